"""A figure shown in the browser as a sharp static PNG plus moving parts drawn from data.

Why: a slider move used to send a whole PNG of the figure (72 dpi, stretched by
the page, so blurry on high-DPI screens). A PNG at the device's pixel ratio 2
has four times the pixels: encoding it in the kernel and decoding it in the
browser would cost more than the simulation. Here the static part of the figure
(axes, ticks, labels, legends) is a PNG at twice its CSS size, sent only when it
changes (new axis limits); a slider move sends only the moving artists, as
figure-pixel coordinates in one Float32 buffer and a short JSON list of styles,
and :file:`figure_view.js` draws them on a canvas at the screen's pixel ratio.

The matplotlib artists stay the single description of the picture: the same
figure renders a complete PNG (``Explorer.png``) for tests and static pages.

One slider move, one message to the browser: the frame also carries the new
values of the explorer's other widgets that change with it (status line, value
boxes) in ``mirror``; the kernel sets them without sending them
(:func:`set_quietly`) and the browser sets them on their models from the frame.
Each message costs the browser some milliseconds of parsing and dispatch, more
than drawing the frame itself.

Supported moving artists: ``Line2D`` (any line style, the markers ``o s D ^ v
| _ x X +``) and ``Text`` (one font size, no rotation, optional box).
"""

from __future__ import annotations

import functools
import io
import pathlib

import anywidget
import numpy as np
import traitlets
from matplotlib import rcParams
from matplotlib.colors import to_hex
from matplotlib.lines import Line2D
from matplotlib.path import Path
from matplotlib.text import Text
from PIL import Image

__all__ = ["FigureView", "serialize", "simplified", "png_bytes", "set_quietly", "no_echo"]

_MARKERS = {"o", "s", "D", "^", "v", "|", "_", "x", "X", "+"}


class FigureView(anywidget.AnyWidget):
    """The browser view: background PNG, moving shapes, their coordinates."""

    _esm = pathlib.Path(__file__).with_name("figure_view.js")
    width = traitlets.Int(600).tag(sync=True)           # CSS px
    height = traitlets.Int(400).tag(sync=True)          # CSS px
    figure_width = traitlets.Int(1200).tag(sync=True)   # px of the background PNG
    background = traitlets.Bytes(b"").tag(sync=True)    # PNG of the static layer
    background_id = traitlets.Int(0).tag(sync=True)     # changes with background
    shapes = traitlets.List([]).tag(sync=True)          # styles, offsets into points
    points = traitlets.Bytes(b"").tag(sync=True)        # float32 x, y pairs [px]
    frame = traitlets.Int(0).tag(sync=True)             # one per update
    timing = traitlets.Dict({}).tag(sync=True)          # kernel-side ms, for benchmarks
    # {model id: {trait: value}} of other widgets, set in the browser with the frame
    mirror = traitlets.Dict({}).tag(sync=True)


def set_quietly(widget, name: str, value) -> bool:
    """Set ``widget.name = value`` in the kernel without a message to the browser
    (a frame's ``mirror`` carries it); True if the value changed.

    ipywidgets sends no update for a value equal to its "property lock" (the
    value the browser just sent, normally): lock the new value while setting it,
    then restore the lock (this may run while the browser's own update of this
    widget is being handled). ``value`` must be its own JSON form (str, number).
    """
    if getattr(widget, name) == value:
        return False
    saved = widget._property_lock
    widget._property_lock = {**saved, name: value}
    try:
        setattr(widget, name, value)
    finally:
        widget._property_lock = saved
    return True


def no_echo(widget, *names: str) -> None:
    """No "echo" of the browser's updates of ``names`` back to the browser.

    ipywidgets 8 answers every update from the browser with a copy of it (for
    other browsers showing the same widget): one more message per slider move,
    handled by the browser before the new frame. traitlets reads the per-instance
    ``_<name>_metadata`` before the trait's own metadata.
    """
    for name in names:
        setattr(widget, f"_{name}_metadata", {"echo_update": False})


def png_bytes(rgba: memoryview, size: tuple[int, int]) -> bytes:
    """PNG of an RGBA buffer (fast settings: thrown away after one use)."""
    frame = Image.frombuffer("RGBA", size, rgba, "raw", "RGBA", 0, 1)
    buffer = io.BytesIO()
    frame.convert("RGB").save(buffer, format="png", compress_level=1)
    return buffer.getvalue()


@functools.lru_cache(maxsize=512)
def _hex(color) -> str:
    return to_hex(color, keep_alpha=True)


def _color(color) -> str | None:
    """``#rrggbbaa`` of a matplotlib color, None for no color (remembered: the
    same few colors come back at every frame)."""
    if color is None or (isinstance(color, str) and color.lower() == "none"):
        return None
    try:
        return _hex(color)
    except TypeError:  # unhashable (an array of RGBA values)
        return to_hex(color, keep_alpha=True)


def _clip(artist, height: float):
    box = artist.get_clip_box() if artist.get_clip_on() else None
    if box is None:
        return None
    return [float(box.x0), float(height - box.y1), float(box.x1), float(height - box.y0)]


