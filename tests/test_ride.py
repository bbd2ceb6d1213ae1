"""Ride figures: ISO 2631-1 weighting, comfort bands, tire load, working space,
and random-road responses in the frequency domain against long simulations."""

import math

import numpy as np
import pytest
from scipy import integrate

from suspension import ride, roads
from suspension.half_car import HalfCar
from suspension.quarter_car import QuarterCar


# --- the ISO 2631-1 weightings -----------------------------------------------------
def _weighting_by_hand(f, f1, f2, f3, f4, Q4, f5=None, Q5=None, f6=None, Q6=None):
    """ISO 2631-1 Annex A written out stage by stage, as the standard prints it."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w1, w2, w3, w4 = (2 * np.pi * x for x in (f1, f2, f3, f4))
    high_pass = 1 / (1 + math.sqrt(2) * w1 / s + (w1 / s) ** 2)
    low_pass = 1 / (1 + math.sqrt(2) * s / w2 + (s / w2) ** 2)
    transition = (1 + s / w3) / (1 + s / (Q4 * w4) + (s / w4) ** 2)
    step = 1.0
    if f5 is not None:
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        step = ((1 + s / (Q5 * w5) + (s / w5) ** 2) / (1 + s / (Q6 * w6) + (s / w6) ** 2)
                * (w5 / w6) ** 2)
    return np.abs(high_pass * low_pass * transition * step)


F = np.geomspace(0.05, 400.0, 257)


def test_wk_equals_the_standards_formula_by_hand():
    by_hand = _weighting_by_hand(F, 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91)
    np.testing.assert_allclose(ride.iso2631_weighting(F, "k"), by_hand, rtol=1e-12)


def test_wd_equals_the_standards_formula_by_hand():
    by_hand = _weighting_by_hand(F, 0.4, 100.0, 2.0, 2.0, 0.63)
    np.testing.assert_allclose(ride.iso2631_weighting(F, "d"), by_hand, rtol=1e-12)


# ISO 2631-1:1997 Table 3 (factors x 1000 in the standard), at the nominal
# one-third-octave frequencies; printed to 3 significant digits.
WK_TABLE = [(0.5, 0.418), (1.0, 0.482), (2.0, 0.531), (4.0, 0.967), (5.0, 1.039),
            (6.3, 1.054), (8.0, 1.036), (10.0, 0.988), (31.5, 0.405), (63.0, 0.186),
            (100.0, 0.0887)]
WD_TABLE = [(1.0, 1.011), (2.0, 0.890), (4.0, 0.512), (8.0, 0.253)]
# ISO 2631-1:1997 Table 4, We (rotational: roll, pitch, yaw), every band 0.1-80 Hz.
WE_TABLE = [(0.1, 0.0625), (0.125, 0.0975), (0.16, 0.159), (0.2, 0.245), (0.25, 0.368),
            (0.315, 0.536), (0.4, 0.723), (0.5, 0.862), (0.63, 0.939), (0.8, 0.941),
            (1.0, 0.880), (1.25, 0.772), (1.6, 0.632), (2.0, 0.512), (2.5, 0.409),
            (3.15, 0.323), (4.0, 0.253), (5.0, 0.202), (6.3, 0.160), (8.0, 0.125),
            (10.0, 0.100), (12.5, 0.0801), (16.0, 0.0625), (20.0, 0.0500), (25.0, 0.0399),
            (31.5, 0.0316), (40.0, 0.0247), (50.0, 0.0194), (63.0, 0.0148), (80.0, 0.0105)]


@pytest.mark.parametrize("key, table", [("k", WK_TABLE), ("d", WD_TABLE), ("e", WE_TABLE)])
def test_weighting_matches_the_published_table(key, table):
    f, expected = np.array(table).T
    got = ride.iso2631_weighting(f, key)
    # Rounded to 3 significant digits: within half a unit of the last digit.
    half_unit = 0.5 * 10.0 ** (np.floor(np.log10(expected)) - 2)
    assert np.all(np.abs(got - expected) <= half_unit + 1e-12), got


def test_wk_shape():
    f = np.geomspace(0.1, 100, 2001)
    w = ride.iso2631_weighting(f, "k")
    assert 4.0 < f[np.argmax(w)] < 8.0
    assert ride.iso2631_weighting(0.0, "k") == 0.0


@pytest.mark.parametrize("key", ["x", "Wz", "", None, 2])
def test_unknown_weighting(key):
    with pytest.raises(ValueError, match="weighting"):
        ride.iso2631_weighting(1.0, key)


def test_weighting_names_and_bad_frequencies():
    np.testing.assert_array_equal(ride.iso2631_weighting(F, "Wk"), ride.iso2631_weighting(F, "K"))
    with pytest.raises(ValueError, match=r"f \[Hz\]"):
        ride.iso2631_weighting([1.0, -2.0])
    with pytest.raises(ValueError, match="fs"):
        ride.weighted_acceleration(np.zeros(10), -100.0)


@pytest.mark.parametrize("key, f0, fs", [("k", 1.0, 1000.0), ("k", 5.0, 1000.0),
                                          ("k", 16.0, 500.0), ("d", 2.0, 1000.0)])
def test_filter_steady_state_gain_is_the_weighting(key, f0, fs):
    t = np.arange(0, 60.0, 1 / fs)
    a = np.sin(2 * np.pi * f0 * t)
    aw = ride.weighted_acceleration(a, fs, key)
    # Amplitude from a least-squares fit of sin and cos over the last 10 s (settled).
    last = t >= 50.0
    basis = np.column_stack([np.sin(2 * np.pi * f0 * t[last]), np.cos(2 * np.pi * f0 * t[last])])
    coef, *_ = np.linalg.lstsq(basis, aw[last], rcond=None)
    gain = math.hypot(*coef)
    # The bilinear transform maps f to the analog frequency (fs/pi) tan(pi f/fs) exactly ...
    warped = fs / np.pi * np.tan(np.pi * f0 / fs)
    assert gain == pytest.approx(ride.iso2631_weighting(warped, key), rel=1e-8)
    # ... which is (pi f/fs)^2 / 3 above f, relatively; the weighting's log-log slope is
    # below 2.5 in magnitude everywhere, which bounds the gain error at f itself.
    shift = (np.pi * f0 / fs) ** 2 / 3
    assert gain == pytest.approx(ride.iso2631_weighting(f0, key), rel=2.5 * shift)
    # and the weighted RMS of a settled sine is its amplitude / sqrt(2) times the gain.
    assert ride.weighted_rms(a, fs, key, skip=50.0) == pytest.approx(gain / math.sqrt(2), rel=1e-4)


def test_weighted_rms_rejects_skip_beyond_signal():
    with pytest.raises(ValueError, match="skip"):
        ride.weighted_rms(np.ones(100), 100.0, skip=2.0)


# --- comfort, tire load, working space --------------------------------------------------
@pytest.mark.parametrize("a_w, expected", [
    (0.0, ("not uncomfortable",)), (0.2, ("not uncomfortable",)),
    (0.315, ("a little uncomfortable",)), (0.45, ("a little uncomfortable",)),
    (0.6, ("a little uncomfortable", "fairly uncomfortable")),
    (0.7, ("fairly uncomfortable",)), (0.9, ("fairly uncomfortable", "uncomfortable")),
    (1.1, ("uncomfortable",)), (1.4, ("uncomfortable", "very uncomfortable")),
    (2.2, ("very uncomfortable", "extremely uncomfortable")), (5.0, ("extremely uncomfortable",)),
])
def test_comfort_reactions_follow_annex_c(a_w, expected):
    assert ride.comfort_reactions(a_w) == expected
    assert ride.comfort_label(a_w) == " / ".join(expected)


def test_comfort_bands_cover_every_value_with_one_or_two_reactions():
    for a_w in np.linspace(0, 4, 4001):
        assert 1 <= len(ride.comfort_reactions(a_w)) <= 2
    with pytest.raises(ValueError, match=r"a_w.*\[m/s\^2\]"):
        ride.comfort_reactions(-0.1)


def test_tire_load_and_working_space():
    t = np.linspace(0, 10, 100001)
    force = 900.0 * np.sin(2 * np.pi * 3 * t)
    assert ride.dynamic_tire_load(force, 3000.0) == pytest.approx(900 / math.sqrt(2) / 3000, rel=1e-4)
    with pytest.raises(ValueError, match=r"static_load.*\[N\]"):
        ride.dynamic_tire_load(force, 0.0)
    ws = ride.working_space(0.02 * np.cos(2 * np.pi * t) - 0.001)
    assert ws.peak == pytest.approx(0.021) and ws.rms == pytest.approx(math.sqrt(0.02 ** 2 / 2 + 1e-6),
                                                                       rel=1e-4)


def test_rms_from_psd():
    f = np.linspace(1.0, 11.0, 1001)
    assert ride.rms_from_psd(f, np.full_like(f, 0.04)) == pytest.approx(math.sqrt(0.4), rel=1e-12)
    w2 = ride.iso2631_weighting(f, "k") ** 2
    assert ride.rms_from_psd(f, np.full_like(f, 0.04), "k") == pytest.approx(
        math.sqrt(0.04 * integrate.trapezoid(w2, f)), rel=1e-5)
    with pytest.raises(ValueError, match="increasing"):
        ride.rms_from_psd(f[::-1], f)


def test_response_psd_limits():
    car = QuarterCar.seed()
    road = roads.iso8608("C", 1000.0)
    f = np.array([0.02, 0.05, 200.0])
    psd = ride.response_psd(car, road, 20.0, f, names=["Zs", "tire_deflection"])
    S = road.time_psd(f, 20.0)
    # Far below the body mode the car rides the road's long waves: Zs = Zr.
    assert psd["Zs"][0] == pytest.approx(S[0], rel=1e-3)
    # Far above the wheel-hop mode the wheel stands still and the tire takes the road: Zu - Zr = -Zr.
    assert psd["tire_deflection"][2] == pytest.approx(S[2], rel=1e-2)
    assert set(ride.response_psd(car, road, 20.0, f)) == set(car.frequency_response(f))
    with pytest.raises(ValueError, match=r"speed.*\[m/s\]"):
        ride.response_psd(car, road, -20.0, f)


# --- frequency domain against long simulations --------------------------------------------------
def _compare_long_ride(car, simulate, names, v, T, skip, dt, seed):
    road = roads.iso8608("C", v * (T + skip), dx=0.05, seed=seed)
    res = simulate(car, road.at_speed(v), T + skip, dt)
    keep = res.t >= skip
    f = np.linspace(v * road.n_min, v * road.n_max, 400001)
    psd = ride.response_psd(car, road, v, f, names=names)
    out = {}
    for name in names:
        S = psd[name]
        expected = ride.rms_from_psd(f, S)
        # A time average over T of the square of a random signal with PSD S has the
        # relative standard deviation sqrt(int S^2 df / T) / int S df; the RMS half of it.
        sigma = 0.5 * math.sqrt(integrate.simpson(S ** 2, x=f) / T) / integrate.simpson(S, x=f)
        # (Not the body height itself: it rides the road's longest waves, whose few
        # lines give no average. The road is linear between samples, which takes
        # a little of its shortest waves away: the tire force, which feels them
        # most, comes out about 0.5-1 % low, well inside the tolerance.)
        got = ride.rms(res[name][keep])
        assert abs(got / expected - 1) < 4 * sigma, (name, got, expected, sigma)
        out[name] = (got, expected, sigma)
    aw = ride.weighted_rms(res["body_acceleration"], 1 / dt, "k", skip=skip)
    aw_expected = ride.rms_from_psd(f, psd["body_acceleration"], "k")
    s_a = out["body_acceleration"][2]
    assert abs(aw / aw_expected - 1) < 4 * s_a, (aw, aw_expected)
    return out


def test_quarter_car_rms_time_domain_equals_frequency_domain():
    _compare_long_ride(QuarterCar.seed(), lambda c, r, te, dt: c.simulate(r, te, dt),
                       ["body_acceleration", "suspension_deflection", "tire_force"],
                       v=20.0, T=200.0, skip=10.0, dt=1e-3, seed=3)


def test_half_car_rms_time_domain_equals_frequency_domain():
    v = 25.0
    _compare_long_ride(HalfCar.seed(), lambda c, r, te, dt: c.simulate(r, speed=v, t_end=te, dt=dt),
                       ["body_acceleration", "theta_ddot", "Zsr_ddot", "tire_force_front",
                        "tire_force_rear", "suspension_deflection_front"],
                       v=v, T=200.0, skip=10.0, dt=1e-3, seed=5)


# --- the lesson's explorer --------------------------------------------------------------
def test_rough_road_explorer_runs_at_every_control_extreme():
    from suspension.explorers.rough_road import RoughRoadExplorer

    explorer = RoughRoadExplorer()
    base = explorer.values()
    for name, control in explorer.controls.items():
        ends = (control.options[0], control.options[-1]) if hasattr(control, "options") \
            else (control.min, control.max)
        for value in ends:
            explorer.update(**(base | {name: value}))
            assert explorer.png()[:4] == b"\x89PNG"
            assert "nan" not in explorer.message.value.lower()
    # The status line's long-ride a_w is the frequency-domain value of the library.
    explorer.update(**base)
    car = explorer.car
    from suspension.explorers.rough_road import F_RMS, T_END
    road = roads.iso8608(base["road_class"], 45.0 * (T_END + 1.0))  # the explorer's road
    psd = ride.response_psd(car, road, base["speed"], F_RMS, names=["body_acceleration"])
    a_w = ride.rms_from_psd(F_RMS, psd["body_acceleration"], "k")
    assert f"= {a_w:.2f} m/s" in explorer.message.value


def test_weighted_acceleration_input_checks_and_axes():
    with pytest.raises(ValueError, match=r"a \[m/s\^2\]"):
        ride.weighted_acceleration(np.array([0.0, math.nan]), 100.0)
    rng = np.random.default_rng(0)
    a = rng.normal(size=(2, 2000))
    both = ride.weighted_acceleration(a, 250.0, "k")
    np.testing.assert_array_equal(both[1], ride.weighted_acceleration(a[1], 250.0, "k"))
    # The filter is linear: weighting a sum is the sum of the weighted signals.
    np.testing.assert_allclose(ride.weighted_acceleration(a[0] + 3 * a[1], 250.0, "k"),
                               both[0] + 3 * both[1], rtol=1e-12, atol=1e-12)


def test_we_equals_the_standards_formula_by_hand():
    # ISO 2631-1 Annex A, Table A.2: We has band limits 0.4 and 100 Hz, the
    # acceleration-velocity transition at 1 Hz (Q4 0.63), no upward step.
    by_hand = _weighting_by_hand(F, 0.4, 100.0, 1.0, 1.0, 0.63)
    np.testing.assert_allclose(ride.iso2631_weighting(F, "e"), by_hand, rtol=1e-12)
    # Above the transition it weights angular velocity: the gain falls as 1/f.
    f = np.array([5.0, 10.0, 20.0])
    w = ride.iso2631_weighting(f, "e")
    np.testing.assert_allclose(w * f / (w[0] * f[0]), 1.0, rtol=0.03)


def test_vibration_total_value():
    assert ride.vibration_total_value(0.3) == 0.3
    got = ride.vibration_total_value(0.3, roll=0.5, pitch=0.2)
    assert math.isclose(got, math.sqrt(0.3 ** 2 + (0.63 * 0.5) ** 2 + (0.40 * 0.2) ** 2),
                        rel_tol=1e-15)
    with pytest.raises(ValueError, match=r"roll = -1 \[rad/s\^2\] must not be negative"):
        ride.vibration_total_value(0.3, roll=-1)
