"""Tests of the half car (lesson 05): symbolic, numeric, physics and bad input."""

import math
import re

import numpy as np
import pytest
import sympy as sm
from scipy import linalg

import suspension
from suspension import HalfCar, roads
from suspension.half_car import GRAVITY

SEED = HalfCar.seed()


# --- helpers -------------------------------------------------------------------
def lagrange_equations(L, R, coordinates, t):
    """d/dt dL/dq' - dL/dq + dR/dq' for each coordinate (the residual form)."""
    return [sm.diff(L.diff(q.diff(t)), t) - L.diff(q) + R.diff(q.diff(t)) for q in coordinates]


def energies(d, eps=1):
    """Kinetic, potential energy and Rayleigh function of the half car, written
    from the rigid-body kinematics (corners Zb +- x sin(theta)); every motion
    and road height scaled by eps (eps = 1: the exact car)."""
    t, P, g = d.t, d.parameters, d.gravity
    Zb, th, Zuf, Zur = (eps * q for q in d.coordinates)
    Hf, Hr = (eps * u for u in d.inputs)
    Zsf = Zb + P["a"] * sm.sin(th)
    Zsr = Zb - P["b"] * sm.sin(th)
    T = (P["Mb"] * Zb.diff(t) ** 2 + P["Iyy"] * th.diff(t) ** 2
         + P["Muf"] * Zuf.diff(t) ** 2 + P["Mur"] * Zur.diff(t) ** 2) / 2
    V = (P["Ksf"] * (Zsf - Zuf) ** 2 + P["Ksr"] * (Zsr - Zur) ** 2
         + P["Ktf"] * (Zuf - Hf) ** 2 + P["Ktr"] * (Zur - Hr) ** 2) / 2 \
        + g * (P["Mb"] * Zb + P["Muf"] * Zuf + P["Mur"] * Zur)
    R = (P["Cdf"] * (Zsf.diff(t) - Zuf.diff(t)) ** 2
         + P["Cdr"] * (Zsr.diff(t) - Zur.diff(t)) ** 2) / 2
    return T, V, R


def hand_matrices(car):
    """M, C, K, Fu written by hand from the corner coordinates (small angles)."""
    a, b = car.a, car.b
    # Generalised displacement of each corner per coordinate (Zb, theta, Zuf, Zur).
    front = np.array([1.0, a, -1.0, 0.0])   # Zsf - Zuf
    rear = np.array([1.0, -b, 0.0, -1.0])   # Zsr - Zur
    tf = np.array([0.0, 0.0, 1.0, 0.0])
    tr = np.array([0.0, 0.0, 0.0, 1.0])
    M = np.diag([car.Mb, car.Iyy, car.Muf, car.Mur])
    C = car.Cdf * np.outer(front, front) + car.Cdr * np.outer(rear, rear)
    K = (car.Ksf * np.outer(front, front) + car.Ksr * np.outer(rear, rear)
         + car.Ktf * np.outer(tf, tf) + car.Ktr * np.outer(tr, tr))
    Fu = np.column_stack([car.Ktf * tf, car.Ktr * tr])
    return M, C, K, Fu


def exact_steps(car, steps, t):
    """Coordinates for road steps [(t0 [s], Hf step [m], Hr step [m]), ...] from rest,
    by the matrix exponential of the hand-built state matrix (no tire damper)."""
    M, C, K, Fu = hand_matrices(car)
    n = 4
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    x = np.zeros((2 * n, t.size))
    for t0, hf, hr in steps:
        B = np.concatenate([np.zeros(n), Minv @ Fu @ np.array([hf, hr])])
        xs = -np.linalg.solve(A, B)      # final state of this step on its own
        for k in np.flatnonzero(t >= t0):
            x[:, k] += xs - linalg.expm(A * (t[k] - t0)) @ xs
    return x[:n]