def simplified(xy: np.ndarray) -> np.ndarray:
    """The polyline ``xy`` [px] with the vertices matplotlib's own renderer would
    drop: runs of nearly collinear points merged within ``path.simplify_threshold``
    (1/9 px) of the line, as Agg does for the same line (``Path.cleaned``). NaN
    rows (gaps in the line) are kept as single NaN rows between the pieces.

    Why: a browser without a GPU strokes a wide line at a cost proportional to
    its segments (07's four 1251-point traces took 12 ms of the page's frame).
    """
    if len(xy) < 128 or not rcParams["path.simplify"]:  # matplotlib's own lower bound
        return xy
    path = Path(xy).cleaned(remove_nans=True, simplify=True)
    keep = path.codes != Path.STOP
    # ... and a vertex repeated (simplification ends on a copy of the last one)
    keep[1:] &= np.any(path.vertices[1:] != path.vertices[:-1], axis=1)
    vertices, codes = path.vertices[keep], path.codes[keep]
    breaks = np.flatnonzero(codes[1:] == Path.MOVETO) + 1  # a gap before each new piece
    return np.insert(vertices, breaks, np.nan, axis=0)


def _line(line: Line2D, height: float, px_per_pt: float, chunks: list) -> dict:
    xy = np.column_stack([np.asarray(line.get_xdata(), float),
                          np.asarray(line.get_ydata(), float)])
    if len(xy):
        with np.errstate(all="ignore"):
            xy = line.get_transform().transform(xy)
        if line.get_marker() in (None, "None", "none", "", " "):  # every marker is drawn
            xy = simplified(xy)
        xy[:, 1] = height - xy[:, 1]
    start = sum(len(c) for c in chunks)
    chunks.append(xy.astype(np.float32))
    style = line.get_linestyle()
    lw = line.get_linewidth() * px_per_pt if style not in ("None", "none", " ", "") else 0.0
    offset, dash = getattr(line, "_dash_pattern", (0, None))
    shape = {"kind": "line", "start": start, "count": len(xy), "color": _color(line.get_color()),
             "lw": lw, "dash": [d * px_per_pt for d in dash] if dash else [],
             "cap": line.get_solid_capstyle() if not dash else line.get_dash_capstyle(),
             "alpha": 1.0 if line.get_alpha() is None else float(line.get_alpha()),
             "clip": _clip(line, height)}
    mark = line.get_marker()
    if mark not in (None, "None", "none", "", " "):
        if mark not in _MARKERS:
            raise ValueError(f"marker {mark!r} of a moving line cannot be drawn in the browser "
                             f"(choose one of {sorted(_MARKERS)})")
        shape.update(marker=mark, ms=line.get_markersize() * px_per_pt,
                     mew=line.get_markeredgewidth() * px_per_pt,
                     mfc=_color(line.get_markerfacecolor()),
                     mec=_color(line.get_markeredgecolor()))
    return shape


def _text(text: Text, height: float, px_per_pt: float) -> dict | None:
    if not text.get_text():
        return None
    if text.get_rotation() not in (0, 0.0):
        raise ValueError("a moving text cannot be rotated")
    x, y = text.get_transform().transform(text.get_unitless_position())
    shape = {"kind": "text", "text": text.get_text(), "x": float(x), "y": float(height - y),
             "size": text.get_fontsize() * px_per_pt, "color": _color(text.get_color()),
             "weight": "bold" if text.get_fontweight() in ("bold", 700, "heavy") else "normal",
             "family": "DejaVu Sans, Arial, sans-serif", "ha": text.get_horizontalalignment(),
             "va": text.get_verticalalignment(),
             "alpha": 1.0 if text.get_alpha() is None else float(text.get_alpha()),
             "clip": _clip(text, height) if text.get_clip_on() else None}
    patch = text.get_bbox_patch()
    if patch is not None:
        style = patch.get_boxstyle()
        pad = getattr(style, "pad", 0.3) * text.get_fontsize() * px_per_pt
        shape["box"] = {"fc": _color(patch.get_facecolor()), "ec": _color(patch.get_edgecolor()),
                        "lw": patch.get_linewidth() * px_per_pt, "pad": pad,
                        "round": type(style).__name__ in ("Round", "Round4")}
    return shape


def serialize(artists, fig) -> tuple[list, bytes]:
    """Shapes and packed coordinates of the visible ``artists`` of ``fig``, in the
    pixels of the figure as rendered (origin top left)."""
    height = fig.bbox.height
    px_per_pt = fig.dpi / 72.0
    shapes, chunks = [], []
    for artist in artists:
        if not artist.get_visible():
            continue
        if isinstance(artist, Line2D):
            shapes.append(_line(artist, height, px_per_pt, chunks))
        elif isinstance(artist, Text):
            shape = _text(artist, height, px_per_pt)
            if shape:
                shapes.append(shape)
        else:
            raise TypeError(f"a moving {type(artist).__name__} cannot be drawn in the browser: "
                            "use Line2D or Text")
    points = np.concatenate(chunks) if chunks else np.zeros((0, 2), np.float32)
    return shapes, np.ascontiguousarray(points, dtype="<f4").tobytes()
