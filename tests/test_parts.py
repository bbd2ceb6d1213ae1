"""suspension.parts: the force laws against their closed forms, signs and bad input."""

import math

import numpy as np
import pytest

from suspension import parts
from suspension.parts import BumpStop, Damper

V = np.linspace(-2.0, 2.0, 4001)   # suspension velocities [m/s]
D = np.linspace(-0.2, 0.2, 4001)   # suspension deflections [m]


def test_parts_is_exported():
    import suspension
    assert suspension.parts is parts


def test_equal_coefficients_make_the_linear_damper():
    d = Damper(1800.0, 1800.0)
    assert d.is_linear and d.breakpoints == ()
    np.testing.assert_allclose(d.force(V), -1800.0 * V, rtol=1e-15, atol=0)


def test_damper_pushes_the_body_up_in_compression_and_pulls_in_rebound():
    d = Damper(compression=1000.0, rebound=3000.0)
    # Shortening (v < 0): the damper resists by pushing the body up (positive).
    assert d.force(-0.5) == pytest.approx(500.0, rel=1e-15)
    assert d.force(0.5) == pytest.approx(-1500.0, rel=1e-15)
    expected = np.where(V < 0, -1000.0 * V, -3000.0 * V)
    np.testing.assert_allclose(d.force(V), expected, rtol=1e-15, atol=1e-12)
    assert d.breakpoints == (0.0,)


def test_blow_off_is_bilinear_and_continuous():
    d = Damper(1200.0, 3600.0, knee_velocity=0.13, compression_above_knee=300.0,
               rebound_above_knee=900.0)
    vk = 0.13
    expected = np.select(
        [V < -vk, V < 0, V < vk],
        [1200.0 * vk + 300.0 * (-V - vk), -1200.0 * V, -3600.0 * V],
        -(3600.0 * vk + 900.0 * (V - vk)))
    np.testing.assert_allclose(d.force(V), expected, rtol=1e-14, atol=1e-10)
    for knee in (-vk, vk):
        left, right = d.force(knee - 1e-12), d.force(knee + 1e-12)
        assert abs(right - left) < 1e-8       # no jump at the knee
    assert d.breakpoints == (-vk, 0.0, vk)


def test_blow_off_on_one_side_only_keeps_the_other_linear():
    d = Damper(1000.0, 3000.0, knee_velocity=0.2, rebound_above_knee=1000.0)
    assert d.compression_above_knee == 1000.0
    np.testing.assert_allclose(d.force(-1.0), 1000.0, rtol=1e-15)
    np.testing.assert_allclose(d.force(1.0), -(3000.0 * 0.2 + 1000.0 * 0.8), rtol=1e-15)


def test_bump_stop_closed_form_and_signs():
    stop = BumpStop(jounce=0.07, rebound=0.09, stiffness=2.0e5)
    expected = np.where(D < -0.07, 2.0e5 * (-0.07 - D), 0.0) - \
        np.where(D > 0.09, 2.0e5 * (D - 0.09), 0.0)
    np.testing.assert_allclose(stop.force(D), expected, rtol=1e-15, atol=1e-9)
    # Compressed past the clearance the stop pushes the body up, extended it pulls down.
    assert stop.force(-0.08) == pytest.approx(2000.0, rel=1e-12)
    assert stop.force(0.10) == pytest.approx(-2000.0, rel=1e-12)
    assert stop.force(0.0) == 0.0
    assert stop.breakpoints == (-0.07, 0.09)


def test_progressive_bump_stop():
    stop = BumpStop(0.05, None, 1.0e5, cubic_stiffness=4.0e8)
    x = np.clip(-0.05 - D, 0.0, None)
    np.testing.assert_allclose(stop.force(D), 1.0e5 * x + 4.0e8 * x ** 3, rtol=1e-15, atol=1e-9)
    assert not stop.piecewise_linear
    assert stop.force(1.0) == 0.0          # no rebound stop


def test_pieces_reproduce_the_force():
    stop = BumpStop(0.03, 0.02, 5.0e4)
    bps, slopes, intercepts = stop.pieces()
    i = np.searchsorted(bps, D, side="right")
    np.testing.assert_allclose(np.asarray(slopes)[i] * D + np.asarray(intercepts)[i],
                               stop.force(D), rtol=1e-13, atol=1e-9)


def test_parts_compare_by_value():
    assert Damper(1.0, 2.0) == Damper(1.0, 2.0) != Damper(2.0, 1.0)
    assert hash(BumpStop(0.1, 0.1, 1e5)) == hash(BumpStop(0.1, 0.1, 1e5))


@pytest.mark.parametrize("build, name, value, unit", [
    (lambda: Damper(-1.0, 2000.0), "compression", "-1.0", "N s/m"),
    (lambda: Damper(1000.0, math.nan), "rebound", "nan", "N s/m"),
    (lambda: Damper(1000.0, "3000"), "rebound", "'3000'", "N s/m"),
    (lambda: Damper(1000.0, 2000.0, knee_velocity=0.0, rebound_above_knee=1.0),
     "knee_velocity", "0.0", "m/s"),
    (lambda: Damper(1000.0, 2000.0, knee_velocity=0.1, rebound_above_knee=-5.0),
     "rebound_above_knee", "-5.0", "N s/m"),
    (lambda: Damper(1000.0, 2000.0, knee_velocity=0.1), "knee_velocity", "0.1", "m/s"),
    (lambda: Damper(1000.0, 2000.0, compression_above_knee=100.0),
     "compression_above_knee", "100.0", "N s/m"),
    (lambda: BumpStop(-0.05, 0.05, 1e5), "jounce", "-0.05", "m"),
    (lambda: BumpStop(0.05, 0.0, 1e5), "rebound", "0.0", "m"),
    (lambda: BumpStop(0.05, 0.05, 0.0), "stiffness", "0.0", "N/m"),
    (lambda: BumpStop(0.05, 0.05, math.inf), "stiffness", "inf", "N/m"),
    (lambda: BumpStop(0.05, 0.05, 1e5, cubic_stiffness=-1.0), "cubic_stiffness", "-1.0",
     "N/m^3"),
])
def test_bad_values_name_the_parameter_value_and_unit(build, name, value, unit):
    with pytest.raises(ValueError) as err:
        build()
    text = str(err.value)
    assert name in text and value in text and f"[{unit}]" in text


def test_a_bump_stop_needs_a_clearance():
    with pytest.raises(ValueError, match="jounce and rebound"):
        BumpStop(None, None, 1e5)
