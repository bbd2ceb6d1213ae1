"""Drawing pieces for the lessons' model sketches and free-body diagrams.

One set of springs, dampers, masses, forces and ground, so every lesson draws
them alike and none keeps a private copy::

    fig, ax = plt.subplots()
    ground(ax, -0.8, 0.8)
    spring(ax, -0.2, 0.0, 0.8, label="$K_u$")
    damper(ax, 0.2, 0.0, 0.8, label="$b_u$")
    mass(ax, 0.0, 1.05, 0.9, 0.5, "$M_u$")
    force(ax, (0.5, 1.05), (0.5, 1.45), "$F_t$")

Coordinates are the axes' data units (the sketches are not to scale).
:func:`zigzag` and :func:`damper_outline` return bare geometry, for drawings
whose artists move (``suspension.animation``).
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import FancyBboxPatch, Rectangle

__all__ = ["zigzag", "damper_outline", "spring", "damper", "mass", "force", "ground"]


def zigzag(x: float, y0: float, y1: float, width: float = 0.07, turns: int = 6,
           lead: float = 0.18) -> tuple[np.ndarray, np.ndarray]:
    """A spring drawn as a zig-zag from (x, y0) to (x, y1).

    width  half-width of the zig-zag; turns  number of full zigs;
    lead   straight fraction at each end [-]. Returns ``(xs, ys)``; the first
    point is (x, y0) and the last (x, y1) exactly.
    """
    n = 2 * turns
    s = np.concatenate(([0.0, lead], lead + (1 - 2 * lead) * (np.arange(1, n) / n),
                        [1 - lead, 1.0]))
    offsets = np.zeros_like(s)
    offsets[2:-2] = width * np.where(np.arange(1, n) % 2 == 1, 1.0, -1.0)
    return x + offsets, y0 + s * (y1 - y0)


def damper_outline(x: float, y0: float, y1: float, width: float = 0.05,
                   cylinder: float = 0.36, rod: float = 0.36,
                   collar: float = 0.06) -> tuple[tuple, tuple]:
    """A damper from (x, y0) (cylinder side) to (x, y1) (rod side).

    Returns two polylines ``((xs, ys), (xs, ys))``: the cylinder, fixed to the
    lower end (``collar`` above it, ``cylinder`` long), and the piston on a rod
    of length ``rod`` hanging from the upper end, so the piston slides in the
    cylinder as the damper shortens and extends (it is kept inside the cylinder
    when the travel is drawn larger than the damper).
    """
    bottom, top = y0 + collar, y0 + collar + cylinder
    cyl_x = np.array([x, x, x - width, x - width, x + width, x + width, x])
    cyl_y = np.array([y0, bottom, bottom, top, top, bottom, bottom])
    piston = min(max(y1 - rod, bottom + 0.01), top)
    rod_x = np.array([x - 0.8 * width, x + 0.8 * width, x, x])
    rod_y = np.array([piston, piston, piston, y1])
    return (cyl_x, cyl_y), (rod_x, rod_y)


def _label(ax, x, y, text, side, gap, fontsize):
    if text:
        dx = gap if side == "right" else -gap
        ax.text(x + dx, y, text, ha="left" if side == "right" else "right", va="center",
                fontsize=fontsize)


def spring(ax, x: float, y0: float, y1: float, *, width: float = 0.1, turns: int = 5,
           lead: float = 0.15, label: str | None = None, side: str = "left",
           fontsize: float = 11, **line):
    """A spring from (x, y0) to (x, y1), labeled on ``side``; returns its line."""
    line = {"color": "k", "lw": 1.2} | line
    xs, ys = zigzag(x, y0, y1, width=width, turns=turns, lead=lead)
    (artist,) = ax.plot(xs, ys, **line)
    _label(ax, x, 0.5 * (y0 + y1), label, side, width + 0.05, fontsize)
    return artist


def damper(ax, x: float, y0: float, y1: float, *, width: float = 0.1,
           label: str | None = None, side: str = "right", fontsize: float = 11, **line):
    """A dashpot from (x, y0) (cylinder) to (x, y1) (piston rod), at mid-stroke."""
    line = {"color": "k", "lw": 1.2} | line
    span = y1 - y0
    (cx, cy), (rx, ry) = damper_outline(x, y0, y1, width=width, cylinder=0.45 * span,
                                        rod=0.5 * span, collar=0.2 * span)
    artists = ax.plot(cx, cy, **line) + ax.plot(rx, ry, **line)
    # The piston head, drawn thicker so the dashpot reads at a glance.
    artists += ax.plot(rx[:2], ry[:2], **(line | {"lw": 2.5 * line["lw"]}))
    _label(ax, x, 0.5 * (y0 + y1), label, side, width + 0.05, fontsize)
    return artists


def mass(ax, x: float, y: float, width: float, height: float, label: str = "",
         color: str = "#cfe3f5", fontsize: float = 12):
    """A rounded block centered at (x, y) with ``label`` inside; returns the patch."""
    patch = ax.add_patch(FancyBboxPatch((x - width / 2, y - height / 2), width, height,
                                        boxstyle="round,pad=0.02", fc=color, ec="k", lw=1.2))
    if label:
        ax.text(x, y, label, ha="center", va="center", fontsize=fontsize)
    return patch


def force(ax, tail, head, label: str = "", color: str = "C3", *, side: str = "right",
          fontsize: float = 11, lw: float = 1.8, gap: float = 0.06, **arrow):
    """A force arrow from ``tail`` to ``head`` (x, y), labeled ``gap`` beside it
    (a vertical arrow at its middle, any other beside its head)."""
    ax.annotate("", xy=head, xytext=tail,
                arrowprops=dict(arrowstyle="-|>", color=color, lw=lw, mutation_scale=16) | arrow)
    if label:
        dx = gap if side == "right" else -gap
        ax.text(head[0] + dx, 0.5 * (tail[1] + head[1]) if tail[0] == head[0] else head[1],
                label, color=color, fontsize=fontsize, va="center",
                ha="left" if side == "right" else "right")


def ground(ax, x0: float, x1: float, y: float = 0.0, depth: float = 0.12):
    """Hatched ground (or road) surface from x0 to x1 at height y."""
    ax.add_patch(Rectangle((x0, y - depth), x1 - x0, depth, fc="0.9", ec="none", hatch="///"))
    ax.plot([x0, x1], [y, y], color="0.3", lw=1.5)
