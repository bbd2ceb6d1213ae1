"""QuarterCar: the derivation, the matrices, the simulation and the frequency
response, each checked against something computed independently here."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sm
from scipy import integrate, linalg

from suspension import GRAVITY as G
from suspension import QuarterCar, roads

SEED = dict(Ms=260.0, Mu=45.0, Ks=29000.0, bs=2100.0, Ku=130000.0)  # report appendix A


def hand_matrices(Ms, Mu, Ks, bs, Ku, bu=0.0):
    """M, C, K, Fu, Fud written by hand from the two free-body diagrams."""
    M = np.array([[Ms, 0.0], [0.0, Mu]])
    C = np.array([[bs, -bs], [-bs, bs + bu]])
    K = np.array([[Ks, -Ks], [-Ks, Ks + Ku]])
    Fu = np.array([[0.0], [Ku]])
    Fud = np.array([[0.0], [bu]])
    return M, C, K, Fu, Fud


def state_matrix(p):
    M, C, K, _, _ = hand_matrices(**p)
    Minv = np.diag(1.0 / np.diag(M))
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ C]])


def energy(p, Zs, Zu, vs, vu, Zr):
    """Kinetic plus elastic energy about static equilibrium [J]."""
    return (0.5 * p["Ms"] * vs ** 2 + 0.5 * p["Mu"] * vu ** 2
            + 0.5 * p["Ks"] * (Zs - Zu) ** 2 + 0.5 * p["Ku"] * (Zu - Zr) ** 2)


# --- seed and construction ----------------------------------------------------

def test_seed_is_appendix_a_without_the_seat():
    car = QuarterCar.seed()
    assert car.parameters() == SEED | {"bu": 0.0}
    assert QuarterCar.coordinates == ("Zs", "Zu")
    assert QuarterCar.inputs == ("Zr",)


@pytest.mark.parametrize("name, value, unit", [
    ("Ms", 0.0, "kg"), ("Ms", -260.0, "kg"), ("Ms", math.nan, "kg"),
    ("Mu", 0.0, "kg"), ("Mu", -1.0, "kg"), ("Mu", math.inf, "kg"),
    ("Ks", 0.0, "N/m"), ("Ks", -29000.0, "N/m"), ("Ks", math.nan, "N/m"),
    ("Ku", 0.0, "N/m"), ("Ku", -1.0, "N/m"),
    ("bs", -1.0, "N s/m"), ("bs", math.nan, "N s/m"),
    ("bu", -0.5, "N s/m"), ("bu", math.nan, "N s/m"),
])
def test_bad_parameters_are_refused_by_name_value_and_unit(name, value, unit):
    with pytest.raises(ValueError) as err:
        QuarterCar(**(SEED | {name: value}))
    text = str(err.value)
    assert f"parameter {name} = {value!r}" in text
    assert f"[{unit}]" in text


def test_zero_damping_is_allowed():
    car = QuarterCar(**(SEED | {"bs": 0.0}))
    assert car.bs == 0.0 and car.bu == 0.0
    modes = car.modes()
    assert all(abs(m.damping_ratio) < 1e-12 for m in modes)


# --- symbolic: a second derivation --------------------------------------------

def test_equations_equal_lagrange_with_rayleigh_dissipation():
    d = QuarterCar.derivation()
    t, g = d.t, d.gravity
    Zs, Zu = d.coordinates
    (Zr,) = d.inputs
    P = d.parameters
    Ms, Mu, Ks, bs, Ku, bu = (P[k] for k in ("Ms", "Mu", "Ks", "bs", "Ku", "bu"))
    T = (Ms * Zs.diff(t) ** 2 + Mu * Zu.diff(t) ** 2) / 2
    V = (Ks * (Zs - Zu) ** 2 + Ku * (Zu - Zr) ** 2) / 2 + Ms * g * Zs + Mu * g * Zu
    D = (bs * (Zs.diff(t) - Zu.diff(t)) ** 2 + bu * (Zu.diff(t) - Zr.diff(t)) ** 2) / 2
    L = T - V
    for q, eq in zip((Zs, Zu), QuarterCar.equations()):
        lagrange = (L.diff(q.diff(t)).diff(t) - L.diff(q) + D.diff(q.diff(t)))
        assert sm.simplify(lagrange - (eq.lhs - eq.rhs)) == 0


def test_symbolic_matrices_are_the_hand_written_ones():
    P = QuarterCar.derivation().parameters
    Ms, Mu, Ks, bs, Ku, bu = (P[k] for k in ("Ms", "Mu", "Ks", "bs", "Ku", "bu"))
    mats = QuarterCar.symbolic_matrices()
    expected = {
        "M": sm.Matrix([[Ms, 0], [0, Mu]]),
        "C": sm.Matrix([[bs, -bs], [-bs, bs + bu]]),
        "K": sm.Matrix([[Ks, -Ks], [-Ks, Ks + Ku]]),
        "Fu": sm.Matrix([[0], [Ku]]),
        "Fud": sm.Matrix([[0], [bu]]),
        "G": sm.Matrix([[-Ms], [-Mu]]),
    }
    for name, X in expected.items():
        assert sm.simplify(getattr(mats, name) - X) == sm.zeros(*X.shape), name


@pytest.mark.parametrize("bu", [0.0, 150.0])
def test_numeric_matrices_symmetric_and_as_written(bu):
    p = SEED | {"bu": bu}
    car = QuarterCar(**p)
    M, C, K = car.matrices()
    Fu, Fud, Gm = car.input_matrices()
    for X in (M, C, K):
        np.testing.assert_array_equal(X, X.T)
    for got, want in zip((M, C, K, Fu, Fud), hand_matrices(**p)):
        np.testing.assert_allclose(got, want, rtol=1e-15, atol=0)
    np.testing.assert_allclose(Gm, [[-p["Ms"]], [-p["Mu"]]], rtol=1e-15)
    # M and K positive definite; C positive semi-definite.
    assert np.all(linalg.eigvalsh(M) > 0) and np.all(linalg.eigvalsh(K) > 0)
    assert np.all(linalg.eigvalsh(C) > -1e-9 * np.max(np.abs(C)))


# --- statics -------------------------------------------------------------------

def test_static_sag_under_the_weights():
    car = QuarterCar.seed()
    p = SEED
    # Springs in series: the tire carries both weights, the suspension the body's.
    tire_sag = (p["Ms"] + p["Mu"]) * G / p["Ku"]
    body_sag = p["Ms"] * G / p["Ks"] + tire_sag
    eq = car.static_equilibrium(G)
    assert eq["Zs"] == pytest.approx(-body_sag, rel=1e-12)
    assert eq["Zu"] == pytest.approx(-tire_sag, rel=1e-12)
    # The same from K^-1 of the weight vector, using the hand-written K.
    _, _, K, _, _ = hand_matrices(**p)
    np.testing.assert_allclose(linalg.solve(K, [-p["Ms"] * G, -p["Mu"] * G]),
                               [-body_sag, -tire_sag], rtol=1e-12)


def test_static_equilibrium_rejects_bad_gravity():
    with pytest.raises(ValueError, match=r"g = -9.81 \[m/s\^2\]"):
        QuarterCar.seed().static_equilibrium(-9.81)


def test_step_settles_where_both_springs_are_unloaded_again():
    h = 0.1
    res = QuarterCar.seed().simulate(roads.step(h), 20.0, 1e-3)
    assert res["Zs"][-1] == pytest.approx(h, abs=1e-12)
    assert res["Zu"][-1] == pytest.approx(h, abs=1e-12)
    assert abs(res["tire_force"][-1]) < 1e-7
    assert abs(res["suspension_deflection"][-1]) < 1e-12


# --- simulation against the matrix exponential -----------------------------------

@pytest.mark.parametrize("bu, dt", [(0.0, 1e-3), (150.0, 1e-3), (400.0, 2e-3)])
def test_step_response_matches_matrix_exponential(bu, dt):
    h = 0.1
    p = SEED | {"bu": bu}
    car = QuarterCar(**p)
    res = car.simulate(roads.step(h), 3.0, dt)
    A = state_matrix(p)
    # After the step: deviation from the new equilibrium (Zs = Zu = h) decays freely.
    # The tire damper's impulse bu h gives the wheel the velocity bu h / Mu at t = 0+.
    x0 = np.array([-h, -h, 0.0, bu * h / p["Mu"]])
    Phi = linalg.expm(A * dt)
    x = np.empty((4, res.t.size))
    x[:, 0] = x0
    for k in range(1, res.t.size):
        x[:, k] = Phi @ x[:, k - 1]
    # One expm per step accumulates rounding only; spot-check it against expm(A t).
    np.testing.assert_allclose(x[:, -1], linalg.expm(A * res.t[-1]) @ x0, atol=1e-14)
    np.testing.assert_allclose(res["Zs"], h + x[0], atol=1e-12, rtol=0)
    np.testing.assert_allclose(res["Zu"], h + x[1], atol=1e-12, rtol=0)
    np.testing.assert_allclose(res["Zs_dot"], x[2], atol=1e-10, rtol=0)
    np.testing.assert_allclose(res["Zu_dot"], x[3], atol=1e-10, rtol=0)
    assert res["Zu_dot"][0] == pytest.approx(bu * h / p["Mu"], abs=1e-12)
    assert res["Zs_dot"][0] == 0.0
    acc = A @ x
    np.testing.assert_allclose(res["Zs_ddot"], acc[2], atol=1e-8, rtol=0)
    np.testing.assert_allclose(res["Zu_ddot"], acc[3], atol=1e-8, rtol=0)


def test_delayed_step_between_samples_is_exact():
    h, t0 = 0.05, 0.1234567
    p = SEED | {"bu": 200.0}
    res = QuarterCar(**p).simulate(roads.step(h, t0), 2.0, 1e-2)
    A = state_matrix(p)
    x0 = np.array([-h, -h, 0.0, p["bu"] * h / p["Mu"]])
    after = res.t > t0
    for k in np.flatnonzero(after):
        x = linalg.expm(A * (res.t[k] - t0)) @ x0
        assert res["Zs"][k] == pytest.approx(h + x[0], abs=1e-12)
        assert res["Zu"][k] == pytest.approx(h + x[1], abs=1e-12)
    assert np.all(res["Zs"][~after] == 0.0) and np.all(res["Zu"][~after] == 0.0)


def test_signals_close_newton_on_each_mass():
    p = SEED | {"bu": 120.0}
    car = QuarterCar(**p)
    road = roads.TimeProfile(lambda t: 0.02 * np.minimum(t, 0.5), breakpoints=(0.0, 0.5))
    r = car.simulate(road, 2.0, 1e-3)
    Fs = p["Ks"] * (r["Zu"] - r["Zs"]) + p["bs"] * (r["Zu_dot"] - r["Zs_dot"])
    Ft = p["Ku"] * (r["Zr"] - r["Zu"]) + p["bu"] * (r["Zr_dot"] - r["Zu_dot"])
    np.testing.assert_allclose(r["tire_force"], Ft, rtol=1e-14, atol=1e-9)
    np.testing.assert_allclose(p["Ms"] * r["Zs_ddot"], Fs, atol=1e-8)
    np.testing.assert_allclose(p["Mu"] * r["Zu_ddot"], Ft - Fs, atol=1e-8)
    # One row each of the simulation's output product: to a few ulps of the size.
    for name, definition in (("body_acceleration", r["Zs_ddot"]),
                             ("suspension_deflection", r["Zs"] - r["Zu"]),
                             ("tire_deflection", r["Zu"] - r["Zr"])):
        np.testing.assert_allclose(r[name], definition, rtol=0,
                                   atol=1e-12 * np.max(np.abs(definition)))
    # The ramp's rate is 0.02 m/s up to 0.5 s, then 0.
    assert r["Zr_dot"][100] == pytest.approx(0.02) and r["Zr_dot"][600] == 0.0


# --- energy -------------------------------------------------------------------------

@pytest.mark.parametrize("bs, bu", [(2100.0, 0.0), (800.0, 300.0), (0.0, 250.0)])
def test_energy_lost_equals_damper_work_in_free_decay(bs, bu):
    # After a step at t = 0 the car decays freely towards Zs = Zu = h.
    h, dt = 0.1, 2.5e-4
    p = SEED | {"bs": bs, "bu": bu}
    r = QuarterCar(**p).simulate(roads.step(h), 3.0, dt)
    E = energy(p, r["Zs"], r["Zu"], r["Zs_dot"], r["Zu_dot"], h)
    # At t = 0+ only the tire is deflected (by h), and the wheel has the impulse's velocity.
    E0 = 0.5 * p["Ku"] * h ** 2 + 0.5 * p["Mu"] * (bu * h / p["Mu"]) ** 2
    assert E[0] == pytest.approx(E0, rel=1e-12)
    power = bs * (r["Zs_dot"] - r["Zu_dot"]) ** 2 + bu * r["Zu_dot"] ** 2
    work = integrate.simpson(power, x=r.t)
    assert E[0] - E[-1] == pytest.approx(work, rel=1e-7)
    # Midway too (Simpson needs an even number of intervals: 2000 of them).
    half = r.t.size // 2 + 1
    assert E[0] - E[half - 1] == pytest.approx(integrate.simpson(power[:half], x=r.t[:half]),
                                               rel=1e-7)
    assert np.all(np.diff(E) <= 1e-12 * E0)  # never gains energy


def test_undamped_car_keeps_its_energy():
    p = SEED | {"bs": 0.0}
    r = QuarterCar(**p).simulate(roads.step(0.1), 5.0, 1e-3)
    E = energy(p, r["Zs"], r["Zu"], r["Zs_dot"], r["Zu_dot"], 0.1)
    np.testing.assert_allclose(E, E[0], rtol=1e-10)


# --- natural frequencies ---------------------------------------------------------------

def test_natural_frequencies_closed_form():
    # det(K - w^2 M) = 0 is a quadratic in w^2: sum and product of the roots.
    p = SEED
    s = p["Ks"] / p["Ms"] + (p["Ks"] + p["Ku"]) / p["Mu"]
    prod = p["Ks"] * p["Ku"] / (p["Ms"] * p["Mu"])
    w2 = np.array([(s - math.sqrt(s * s - 4 * prod)) / 2, (s + math.sqrt(s * s - 4 * prod)) / 2])
    w2[0] = prod / w2[1]  # the small root without cancellation
    f = QuarterCar(**p).natural_frequencies()
    np.testing.assert_allclose(f, np.sqrt(w2) / (2 * np.pi), rtol=1e-12)
    modes = QuarterCar(**p).modes()
    np.testing.assert_allclose([m.natural_frequency for m in modes], f, rtol=1e-14)
    # Body bounce moves mostly the body, wheel hop mostly the wheel.
    assert modes[0].shape["Zs"] == 1.0 and abs(modes[0].shape["Zu"]) < 0.3
    assert modes[1].shape["Zu"] == 1.0 and abs(modes[1].shape["Zs"]) < 0.1


def limits(p):
    """The two one-mass systems [Hz]: body on Ks and Ku in series; wheel on Ks + Ku."""
    body = math.sqrt(p["Ks"] * p["Ku"] / (p["Ks"] + p["Ku"]) / p["Ms"]) / (2 * math.pi)
    wheel = math.sqrt((p["Ks"] + p["Ku"]) / p["Mu"]) / (2 * math.pi)
    return body, wheel


def test_seed_frequencies_near_the_one_mass_limits():
    f = QuarterCar.seed().natural_frequencies()
    body, wheel = limits(SEED)
    assert f[0] == pytest.approx(body, rel=0.01)
    assert f[1] == pytest.approx(wheel, rel=0.01)
    assert f[0] < body and f[1] > wheel  # the coupling pushes the two apart


def test_frequencies_converge_to_limits_as_wheel_gets_light():
    errors = []
    for ratio in (1e-1, 1e-2, 1e-3, 1e-4, 1e-5):
        p = SEED | {"Mu": ratio * SEED["Ms"]}
        f = QuarterCar(**p).natural_frequencies()
        body, wheel = limits(p)
        errors.append((abs(f[0] / body - 1), abs(f[1] / wheel - 1)))
    errors = np.array(errors)
    # First order in Mu/Ms: each tenfold lighter wheel cuts both errors about tenfold.
    assert np.all(errors[1:] < 0.2 * errors[:-1])
    assert np.all(errors[-1] < 1e-5)


# --- frequency response ----------------------------------------------------------------

def test_frequency_response_static_limit():
    fr = QuarterCar(**(SEED | {"bu": 100.0})).frequency_response(np.array([0.0, 1e-7]))
    np.testing.assert_allclose(fr["Zs"], 1.0, atol=1e-9)
    np.testing.assert_allclose(fr["Zu"], 1.0, atol=1e-9)
    np.testing.assert_allclose(fr["suspension_deflection"], 0.0, atol=1e-9)
    np.testing.assert_allclose(fr["tire_force"], 0.0, atol=1e-4)


def test_frequency_response_equals_hand_solved_complex_equations():
    p = SEED | {"bu": 80.0}
    f = np.geomspace(0.1, 50, 40)
    fr = QuarterCar(**p).frequency_response(f)
    M, C, K, Fu, Fud = hand_matrices(**p)
    for i, fi in enumerate(f):
        w = 2 * np.pi * fi
        Z = np.linalg.solve(K - w ** 2 * M + 1j * w * C, (Fu + 1j * w * Fud)[:, 0])
        assert fr["Zs"][i] == pytest.approx(Z[0], rel=1e-12)
        assert fr["Zu"][i] == pytest.approx(Z[1], rel=1e-12)
        assert fr["body_acceleration"][i] == pytest.approx(-w ** 2 * Z[0], rel=1e-12)
        ft = p["Ku"] * (1 - Z[1]) + p["bu"] * 1j * w * (1 - Z[1])
        assert fr["tire_force"][i] == pytest.approx(ft, rel=1e-10)


@pytest.mark.parametrize("f_road", [1.5, 9.0])
@pytest.mark.parametrize("bu", [0.0, 100.0])
def test_frequency_response_matches_long_sine_simulation(f_road, bu):
    p = SEED | {"bu": bu}
    car = QuarterCar(**p)
    w = 2 * np.pi * f_road
    dt, t_end = 1e-4, 12.0
    r = car.simulate(lambda t: np.sin(w * t), t_end, dt)
    H = car.frequency_response(np.array([f_road]))
    late = r.t > 8.0  # the slowest mode has decayed by exp(-0.28 * 9.5 * 8) ~ 5e-10
    names = ["Zs", "Zu", "Zs_dot", "Zu_dot", "suspension_deflection"]
    if bu == 0.0:
        # With a tire damper the tire force contains the road rate, which a
        # sampled result holds per interval (first order in dt for a smooth road).
        names.append("tire_force")
    # The simulation holds the sine piecewise linear between samples, which
    # scales the response by about 1 - (w dt)^2 / 12 (7e-8 at 1.5 Hz, 3e-6 at
    # 9 Hz here); a difference of two signals carries the error of both.
    scale = {"suspension_deflection": abs(H["Zs"][0]) + abs(H["Zu"][0]),
             "tire_force": p["Ku"] * (1 + abs(H["Zu"][0]))}
    for name in names:
        steady = np.imag(H[name][0] * np.exp(1j * w * r.t[late]))
        tol = 1.5 * (w * dt) ** 2 / 12 * scale.get(name, abs(H[name][0]))
        np.testing.assert_allclose(r[name][late], steady, rtol=0, atol=tol, err_msg=name)


def test_frequency_response_rejects_bad_frequencies():
    with pytest.raises(ValueError, match="f"):
        QuarterCar.seed().frequency_response(np.array([1.0, -2.0]))


# --- bad roads ---------------------------------------------------------------------------

@pytest.mark.parametrize("road, words", [
    (lambda t: 0.1, ["road Zr", "shape"]),
    (lambda t: np.zeros(3), ["road Zr", "shape"]),
    (lambda t: np.where(t > 0.5, np.nan, 0.0), ["road Zr", "nan", "t = 0.5"]),
    (0.1, ["road Zr", "function of time"]),
])
def test_bad_road_is_refused_by_name(road, words):
    with pytest.raises(ValueError) as err:
        QuarterCar.seed().simulate(road, 1.0, 1e-2)
    for word in words:
        assert word in str(err.value)


def test_bad_time_grid():
    with pytest.raises(ValueError, match=r"t_end = -1.0 \[s\]"):
        QuarterCar.seed().simulate(roads.step(0.1), -1.0)
    with pytest.raises(ValueError, match="multiple of dt"):
        QuarterCar.seed().simulate(roads.step(0.1), 1.0, 0.3)


# --- explorer -------------------------------------------------------------------------------

def test_explorer_runs_at_every_slider_extreme():
    from suspension.explorers.quarter_car import QuarterCarExplorer
    ex = QuarterCarExplorer()
    base = ex.values()
    assert set(base) >= {"Ms", "Mu", "Ks", "bs", "Ku"}
    for name, control in ex.controls.items():
        for value in (control.min, control.max):
            ex.update(**(base | {name: value}))
            assert ex.image.value[:8] == b"\x89PNG\r\n\x1a\n"
            assert "Hz" in ex.message.value
    # The status warns when the linear tire would have to pull (dynamic force < -static
    # load); the response is linear in h, so the threshold follows from a 1 m step.
    r = QuarterCar.seed().simulate(roads.step(1.0), 5.0, 2e-3)
    h_lift = (SEED["Ms"] + SEED["Mu"]) * G / -r["tire_force"].min()
    ex.update(**(base | {"h": 0.9 * h_lift}))
    assert "leave the road" not in ex.message.value
    ex.update(**(base | {"h": 1.1 * h_lift}))
    assert "leave the road" in ex.message.value
    # All at once, too: the lightest, softest car and the heaviest, stiffest.
    ex.update(**{n: c.min for n, c in ex.controls.items()})
    ex.update(**{n: c.max for n, c in ex.controls.items()})
