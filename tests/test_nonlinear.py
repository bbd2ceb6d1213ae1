"""Nonlinear parts in the simulations: limits, an independent reference, energy, flight, dt.

The reference is written here from the free-body diagrams again, in coordinates
from the unloaded springs (the library works about static equilibrium), and
integrated by DOP853 at rtol 1e-12 with every kink of the force laws as a
terminal event.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from suspension import HalfCar, QuarterCar, SeatQuarterCar, roads
from suspension._engine.ivp import _run_ivp
from suspension._engine.system import linear_model_system
from suspension.constants import GRAVITY
from suspension.parts import BumpStop, Damper
from suspension.roads import TimeProfile

QC = QuarterCar.seed()
SEAT = SeatQuarterCar.seed()
HALF = HalfCar.seed()
DAMPER = Damper(1200.0, 3600.0, knee_velocity=0.25, compression_above_knee=500.0,
                rebound_above_knee=1500.0)
STOP = BumpStop(jounce=0.05, rebound=0.06, stiffness=2.0e5)
ALL = dict(damper=DAMPER, bump_stop=STOP, tire_lift_off=True)


def pothole(depth, start, end):
    """A sharp-edged hole: the road drops by depth [m] at start [s] and comes back at end."""
    return TimeProfile(lambda t: np.where((t >= start) & (t < end), -depth, 0.0),
                       breakpoints=(start, end), description="sharp pothole")


# --- the linear limit --------------------------------------------------------------
def _far_parts(bs):
    return dict(damper=Damper(bs, bs), bump_stop=BumpStop(1.0, 1.0, 1e6), tire_lift_off=True)


@pytest.mark.parametrize("car", [QC, SEAT], ids=["QuarterCar", "SeatQuarterCar"])
def test_linear_parts_reproduce_the_linear_quarter_car_models(car):
    road = roads.bump(0.03, 1.5).at_speed(6.0)
    lin = car.simulate(road, 3.0)
    for kw in (dict(damper=Damper(car.bs, car.bs)), dict(bump_stop=BumpStop(1.0, 1.0, 1e6)),
               dict(tire_lift_off=True), _far_parts(car.bs)):
        res = car.simulate(road, 3.0, **kw)
        for name in car.coordinates:
            np.testing.assert_allclose(res[name], lin[name], rtol=0, atol=1e-9)
            np.testing.assert_allclose(res[f"{name}_dot"], lin[f"{name}_dot"], rtol=0, atol=1e-8)
        assert res.events == ()
        static = -car.Ku * car.static_equilibrium(GRAVITY)["Zu"] \
            if isinstance(car, SeatQuarterCar) else (car.Ms + car.Mu) * GRAVITY
        np.testing.assert_allclose(res["tire_contact_force"], static + lin["tire_force"],
                                   rtol=1e-12, atol=1e-6)
        assert res["in_contact"].all()
        np.testing.assert_allclose(res["damper_force"],
                                   -car.bs * (res["Zs_dot"] - res["Zu_dot"]), rtol=1e-12, atol=1e-9)


def test_damped_tire_on_a_sloped_road_reproduces_the_linear_model():
    """A damped tire (bu > 0) feels the road's rate: a sloped road must not be
    taken as a jump at every sample (it once made one-step blocks with a
    one-sided impulse at each; the result drifted 2e-10 m from the linear one)."""
    car = QC.replace(bu=300.0)
    road = roads.bump(0.05, 3.7).at_speed(30 / 3.6)
    lin = car.simulate(road, 3.0)
    res = car.simulate(road, 3.0, damper=Damper(car.bs, car.bs), tire_lift_off=True)
    assert res.events == () and res["in_contact"].all()
    for name in car.coordinates:
        np.testing.assert_allclose(res[name], lin[name], rtol=0, atol=1e-12)


def test_linear_parts_reproduce_the_linear_half_car():
    road = roads.bump(0.03, 1.5)
    lin = HALF.simulate(road, speed=6.0, t_end=3.0)
    pair = (Damper(HALF.Cdf, HALF.Cdf), Damper(HALF.Cdr, HALF.Cdr))
    res = HALF.simulate(road, speed=6.0, t_end=3.0, damper=pair,
                        bump_stop=BumpStop(1.0, 1.0, 1e6), tire_lift_off=True)
    for name in HALF.coordinates:
        np.testing.assert_allclose(res[name], lin[name], rtol=0, atol=1e-9)
    for axle in ("front", "rear"):
        np.testing.assert_allclose(res[f"suspension_force_{axle}"], lin[f"suspension_force_{axle}"],
                                   rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(res[f"tire_force_{axle}"], lin[f"tire_force_{axle}"],
                                   rtol=1e-9, atol=1e-6)
    assert res.events == ()


def test_no_keyword_is_todays_linear_result():
    road = roads.step(0.05)
    res = QC.simulate(road, 1.0)
    assert type(res).__name__ == "SimulationResult" and "in_contact" not in res
    res = QC.simulate(road, 1.0, tire_lift_off=False)
    assert "in_contact" not in res


# --- an independent reference -----------------------------------------------------------
def reference_quarter_car(car, damper, stop, road, breakpoints, t):
    """Quarter car from the unloaded springs, each force law's kinks as DOP853 events.

    Returns heights from static equilibrium at t and the events (time, part, regime).
    """
    Ms, Mu, Ks, Ku, g = car.Ms, car.Mu, car.Ks, car.Ku, GRAVITY
    zu0 = -(Ms + Mu) * g / Ku            # static tire compression carries both weights
    zs0 = zu0 - Ms * g / Ks              # static spring compression carries the body
    cc, cr, vk = damper.compression, damper.rebound, damper.knee_velocity
    ch, rh = damper.compression_above_knee, damper.rebound_above_knee
    vk = 1e9 if vk is None else vk                      # no knee: never reached
    jounce = 1e9 if stop.jounce is None else stop.jounce
    rebound = 1e9 if stop.rebound is None else stop.rebound
    k3 = stop.cubic_stiffness

    def guards(y, zr):
        zs, zu, vs, vu = y
        ds = (zs - zu) - (zs0 - zu0)
        v = vs - vu
        return np.array([v + vk, v, v - vk, ds + jounce, ds - rebound, zr - zu])

    def rhs(y, zr, s):
        zs, zu, vs, vu = y
        ds = (zs - zu) - (zs0 - zu0)
        v = vs - vu
        if s[0] < 0:
            fd = cc * vk + ch * (-v - vk)
        elif s[1] < 0:
            fd = -cc * v
        elif s[2] < 0:
            fd = -cr * v
        else:
            fd = -(cr * vk + rh * (v - vk))
        x = -jounce - ds
        fb = stop.stiffness * x + k3 * x ** 3 if s[3] < 0 else 0.0
        x = ds - rebound
        fb -= stop.stiffness * x + k3 * x ** 3 if s[4] > 0 else 0.0
        fs = -Ks * (zs - zu) + fd + fb       # on the body, up positive
        ft = Ku * (zr - zu) if s[5] > 0 else 0.0
        return np.array([vs, vu, fs / Ms - g, (ft - fs) / Mu - g])

    def pieces(s):
        damp = ("compression blow-off", "compression", "rebound", "rebound blow-off")[
            int(np.sum(s[:3] > 0))]
        bump = "jounce" if s[3] < 0 else ("rebound" if s[4] > 0 else "free")
        return {"damper": damp, "bump_stop": bump, "tire": "contact" if s[5] > 0 else "air"}

    y = np.array([zs0, zu0, 0.0, 0.0])
    out = np.empty((4, t.size))
    events = []
    edges = [0.0] + [b for b in breakpoints if 0 < b < t[-1]] + [t[-1]]
    s = None
    for lo, hi in zip(edges[:-1], edges[1:]):
        zr = float(road(np.array(0.5 * (lo + hi))))   # the road is flat within a stretch
        gv = guards(y, zr)
        if s is None:   # at rest: a guard at exactly 0 takes the side it moves to
            s = np.where(gv != 0, np.sign(gv), 1.0)
            ahead = guards(y + 1e-7 * rhs(y, zr, s), zr) - gv
            ahead += guards(y + 1e-7 * rhs(y + 1e-7 * rhs(y, zr, s), zr, s), zr) - gv
            s = np.where(gv != 0, np.sign(gv), np.where(ahead != 0, np.sign(ahead), 1.0))
        else:
            new = np.where(np.sign(gv) * s < 0, -s, s)
            if (new != s).any():
                before = pieces(s)
                events += [(lo, k, v) for k, v in pieces(new).items() if before[k] != v]
                s = new
        cur = lo
        while True:
            fns = []
            for i in range(6):
                def fn(tt, yy, i=i):
                    return guards(yy, zr)[i]
                fn.terminal, fn.direction = True, -s[i]
                fns.append(fn)
            sol = solve_ivp(lambda tt, yy: rhs(yy, zr, s), (cur, hi), y, method="DOP853",
                            rtol=1e-12, atol=1e-14, events=fns, dense_output=True)
            inside = (t >= cur) & (t <= sol.t[-1])
            if inside.any():
                out[:, inside] = sol.sol(t[inside])
            y = sol.y[:, -1]
            if sol.status != 1:
                break
            i = int(np.argmin([te[0] if len(te) else np.inf for te in sol.t_events]))
            cur = float(sol.t_events[i][0])
            before = pieces(s)
            s = s.copy()
            s[i] = -s[i]
            events += [(cur, k, v) for k, v in pieces(s).items() if before[k] != v]
    return out[0] - zs0, out[1] - zu0, events


@pytest.fixture(scope="module")
def pothole_runs():
    """The seed quarter car through a 0.12 m deep, 0.15 s long sharp pothole, then a 0.1 m curb."""
    hole = pothole(0.12, 0.1, 0.25)
    road = TimeProfile(lambda t: hole(t) + np.where(t >= 0.9, 0.1, 0.0),
                       breakpoints=(0.1, 0.25, 0.9))
    t = QC.time_grid(2.0, 1e-3)
    ours = QC.simulate(road, 2.0, **ALL)
    ref = reference_quarter_car(QC, DAMPER, STOP, road, road.breakpoints, t)
    return ours, ref


def test_contact_times_and_motion_match_the_independent_reference(pothole_runs):
    ours, (zs, zu, events) = pothole_runs
    # At rest before the road moves the reference's damper velocity is round-off,
    # whose sign changes are no events (the library ignores a guard below 1e-12 of its scale).
    events = [e for e in events if e[0] > 0.0]
    mine = [(e.time, e.part, e.regime) for e in ours.events]
    assert [(p, r) for _, p, r in mine] == [(p, r) for _, p, r in events]
    times = np.array([e[0] for e in mine])
    ref_times = np.array([e[0] for e in events])
    # Every kind of event happens: the tire leaves and lands, both stops are hit,
    # the damper reverses and blows off.
    kinds = {(p, r) for _, p, r in mine}
    assert {("tire", "air"), ("tire", "contact"), ("bump_stop", "jounce"),
            ("bump_stop", "rebound"), ("damper", "compression blow-off"),
            ("damper", "rebound blow-off")} <= kinds
    assert np.max(np.abs(times - ref_times)) < 1e-8     # the issue asks for 1e-6 s
    np.testing.assert_allclose(ours["Zs"], zs, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ours["Zu"], zu, rtol=0, atol=1e-10)


def test_tire_only_pushes(pothole_runs):
    res = pothole_runs[0]
    force, contact = res["tire_contact_force"], res["in_contact"]
    assert force.min() == 0.0 and not contact.all()
    assert np.all(force[~contact] == 0.0) and np.all(force[contact] > 0.0)
    static = (QC.Ms + QC.Mu) * GRAVITY
    np.testing.assert_allclose(res["tire_force"], force - static, rtol=1e-15, atol=1e-9)
    # The road drops at 0.1 s by more than the static tire compression: the tire
    # leaves at that instant.
    assert res.event_times("tire", "air")[0] == pytest.approx(0.1, abs=1e-12)


def test_quarter_car_dopri_path_agrees_with_the_exact_path(pothole_runs):
    """The same piecewise-linear system through DOP853 with events (the path of
    nonlinear laws) agrees with the exact matrix-exponential path."""
    ours = pothole_runs[0]
    system = linear_model_system(QC, [("", (1.0, -1.0), QC.bs)], [("", (0.0, 1.0), (1.0,), QC.Ku, 0.0)],
                                 [DAMPER], [STOP], True, GRAVITY)
    hole = pothole(0.12, 0.1, 0.25)
    road = TimeProfile(lambda t: hole(t) + np.where(t >= 0.9, 0.1, 0.0),
                       breakpoints=(0.1, 0.25, 0.9))
    run = _run_ivp(system, {"Zr": road}, ("Zr",), ours.t, road.breakpoints)
    assert [(e.part, e.regime) for e in run.events] == [(e.part, e.regime) for e in ours.events]
    np.testing.assert_allclose([e.time for e in run.events], [e.time for e in ours.events],
                               rtol=0, atol=1e-8)
    np.testing.assert_allclose(run.q[0], ours["Zs"], rtol=0, atol=1e-8)


def test_progressive_bump_stop_matches_the_independent_reference():
    """A progressive stop goes through the DOP853 path; the reference integrates the
    same cubic contact law written out again."""
    stop = BumpStop(0.04, None, 1.0e5, cubic_stiffness=3.0e8)
    road = roads.step(0.12)
    res = QC.simulate(road, 1.0, bump_stop=stop, tire_lift_off=True)
    zs, zu, events = reference_quarter_car(QC, Damper(QC.bs, QC.bs), stop, road, (0.0,), res.t)
    events = [e for e in events if e[1] != "damper"]   # a linear damper has no pieces
    assert [(e.part, e.regime) for e in res.events] == [(p, r) for _, p, r in events]
    assert ("bump_stop", "jounce") in {(e.part, e.regime) for e in res.events}
    np.testing.assert_allclose([e.time for e in res.events], [e[0] for e in events],
                               rtol=0, atol=1e-8)
    np.testing.assert_allclose(res["Zs"], zs, rtol=0, atol=1e-8)
    np.testing.assert_allclose(res["Zu"], zu, rtol=0, atol=1e-8)
    x = np.clip(-0.04 - res["suspension_deflection"], 0, None)
    np.testing.assert_allclose(res["bump_stop_force"], 1e5 * x + 3e8 * x ** 3, rtol=1e-12, atol=1e-9)


# --- energy -------------------------------------------------------------------------
def simpson(y, dt):
    assert (y.size - 1) % 2 == 0
    return dt / 3 * (y[0] + y[-1] + 4 * y[1:-1:2].sum() + 2 * y[2:-1:2].sum())


def _step_work(static_load, k, h):
    """Work [J] of a road step h [m] under a tire of stiffness k [N/m] carrying static_load
    [N]: the wheel does not move during the jump, the force rises linearly."""
    return static_load * h + 0.5 * k * h * h


def test_energy_balance_quarter_car():
    h, dt = 0.14, 5e-5
    res = QC.simulate(roads.step(h), 1.0, dt=dt, **ALL)
    assert len(res.event_times("tire", "air")) and len(res.event_times("bump_stop", "jounce"))
    st = QC.static_equilibrium(GRAVITY)
    zs, zu = res["Zs"] + st["Zs"], res["Zu"] + st["Zu"]          # from the unloaded springs
    ds = res["suspension_deflection"]
    v = res["Zs_dot"] - res["Zu_dot"]
    tire = np.clip(res["Zr"] - zu, 0, None)
    pen = np.clip(-STOP.jounce - ds, 0, None) + np.clip(ds - STOP.rebound, 0, None)
    energy = (0.5 * QC.Ms * res["Zs_dot"] ** 2 + 0.5 * QC.Mu * res["Zu_dot"] ** 2
              + 0.5 * QC.Ks * (zs - zu) ** 2 + 0.5 * QC.Ku * tire ** 2
              + 0.5 * STOP.stiffness * pen ** 2 + GRAVITY * (QC.Ms * zs + QC.Mu * zu))
    e0 = 0.5 * QC.Ks * (st["Zs"] - st["Zu"]) ** 2 + 0.5 * QC.Ku * st["Zu"] ** 2 + \
        GRAVITY * (QC.Ms * st["Zs"] + QC.Mu * st["Zu"])
    dissipated = simpson(-res["damper_force"] * v, dt)
    work = _step_work((QC.Ms + QC.Mu) * GRAVITY, QC.Ku, h)
    assert dissipated > 0.5 * work
    assert abs(energy[-1] - e0 + dissipated - work) < 1e-6 * work


def test_energy_balance_half_car():
    h, dt = 0.12, 5e-5
    res = HALF.simulate(roads.step(h), t_end=1.0, dt=dt, **ALL)
    assert len(res.event_times("tire_front", "air"))
    st = HALF.static_equilibrium(GRAVITY)

    def potential(zb, th, zuf, zur, hf, hr):
        zsf, zsr = zb + HALF.a * th, zb - HALF.b * th
        return (GRAVITY * (HALF.Mb * zb + HALF.Muf * zuf + HALF.Mur * zur)
                + 0.5 * HALF.Ksf * (zsf - zuf) ** 2 + 0.5 * HALF.Ksr * (zsr - zur) ** 2
                + 0.5 * HALF.Ktf * np.clip(hf - zuf, 0, None) ** 2
                + 0.5 * HALF.Ktr * np.clip(hr - zur, 0, None) ** 2)

    q = {nm: res[nm] + st[nm] for nm in HALF.coordinates}
    energy = 0.5 * (HALF.Mb * res["Zb_dot"] ** 2 + HALF.Iyy * res["theta_dot"] ** 2
                    + HALF.Muf * res["Zuf_dot"] ** 2 + HALF.Mur * res["Zur_dot"] ** 2)
    energy = energy + potential(q["Zb"], q["theta"], q["Zuf"], q["Zur"], res["Hf"], res["Hr"])
    dissipated = 0.0
    for axle, corner, wheel in (("front", "Zsf", "Zuf"), ("rear", "Zsr", "Zur")):
        ds = res[f"suspension_deflection_{axle}"]
        pen = np.clip(-STOP.jounce - ds, 0, None) + np.clip(ds - STOP.rebound, 0, None)
        energy = energy + 0.5 * STOP.stiffness * pen ** 2
        v = res[f"{corner}_dot"] - res[f"{wheel}_dot"]
        dissipated += simpson(-res[f"damper_force_{axle}"] * v, dt)
    e0 = potential(st["Zb"], st["theta"], st["Zuf"], st["Zur"], 0.0, 0.0)
    work = _step_work(-HALF.Ktf * st["Zuf"], HALF.Ktf, h)
    assert dissipated > 0.3 * work
    assert abs(energy[-1] - e0 + dissipated - work) < 1e-6 * work


def test_energy_balance_seat_quarter_car():
    h, dt = 0.14, 5e-5
    res = SEAT.simulate(roads.step(h), 1.0, dt=dt, **ALL)
    st = SEAT.static_equilibrium(GRAVITY)
    z = {nm: res[nm] + st[nm] for nm in SEAT.coordinates}
    ds = res["suspension_deflection"]
    pen = np.clip(-STOP.jounce - ds, 0, None) + np.clip(ds - STOP.rebound, 0, None)
    masses = {"Zse": SEAT.Mse, "Zs": SEAT.Ms, "Zu": SEAT.Mu}
    energy = sum(0.5 * m * res[f"{nm}_dot"] ** 2 + GRAVITY * m * z[nm] for nm, m in masses.items())
    energy = energy + 0.5 * SEAT.Kse * (z["Zse"] - z["Zs"]) ** 2 + 0.5 * SEAT.Ks * (z["Zs"] - z["Zu"]) ** 2
    energy = energy + 0.5 * SEAT.Ku * np.clip(res["Zr"] - z["Zu"], 0, None) ** 2
    energy = energy + 0.5 * STOP.stiffness * pen ** 2
    v = res["Zs_dot"] - res["Zu_dot"]
    vse = res["Zse_dot"] - res["Zs_dot"]
    dissipated = simpson(-res["damper_force"] * v + SEAT.bse * vse ** 2, dt)
    e0 = sum(GRAVITY * m * st[nm] for nm, m in masses.items()) + 0.5 * SEAT.Kse * (
        st["Zse"] - st["Zs"]) ** 2 + 0.5 * SEAT.Ks * (st["Zs"] - st["Zu"]) ** 2 + \
        0.5 * SEAT.Ku * st["Zu"] ** 2
    work = _step_work(-SEAT.Ku * st["Zu"], SEAT.Ku, h)
    assert abs(energy[-1] - e0 + dissipated - work) < 1e-6 * work


# --- free flight -----------------------------------------------------------------------
def _assert_ballistic(res, heights, masses, part):
    """While every tire is off the road the center of mass falls freely."""
    m = sum(masses)
    z = sum(mi * res[h] for mi, h in zip(masses, heights)) / m
    v = sum(mi * res[f"{h}_dot"] for mi, h in zip(masses, heights)) / m
    off = [(a, b) for a, b in zip(res.event_times(part, "air"), res.event_times(part, "contact"))]
    assert off, "the test needs a flight"
    for lo, hi in off:
        inside = np.flatnonzero((res.t > lo) & (res.t < hi))
        assert inside.size > 20
        k = inside[0]
        dt = res.t[inside] - res.t[k]
        np.testing.assert_allclose(z[inside], z[k] + v[k] * dt - 0.5 * GRAVITY * dt ** 2,
                                   rtol=0, atol=1e-10)
        np.testing.assert_allclose(v[inside], v[k] - GRAVITY * dt, rtol=0, atol=1e-9)


def test_quarter_car_in_free_flight_is_ballistic(pothole_runs):
    _assert_ballistic(pothole_runs[0], ("Zs", "Zu"), (QC.Ms, QC.Mu), "tire")


def test_seat_quarter_car_in_free_flight_is_ballistic():
    res = SEAT.simulate(pothole(0.15, 0.1, 0.5), 1.0, **ALL)
    _assert_ballistic(res, ("Zse", "Zs", "Zu"), (SEAT.Mse, SEAT.Ms, SEAT.Mu), "tire")


def test_half_car_in_free_flight_is_ballistic():
    hole = pothole(0.2, 0.1, 0.6)
    res = HALF.simulate(hole, hole, t_end=1.0, **ALL)
    # Both wheels off: the body and wheels fall together (pitch is internal).
    both = (res.t > 0.1) & ~res["in_contact_front"] & ~res["in_contact_rear"]
    assert both.sum() > 20
    m = HALF.Mb + HALF.Muf + HALF.Mur
    z = (HALF.Mb * res["Zb"] + HALF.Muf * res["Zuf"] + HALF.Mur * res["Zur"]) / m
    k = np.flatnonzero(both)
    run = k[: np.argmax(np.diff(k) > 1) + 1] if np.any(np.diff(k) > 1) else k
    v = (HALF.Mb * res["Zb_dot"] + HALF.Muf * res["Zuf_dot"] + HALF.Mur * res["Zur_dot"]) / m
    dt = res.t[run] - res.t[run[0]]
    np.testing.assert_allclose(z[run], z[run[0]] + v[run[0]] * dt - 0.5 * GRAVITY * dt ** 2,
                               rtol=0, atol=1e-10)


# --- convergence ------------------------------------------------------------------------
def test_exact_for_a_step_road_whatever_dt():
    road = pothole(0.12, 0.1, 0.25)
    coarse = QC.simulate(road, 1.0, dt=4e-3, **ALL)
    fine = QC.simulate(road, 1.0, dt=5e-4, **ALL)
    np.testing.assert_allclose(coarse["Zs"], fine["Zs"][::8], rtol=0, atol=1e-10)
    np.testing.assert_allclose([e.time for e in coarse.events], [e.time for e in fine.events],
                               rtol=0, atol=1e-10)


def test_converges_as_dt_shrinks_on_a_smooth_road():
    """The road is held linear between samples, so the error is second order in dt."""
    road = roads.bump(0.1, 1.2).at_speed(8.0)
    runs = {dt: QC.simulate(road, 1.2, dt=dt, **ALL) for dt in (4e-3, 2e-3, 1e-3, 2.5e-4)}
    ref = runs[2.5e-4]
    errors, landing = [], []
    for dt in (4e-3, 2e-3, 1e-3):
        run = runs[dt]
        assert [(e.part, e.regime) for e in run.events] == [(e.part, e.regime) for e in ref.events]
        err = np.max(np.abs(run["Zs"][::int(round(4e-3 / dt))] - ref["Zs"][::16]))
        errors.append(err)
        # Lift-off on the bump: within 3 dt^2 [s] (the road's first-order-hold error
        # at that instant, whose size depends on where the samples fall).
        lift = run.event_times("tire", "air") - ref.event_times("tire", "air")
        assert lift.size == 1 and abs(lift[0]) < 3.0 * dt ** 2
        landing.append(abs(run.event_times("tire", "contact")[0]
                           - ref.event_times("tire", "contact")[0]))
    # Each halving of dt makes the motion error, and with it the landing time
    # on the flat road after the bump, about 4 times smaller.
    for e1, e2 in zip(errors, errors[1:]):
        assert 3.5 < e1 / e2 < 4.5
    for e1, e2 in zip(landing, landing[1:]):
        assert 3.5 < e1 / e2 < 4.5
    assert errors[-1] < 2e-5 and landing[-1] < 3e-5


# --- the half car ---------------------------------------------------------------------
def test_half_car_pair_and_single_part():
    road = roads.bump(0.1, 1.0)
    one = HALF.simulate(road, speed=5.0, t_end=2.0, damper=DAMPER, bump_stop=STOP)
    two = HALF.simulate(road, speed=5.0, t_end=2.0, damper=(DAMPER, DAMPER), bump_stop=(STOP, STOP))
    np.testing.assert_array_equal(one["Zb"], two["Zb"])
    rear_linear = HALF.simulate(road, speed=5.0, t_end=2.0, damper=(DAMPER, None))
    v = rear_linear["Zsr_dot"] - rear_linear["Zur_dot"]
    np.testing.assert_allclose(rear_linear["damper_force_rear"], -HALF.Cdr * v, rtol=1e-12, atol=1e-9)
    assert not any(e.part == "damper_rear" for e in rear_linear.events)


def test_half_car_large_angle_with_parts_is_close_to_small_angle():
    road = roads.bump(0.08, 1.0)
    small = HALF.simulate(road, speed=8.0, t_end=1.0, **ALL)
    large = HALF.simulate(road, speed=8.0, t_end=1.0, nonlinear=True, **ALL)
    assert [(e.part, e.regime) for e in small.events][:4] == [(e.part, e.regime) for e in large.events][:4]
    theta = np.max(np.abs(small["theta"]))
    # The geometry differs by terms of order theta^2 times the motion.
    assert np.max(np.abs(large["Zb"] - small["Zb"])) < 10 * theta ** 2 * np.max(np.abs(small["Zb"])) + 1e-4


def test_half_car_exact_events_agree_with_dopri():
    road = pothole(0.15, 0.1, 0.35)
    res = HALF.simulate(road, road, t_end=1.0, **ALL)
    system = linear_model_system(
        HALF, [("_front", (1.0, HALF.a, -1.0, 0.0), HALF.Cdf), ("_rear", (1.0, -HALF.b, 0.0, -1.0), HALF.Cdr)],
        [("_front", (0, 0, 1.0, 0), (1.0, 0), HALF.Ktf, 0.0), ("_rear", (0, 0, 0, 1.0), (0, 1.0), HALF.Ktr, 0.0)],
        [DAMPER, DAMPER], [STOP, STOP], True, GRAVITY)
    run = _run_ivp(system, {"Hf": road, "Hr": road}, ("Hf", "Hr"), res.t, road.breakpoints)
    assert [(e.part, e.regime) for e in run.events] == [(e.part, e.regime) for e in res.events]
    times = np.array([e.time for e in run.events]) - [e.time for e in res.events]
    # DOP853 at rtol 1e-10 places a slow damper reversal to ~1e-7 s; contacts far better.
    contact = np.array([e.part.startswith(("tire", "bump_stop")) for e in res.events])
    assert np.max(np.abs(times)) < 1e-6 and np.max(np.abs(times[contact])) < 1e-8
    np.testing.assert_allclose(run.q[0], res["Zb"], rtol=0, atol=1e-8)


# --- bad input -----------------------------------------------------------------------
def test_bad_keywords():
    road = roads.step(0.05)
    with pytest.raises(ValueError, match="damper = 2000"):
        QC.simulate(road, 1.0, damper=2000)
    with pytest.raises(ValueError, match="bump_stop"):
        SEAT.simulate(road, 1.0, bump_stop=(STOP, STOP))
    with pytest.raises(ValueError, match="pair"):
        HALF.simulate(road, t_end=1.0, damper=(DAMPER, DAMPER, DAMPER))
    with pytest.raises(ValueError, match="tire_lift_off = 'yes'"):
        QC.simulate(road, 1.0, tire_lift_off="yes")
    with pytest.raises(ValueError, match="gravity=True"):
        HALF.simulate(road, t_end=1.0, gravity=True, tire_lift_off=True)
    with pytest.raises(ValueError, match="road Zr"):
        QC.simulate(lambda t: np.nan * t, 1.0, tire_lift_off=True)
    from suspension.half_car_report import ReportHalfCar
    from suspension.seat_quarter_car import ReportSeatQuarterCar
    with pytest.raises(ValueError, match="derived"):
        ReportHalfCar.seed().simulate(road, t_end=1.0, tire_lift_off=True)
    with pytest.raises(ValueError, match="derived"):
        ReportSeatQuarterCar.seed().simulate(road, 1.0, bump_stop=STOP)


# --- a damped tire ---------------------------------------------------------------------
def test_damped_tire_takes_a_step_as_the_linear_model_and_a_drop_without_pulling():
    car = QC.replace(bu=300.0)
    # A step up under a tire that stays on the road: the impulse bu h of the linear model.
    up = roads.step(0.03, t0=0.1)
    lin = car.simulate(up, 1.0)
    res = car.simulate(up, 1.0, tire_lift_off=True, damper=Damper(car.bs, car.bs))
    assert res.events == ()
    np.testing.assert_allclose(res["Zu_dot"], lin["Zu_dot"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["Zu"], lin["Zu"], rtol=0, atol=1e-10)
    # A drop deeper than the tire's static compression: the tire leaves at once and,
    # since it cannot pull, the wheel keeps its velocity (no impulse).
    hole = pothole(0.12, 0.1, 0.25)
    res = car.simulate(hole, 1.0, **ALL)
    k = int(round(0.1 / 1e-3))
    assert res.event_times("tire", "air")[0] == pytest.approx(0.1, abs=1e-12)
    assert abs(res["Zu_dot"][k] - res["Zu_dot"][k - 1]) < 1e-3   # one step of free fall
    # The same system through DOP853 (its own handling of the jumps) agrees.
    system = linear_model_system(car, [("", (1.0, -1.0), car.bs)],
                                 [("", (0.0, 1.0), (1.0,), car.Ku, car.bu)], [DAMPER], [STOP],
                                 True, GRAVITY)
    run = _run_ivp(system, {"Zr": hole}, ("Zr",), res.t, hole.breakpoints)
    assert [(e.part, e.regime) for e in run.events] == [(e.part, e.regime) for e in res.events]
    np.testing.assert_allclose([e.time for e in run.events], [e.time for e in res.events],
                               rtol=0, atol=1e-8)
    np.testing.assert_allclose(run.q[1], res["Zu"], rtol=0, atol=1e-9)