# --- symbolic --------------------------------------------------------------------
def test_nonlinear_newton_euler_equals_lagrange():
    d = HalfCar.nonlinear_derivation()
    T, V, R = energies(d)
    lag = lagrange_equations(T - V, R, d.coordinates, d.t)
    for eq, le in zip(d.equations, lag):
        assert sm.simplify(sm.expand(le - (eq.lhs - eq.rhs))) == 0


def test_linear_equations_equal_lagrange_of_quadratic_energies():
    d = HalfCar.derivation()
    eps = sm.symbols("epsilon")
    T, V, R = energies(d, eps)
    # Second-order Taylor expansion of the energies in eps (small motions), then eps = 1.
    quad = [sum(E.diff(eps, k).subs(eps, 0) / math.factorial(k) for k in range(3)).subs(eps, 1)
            for E in (T, V, R)]
    lag = lagrange_equations(quad[0] - quad[1], quad[2], d.coordinates, d.t)
    for eq, le in zip(d.equations, lag):
        assert sm.expand(le - (eq.lhs - eq.rhs)) == 0


def test_linear_equations_are_the_first_order_expansion_of_the_nonlinear():
    nl = HalfCar.nonlinear_derivation()
    lin = HalfCar.derivation()
    eps = sm.symbols("epsilon")
    t = nl.t
    scale = {f: eps * f for f in nl.coordinates + nl.inputs}
    for e_nl, e_lin in zip(nl.equations, lin.equations):
        r = (e_nl.lhs - e_nl.rhs).subs(scale).doit()
        # Weights are order 0 in eps, motion order 1; the linear model keeps both.
        r1 = (r.subs(eps, 0) + r.diff(eps).subs(eps, 0))
        assert sm.expand(r1 - (e_lin.lhs - e_lin.rhs)) == 0
    # The nonlinear equations keep the trigonometry, the linear ones have none left.
    assert any(eq.has(sm.sin) for eq in nl.equations)
    assert not any(eq.has(sm.sin) or eq.has(sm.cos) for eq in lin.equations)
    assert t is lin.t


def test_matrices_match_hand_built_ones():
    car = SEED.replace(Ktr=170000.0, Mur=51.0, Cdr=2000.0)
    M, C, K = car.matrices()
    Fu, Fud, G = car.input_matrices()
    Mh, Ch, Kh, Fuh = hand_matrices(car)
    for X, Xh in ((M, Mh), (C, Ch), (K, Kh), (Fu, Fuh)):
        np.testing.assert_allclose(X, Xh, rtol=1e-14, atol=1e-9)
    np.testing.assert_array_equal(Fud, 0.0)
    np.testing.assert_allclose(G[:, 0], [-car.Mb, 0.0, -car.Muf, -car.Mur], rtol=1e-15)


# --- numeric -----------------------------------------------------------------------
def test_simulation_equals_matrix_exponential_with_off_grid_delay():
    # 2.6 m / 7 m/s: the rear step falls between samples.
    speed = 7.0
    delay = SEED.wheelbase / speed
    res = SEED.simulate(roads.step(0.15, t0=0.05), speed=speed, t_end=1.5, dt=5e-3)
    ref = exact_steps(SEED, [(0.05, 0.15, 0.0), (0.05 + delay, 0.0, 0.15)], res.t)
    for i, name in enumerate(SEED.coordinates):
        scale = np.max(np.abs(ref[i]))
        assert np.max(np.abs(res[name] - ref[i])) < 1e-9 * scale, name


def test_front_step_with_gravity_against_matrix_exponential():
    res = SEED.simulate(roads.step(0.15), t_end=1.0, dt=2e-3, gravity=True)
    # Gravity acts like a step of the weights at t = 0: add its exact response.
    M, C, K, Fu = hand_matrices(SEED)
    n = 4
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    W = -GRAVITY * np.array([SEED.Mb, 0.0, SEED.Muf, SEED.Mur])
    Bw = np.concatenate([np.zeros(n), Minv @ W])
    xs = -np.linalg.solve(A, Bw)
    ref = exact_steps(SEED, [(0.0, 0.15, 0.0)], res.t)
    ref += np.array([(xs - linalg.expm(A * tk) @ xs)[:n] for tk in res.t]).T
    for i, name in enumerate(SEED.coordinates):
        assert np.max(np.abs(res[name] - ref[i])) < 1e-9 * np.max(np.abs(ref[i])), name


