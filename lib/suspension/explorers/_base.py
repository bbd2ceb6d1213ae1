"""What every explorer shares: sliders, one reused figure, a PNG image widget.

An explorer owns one matplotlib ``Figure`` (made without pyplot, so it never
appears twice and works with any backend) and shows it as an
``ipywidgets.Image``. A slider move calls :meth:`Explorer.update`, which
recomputes through the library, moves the data of the existing artists and
re-renders the PNG: no new figure, no Output widget. ``update`` is a plain
method, so ``benchmarks/`` can time exactly what a slider move costs.

Rendering text (tick labels, titles, legends) is most of the cost of a
matplotlib draw. So the static part of the figure is drawn once and kept as a
bitmap; a slider move only restores that bitmap and draws the artists that
changed (blitting). Subclasses mark those artists with :meth:`Explorer.dynamic`
and change axis limits only through :meth:`Explorer.set_limits`, which asks for
a full redraw when the limits really change. An explorer that registers no
dynamic artist is simply redrawn in full at every update.
"""

from __future__ import annotations

import io

import ipywidgets as widgets
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

__all__ = ["Explorer", "slider", "nice_limits"]


def slider(name: str, unit: str, min: float, max: float, step: float, value: float,
           fmt: str = ".3g") -> widgets.FloatSlider:
    """A float slider labeled ``name [unit]``, updating while it is dragged."""
    label = f"{name} [{unit}]" if unit else name
    return widgets.FloatSlider(value=value, min=min, max=max, step=step, description=label,
                               readout_format=fmt, continuous_update=True,
                               style={"description_width": "8em"},
                               layout=widgets.Layout(width="26em"))


def nice_limits(low: float, high: float, margin: float = 0.05) -> tuple[float, float]:
    """Limits around ``[low, high]`` rounded outwards to a 1-2-5 step (stable while data moves)."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return (-1.0, 1.0)
    if high - low <= 1e-12 * max(1.0, abs(high), abs(low)):
        pad = max(abs(high), 1e-9) * 0.5
        low, high = low - pad, high + pad
    span = (high - low) * (1 + 2 * margin)
    exponent = np.floor(np.log10(span / 8))
    step = min(m * 10 ** exponent for m in (1, 2, 2.5, 5, 10) if m * 10 ** exponent * 8 >= span)
    return (float(np.floor((low - margin * (high - low)) / step) * step),
            float(np.ceil((high + margin * (high - low)) / step) * step))


class Explorer:
    """Base class: subclasses build ``self.fig`` and implement ``_draw(**values)``.

    controls  ``{parameter name: widget}``; each widget's value is passed to
              ``_draw`` under that name
    figsize   figure size [inch]; rendered at ``dpi`` (72) pixels per inch
    """

    dpi = 72

    def __init__(self, controls: dict, figsize=(9.0, 4.0)):
        self.controls = dict(controls)
        self.fig = Figure(figsize=figsize, dpi=self.dpi, layout="constrained")
        self.canvas = FigureCanvasAgg(self.fig)
        self.image = widgets.Image(format="png")
        self.message = widgets.HTML()
        self._dynamic = []
        self._background = None
        self._build()
        for control in self.controls.values():
            control.observe(self._on_change, names="value")
        self.update(**self.values())

    # --- for subclasses ---------------------------------------------------
    def _build(self) -> None:
        """Create the axes and artists once (subclass hook)."""
        raise NotImplementedError

    def _draw(self, **values) -> str:
        """Update the artists' data for ``values``; return a short status text."""
        raise NotImplementedError

    def dynamic(self, *artists):
        """Mark artists whose data change with the sliders (drawn on every update)."""
        for artist in artists:
            artist.set_animated(True)
            self._dynamic.append(artist)
        return artists[0] if len(artists) == 1 else artists

    def set_limits(self, ax, xlim=None, ylim=None) -> None:
        """Set axis limits; a real change triggers one full redraw of the figure."""
        for lim, get, put in ((xlim, ax.get_xlim, ax.set_xlim), (ylim, ax.get_ylim, ax.set_ylim)):
            if lim is not None and not np.allclose(get(), lim, rtol=1e-9, atol=0):
                put(lim)
                self._background = None

    def autoscale(self, ax, low: float, high: float, axis: str = "y") -> None:
        """Fit the ``axis`` limits to data in ``[low, high]``, with hysteresis.

        The limits stay as they are while they hold the data and the data fill
        at least 40 % of them, so small slider moves never trigger a full redraw.
        """
        current = ax.get_ylim() if axis == "y" else ax.get_xlim()
        lo, hi = min(current), max(current)
        if lo <= low and high <= hi and (high - low) >= 0.4 * (hi - lo):
            return
        lim = nice_limits(low, high)
        self.set_limits(ax, **{f"{axis}lim": lim})

    def redraw_all(self) -> None:
        """Ask for a full redraw at the next update (e.g. after changing a text)."""
        self._background = None

    # --- the update cycle -----------------------------------------------------
    def values(self) -> dict:
        """The current control values."""
        return {name: control.value for name, control in self.controls.items()}

    def update(self, **values) -> None:
        """Recompute and redraw for ``values`` (what one slider move does)."""
        status = self._draw(**values)
        self.message.value = status or ""
        self._render()

    def _render(self) -> None:
        if not self._dynamic:
            self.canvas.draw()
        else:
            if self._background is None:
                # The static layer: everything but the dynamic artists, once.
                self.canvas.draw()
                self._background = self.canvas.copy_from_bbox(self.fig.bbox)
            else:
                self.canvas.restore_region(self._background)
            for artist in self._dynamic:
                if artist.get_visible():
                    self.fig.draw_artist(artist)
        width, height = self.canvas.get_width_height()
        frame = Image.frombuffer("RGBA", (width, height), self.canvas.buffer_rgba(),
                                 "raw", "RGBA", 0, 1)
        buffer = io.BytesIO()
        # Fast PNG settings: the image is sent to the browser once and thrown away.
        frame.convert("RGB").save(buffer, format="png", compress_level=1)
        self.image.value = buffer.getvalue()

    def png(self) -> bytes:
        """The figure as currently shown, as PNG bytes."""
        return bytes(self.image.value)

    def _on_change(self, _change) -> None:
        self.update(**self.values())

    @property
    def widget(self) -> widgets.Widget:
        """The whole explorer: controls, status line and figure."""
        box = widgets.GridBox(list(self.controls.values()),
                              layout=widgets.Layout(grid_template_columns="repeat(2, 27em)"))
        return widgets.VBox([box, self.message, self.image])

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)
