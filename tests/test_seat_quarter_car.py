"""SeatQuarterCar (report appendix A): physics checks independent of the code under test.

References used here and nowhere in the library: Lagrange's equations with a
Rayleigh dissipation function, hand-written M, C, K and the matrix
exponential, the load path of the static weights, closed-form two-mass
frequencies, and the energy balance of a free decay.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sm
from scipy import integrate, linalg

from suspension import GRAVITY, SeatQuarterCar, roads
from suspension.seat_quarter_car import ReportSeatQuarterCar, report_equations, report_typos

SEED = dict(Mse=92.0, Ms=260.0, Mu=45.0, Kse=8000.0, bse=3200.0, Ks=29000.0,
            bs=2100.0, Ku=130000.0)


@pytest.fixture(scope="module")
def car():
    return SeatQuarterCar.seed()


def hand_matrices(Mse, Ms, Mu, Kse, bse, Ks, bs, Ku):
    """M, C, K and the road force vector, written out from the chain of springs."""
    M = np.diag([Mse, Ms, Mu])
    C = np.array([[bse, -bse, 0.0], [-bse, bse + bs, -bs], [0.0, -bs, bs]])
    K = np.array([[Kse, -Kse, 0.0], [-Kse, Kse + Ks, -Ks], [0.0, -Ks, Ks + Ku]])
    F = np.array([0.0, 0.0, Ku])
    return M, C, K, F


def two_mass_frequencies(M, m, ks, ku):
    """Closed-form undamped frequencies [Hz] of body M on spring ks over wheel m on ku."""
    a = M * m
    b = -(M * (ks + ku) + m * ks)
    c = ks * ku
    disc = math.sqrt(b * b - 4 * a * c)
    w2_hi = (-b + disc) / (2 * a)
    w2_lo = c / (a * w2_hi)  # product of the roots; avoids cancellation
    return np.sqrt([w2_lo, w2_hi]) / (2 * math.pi)


# --- seed and interface ------------------------------------------------------------


def test_seed_is_the_report_values(car):
    assert car.parameters() == SEED
    assert SeatQuarterCar.coordinates == ("Zse", "Zs", "Zu")
    assert SeatQuarterCar.inputs == ("Zr",)


# --- symbolic ------------------------------------------------------------------------


def test_equations_match_lagrange_with_rayleigh_dissipation():
    d = SeatQuarterCar.derivation()
    t, g = d.t, d.gravity
    Zse, Zs, Zu = d.coordinates
    (Zr,) = d.inputs
    p = d.parameters
    T = sm.Rational(1, 2) * (p["Mse"] * Zse.diff(t) ** 2 + p["Ms"] * Zs.diff(t) ** 2
                             + p["Mu"] * Zu.diff(t) ** 2)
    V = (sm.Rational(1, 2) * (p["Kse"] * (Zse - Zs) ** 2 + p["Ks"] * (Zs - Zu) ** 2
                              + p["Ku"] * (Zu - Zr) ** 2)
         + g * (p["Mse"] * Zse + p["Ms"] * Zs + p["Mu"] * Zu))
    R = sm.Rational(1, 2) * (p["bse"] * (Zse.diff(t) - Zs.diff(t)) ** 2
                             + p["bs"] * (Zs.diff(t) - Zu.diff(t)) ** 2)
    L = T - V
    for q, eq in zip(d.coordinates, d.equations):
        lagrange = (L.diff(q.diff(t)).diff(t) - L.diff(q) + R.diff(q.diff(t)))
        assert sm.simplify((eq.lhs - eq.rhs) - lagrange) == 0


def test_matrices_are_symmetric_and_as_written_by_hand(car):
    M, C, K = car.matrices()
    for X in (M, C, K):
        np.testing.assert_array_equal(X, X.T)
    Mh, Ch, Kh, Fh = hand_matrices(**SEED)
    np.testing.assert_array_equal(M, Mh)
    np.testing.assert_array_equal(C, Ch)
    np.testing.assert_array_equal(K, Kh)
    Fu, Fud, G = car.input_matrices()
    np.testing.assert_array_equal(Fu[:, 0], Fh)
    np.testing.assert_array_equal(Fud, 0.0)
    np.testing.assert_array_equal(G[:, 0], -np.diag(Mh))
    sM, sC, sK = SeatQuarterCar.symbolic_matrices()[:3]
    for X in (sM, sC, sK):
        assert sm.simplify(X - X.T) == sm.zeros(3, 3)


def test_report_equations_differ_in_exactly_the_identified_terms():
    d = SeatQuarterCar.derivation()
    t = d.t
    Zse, Zs, Zu = d.coordinates
    (Zr,) = d.inputs
    p = d.parameters
    masses = (p["Mse"], p["Ms"], p["Mu"])
    derived = SeatQuarterCar.equations_about_equilibrium()
    printed = report_equations()
    # Hand-written: printed force sum minus correct force sum, per equation.
    expected = [
        0,
        -(p["bse"] - p["bs"]) * (Zs.diff(t) - Zu.diff(t)),
        p["bs"] * (Zse.diff(t) - Zu) - p["bs"] * (Zs.diff(t) - Zu.diff(t))
        - (p["Ks"] - p["Ku"]) * (Zu - Zr),
    ]
    for m, pr, de, ex in zip(masses, printed, derived, expected):
        # Same left-hand side (mass times acceleration) ...
        assert sm.simplify(m * pr.lhs - de.lhs) == 0
        # ... and the right-hand sides differ by exactly the typos.
        assert sm.simplify(m * pr.rhs - de.rhs - ex) == 0
    # report_typos() names the same terms: replacing each printed term by its
    # correction turns the printed equations into the derived ones.
    fixed = [m * eq.rhs for m, eq in zip(masses, printed)]
    for typo in report_typos():
        fixed[typo.equation] = fixed[typo.equation] - typo.printed + typo.correct
    for f, de in zip(fixed, derived):
        assert sm.simplify(sm.expand(f) - de.rhs) == 0


def test_report_model_matrices_show_the_typos(car):
    rep = ReportSeatQuarterCar(**SEED)
    M, C, K = rep.matrices()
    Mh, Ch, Kh, _ = hand_matrices(**SEED)
    np.testing.assert_array_equal(M, Mh)
    # Body row: both dampers read b_se. Wheel row: -b_s on the seat velocity, nothing else.
    np.testing.assert_array_equal(C, [[3200, -3200, 0], [-3200, 6400, -3200], [-2100, 0, 0]])
    assert not np.array_equal(C, C.T)
    # Wheel: k_s twice (suspension + "tire") plus the b_s "spring" to ground.
    np.testing.assert_array_equal(K, Kh + np.diag([0.0, 0.0, 2 * 29000.0 + 2100.0 - 159000.0]))
    Fu = rep.input_matrices()[0]
    np.testing.assert_array_equal(Fu[:, 0], [0.0, 0.0, 29000.0])
    # Stability from the hand-written printed matrices, not the library's state space.
    Cp = np.array([[3200.0, -3200, 0], [-3200, 6400, -3200], [-2100, 0, 0]])
    Kp = np.array([[8000.0, -8000, 0], [-8000, 37000, -29000], [0, -29000, 60100]])
    Minv = linalg.inv(Mh)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ Kp, -Minv @ Cp]])
    lam = linalg.eigvals(A)
    np.testing.assert_allclose(np.sort_complex(rep.eigenvalues()), np.sort_complex(lam),
                               rtol=1e-10)
    assert lam.real.max() < 0 and rep.is_stable()


# --- time domain -----------------------------------------------------------------


@pytest.mark.parametrize("params", [SEED, dict(SEED, bse=0.0), dict(SEED, bs=0.0, Kse=30000.0)])
def test_step_response_matches_matrix_exponential(params):
    h = 0.3
    model = SeatQuarterCar(**params)
    res = model.simulate(roads.step(h), 3.0, dt=1e-3)
    M, C, K, F = hand_matrices(**params)
    Minv = linalg.inv(M)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ K, -Minv @ C]])
    # After the step the road stays at h: a free motion about the raised rest state.
    x_eq = np.concatenate([linalg.solve(K, F * h), np.zeros(3)])
    x0 = np.zeros(6)
    for ti in (0.0, 0.001, 0.137, 0.5, 1.234, 3.0):
        k = int(round(ti / 1e-3))
        x = x_eq + linalg.expm(A * ti) @ (x0 - x_eq)
        for i, name in enumerate(model.coordinates):
            assert abs(res[name][k] - x[i]) < 1e-9, (name, ti)
            assert abs(res[f"{name}_dot"][k] - x[3 + i]) < 1e-9, (name, ti)
        acc = (A @ x + np.concatenate([np.zeros(3), Minv @ F * h]))[3:]
        for i, name in enumerate(model.coordinates):
            assert abs(res[f"{name}_ddot"][k] - acc[i]) < 1e-7, (name, ti)


def test_delayed_step_between_samples_is_exact():
    h, t0 = 0.05, 0.2345  # jump between samples of dt = 1e-2
    model = SeatQuarterCar(**SEED)
    res = model.simulate(roads.step(h, t0), 2.0, dt=1e-2)
    M, C, K, F = hand_matrices(**SEED)
    Minv = linalg.inv(M)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ K, -Minv @ C]])
    x_eq = np.concatenate([linalg.solve(K, F * h), np.zeros(3)])
    for k in (0, 23, 24, 50, 200):
        ti = res.t[k]
        x = np.zeros(6) if ti < t0 else x_eq - linalg.expm(A * (ti - t0)) @ x_eq
        np.testing.assert_allclose([res[n][k] for n in model.coordinates], x[:3],
                                   rtol=0, atol=1e-9)


def test_final_values_every_mass_rises_by_the_step(car):
    h = 0.3
    res = car.simulate(roads.step(h), 30.0, dt=1e-2)
    for name in car.coordinates:
        assert abs(res[name][-1] - h) < 1e-9
    for name in ("seat_deflection", "suspension_deflection", "tire_deflection", "tire_force"):
        assert abs(res[name][-1]) < 1e-9 * max(1.0, car.Ku)


def test_extra_signals_follow_their_definitions(car):
    res = car.simulate(roads.step(0.02), 1.0)

    def same(signal, definition):
        # Every signal is one row of the same matrix product (rounded in another
        # order than the definition): equal to a few ulps of the signal's size.
        np.testing.assert_allclose(signal, definition, rtol=0,
                                   atol=1e-12 * np.max(np.abs(definition)))

    same(res["seat_deflection"], res["Zse"] - res["Zs"])
    same(res["suspension_deflection"], res["Zs"] - res["Zu"])
    same(res["tire_deflection"], res["Zu"] - res["Zr"])
    same(res["tire_force"], car.Ku * (res["Zr"] - res["Zu"]))
    same(res["body_acceleration"], res["Zs_ddot"])
    same(res["seat_acceleration"], res["Zse_ddot"])
    # The step makes only the wheel's acceleration jump, by Ku h / Mu.
    assert res["Zu_ddot"][0] == pytest.approx(car.Ku * 0.02 / car.Mu, rel=1e-12)
    assert res["Zse_ddot"][0] == 0.0 and res["Zs_ddot"][0] == 0.0


def test_free_decay_energy_loss_equals_damper_work(car):
    """After a road step the road stays still: the tire's initial strain energy
    Ku h^2 / 2 is dissipated by the two dampers and nothing else."""
    h = 0.05
    dt = 1e-4
    res = car.simulate(roads.step(h), 4.0, dt=dt)
    t = res.t
    kinetic = 0.5 * (car.Mse * res["Zse_dot"] ** 2 + car.Ms * res["Zs_dot"] ** 2
                     + car.Mu * res["Zu_dot"] ** 2)
    strain = 0.5 * (car.Kse * res["seat_deflection"] ** 2
                    + car.Ks * res["suspension_deflection"] ** 2
                    + car.Ku * res["tire_deflection"] ** 2)
    energy = kinetic + strain
    assert energy[0] == pytest.approx(0.5 * car.Ku * h * h, rel=1e-12)
    power = (car.bse * (res["Zse_dot"] - res["Zs_dot"]) ** 2
             + car.bs * (res["Zs_dot"] - res["Zu_dot"]) ** 2)
    work = integrate.cumulative_simpson(power, x=t, initial=0.0)
    lost = energy[0] - energy
    np.testing.assert_allclose(lost[::500], work[::500], rtol=0, atol=1e-7 * energy[0])
    assert lost[-1] > 0.99 * energy[0]  # and the decay is nearly complete


# --- statics and modes ----------------------------------------------------------


def test_static_sag_follows_the_load_path(car):
    g = GRAVITY
    sag = car.static_equilibrium(g)
    # Each spring carries the weight of everything above it.
    tire = (car.Mse + car.Ms + car.Mu) * g / car.Ku
    susp = (car.Mse + car.Ms) * g / car.Ks
    seat = car.Mse * g / car.Kse
    assert sag["Zu"] == pytest.approx(-tire, rel=1e-12)
    assert sag["Zs"] - sag["Zu"] == pytest.approx(-susp, rel=1e-12)
    assert sag["Zse"] - sag["Zs"] == pytest.approx(-seat, rel=1e-12)
    with pytest.raises(ValueError, match=r"g = -1.0 \[m/s\^2\]"):
        car.static_equilibrium(-1.0)


def test_seat_on_a_rigid_body_limit(car):
    stiff = car.replace(Ms=1e9)
    f = stiff.natural_frequencies()
    expected = sorted([math.sqrt(car.Kse / car.Mse) / (2 * math.pi),
                       math.sqrt((car.Ks + car.Ku) / car.Mu) / (2 * math.pi)])
    np.testing.assert_allclose(f[1:], expected, rtol=1e-6)
    assert stiff.seat_mode().natural_frequency == pytest.approx(expected[0], rel=1e-6)
    assert car.seat_natural_frequency == pytest.approx(expected[0], rel=1e-15)
    assert car.seat_damping_ratio == pytest.approx(3200 / (2 * math.sqrt(8000 * 92)), rel=1e-15)


def test_vanishing_seat_mass_leaves_the_two_mass_quarter_car(car):
    light = car.replace(Mse=1e-6)
    f = light.natural_frequencies()
    np.testing.assert_allclose(f[:2], two_mass_frequencies(car.Ms, car.Mu, car.Ks, car.Ku),
                               rtol=1e-6)


def test_rigid_seat_lumps_the_driver_into_the_body(car):
    rigid = car.replace(Kse=1e10)
    f = rigid.natural_frequencies()
    np.testing.assert_allclose(
        f[:2], two_mass_frequencies(car.Ms + car.Mse, car.Mu, car.Ks, car.Ku), rtol=1e-6)


def test_seat_mode_is_the_mode_of_the_seat_spring(car):
    # A soft seat on the car: the seat mode is the lowest one, near the fixed-body value.
    soft = car.replace(Kse=2000.0, bse=0.0, Mse=150.0)
    mode = soft.seat_mode()
    assert mode.natural_frequency == pytest.approx(soft.natural_frequencies()[0], rel=1e-12)
    assert abs(mode.natural_frequency / soft.seat_natural_frequency - 1) < 0.1
    # A stiff light seat: the seat mode lies above the body bounce, below wheel hop.
    stiff = car.replace(Kse=40000.0, Mse=50.0)
    assert stiff.seat_mode().natural_frequency == pytest.approx(
        stiff.natural_frequencies()[1], rel=1e-12)
    # The report's seat: the overdamped middle mode (two real eigenvalues).
    mode = car.seat_mode()
    assert mode.natural_frequency == pytest.approx(car.natural_frequencies()[1], rel=1e-12)
    assert all(abs(z.imag) < 1e-9 for z in mode.eigenvalues)


def test_modes_are_stable_and_match_state_eigenvalues(car):
    lam = car.eigenvalues()
    assert car.is_stable()
    paired = np.sort_complex(np.concatenate([m.eigenvalues for m in car.modes()]))
    np.testing.assert_allclose(np.sort_complex(lam), paired, rtol=1e-10)
    # The report's seat damping overdamps the seat on a rigid body.
    assert car.seat_damping_ratio > 1


# --- frequency response ------------------------------------------------------------


def test_frequency_response_matches_hand_solution(car):
    f = np.array([0.0, 0.5, 1.3, 9.0, 25.0])
    fr = car.frequency_response(f)
    M, C, K, F = hand_matrices(**SEED)
    for i, fi in enumerate(f):
        w = 2 * math.pi * fi
        X = linalg.solve(K - w * w * M + 1j * w * C, F.astype(complex))
        np.testing.assert_allclose([fr["Zse"][i], fr["Zs"][i], fr["Zu"][i]], X, rtol=1e-12)
        assert fr["seat_acceleration"][i] == pytest.approx(-w * w * X[0], rel=1e-12, abs=1e-12)
        assert fr["body_acceleration"][i] == pytest.approx(-w * w * X[1], rel=1e-12, abs=1e-12)
        assert fr["tire_force"][i] == pytest.approx(car.Ku * (1 - X[2]), rel=1e-12, abs=1e-9)
    np.testing.assert_allclose(fr["Zse"][0], 1.0, rtol=1e-12)  # quasi-static: rides the road


# --- the report's printed model ----------------------------------------------------


def test_report_model_settles_below_the_step_and_has_a_soft_tire():
    rep = ReportSeatQuarterCar(**SEED)
    assert rep.is_stable()
    # Wheel equilibrium of the printed equation: k_s h = (k_s + b_s) Zu (with Zs = Zu).
    final = 29000.0 * 0.3 / (29000.0 + 2100.0)
    res = rep.simulate(roads.step(0.3), 40.0, dt=1e-2)
    for name in rep.coordinates:
        assert res[name][-1] == pytest.approx(final, abs=1e-9)
    assert rep.natural_frequencies()[-1] < SeatQuarterCar(**SEED).natural_frequencies()[-1]
    np.testing.assert_array_equal(rep.simulate(roads.step(0.3), 0.1)["tire_force"][:1],
                                  [29000.0 * 0.3])


def test_report_model_is_unstable_with_a_lighter_seat_damper():
    """The printed wheel equation's b_s Z_se' feeds energy in; the derived model cannot."""
    params = dict(SEED, bse=500.0)
    rep = ReportSeatQuarterCar(**params)
    Cp = np.array([[500.0, -500, 0], [-500, 1000, -500], [-2100, 0, 0]])
    Kp = np.array([[8000.0, -8000, 0], [-8000, 37000, -29000], [0, -29000, 60100]])
    Minv = np.diag([1 / 92.0, 1 / 260.0, 1 / 45.0])
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ Kp, -Minv @ Cp]])
    assert linalg.eigvals(A).real.max() > 0.5
    assert not rep.is_stable()
    res = rep.simulate(roads.step(0.02), 10.0, dt=1e-2)
    assert np.max(np.abs(res["Zse"][-100:])) > 10 * 0.02   # grows, does not settle
    derived = SeatQuarterCar(**params)
    assert derived.is_stable()


# --- bad input ----------------------------------------------------------------------


@pytest.mark.parametrize("name,value,unit", [
    ("Mse", 0.0, "kg"), ("Ms", -260.0, "kg"), ("Mu", float("nan"), "kg"),
    ("Kse", 0.0, "N/m"), ("bse", -1.0, "N s/m"), ("Ks", float("inf"), "N/m"),
    ("bs", -2100.0, "N s/m"), ("Ku", 0.0, "N/m"), ("Mse", "92", "kg"),
])
def test_bad_parameters_name_parameter_value_and_unit(name, value, unit):
    with pytest.raises(ValueError) as err:
        SeatQuarterCar(**(SEED | {name: value}))
    msg = str(err.value)
    assert f"parameter {name} = {value!r} [{unit}]" in msg


def test_zero_damping_is_allowed():
    SeatQuarterCar(**(SEED | {"bse": 0.0, "bs": 0.0}))


@pytest.mark.parametrize("road,pattern", [
    (lambda t: 0.1, r"road Zr returned shape \(\)"),
    (lambda t: np.zeros((2, t.size)), r"road Zr returned shape \(2, "),
    (lambda t: np.where(t > 0.5, np.nan, 0.0), r"road Zr returned nan m at t = 0.5"),
    (0.3, r"road Zr must be a function of time"),
])
def test_bad_road_profiles(car, road, pattern):
    with pytest.raises(ValueError, match=pattern):
        car.simulate(road, 1.0)


def test_bad_time_grid(car):
    with pytest.raises(ValueError, match=r"t_end = -1.0 \[s\]"):
        car.simulate(roads.step(0.1), -1.0)
    with pytest.raises(ValueError, match=r"dt"):
        car.simulate(roads.step(0.1), 1.0, dt=0.3)


# --- explorer --------------------------------------------------------------------------


def test_explorer_updates_at_every_slider_extreme():
    from suspension.explorers.seat import SeatExplorer

    ex = SeatExplorer()
    base = ex.values()
    for name, control in ex.controls.items():
        for value in (control.min, control.max):
            ex.update(**(base | {name: value}))
            assert ex.image.value[:8] == b"\x89PNG\r\n\x1a\n"
            assert "seat" in ex.message.value
    # All extremes at once, both corners.
    ex.update(**{n: c.min for n, c in ex.controls.items()})
    ex.update(**{n: c.max for n, c in ex.controls.items()})