def test_static_equilibrium_matches_hand_load_split():
    car = SEED
    g = GRAVITY
    L = car.a + car.b
    # Axle loads from the moment balance about the CG, then the springs in series.
    Fsf = car.Mb * g * car.b / L
    Fsr = car.Mb * g * car.a / L
    Zuf = -(Fsf + car.Muf * g) / car.Ktf
    Zur = -(Fsr + car.Mur * g) / car.Ktr
    Zsf = Zuf - Fsf / car.Ksf
    Zsr = Zur - Fsr / car.Ksr
    theta = (Zsf - Zsr) / L
    Zb = (car.b * Zsf + car.a * Zsr) / L
    expected = {"Zb": Zb, "theta": theta, "Zuf": Zuf, "Zur": Zur, "Zsf": Zsf, "Zsr": Zsr,
                "suspension_force_front": Fsf, "suspension_force_rear": Fsr,
                "tire_force_front": Fsf + car.Muf * g, "tire_force_rear": Fsr + car.Mur * g}
    stat = car.static_equilibrium()
    # A long, damped run on unloaded springs settles at the same place.
    res = car.simulate(roads.step(0.0), t_end=30.0, dt=1e-2, gravity=True)
    for name, value in expected.items():
        assert stat[name] == pytest.approx(value, rel=1e-12), name
        assert res[name][-1] == pytest.approx(value, rel=1e-9), name
    assert stat["suspension_deflection_front"] == pytest.approx(-Fsf / car.Ksf, rel=1e-12)
    assert stat["tire_deflection_rear"] == pytest.approx(Zur, rel=1e-12)
    # The weights load the axles as the lever rule says.
    assert sum(car.corner_masses()) == pytest.approx(car.Mb, rel=1e-15)


def test_nonlinear_static_equilibrium_has_the_same_corners():
    car = SEED
    stat = car.static_equilibrium()
    res = car.simulate(roads.step(0.0), t_end=12.0, dt=1e-2, gravity=True, nonlinear=True)
    # Forces do not depend on the angle's sine vs the angle itself; the corner
    # heights are the same, the angle is their arcsine.
    for name in ("Zsf", "Zsr", "Zuf", "Zur"):
        assert res[name][-1] == pytest.approx(stat[name], rel=1e-8), name
    theta = math.asin((stat["Zsf"] - stat["Zsr"]) / car.wheelbase)
    assert res["theta"][-1] == pytest.approx(theta, rel=1e-8)
    assert res["Zb"][-1] == pytest.approx(stat["Zsf"] - car.a * math.sin(theta), rel=1e-8)


def test_nonlinear_agrees_with_linear_at_small_amplitude_and_error_scales_with_square():
    rel = []
    for h in (1e-3, 4e-3):
        lin = SEED.simulate(roads.step(h), t_end=2.0, dt=1e-2)
        nl = SEED.simulate(roads.step(h), t_end=2.0, dt=1e-2, nonlinear=True)
        errs = [np.max(np.abs(nl[n] - lin[n])) / np.max(np.abs(lin[n])) for n in ("Zb", "theta")]
        rel.append(max(errs))
    assert rel[0] < 1e-6
    # Relative difference ~ amplitude^2: 4x the step, 16x the relative difference.
    assert 16 * 0.8 < rel[1] / rel[0] < 16 * 1.2
    # Driving over a small step, the rear jump falls between samples (segment ends).
    kw = dict(speed=7.0, t_end=1.0, dt=1e-2)
    lin = SEED.simulate(roads.step(1e-3, t0=0.03), **kw)
    nl = SEED.simulate(roads.step(1e-3, t0=0.03), nonlinear=True, **kw)
    for n in ("Zb", "theta", "Zur"):
        assert np.max(np.abs(nl[n] - lin[n])) < 1e-6 * np.max(np.abs(lin[n])), n


