"""suspension.design: exact stationary ride figures, checked against independent routes.

- the SymPy closed forms against a numerical Lyapunov solution of a state
  space built here by hand (1e-9 relative);
- every figure against the frequency-domain integral of lesson 07's route,
  ``ride.response_psd`` on the (unbanded) ISO 8608 PSD (1e-3);
- the closed-form optimal dampings against ``scipy.optimize`` (1e-6);
- the Wk state-space filter against the standard's transfer function;
- limiting cases (massless wheel, rigid tire) against one- and two-state models;
- bad inputs: errors that name the parameter, its value and its unit.
"""

import numpy as np
import pytest
import sympy as sm
from scipy import integrate, linalg, optimize

from suspension import HalfCar, Oscillator, QuarterCar, SeatQuarterCar, design, ride, roads
from suspension.half_car import GRAVITY

RNG = np.random.default_rng(8)
CARS = [QuarterCar.seed()] + [
    QuarterCar(Ms=RNG.uniform(200, 500), Mu=RNG.uniform(25, 70), Ks=RNG.uniform(1.2e4, 6e4),
               bs=RNG.uniform(600, 5000), Ku=RNG.uniform(1.2e5, 3e5)) for _ in range(4)]
F = np.geomspace(1e-3, 1e4, 200_001)   # Hz; the tire-deflection tail above 1e4 Hz is < 3e-4


class Unbanded:
    """An ISO 8608 road with the class's PSD at every spatial frequency (no band limits)."""

    def __init__(self, road_class):
        self.road_class = road_class

    def time_psd(self, f, speed):
        return roads.iso8608_psd(f / speed, self.road_class) / speed


def intensity(road_class, speed):
    gd0 = roads.ISO8608_CLASSES[road_class]
    return 0.5 * (2 * np.pi * roads.ISO8608_N0) ** 2 * gd0 * speed


def hand_state_space(car):
    """x = (Zs - Zr, Zu - Zr, Zs', Zu'), input Zr' (written out from the free-body diagrams)."""
    Ms, Mu, Ks, bs, Ku = car.Ms, car.Mu, car.Ks, car.bs, car.Ku
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-Ks / Ms, Ks / Ms, -bs / Ms, bs / Ms],
                  [Ks / Mu, -(Ks + Ku) / Mu, bs / Mu, -bs / Mu]])
    return A, np.array([[-1.0], [-1.0], [0.0], [0.0]])


@pytest.mark.parametrize("car", CARS)
def test_closed_forms_equal_the_numerical_lyapunov_solution(car):
    W = intensity("C", 20.0)
    A, B = hand_state_space(car)
    P = linalg.solve_continuous_lyapunov(A, -W * B @ B.T)
    acc = A[2]
    v = design.white_noise_variances(car, "C", 20.0)
    np.testing.assert_allclose(v["body_acceleration"], acc @ P @ acc, rtol=1e-9)
    np.testing.assert_allclose(v["suspension_deflection"], P[0, 0] - 2 * P[0, 1] + P[1, 1], rtol=1e-9)
    np.testing.assert_allclose(v["tire_deflection"], P[1, 1], rtol=1e-9)


def test_closed_forms_read_as_the_literature_gives_them():
    forms = design.closed_forms()
    Ms, Mu, Ks, bs, Ku, W = forms["symbols"]
    assert sm.simplify(forms["suspension_deflection"] - W * (Ms + Mu) / (2 * bs)) == 0
    assert sm.simplify(forms["body_acceleration"]
                       - W * (Ks ** 2 * (Ms + Mu) + Ku * bs ** 2) / (2 * Ms ** 2 * bs)) == 0
    assert sm.simplify(forms["comfort"] - Ks * sm.sqrt((Ms + Mu) / Ku)) == 0
    # The covariance solves the Lyapunov equation exactly.
    A, B, P = forms["state_matrix"], forms["input_matrix"], forms["covariance"]
    assert sm.simplify(A * P + P * A.T + B * W * B.T) == sm.zeros(4)


@pytest.mark.parametrize("car", CARS[:3])
def test_closed_forms_match_the_frequency_domain_integral(car):
    psd = ride.response_psd(car, Unbanded("D"), 15.0, F,
                            names=["body_acceleration", "suspension_deflection", "tire_deflection"])
    v = design.white_noise_variances(car, "D", 15.0)
    for name, S in psd.items():
        np.testing.assert_allclose(v[name], integrate.trapezoid(S, F), rtol=1e-3, err_msg=name)


@pytest.mark.parametrize("model", [QuarterCar.seed(), SeatQuarterCar.seed(), HalfCar.seed()],
                         ids=lambda m: type(m).__name__)
