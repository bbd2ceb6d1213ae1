"""Lesson 03 explorer: the quarter car's step response and frequency response.

Sliders for Ms, Mu [kg], Ks [N/m], bs [N s/m], Ku [N/m] and the road step
height h [m]. Three panels of one figure: the body, wheel and road heights
after the step; the body acceleration after the step; and, against
frequency, the three ratios that sum up a suspension, all in m per m of road:
body displacement (comfort), suspension travel (space needed) and tire
deflection (road holding: the dynamic tire force is Ku times it). Dotted
lines mark the two natural frequencies. Everything is computed by
``QuarterCar.simulate`` and ``QuarterCar.frequency_response``.
"""

from __future__ import annotations

import numpy as np

from .. import roads
from ..quarter_car import QuarterCar
from ._base import PLOT_WIDTH, Explorer, slider, status_items

__all__ = ["QuarterCarExplorer"]

# A legend above its axes, under the title (no moving curve reaches it).
_ABOVE = {"loc": "lower left", "bbox_to_anchor": (0.0, 1.0), "frameon": False,
          "borderaxespad": 0.1, "handlelength": 1.2, "columnspacing": 0.8,
          "handletextpad": 0.4, "fontsize": 7.5}


class QuarterCarExplorer(Explorer):
    """Step and frequency response of ``QuarterCar(Ms, Mu, Ks, bs, Ku)``.

    model   the car whose values the sliders start from
            (default ``QuarterCar.seed()``: the report's appendix A car without its seat)
    height  road step height the slider starts from [m]
    t_end   plotted time window [s]
    """

    dt = 2e-3        # s; exact at any dt (matrix exponential), 23 samples per period at 22 Hz
    every = 2        # plot every 2nd sample: 1251 points per line for 5 s
    f = np.geomspace(0.3, 40.0, 300)  # Hz

    def __init__(self, model: QuarterCar | None = None, height: float = 0.1,
                 t_end: float = 5.0):
        model = QuarterCar.seed() if model is None else model
        self.t_end = t_end
        controls = {
            "Ms": slider("Ms", "kg", 150.0, 600.0, 5.0, model.Ms, fmt=".0f",
                         label="body mass M<sub>s</sub>"),
            "Mu": slider("Mu", "kg", 20.0, 100.0, 1.0, model.Mu, fmt=".0f",
                         label="wheel mass M<sub>u</sub>"),
            "Ks": slider("Ks", "N/m", 10000.0, 80000.0, 500.0, model.Ks, fmt=".0f",
                         label="spring K<sub>s</sub>"),
            "bs": slider("bs", "N s/m", 0.0, 8000.0, 50.0, model.bs, fmt=".0f",
                         label="damper b<sub>s</sub>"),
            "Ku": slider("Ku", "N/m", 60000.0, 300000.0, 2000.0, model.Ku, fmt=".0f",
                         label="tire K<sub>u</sub>"),
            "h": slider("h", "m", 0.01, 0.3, 0.01, height, fmt=".2f", label="step height h"),
        }
        super().__init__(controls, figsize=(PLOT_WIDTH, 3.3))

    def _build(self) -> None:
        # Constrained layout, redone only when the static layer is redrawn (new
        # limits): labels follow the tick labels. Legends sit above the axes,
        # where no moving curve covers them.
        ax_z, ax_a, ax_f = self.fig.subplots(1, 3)
        keep = self.dynamic
        self.road_line = keep(ax_z.plot([], [], color="0.5", lw=1.0, label="road $Z_r$")[0])
        self.body_line = keep(ax_z.plot([], [], color="C0", lw=1.6, label="body $Z_s$")[0])
        self.wheel_line = keep(ax_z.plot([], [], color="C1", lw=1.0, label="wheel $Z_u$")[0])
        ax_z.set_xlim(0.0, self.t_end)
        ax_z.set_xlabel("time $t$ [s]")
        ax_z.set_ylabel("road step: height [mm]")
        ax_z.legend(**_ABOVE, ncols=3)

        ax_a.axhline(0.0, color="0.6", lw=0.8)
        self.acc_line = keep(ax_a.plot([], [], color="C0", lw=1.2, label=r"body $\ddot Z_s$")[0])
        ax_a.set_xlim(0.0, self.t_end)
        ax_a.set_xlabel("time $t$ [s]")
        ax_a.set_ylabel("road step: body acceleration [m/s²]")
        self.lift_note = keep(ax_z.text(0.98, 0.04, "", transform=ax_z.transAxes, ha="right",
                                        va="bottom", color="#b00020", fontsize=8,
                                        bbox={"boxstyle": "round", "fc": "white",
                                              "ec": "#b00020"}))

        self.fr_body = keep(ax_f.loglog([], [], color="C0", lw=1.6, label="body $|Z_s/Z_r|$")[0])
        self.fr_travel = keep(ax_f.loglog([], [], color="C2", lw=1.2,
                                          label="travel $|Z_s - Z_u|/|Z_r|$")[0])
        self.fr_tire = keep(ax_f.loglog([], [], color="C3", lw=1.2,
                                        label="tire $|Z_u - Z_r|/|Z_r|$")[0])
        self.mode_marks = [keep(ax_f.axvline(1.0, color="0.4", lw=0.8, ls=":"))
                           for _ in range(2)]
        ax_f.set_xlim(self.f[0], self.f[-1])
        ax_f.set_ylim(1e-3, 30.0)
        ax_f.set_xlabel("frequency $f$ [Hz]")
        ax_f.set_ylabel("frequency response [m/m]")
        self.mode_marks[0].set_label("undamped $f_n$")
        self.fr_body.set_label("body $|Z_s|/|Z_r|$")
        ax_f.legend(**_ABOVE, ncols=2)
        self.ax_z, self.ax_a = ax_z, ax_a

    def _draw(self, Ms, Mu, Ks, bs, Ku, h) -> str:
        car = QuarterCar(Ms=Ms, Mu=Mu, Ks=Ks, bs=bs, Ku=Ku)
        res = car.simulate(roads.step(h), self.t_end, self.dt)
        k = slice(None, None, self.every)
        t = res.t[k]
        self.road_line.set_data(t, 1e3 * res["Zr"][k])
        self.body_line.set_data(t, 1e3 * res["Zs"][k])
        self.wheel_line.set_data(t, 1e3 * res["Zu"][k])
        # Limits from the full-rate signals, so decimation never clips a peak.
        z = np.concatenate([res["Zs"], res["Zu"], [0.0, h]]) * 1e3
        self.autoscale(self.ax_z, float(z.min()), float(z.max()))
        acc = res["body_acceleration"]
        self.acc_line.set_data(t, acc[k])
        peak_acc = float(np.max(np.abs(acc)))
        self.autoscale(self.ax_a, -peak_acc, peak_acc)

        fr = car.frequency_response(self.f)
        self.fr_body.set_data(self.f, np.abs(fr["Zs"]))
        self.fr_travel.set_data(self.f, np.abs(fr["suspension_deflection"]))
        self.fr_tire.set_data(self.f, np.abs(fr["tire_deflection"]))
        modes = car.modes()
        for mark, mode in zip(self.mode_marks, modes):
            mark.set_xdata([mode.natural_frequency] * 2)

        # The static wheel load is the tire force at the car's static equilibrium.
        static_load = -car.Ku * car.static_equilibrium()["Zu"]
        peak_tire = float(np.max(np.abs(res["tire_force"])))
        body, wheel = modes
        # Pole frequency and damping ratio: the pair lesson 01's formulas apply to.
        items = [f"body bounce f<sub>p</sub> = {body.pole_frequency:.2f} Hz, "
                 f"&zeta; = {body.damping_ratio:.2f}",
                 f"wheel hop f<sub>p</sub> = {wheel.pole_frequency:.2f} Hz, "
                 f"&zeta; = {wheel.damping_ratio:.2f}",
                 f"step: peak |Z&#776;<sub>s</sub>| = {peak_acc:.1f} m/s&sup2;",
                 f"peak |dynamic tire force| = {peak_tire / static_load:.2f} &times; "
                 f"static load ({static_load:.0f} N)"]
        unstable = any(m.damping_ratio <= 0 for m in modes)
        if float(np.min(res["tire_force"])) < -static_load:
            # The linear tire pulls the wheel down; a real one would leave the road.
            items.append("<b style='color:#b00020'>&#9888; the tire would leave the road</b> "
                         "(the linear model lets it pull)")
            self.lift_note.set_text("tire leaves the road")
        else:
            self.lift_note.set_text("")
        if unstable:
            items.append("<b style='color:#b00020'>&#9888; no damping: undamped modes</b>")
        return status_items(*items)