def test_symmetric_car_does_not_pitch_under_equal_inputs():
    car = SEED.replace(a=1.3, b=1.3, Ksr=SEED.Ksf, Cdr=SEED.Cdf, Mur=SEED.Muf, Ktr=SEED.Ktf)
    step = roads.step(0.1, t0=0.02)
    for kwargs in ({}, {"gravity": True}, {"nonlinear": True}):
        res = car.simulate(step, step, t_end=1.0, dt=1e-2, **kwargs)
        assert np.max(np.abs(res["theta"])) < 1e-12, kwargs
        assert np.max(np.abs(res["Zb"])) > 0.01


def test_delayed_rear_is_superposition_of_shifted_single_responses():
    speed = 10.0                                   # delay 0.26 s = 26 samples of 10 ms
    dt = 1e-2
    k = round(SEED.wheelbase_delay(speed) / dt)
    assert SEED.wheelbase_delay(speed) == pytest.approx(k * dt, rel=1e-12)
    bump = roads.step(0.1, t0=0.03)
    both = SEED.simulate(bump, speed=speed, t_end=2.0, dt=dt)
    front = SEED.simulate(bump, t_end=2.0, dt=dt)
    rear = SEED.simulate(roads.step(0.0), bump, t_end=2.0, dt=dt)
    for name in ("Zb", "theta", "Zuf", "Zur", "Zsr", "tire_force_rear"):
        shifted = np.concatenate([np.zeros(k), rear[name][:-k]])
        expected = front[name] + shifted
        assert np.max(np.abs(both[name] - expected)) < 1e-9 * np.max(np.abs(expected)), name


def test_dynamic_index_one_decouples_front_and_rear():
    assert SEED.dynamic_index() == pytest.approx(1.0, rel=1e-14)
    res = SEED.simulate(roads.step(0.15), t_end=3.0, dt=1e-2)
    soft = SEED.replace(Cdr=1600.0).simulate(roads.step(0.15), t_end=3.0, dt=1e-2)
    for name in ("Zsr", "Zur"):
        assert np.max(np.abs(res[name])) < 1e-12 * 0.15, name
    for name in ("Zb", "theta"):
        assert np.max(np.abs(res[name] - soft[name])) < 1e-12 * np.max(np.abs(res[name]))
    # In the modes: each body mode keeps one axle still.
    centers = sorted(SEED.pitch_center(m) for m in SEED.modes()[:2])
    assert centers == pytest.approx([-SEED.b, SEED.a], rel=1e-9)
    # Away from index 1 both corners move.
    other = SEED.replace(Iyy=0.8 * SEED.Iyy).simulate(roads.step(0.15), t_end=3.0, dt=1e-2)
    assert np.max(np.abs(other["Zsr"])) > 1e-3


def test_modes_kinds_and_frequencies():
    modes = SEED.modes()
    kinds = [SEED.mode_kind(m) for m in modes]
    assert sorted(kinds) == ["bounce", "front wheel hop", "pitch", "rear wheel hop"]
    # A symmetric car: the two wheels share each wheel mode (by symmetry their
    # amplitudes are equal), one in phase with each other, one in antiphase.
    even = SEED.replace(a=1.3, b=1.3, Mur=SEED.Muf, Ksr=SEED.Ksf, Cdr=SEED.Cdf, Ktr=SEED.Ktf)
    kinds = [even.mode_kind(m) for m in even.modes()]
    assert sorted(kinds) == ["bounce", "pitch", "wheel hop (antiphase)", "wheel hop (in phase)"]
    f = SEED.natural_frequencies()
    np.testing.assert_allclose([m.natural_frequency for m in modes], f, rtol=1e-12)
    # The undamped frequencies are those of M^-1 K (an unsymmetric solver, not eigh).
    M, C, K = SEED.matrices()
    w2 = np.sort(linalg.eigvals(np.linalg.solve(M, K)).real)
    np.testing.assert_allclose(f, np.sqrt(w2) / (2 * np.pi), rtol=1e-10)


