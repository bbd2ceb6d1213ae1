"""What every explorer shares: labeled controls, one reused figure, a browser view.

An explorer owns one matplotlib ``Figure`` (made without pyplot, so it never
appears twice and works with any backend). A slider move calls
:meth:`Explorer.update`, which recomputes through the library and moves the
data of the existing artists. ``update`` is a plain method, so ``benchmarks/``
can time exactly what a slider move costs in the kernel.

What reaches the browser (see ``_view``): the static part of the figure (axes,
ticks, labels, legends) as a PNG at twice its CSS size, drawn and sent only
when it changes, and at every move only the moving artists' data, drawn on a
canvas at the screen's pixel ratio. Subclasses mark those artists with
:meth:`Explorer.dynamic` (``Line2D`` or ``Text``) and change axis limits only
through :meth:`Explorer.set_limits` / :meth:`Explorer.autoscale`, which ask for
a new static layer when the limits really change. Legends and notes that must
stay readable belong outside the axes or among the moving artists (drawn last).

Displayed, an explorer is two outputs: its widget, and a PNG of the start
state captioned that the controls need a running kernel, which static renderers
(nbconvert HTML, GitHub) show and a live JupyterLab hides (``_ipython_display_``).
"""

from __future__ import annotations

import base64
import io
import threading
import time

import ipywidgets as widgets
from IPython.display import display
import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image, ImageDraw, ImageFont

from ._controls import Row, parse_number, slider, unit_html
from ._view import FigureView, no_echo, png_bytes, serialize, set_quietly

__all__ = ["Explorer", "slider", "nice_limits", "parse_number", "unit_html", "status_items",
           "PLOT_WIDTH"]

# Compact rows, so that an explorer with its controls and plots fits the ~600 px
# of notebook area a 1280x720 laptop screen leaves under JupyterLab's bars.
CSS = """<style>
.suspension-explorer .suspension-control { min-height: 26px; height: auto; margin: 0; }
.suspension-explorer .suspension-label { line-height: 1.05; font-size: 12px; margin: 0 4px 0 0;
  height: auto; }
.suspension-explorer .suspension-label sub { line-height: 0; }
.suspension-explorer .suspension-label .widget-html-content { white-space: normal;
  line-height: 1.05; height: auto; }
.suspension-explorer .suspension-unit { white-space: nowrap; }
.suspension-explorer .suspension-wide { grid-column: span 2; }
.suspension-explorer .suspension-span-2 { grid-column: span 2; }
.suspension-explorer .suspension-span-3 { grid-column: span 3; }
.suspension-explorer .suspension-notice { align-self: center; margin: 0 2px; }
.suspension-explorer .widget-text input { height: 22px; font-size: 12px; padding: 0 4px; }
.suspension-explorer .widget-text, .suspension-explorer .widget-slider,
.suspension-explorer .widget-dropdown { height: 24px; margin: 1px 2px; }
.suspension-explorer .widget-dropdown select { height: 22px; font-size: 12px; }
.suspension-explorer .suspension-disabled { opacity: 0.45; }
.suspension-explorer .suspension-status .widget-html-content,
.suspension-explorer .suspension-notice .widget-html-content { white-space: normal;
  line-height: 1.35; font-size: 12px; height: auto; }
</style>"""

#: what every explorer's figure uses: sizes that stay readable at 820 CSS px wide
RC = {"font.size": 9.0, "axes.titlesize": 9.5, "axes.labelsize": 9.0, "legend.fontsize": 8.0,
      "xtick.labelsize": 8.5, "ytick.labelsize": 8.5, "axes.formatter.useoffset": False,
      "axes.formatter.limits": (-4, 5), "legend.handlelength": 1.6,
      "legend.borderaxespad": 0.3}
PLOT_WIDTH = 8.2  # inch: 820 CSS px, the notebook area of a 1280 px screen with the file browser


def status_items(*items: str, sep: str = "; ") -> str:
    """A status line that wraps only between ``items``, never inside one."""
    return sep.join(f"<span style='white-space:nowrap'>{item}</span>" for item in items if item)