@pytest.mark.parametrize("speed", [12.0, 31.0])
def test_ride_figures_match_the_frequency_domain_integral(model, speed):
    fig = design.ride_figures(model, "C", speed)
    names = {QuarterCar: ("body_acceleration", ["tire_force"], ["suspension_deflection"]),
             SeatQuarterCar: ("seat_acceleration", ["tire_force"], ["suspension_deflection"]),
             HalfCar: ("body_acceleration", ["tire_force_front", "tire_force_rear"],
                       ["suspension_deflection_front", "suspension_deflection_rear"])}[type(model)]
    comfort, tires, travels = names
    psd = ride.response_psd(model, Unbanded("C"), speed, F, names=[comfort, *tires, *travels])
    np.testing.assert_allclose(fig["a_w"], ride.rms_from_psd(F, psd[comfort], "k"), rtol=1e-3)
    np.testing.assert_allclose(fig["a_rms"], ride.rms_from_psd(F, psd[comfort]), rtol=1e-3)
    if isinstance(model, HalfCar):
        m_f, m_r = model.corner_masses()
        loads = [(m_f + model.Muf) * GRAVITY, (m_r + model.Mur) * GRAVITY]
    else:
        loads = [(model.Ms + model.Mu + getattr(model, "Mse", 0.0)) * GRAVITY]
    tire = np.atleast_1d(fig["tire_load"])
    travel = np.atleast_1d(fig["travel_rms"])
    for i, name in enumerate(tires):
        np.testing.assert_allclose(tire[i], ride.rms_from_psd(F, psd[name]) / loads[i], rtol=1e-3)
    for i, name in enumerate(travels):
        np.testing.assert_allclose(travel[i], ride.rms_from_psd(F, psd[name]), rtol=1e-3)
    if isinstance(model, SeatQuarterCar):
        seat = ride.response_psd(model, Unbanded("C"), speed, F, names=["seat_deflection"])
        np.testing.assert_allclose(fig["seat_travel_rms"],
                                   ride.rms_from_psd(F, seat["seat_deflection"]), rtol=1e-3)
        np.testing.assert_allclose(fig["static_sag"], (model.Ms + model.Mse) * GRAVITY / model.Ks,
                                   rtol=1e-12)
    if isinstance(model, HalfCar):
        # The sag per axle is the load the spring carries over its stiffness.
        np.testing.assert_allclose(fig["static_sag"], [m_f * GRAVITY / model.Ksf,
                                                       m_r * GRAVITY / model.Ksr], rtol=1e-12)