def test_frequency_response_static_limit_and_speed():
    car = SEED
    fr = car.frequency_response([0.0, 1.0], speed=None)
    # A raised front road lifts the front corner and wheel by the same amount.
    assert fr["Zsf"][0] == pytest.approx(1.0, rel=1e-12)
    assert abs(fr["Zsr"][0]) < 1e-12
    assert fr["theta"][0] == pytest.approx(1.0 / car.wheelbase, rel=1e-12)
    assert fr["Zb"][0] == pytest.approx(car.b / car.wheelbase, rel=1e-12)
    # With a speed, the rear road is the delayed front road.
    speed = 12.0
    f = np.array([0.5, 1.1, 3.0])
    both = car.frequency_response(f, speed=speed)
    M, C, K, Fu = hand_matrices(car)
    w = 2 * np.pi * f
    for i, wi in enumerate(w):
        u = np.array([1.0, np.exp(-1j * wi * car.wheelbase / speed)])
        H = np.linalg.solve(K - wi ** 2 * M + 1j * wi * C, Fu @ u)
        np.testing.assert_allclose([both[n][i] for n in car.coordinates], H, rtol=1e-12)


def test_result_has_the_agreed_signals_and_consistent_kinematics():
    res = SEED.simulate(roads.step(0.15), t_end=1.0, dt=1e-3, gravity=True)
    names = ["Zsf", "Zsf_dot", "Zsf_ddot", "Zsr", "Zsr_dot", "Zsr_ddot",
             "suspension_deflection_front", "suspension_deflection_rear",
             "suspension_force_front", "suspension_force_rear",
             "tire_force_front", "tire_force_rear", "body_acceleration", "Hf", "Hr", "Hf_dot"]
    for c in SEED.coordinates:
        names += [c, c + "_dot", c + "_ddot"]
    assert set(names) <= set(res)
    # Newton for the body from the reported forces (with gravity: totals).
    np.testing.assert_allclose(
        SEED.Mb * res["Zb_ddot"],
        res["suspension_force_front"] + res["suspension_force_rear"] - SEED.Mb * GRAVITY,
        atol=1e-8 * SEED.Mb * GRAVITY)
    np.testing.assert_allclose(res["tire_force_front"], SEED.Ktf * (res["Hf"] - res["Zuf"]))
    nl = SEED.simulate(roads.step(0.15), t_end=1.0, dt=1e-3, nonlinear=True)
    np.testing.assert_allclose(nl["Zsf"], nl["Zb"] + SEED.a * np.sin(nl["theta"]), rtol=1e-14)
    # Euler about the CG with the nonlinear lever arm a cos(theta).
    np.testing.assert_allclose(
        SEED.Iyy * nl["theta_ddot"],
        np.cos(nl["theta"]) * (SEED.a * nl["suspension_force_front"]
                               - SEED.b * nl["suspension_force_rear"]),
        atol=1e-9 * np.max(np.abs(SEED.Iyy * nl["theta_ddot"])))
    # Zsf_dot of the nonlinear result is the derivative of Zsf.
    np.testing.assert_allclose(np.gradient(nl["Zsf"], nl.t)[5:-5], nl["Zsf_dot"][5:-5],
                               atol=2e-3 * np.max(np.abs(nl["Zsf_dot"])))


# --- bad input ---------------------------------------------------------------------
@pytest.mark.parametrize("name,value", [("a", 0.0), ("a", -1.4), ("b", 0.0), ("b", -0.2),
                                        ("Mb", float("nan")), ("Iyy", 0.0), ("Ktf", -1.0),
                                        ("Cdr", -10.0), ("Ksr", float("inf"))])
def test_bad_parameters_are_named(name, value):
    with pytest.raises(ValueError, match=rf"HalfCar: parameter {name} = .*\[{re.escape(SEED.units()[name])}\]"):
        SEED.replace(**{name: value})


