"""Explorer of lesson 02: pitch inertia, radius of gyration, dynamic index.

Sliders: body mass M, the two lever arms l_f (CG to front axle; code name
l1) and l_r (CG to rear axle; l2), and the dynamic index DI of the real body.
The two-point-mass model always has DI = 1; a real body's inertia is DI times
the two-mass value, I_yy = DI M l_f l_r, so the radius of gyration is
r_g = sqrt(DI l_f l_r) (the report's k; labels follow notebooks/notation.md).

Left: the body as two point masses over the axles (marker area proportional
to the mass) and, below it, the dumbbell with the same mass and the same
inertia (M/2 at +-r_g from the CG). Right: how the rear axle point of the body
at rest starts to move when a vertical force pushes the front axle point, as
a fraction of the center of gravity's acceleration F/M, against DI, with the
current body marked.

Every axis range is fixed, so the base class draws the axes, ticks, titles
and legends once; a slider move redraws only the artists marked dynamic.
"""

from __future__ import annotations

import numpy as np

from .. import data
from ..inertia import (axle_loads, dynamic_index, initial_axle_accelerations,
                       pitch_inertia, radius_of_gyration)
from ._base import PLOT_WIDTH, Explorer, slider, status_items

__all__ = ["InertiaExplorer"]

_DI_MIN, _DI_MAX = 0.5, 1.5
_Y_BODY, _Y_DUMBBELL = 0.6, -0.6  # heights of the two rows in the body sketch [m]
_MASS_MARKER = 32.0               # marker size [pt] of a 1000 kg lump