STATIC_CAPTION = ("Start state only: the controls of this explorer need a running kernel "
                  "(open the notebook in JupyterLab and run it).")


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


class _Picture:
    """``explorer.image.value``: the figure as currently shown, as PNG bytes."""

    def __init__(self, explorer):
        self._explorer = explorer

    @property
    def value(self) -> bytes:
        return self._explorer.png()


class Explorer:
    """Base class: subclasses build ``self.fig`` and implement ``_draw(**values)``.

    controls  ``{parameter name: widget}``; each widget's value is passed to
              ``_draw`` under that name (sliders from :func:`slider` carry their
              label, unit and number format; others their ``description``)
    figsize   figure size [inch] at ``css_dpi`` CSS pixels per inch: the size
              on the page, whatever the screen; rendered at ``pixel_ratio``
    columns   columns of controls above the figure; 0: one column beside it
    """

    css_dpi = 100       # CSS px per inch of figsize
    pixel_ratio = 2     # background PNG pixels per CSS px (sharp at device pixel ratio 2)

    def __init__(self, controls: dict, figsize=(PLOT_WIDTH, 3.4), columns: int = 3,
                 control_width: str = "266px"):
        self.controls = dict(controls)
        self.fig = Figure(figsize=figsize, dpi=self.css_dpi * self.pixel_ratio,
                          layout="constrained")
        self.canvas = FigureCanvasAgg(self.fig)
        width, height = (round(v * self.css_dpi) for v in figsize)
        self.view = FigureView(width=width, height=height,
                               figure_width=round(figsize[0] * self.fig.dpi))
        self.view.add_class("suspension-plot")
        self.image = _Picture(self)
        self.message = widgets.HTML(layout=widgets.Layout(width=f"{width}px"))
        self.message.add_class("suspension-status")
        self.notice = widgets.HTML()
        self.notice.add_class("suspension-notice")
        # JupyterLab 4.4+ sends widget messages to kernel "subshells": the
        # messages of two controls can be handled on two threads at once, and
        # two updates drawing into one Agg canvas together corrupt its memory
        # (the kernel died with "malloc(): ... corrupted"). One update at a
        # time; reentrant, since an update may set a control (and so call
        # itself) on the same thread.
        self._lock = threading.RLock()
        for control in self.controls.values():
            # Before the rows' own observers: the frame carries the new readout, so
            # the row finds its value box already showing it (no message of its own).
            control.observe(self._on_change, names="value")
            no_echo(control, "value", "index")
        self.rows = {name: self._row(control) for name, control in self.controls.items()}
        # Widgets whose values travel with each frame (see _view.set_quietly).
        self._mirrored = [self.message] + [row.text for row in self.rows.values()
                                           if row.text is not None]
        for box in self._mirrored[1:]:
            no_echo(box, "value")
        self._columns, self._control_width = columns, control_width
        self._dynamic = []
        self._background = None
        self._background_changed = False
        self._background_ids = {}  # background PNG -> its id (see _background_id)
        self._next_background_id = 0
        self._png = None
        self.timing = {}
        with matplotlib.rc_context(RC):
            self._build()
        self.update(**self.values())

    def _row(self, control) -> Row:
        label = getattr(control, "_label", None) or control.description
        unit = getattr(control, "_unit", "")
        fmt = getattr(control, "readout_format", ".3g")
        control.description = ""
        if isinstance(control, (widgets.IntSlider, widgets.SelectionSlider, widgets.FloatSlider)):
            control.readout = False
            control.layout = widgets.Layout(width="auto", flex="1 1 8em", min_width="6em")
        return Row(control, label, unit, fmt, notice=self.notice, lock=self._lock)

    # --- for subclasses ---------------------------------------------------
    def _build(self) -> None:
        """Create the axes and artists once (subclass hook)."""
        raise NotImplementedError

    def _draw(self, **values) -> str:
        """Update the artists' data for ``values``; return a short status text."""
        raise NotImplementedError

    def dynamic(self, *artists):
        """Mark artists whose data change with the sliders (sent at every update)."""
        for artist in artists:
            artist.set_animated(True)
            self._dynamic.append(artist)
        return artists[0] if len(artists) == 1 else artists

    def set_limits(self, ax, xlim=None, ylim=None) -> None:
        """Set axis limits; a real change triggers one full redraw of the static layer."""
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

    def _after_full_draw(self) -> None:
        """Hook: the static layer was just drawn in full (layout may have moved)."""

    # --- the update cycle -----------------------------------------------------
    def values(self) -> dict:
        """The current control values."""
        return {name: control.value for name, control in self.controls.items()}

    def update(self, **values) -> None:
        """Recompute and redraw for ``values`` (what one slider move does).

        One message to the browser: the frame, with the status line and the
        value boxes of the controls (each message of its own would cost the
        browser a few milliseconds more before it paints). Thread-safe: one
        update at a time (see ``_lock``).
        """
        with self._lock:
            self._update(values)

    def _update(self, values: dict) -> None:
        self._drawn = dict(values)
        self._t_start = time.time()
        start, start_cpu = time.perf_counter(), time.thread_time()
        status = self._draw(**values)
        computed = time.perf_counter()
        self._compute_ms = 1e3 * (computed - start)
        # This thread's CPU time: less than the wall time when it waited (for
        # a processor, or for the GIL held by another thread of the kernel).
        self._compute_cpu_ms = 1e3 * (time.thread_time() - start_cpu)
        set_quietly(self.message, "value", status or "")
        for row in self.rows.values():
            row.show_value(quietly=True)
        self._render()
        self.timing = {"compute_ms": 1e3 * (computed - start),
                       "render_ms": 1e3 * (time.perf_counter() - computed),
                       "background": self._background_changed}

    def _render(self) -> None:
        start = time.perf_counter()
        if self._background is None:
            self._draw_static_layer()
        drawn = time.perf_counter()
        background = None
        if self._background_changed:
            background = self._static_png()
            self._background_changed = False
        encoded = time.perf_counter()
        shapes, points = serialize(self._dynamic, self.fig)
        view = self.view
        with view.hold_sync():
            if background is not None and background != view.background:
                view.background = background
                view.background_id = self._background_id(background)
            view.shapes = shapes
            view.points = points
            view.mirror = {w.model_id: {"value": w.value} for w in self._mirrored}
            view.frame += 1
            view.timing = {"compute_ms": getattr(self, "_compute_ms", 0.0),
                           "compute_cpu_ms": getattr(self, "_compute_cpu_ms", 0.0),
                           "draw_ms": 1e3 * (drawn - start),
                           "encode_ms": 1e3 * (encoded - drawn),
                           "serialize_ms": 1e3 * (time.perf_counter() - encoded),
                           "bytes": len(points) + (len(background) if background else 0),
                           "t_start": getattr(self, "_t_start", 0.0),
                           "t_kernel": time.time()}
        self._png = None

    def _background_id(self, png: bytes) -> int:
        """The id of background ``png``: the same picture always the same id, so
        that the browser shows one it decoded before from its cache."""
        if png not in self._background_ids:
            if len(self._background_ids) >= 32:  # bounded: limits change freely
                self._background_ids.clear()
            # Never an id used before: the browser may still hold that picture.
            self._background_ids[png] = self._next_background_id = self._next_background_id + 1
        return self._background_ids[png]

    def _draw_static_layer(self) -> None:
        """Draw the static layer: everything but the dynamic artists (constrained
        layout runs again here, so labels follow the tick labels' width)."""
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(self.fig.bbox)
        self._background_changed = True
        self._after_full_draw()

    def _static_png(self) -> bytes:
        """The static layer just drawn, as PNG bytes for the browser."""
        return png_bytes(self.canvas.buffer_rgba(), self.canvas.get_width_height())

    def png(self) -> bytes:
        """The figure as currently shown (static layer and moving artists), as PNG bytes."""
        with self._lock:  # it draws into the canvas an update draws into
            return self._current_png()

    def _current_png(self) -> bytes:
        if self._png is None:
            self.canvas.restore_region(self._background)
            for artist in self._dynamic:
                if artist.get_visible():
                    self.fig.draw_artist(artist)
            self._png = png_bytes(self.canvas.buffer_rgba(), self.canvas.get_width_height())
            self.canvas.restore_region(self._background)  # the buffer stays the static layer
        return self._png

    def static_png(self) -> bytes:
        """The current picture captioned for static renderers: the controls need a kernel."""
        picture = Image.open(io.BytesIO(self.png())).convert("RGB")
        from matplotlib import font_manager
        size = round(12 * self.pixel_ratio)
        font = ImageFont.truetype(font_manager.findfont("DejaVu Sans"), size)
        strip = round(2.2 * size)
        out = Image.new("RGB", (picture.width, picture.height + strip), "white")
        out.paste(picture, (0, strip))
        ImageDraw.Draw(out).text((round(0.6 * size), round(0.5 * size)), STATIC_CAPTION,
                                 fill=(90, 90, 90), font=font)
        buffer = io.BytesIO()
        out.save(buffer, format="png", optimize=True)
        return buffer.getvalue()

    def _on_change(self, _change) -> None:
        with self._lock:  # the values read and drawn by one and the same update
            values = self.values()
            # Another thread's update, which waited for this one, may find
            # its change already drawn (values are read when an update starts).
            if values != self._drawn:
                self.update(**values)

    @property
    def widget(self) -> widgets.Widget:
        """The whole explorer: controls, status line and figure."""
        rows = [row.widget for row in self.rows.values()]
        if self._columns:
            # The notice (why a control is grayed out, what became of a typed
            # value) takes the free cells of the last row of controls, if any:
            # a line less, so that the half car fits a 1280x720 screen.
            cells = sum(2 if "suspension-wide" in row.box._dom_classes else 1
                        for row in self.rows.values())
            free = -cells % self._columns
            if free:
                self.notice.add_class(f"suspension-span-{free}")
            box = widgets.GridBox(rows + ([self.notice] if free else []),
                                  layout=widgets.Layout(
                grid_template_columns=f"repeat({self._columns}, {self._control_width})",
                grid_gap="0px 10px", width="max-content"))
            parts = [widgets.HTML(CSS), box] + ([] if free else [self.notice]) + [self.view,
                                                                                 self.message]
            whole = widgets.VBox(parts)
        else:
            controls = widgets.VBox(rows + [self.notice], layout=widgets.Layout(
                width=self._control_width, min_width=self._control_width, margin="0 1em 0 0"))
            whole = widgets.HBox([widgets.HTML(CSS, layout=widgets.Layout(display="none")),
                                  controls, widgets.VBox([self.view, self.message])])
        whole.add_class("suspension-explorer")
        return whole

    def _repr_mimebundle_(self, include=None, exclude=None):
        """The widget's view (for front ends that ask for a bundle rather than
        calling :meth:`_ipython_display_`)."""
        data = self.widget._repr_mimebundle_(include=include, exclude=exclude)
        data, metadata = data if isinstance(data, tuple) else (data, {})
        data = dict(data)
        data["text/plain"] = (f"{type(self).__name__}: an interactive explorer "
                              "(needs a running kernel)")
        return data, dict(metadata or {})

    def static_bundle(self) -> tuple[dict, dict]:
        """The captioned start picture as an image output ``(data, metadata)``."""
        data = {"image/png": base64.b64encode(self.static_png()).decode("ascii"),
                "text/plain": f"{type(self).__name__}: {STATIC_CAPTION}"}
        return data, {"image/png": {"width": self.view.width}}

    def _ipython_display_(self):
        """Two outputs: the widget, then its captioned start picture as a plain image.

        Renderers without a kernel (nbconvert HTML, GitHub) show the picture: the
        widget's view is empty there, whether or not its state was saved. Where
        the widget renders live, its script hides the image output that follows
        it (figure_view.js), so JupyterLab shows the explorer alone.
        """
        data, metadata = self._repr_mimebundle_()
        display(data, metadata=metadata, raw=True)
        data, metadata = self.static_bundle()
        display(data, metadata=metadata, raw=True)