@pytest.mark.parametrize("speed", [0.0, -5.0, float("nan"), float("inf")])
def test_bad_speed(speed):
    with pytest.raises(ValueError, match=r"speed = .*\[m/s\]"):
        SEED.simulate(roads.step(0.1), speed=speed, t_end=1.0)
    with pytest.raises(ValueError, match=r"speed = .*\[m/s\]"):
        SEED.frequency_response([1.0], speed=speed)


def test_rear_and_speed_together_rejected():
    with pytest.raises(ValueError, match=r"rear.*speed = 10.0 \[m/s\]"):
        SEED.simulate(roads.step(0.1), roads.step(0.1), speed=10.0, t_end=1.0)


@pytest.mark.parametrize("nonlinear", [False, True])
def test_bad_roads(nonlinear):
    with pytest.raises(ValueError, match=r"road Hf returned shape"):
        SEED.simulate(lambda t: 0.1, t_end=1.0, nonlinear=nonlinear)
    with pytest.raises(ValueError, match=r"road Hr returned nan m"):
        SEED.simulate(roads.step(0.1), lambda t: np.where(t > 0.5, np.nan, 0.0),
                      t_end=1.0, nonlinear=nonlinear)
    with pytest.raises(ValueError, match=r"road Hf must be a function"):
        SEED.simulate(0.15, t_end=1.0, nonlinear=nonlinear)


def test_bad_time_grid_and_flags():
    with pytest.raises(ValueError, match=r"t_end = nan \[s\]"):
        SEED.simulate(roads.step(0.1), t_end=float("nan"))
    with pytest.raises(ValueError, match=r"gravity"):
        SEED.simulate(roads.step(0.1), t_end=1.0, gravity=9.81)


def test_exported():
    assert suspension.HalfCar is HalfCar
    assert "HalfCar" in suspension.__all__
    assert HalfCar.coordinates == ("Zb", "theta", "Zuf", "Zur")
    assert HalfCar.inputs == ("Hf", "Hr")
    assert HalfCar.SEED == "half_car"
    assert SEED.Ktf == SEED.Ktr == 180000.0


def test_front_corner_is_a_quarter_car_when_the_dynamic_index_is_one():
    # Corner coordinates make the body mass matrix diagonal, diag(Mb b/L, Mb a/L):
    # the front corner and wheel are then exactly a quarter car with Ms = Mb b / L.
    Ms_front, Ms_rear = SEED.corner_masses()
    qc = suspension.QuarterCar(Ms=Ms_front, Mu=SEED.Muf, Ks=SEED.Ksf, bs=SEED.Cdf, Ku=SEED.Ktf)
    step = roads.step(0.15, t0=0.01)
    half = SEED.simulate(step, t_end=3.0, dt=1e-2)
    quarter = qc.simulate(step, t_end=3.0, dt=1e-2)
    for a_, b_ in (("Zsf", "Zs"), ("Zuf", "Zu"), ("tire_force_front", "tire_force")):
        assert np.max(np.abs(half[a_] - quarter[b_])) < 1e-9 * np.max(np.abs(quarter[b_])), a_
    np.testing.assert_allclose(sorted(SEED.natural_frequencies())[1::2],
                               sorted(qc.natural_frequencies()), rtol=1e-10)


def test_road_along_distance_driven_at_speed():
    bump = roads.bump(0.08, 0.5, start=1.0)
    speed = 9.0
    res = SEED.simulate(bump, speed=speed, t_end=1.5, dt=1e-3)
    front = bump.at_speed(speed)
    ref = SEED.simulate(front, roads.delayed(front, SEED.wheelbase / speed), t_end=1.5, dt=1e-3)
    for name in ("Zb", "theta", "Hr"):
        np.testing.assert_array_equal(res[name], ref[name])
    np.testing.assert_allclose(res["Hf"], bump(speed * res.t), rtol=1e-15, atol=1e-15)
    with pytest.raises(ValueError, match=r"road Hf = .* along distance"):
        SEED.simulate(bump, t_end=1.0)
    with pytest.raises(ValueError, match=r"road Hr = .* along distance"):
        SEED.simulate(roads.step(0.0), bump, t_end=1.0)