class InertiaExplorer(Explorer):
    """Sliders for M [kg], l1 [m], l2 [m] and the dynamic index DI [-].

    The defaults are the source report's car (``data/half_car.json``:
    Mb, a, b, and the DI implied by its Iyy).
    """

    #: test force at the front axle point [N] (the plotted ratio does not depend on it)
    force = 1000.0

    def __init__(self, M: float | None = None, l1: float | None = None,
                 l2: float | None = None, DI: float | None = None):
        seed = data.load_parameter_set("half_car").values
        M = seed["Mb"] if M is None else M
        l1 = seed["a"] if l1 is None else l1
        l2 = seed["b"] if l2 is None else l2
        if DI is None:
            DI = dynamic_index(radius_of_gyration(seed["Iyy"], seed["Mb"]), seed["a"], seed["b"])
        controls = {
            "M": slider("M", "kg", 200.0, 2000.0, 5.0, M, fmt=".0f", label="body mass M"),
            "l1": slider("l1", "m", 0.5, 2.5, 0.01, l1, fmt=".2f", label="front lever arm l<sub>f</sub>"),
            "l2": slider("l2", "m", 0.5, 2.5, 0.01, l2, fmt=".2f", label="rear lever arm l<sub>r</sub>"),
            "DI": slider("DI", "-", _DI_MIN, _DI_MAX, 0.01, DI, fmt=".2f",
                         label="dynamic index DI"),
        }
        super().__init__(controls, figsize=(PLOT_WIDTH, 3.6), columns=2)

    # -- figure -----------------------------------------------------------------
    def _build(self) -> None:
        ax, bx = self.fig.subplots(1, 2, width_ratios=(1.2, 1.0))
        self.ax_body, self.ax_acc = ax, bx
        keep = self.dynamic  # artists that move with the sliders; the rest is drawn once

        ax.set_title("Two point masses, and the dumbbell of equal inertia")
        ax.set_xlabel("position along the body, front to the right [m]")
        ax.set_yticks([])  # the two rows are a sketch: no vertical scale
        ax.set_xlim(-3.65, 3.65)  # the largest dumbbell (r_g = 3.06 m, M = 2000 kg) fits
        ax.set_ylim(-1.45, 1.55)
        ax.axvline(0.0, color="0.75", lw=0.8, zorder=0)
        ax.text(-3.55, _Y_BODY + 0.3, "body model", fontsize=9, color="0.3")
        ax.text(-3.55, _Y_DUMBBELL + 0.3, r"same $M$ and $I_{yy}$", fontsize=9, color="0.3")
        self._beam = keep(ax.plot([], [], color="0.35", lw=3, solid_capstyle="round")[0])
        # One artist per lump: each marker gets its own size.
        self._masses = [keep(ax.plot([], [], "o", color="tab:blue", alpha=0.85, ls="none",
                                     label=label)[0])
                        for label in ("$M_f$, $M_r$ over the axles", None)]
        ax.plot([0.0], [_Y_BODY], marker="X", ms=10, color="k", ls="none", zorder=5,
                label="center of gravity")
        self._dumbbell = keep(ax.plot([], [], "-o", color="tab:orange", lw=2, ms=13,
                                      alpha=0.85, label=r"$M/2$ at $\pm r_g$")[0])
        self._k_two_mass = keep(ax.plot([], [], "|", color="tab:blue", ms=18, mew=2,
                                        ls="none", label=r"$\pm\sqrt{l_f\, l_r}$ (two masses)")[0])
        # The push F: a shaft and its head (moving artists are lines and texts).
        self._force = keep(ax.plot([], [], color="tab:red", lw=2)[0])
        self._force_head = keep(ax.plot([], [], "^", color="tab:red", ms=9)[0])
        self._force_label = keep(ax.text(0, 0, "F", color="tab:red", ha="left",
                                         va="bottom"))
        self._mass_labels = [keep(ax.text(0, 0, "", ha="center", va="top", fontsize=9))
                             for _ in range(2)]
        # At the bottom, below the dumbbell: clear of the push F at any l1.
        self._summary = keep(ax.text(-3.55, -1.4, "", ha="left", va="bottom", fontsize=8.5))
        # Below the axes: the lumps and the dumbbell never cover it.
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, ncols=2,
                  frameon=False, handletextpad=0.3, columnspacing=0.8, markerscale=0.6)

        # Rear point over the center of gravity's acceleration: 1 - 1/DI,
        # independent of M, l1, l2 and F, so the curve itself never moves.
        grid = np.linspace(_DI_MIN, _DI_MAX, 201)
        ratio = 1.0 - 1.0 / grid
        bx.set_title("Rear axle point under a push at the front axle")
        bx.set_xlabel(r"dynamic index $DI = r_g^2/(l_f\, l_r)$ [–]")
        bx.set_ylabel(r"rear acceleration / $(F/M)$ at $t = 0$ [–]")
        bx.set_xlim(_DI_MIN - 0.04, _DI_MAX + 0.04)  # room for the marker at either end
        bx.set_ylim(-1.1, 0.6)
        bx.axhline(0.0, color="0.6", lw=0.8)
        bx.axvline(1.0, color="0.6", lw=0.8, ls=":")
        bx.plot(grid, ratio, color="tab:green", label=r"rear point: $1 - 1/DI$")
        bx.text(0.97, -0.72, "DI < 1: the rear\nstarts downwards", fontsize=9, ha="right",
                va="top")
        bx.text(1.48, 0.56, "DI > 1: the rear\nstarts upwards", fontsize=9, ha="right",
                va="top")
        self._rear_now = keep(bx.plot([], [], "o", color="tab:green", ms=9, ls="none",
                                      label="current body")[0])
        bx.legend(loc="lower right", fontsize=8)
        bx.grid(alpha=0.3)

    @property
    def _y_per_pt(self) -> float:
        """Data units of the body sketch's y axis per point (a fixed axes range)."""
        lo, hi = self.ax_body.get_ylim()
        return (hi - lo) / (self.ax_body.bbox.height * 72.0 / self.fig.dpi)

    def _draw(self, *, M: float, l1: float, l2: float, DI: float) -> str:
        Mf, Mr = axle_loads(M, l1, l2)
        I_two_mass = pitch_inertia(M, l1, l2)
        Iyy = DI * I_two_mass  # the real body's inertia, by the definition of DI
        k = radius_of_gyration(Iyy, M)
        k_two_mass = radius_of_gyration(I_two_mass, M)
        di = dynamic_index(k, l1, l2)
        a_front, a_rear = initial_axle_accelerations(self.force, M, Iyy, l1, l2)
        bounce = self.force / M  # acceleration of the center of gravity [m/s^2]

        self._beam.set_data([-l2, l1], [_Y_BODY, _Y_BODY])
        # Marker area proportional to mass: size (a length) goes with sqrt(mass).
        for artist, x, mass in zip(self._masses, (l1, -l2), (Mf, Mr)):
            artist.set_data([x], [_Y_BODY])
            artist.set_markersize(_MASS_MARKER * np.sqrt(mass / 1000.0))
        self._dumbbell.set_data([-k, k], [_Y_DUMBBELL, _Y_DUMBBELL])
        self._dumbbell.set_markersize(_MASS_MARKER * np.sqrt(0.5 * M / 1000.0))
        self._k_two_mass.set_data([-k_two_mass, k_two_mass], [_Y_DUMBBELL, _Y_DUMBBELL])
        # Arrow from its tail on the body (xytext) to its head above (xy): F is upwards.
        self._force.set_data([l1, l1], [_Y_BODY + 0.12, _Y_BODY + 0.74])
        self._force_head.set_data([l1], [_Y_BODY + 0.78])
        self._force_label.set_position((l1 + 0.06, _Y_BODY + 0.45))
        for label, x, value, name in ((self._mass_labels[0], l1, Mf, "$M_f$"),
                                      (self._mass_labels[1], -l2, Mr, "$M_r$")):
            # Below the disc whatever its size: its radius in data units, plus a gap.
            radius = (_MASS_MARKER * np.sqrt(value / 1000.0) / 2 + 3) * self._y_per_pt
            label.set_position((x, _Y_BODY - radius))
            label.set_text(f"{name} = {value:.0f} kg")
        self._summary.set_text(f"$I_{{yy}}$ = {Iyy:.1f} kg m\u00b2,  $r_g$ = {k:.3f} m,  "
                               f"$DI$ = {di:.2f}")
        self._rear_now.set_data([di], [a_rear / bounce])

        rear = round(a_rear, 3) + 0.0  # no "-0.000" when the rear does not move
        sign = lambda v: f"{v:+.3f}".replace("-", "&minus;")  # noqa: E731
        return status_items(
            f"M<sub>f</sub> = {Mf:.1f} kg, M<sub>r</sub> = {Mr:.1f} kg",
            f"I<sub>yy</sub> = {Iyy:.1f} kg m\u00b2 (two-mass model: {I_two_mass:.1f} kg m\u00b2)",
            f"r<sub>g</sub> = {k:.3f} m (two masses: &radic;(l<sub>f</sub> l<sub>r</sub>) = "
            f"{k_two_mass:.3f} m)",
            f"DI = {di:.2f}",
            f"F = {self.force:g} N up at the front axle",
            f"accelerations: CG {sign(bounce)}, front axle {sign(a_front)}, "
            f"rear axle {sign(rear)} m/s\u00b2")