def test_stationary_covariance_with_a_delayed_input_equals_scipy_and_is_symmetric():
    car = HalfCar.seed()
    A, B = car.state_space()
    # A stable system with two inputs, the second delayed: compare the batched
    # eigen route with scipy (Bartels-Stewart and expm).
    B2 = B[:, :2]
    P = design.stationary_covariance(A[None], B2[None], 2.5, delay=0.13)[0]
    X = linalg.solve_continuous_lyapunov(A, -2.5 * B2[:, 0:1] @ B2[:, 1:2].T)
    cross = linalg.expm(0.13 * A) @ X
    ref = linalg.solve_continuous_lyapunov(A, -2.5 * B2 @ B2.T) + cross + cross.T
    np.testing.assert_allclose(P, ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_allclose(P, P.T, atol=1e-12 * np.abs(P).max())


def test_the_quarter_car_figures_are_the_closed_forms():
    car = CARS[2]
    fig = design.ride_figures(car, "B", 27.0)
    v = design.white_noise_variances(car, "B", 27.0)
    np.testing.assert_allclose(fig["a_rms"] ** 2, v["body_acceleration"], rtol=1e-9)
    np.testing.assert_allclose(fig["travel_rms"] ** 2, v["suspension_deflection"], rtol=1e-9)
    np.testing.assert_allclose(fig["tire_load"], car.Ku * np.sqrt(v["tire_deflection"])
                               / ((car.Ms + car.Mu) * GRAVITY), rtol=1e-9)
    np.testing.assert_allclose(fig["static_sag"], car.Ms * GRAVITY / car.Ks, rtol=1e-12)
    assert fig.units["a_w"] == "m/s^2" and fig.units["travel_rms"] == "m"


@pytest.mark.parametrize("car", CARS[:3])
@pytest.mark.parametrize("objective, name", [("comfort", "body_acceleration"),
                                             ("road_holding", "tire_deflection")])
def test_optimal_damping_is_the_numerical_optimum(car, objective, name):
    best = design.optimal_damping(car, objective)
    found = optimize.minimize_scalar(
        lambda bs: np.log(design.white_noise_variances(car.replace(bs=bs), "C", 20.0)[name]),
        bounds=(50.0, 20000.0), method="bounded", options={"xatol": 1e-7})
    np.testing.assert_allclose(found.x, best, rtol=1e-6)
    # Independent of the road and the speed.
    other = optimize.minimize_scalar(
        lambda bs: np.log(design.white_noise_variances(car.replace(bs=bs), "F", 3.0)[name]),
        bounds=(50.0, 20000.0), method="bounded", options={"xatol": 1e-7})
    np.testing.assert_allclose(other.x, best, rtol=1e-6)


def test_comfort_optimum_is_ks_sqrt_total_mass_over_ku():
    car = QuarterCar.seed()
    np.testing.assert_allclose(design.optimal_damping(car, "comfort"),
                               car.Ks * np.sqrt((car.Ms + car.Mu) / car.Ku), rtol=1e-12)
    assert design.optimal_damping(car, "road_holding") > design.optimal_damping(car, "comfort")


def test_wk_state_space_is_the_standards_transfer_function():
    A, B, C, D = design.wk_state_space("k")
    z, p, k = ride.iso2631_zpk("k")
    f = np.geomspace(0.01, 1000.0, 400)
    s = 2j * np.pi * f
    H_ss = np.array([(C @ np.linalg.solve(si * np.eye(A.shape[0]) - A, B) + D)[0, 0] for si in s])
    H_tf = k * np.prod(s[:, None] - z, axis=1) / np.prod(s[:, None] - p, axis=1)
    np.testing.assert_allclose(H_ss, H_tf, rtol=1e-10)
    np.testing.assert_allclose(np.abs(H_ss), ride.iso2631_weighting(f, "k"), rtol=1e-10)
    assert D[0, 0] == 0.0 and np.all(np.linalg.eigvals(A).real < 0)


def test_massless_wheel_limit_equals_the_three_state_model():
    forms = design.closed_forms()
    Ms_, Mu_, Ks_, bs_, Ku_, W_ = forms["symbols"]
    Ms, Ks, bs, Ku, W = 300.0, 25000.0, 1800.0, 150000.0, 0.7
    # Massless wheel: 0 = Ks (Zs - Zu) + bs (Zs' - Zu') + Ku (Zr - Zu); states
    # (Zs - Zr, Zu - Zr, Zs'), input Zr'; the body feels the tire force -Ku (Zu - Zr).
    A = np.array([[0, 0, 1], [Ks / bs, -(Ks + Ku) / bs, 1], [0, -Ku / Ms, 0]])
    B = np.array([[-1.0], [-1.0], [0.0]])
    P = linalg.solve_continuous_lyapunov(A, -W * B @ B.T)
    values = {Ms_: Ms, Mu_: 0, Ks_: Ks, bs_: bs, Ku_: Ku, W_: W}
    acc = np.array([0, -Ku / Ms, 0])
    travel = np.array([1, -1, 0])
    np.testing.assert_allclose(float(forms["body_acceleration"].subs(values)), acc @ P @ acc, rtol=1e-9)
    np.testing.assert_allclose(float(forms["suspension_deflection"].subs(values)),
                               travel @ P @ travel, rtol=1e-9)
    np.testing.assert_allclose(float(forms["tire_deflection"].subs(values)), P[1, 1], rtol=1e-9)


def test_rigid_tire_limit():
    forms = design.closed_forms()
    Ms, Mu, Ks, bs, Ku, W = forms["symbols"]
    # White road velocity has no upper frequency: a stiffer tire raises the
    # wheel-hop frequency and lowers its damping ratio, and the wheel keeps a
    # tire deflection of variance W Mu / (2 bs), so the tire force grows without
    # bound; so does the body acceleration (the damper passes the road velocity
    # on), while the travel keeps its value. Without wheel mass all tends to the
    # one-mass car on a rigid road.
    assert sm.limit(forms["tire_deflection"], Ku, sm.oo) == W * Mu / (2 * bs)
    assert sm.limit(forms["tire_deflection"].subs(Mu, 0), Ku, sm.oo) == 0
    assert sm.limit(Ku ** 2 * forms["tire_deflection"], Ku, sm.oo) == sm.oo
    assert sm.limit(forms["body_acceleration"], Ku, sm.oo) == sm.oo
    assert sm.limit(forms["suspension_deflection"], Ku, sm.oo) == W * (Ms + Mu) / (2 * bs)
    # With a massless wheel too: the one-mass car on a white-velocity base,
    # states (Zs - Zr, Zs'), whose travel variance is W Ms / (2 bs).
    m, k, b, w = 300.0, 25000.0, 1800.0, 0.7
    A = np.array([[0, 1], [-k / m, -b / m]])
    B = np.array([[-1.0], [b / m]])
    P = linalg.solve_continuous_lyapunov(A, -w * B @ B.T)
    limit = sm.limit(forms["suspension_deflection"].subs(Mu, 0), Ku, sm.oo)
    np.testing.assert_allclose(float(limit.subs({Ms: m, bs: b, W: w})), P[0, 0], rtol=1e-12)


def test_sweep_equals_ride_figures_design_by_design():
    car = QuarterCar.seed()
    Ks = np.array([15000.0, 29000.0, 41000.0])
    bs = np.array([700.0, 2100.0])
    grid = design.sweep(car, "C", 20.0, Ks=Ks, bs=bs)
    assert grid["a_w"].shape == (3, 2)
    for i, j in [(0, 0), (1, 1), (2, 0)]:
        one = design.ride_figures(car.replace(Ks=Ks[i], bs=bs[j]), "C", 20.0)
        for key in ("a_w", "a_rms", "tire_load", "travel_rms", "static_sag"):
            np.testing.assert_allclose(grid[key][i, j], one[key], rtol=1e-9)
    with pytest.raises(ValueError, match="read-only"):
        grid["a_w"][0, 0] = 1.0


def test_half_car_sweep_has_a_wheel_axis_and_broadcast_grids():
    car = HalfCar.seed()
    grid = design.sweep(car, "B", 25.0, Cdf=[1500.0, 2500.0], Cdr=[1200.0, 2000.0, 3000.0])
    assert grid["tire_load"].shape == (2, 3, 2) and grid["tire_load_rear"].shape == (2, 3)
    one = design.ride_figures(car.replace(Cdf=2500.0, Cdr=1200.0), "B", 25.0)
    np.testing.assert_allclose(grid["tire_load"][1, 0], one["tire_load"], rtol=1e-9)
    np.testing.assert_allclose(grid["a_w"][1, 0], one["a_w"], rtol=1e-9)
    # 2-D grids (e.g. from frequencies and damping ratios) are broadcast, not crossed.
    Ks, bs = np.meshgrid([20000.0, 30000.0], [1000.0, 2000.0, 3000.0], indexing="ij")
    q = design.sweep(QuarterCar.seed(), "C", 20.0, Ks=Ks, bs=bs)
    assert q["a_w"].shape == (2, 3)


def test_sweep_progress_bar_runs():
    car = QuarterCar.seed()
    grid = design.sweep(car, "A", 10.0, progress=True, chunk=10, bs=np.linspace(500, 4000, 35))
    assert grid["a_w"].shape == (35,) and np.all(np.diff(grid["travel_rms"]) < 0)


def test_a_design_near_critical_damping_goes_to_scipy_and_stays_exact():
    # A wheel-hop mode close to critical damping (Vc nearly singular).
    car = QuarterCar(Ms=300.0, Mu=40.0, Ks=20000.0, bs=2 * np.sqrt(160000.0 * 40.0), Ku=140000.0)
    fig = design.ride_figures(car, "C", 20.0)
    v = design.white_noise_variances(car, "C", 20.0)
    np.testing.assert_allclose(fig["a_rms"] ** 2, v["body_acceleration"], rtol=1e-8)


@pytest.mark.parametrize("call, words", [
    (lambda: design.white_noise_variances(QuarterCar.seed().replace(bu=50.0), "C", 20.0),
     ["bu", "50.0", "N s/m"]),
    (lambda: design.ride_figures(QuarterCar.seed().replace(bu=50.0), "C", 20.0), ["bu", "N s/m"]),
    (lambda: design.white_noise_variances(QuarterCar.seed(), "Z", 20.0), ["road_class", "'Z'"]),
    (lambda: design.white_noise_variances(QuarterCar.seed(), "C", 0.0), ["speed", "0.0", "m/s"]),
    (lambda: design.ride_figures(HalfCar.seed(), "C", -3.0), ["speed", "-3.0", "m/s"]),
    (lambda: design.optimal_damping(QuarterCar.seed(), "speed"), ["objective", "'speed'"]),
    (lambda: design.optimal_damping(HalfCar.seed(), "comfort"), ["QuarterCar", "HalfCar"]),
    (lambda: design.ride_figures(Oscillator(m=1.0, k=1.0, b=0.1), "C", 20.0), ["model", "Oscillator"]),
    (lambda: design.sweep(QuarterCar.seed(), "C", 20.0, Kz=[1.0]), ["Kz", "Ks"]),
    (lambda: design.sweep(QuarterCar.seed(), "C", 20.0, Ks=[20000.0, -5.0]), ["Ks", "-5.0", "N/m"]),
    (lambda: design.sweep(QuarterCar.seed(), "C", 20.0, bs=[np.nan]), ["bs", "nan", "N s/m"]),
    (lambda: design.sweep(QuarterCar.seed(), "C", 20.0), ["grid"]),
])
def test_bad_inputs_name_parameter_value_and_unit(call, words):
    with pytest.raises(ValueError) as err:
        call()
    for word in words:
        assert word in str(err.value), (word, str(err.value))
