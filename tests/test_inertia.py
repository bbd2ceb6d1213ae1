"""Lesson 02: two-point-mass pitch inertia, radius of gyration, dynamic index.

Each result is checked against something computed another way: the point
masses solved as a linear system, the parallel-axis theorem, a Newton-Euler
computation with SymPy vectors, and the report's printed value.
"""

import math

import numpy as np
import pytest
import sympy as sm
from sympy.physics.vector import ReferenceFrame

from suspension import data
from suspension.explorers.inertia import InertiaExplorer
from suspension.inertia import (axle_loads, dynamic_index, initial_axle_accelerations,
                                pitch_inertia, radius_of_gyration,
                                two_mass_inertia_derivation)

RTOL = 1e-12
rng = np.random.default_rng(20261213)
BODIES = [(float(M), float(l1), float(l2)) for M, l1, l2 in
          zip(rng.uniform(50, 3000, 25), rng.uniform(0.05, 3.0, 25), rng.uniform(0.05, 3.0, 25))]


def point_masses(M, l1, l2):
    """Mf, Mr from the two conditions, solved as a linear system (not the closed form)."""
    A = np.array([[1.0, 1.0],     # Mf + Mr = M
                  [l1, -l2]])     # Mf l1 - Mr l2 = 0 (CG between them)
    return np.linalg.solve(A, [M, 0.0])


# -- numeric closed forms ---------------------------------------------------------
@pytest.mark.parametrize("M, l1, l2", BODIES)
def test_pitch_inertia_is_sum_of_point_masses_and_M_l1_l2(M, l1, l2):
    Mf, Mr = point_masses(M, l1, l2)
    I = pitch_inertia(M, l1, l2)
    assert I == pytest.approx(Mf * l1 ** 2 + Mr * l2 ** 2, rel=RTOL)
    assert I == pytest.approx(M * l1 * l2, rel=RTOL)
    assert axle_loads(M, l1, l2) == pytest.approx((Mf, Mr), rel=RTOL)


@pytest.mark.parametrize("M, l1, l2", BODIES[:8])
def test_parallel_axis_theorem_about_the_front_axle(M, l1, l2):
    # About the front axle only the rear lump has an arm, l1 + l2.
    _, Mr = point_masses(M, l1, l2)
    assert Mr * (l1 + l2) ** 2 == pytest.approx(pitch_inertia(M, l1, l2) + M * l1 ** 2, rel=RTOL)


@pytest.mark.parametrize("M, l1, l2", BODIES)
def test_radius_of_gyration_and_dynamic_index_of_the_two_mass_body(M, l1, l2):
    I = pitch_inertia(M, l1, l2)
    k = radius_of_gyration(I, M)
    assert k == pytest.approx(math.sqrt(l1 * l2), rel=RTOL)
    assert M * k ** 2 == pytest.approx(I, rel=RTOL)  # I = M k^2
    assert dynamic_index(k, l1, l2) == pytest.approx(1.0, rel=RTOL)


def test_radius_of_gyration_and_dynamic_index_closed_forms():
    for I, M, l1, l2 in zip(rng.uniform(1, 5000, 20), rng.uniform(10, 3000, 20),
                            rng.uniform(0.1, 3, 20), rng.uniform(0.1, 3, 20)):
        k = radius_of_gyration(I, M)
        assert k == pytest.approx(math.sqrt(I / M), rel=RTOL)
        assert dynamic_index(k, l1, l2) == pytest.approx(I / (M * l1 * l2), rel=RTOL)


def test_equal_arms_split_the_mass_equally():
    Mf, Mr = axle_loads(800.0, 1.3, 1.3)
    assert Mf == Mr == pytest.approx(400.0, rel=RTOL)


# -- symbolic derivation ----------------------------------------------------------
def test_symbolic_derivation_gives_M_l1_l2():
    d = two_mass_inertia_derivation()
    M, l1, l2, Mf, Mr = d.M, d.l1, d.l2, d.Mf, d.Mr
    assert sm.simplify(d.Iyy - M * l1 * l2) == 0
    assert sm.simplify(d.k - sm.sqrt(l1 * l2)) == 0
    assert sm.simplify(d.dynamic_index - 1) == 0
    # The solved masses satisfy both conditions they were solved from.
    for eq in d.equations:
        assert sm.simplify((eq.lhs - eq.rhs).subs(d.masses)) == 0
    assert sm.simplify(d.masses[Mf] - M * l2 / (l1 + l2)) == 0
    assert sm.simplify(d.masses[Mr] - M * l1 / (l1 + l2)) == 0


def test_swapped_lever_arms_of_report_section_2_4_are_off_by_M_dl_squared():
    d = two_mass_inertia_derivation()
    M, l1, l2 = d.M, d.l1, d.l2
    swapped = (d.Mf * l2 ** 2 + d.Mr * l1 ** 2).subs(d.masses)  # the report's printed form
    assert sm.simplify(swapped - M * (l1 ** 2 - l1 * l2 + l2 ** 2)) == 0
    assert sm.simplify(swapped - d.Iyy - M * (l1 - l2) ** 2) == 0
    # With equal arms (the report's assumption) the error is invisible.
    assert sm.simplify((swapped - d.Iyy).subs(l2, l1)) == 0
    # The report's intermediate step Iyy = Mf l1 (l1 + l2) holds for the correct
    # form in general, by the moment balance, with no assumption l1 = l2.
    step = (d.Mf * l1 * (l1 + l2)).subs(d.masses)
    assert sm.simplify(step - d.Iyy) == 0
    assert sm.simplify(((d.Mf * l2 * (l1 + l2)).subs(d.masses)) - d.Iyy) != 0


# -- the report's car -------------------------------------------------------------
def test_report_Iyy_equals_two_mass_value():
    p = data.load_parameter_set("half_car")
    v = p.values
    assert p.units["Iyy"] == "kg m^2"
    assert v["Iyy"] == pytest.approx(pitch_inertia(v["Mb"], v["a"], v["b"]), rel=RTOL)
    k = radius_of_gyration(v["Iyy"], v["Mb"])
    assert dynamic_index(k, v["a"], v["b"]) == pytest.approx(1.0, rel=RTOL)
    # The swapped form would have given another number for this car.
    Mf, Mr = axle_loads(v["Mb"], v["a"], v["b"])
    swapped = Mf * v["b"] ** 2 + Mr * v["a"] ** 2
    assert swapped - v["Iyy"] == pytest.approx(v["Mb"] * (v["a"] - v["b"]) ** 2, rel=1e-9)
    assert abs(swapped - v["Iyy"]) > 20.0


def test_report_printed_sprung_masses_are_not_the_load_split():
    v = data.load_parameter_set("half_car").values
    Mf, Mr = axle_loads(v["Mb"], v["a"], v["b"])
    assert Mf + Mr == pytest.approx(v["Mb"], rel=RTOL)
    assert v["Msf"] + v["Msr"] != pytest.approx(v["Mb"], rel=0.01)
    assert abs(Mf - v["Msf"]) > 5.0 and abs(Mr - v["Msr"]) > 100.0


# -- center of percussion: Newton-Euler ------------------------------------------
def newton_euler_rear_acceleration():
    """Vertical acceleration of the rear axle point from Newton-Euler, by vectors.

    Body at rest and level, force F N.z at r = +l1 N.x from the CG, rear point
    at r = -l2 N.x. Unknowns: the CG acceleration and the pitch acceleration.
    """
    N = ReferenceFrame("N")
    F = sm.symbols("F", real=True)
    M, I, l1, l2 = sm.symbols("M I l1 l2", positive=True)
    ax_, az_, alpha = sm.symbols("a_x a_z alpha")
    a_G = ax_ * N.x + az_ * N.z
    force = F * N.z
    r_front, r_rear = l1 * N.x, -l2 * N.x
    newton = force - M * a_G
    euler = r_front.cross(force) - I * alpha * N.y  # moments about the CG
    sol = sm.solve([newton.dot(N.x), newton.dot(N.z), euler.dot(N.y)],
                   [ax_, az_, alpha], dict=True)[0]
    # Rigid-body kinematics at zero angular velocity: a_P = a_G + alpha x r_P.
    accel = lambda r: (a_G + (alpha * N.y).cross(r)).dot(N.z).subs(sol)
    return (F, M, I, l1, l2), accel(r_front), accel(r_rear)


def test_rear_axle_point_is_front_centre_of_percussion_when_DI_is_1():
    (F, M, I, l1, l2), _, a_rear = newton_euler_rear_acceleration()
    DI = I / (M * l1 * l2)
    assert sm.simplify(a_rear - F / M * (1 - 1 / DI)) == 0
    assert sm.simplify(a_rear.subs(I, M * l1 * l2)) == 0


def test_initial_axle_accelerations_match_newton_euler():
    (F, M, I, l1, l2), a_front, a_rear = newton_euler_rear_acceleration()
    f = sm.lambdify((F, M, I, l1, l2), (a_front, a_rear))
    for args in zip(rng.uniform(-5000, 5000, 20), rng.uniform(50, 3000, 20),
                    rng.uniform(10, 5000, 20), rng.uniform(0.1, 3, 20),
                    rng.uniform(0.1, 3, 20)):
        args = tuple(float(x) for x in args)
        got = initial_axle_accelerations(*args)
        want = f(*args)
        Fv, Mv, Iv, l1v, l2v = args
        # Relative to the size of the terms, since a_rear may cancel to near zero.
        scale = abs(Fv) / Mv + abs(Fv) * l1v * max(l1v, l2v) / Iv
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-13 * scale)


@pytest.mark.parametrize("M, l1, l2", BODIES[:10])
def test_axle_accelerations_signs_and_rigid_body_line(M, l1, l2):
    F = 1000.0
    I1 = pitch_inertia(M, l1, l2)
    assert abs(initial_axle_accelerations(F, M, I1, l1, l2)[1]) <= 1e-12 * F / M
    assert initial_axle_accelerations(F, M, 0.8 * I1, l1, l2)[1] < 0  # DI < 1: rear dips
    assert initial_axle_accelerations(F, M, 1.2 * I1, l1, l2)[1] > 0  # DI > 1: rear lifts
    # A rigid body's acceleration is linear along it: interpolating the axle
    # points back to the CG must give F/M.
    a_f, a_r = initial_axle_accelerations(F, M, 1.3 * I1, l1, l2)
    assert (a_f * l2 + a_r * l1) / (l1 + l2) == pytest.approx(F / M, rel=1e-12)


# -- bad input --------------------------------------------------------------------
GOOD = {"M": 635.0, "l1": 1.4, "l2": 1.2, "I": 1066.8, "k": 1.3, "F": 1000.0}
FUNCTIONS = {
    axle_loads: ("M", "l1", "l2"),
    pitch_inertia: ("M", "l1", "l2"),
    radius_of_gyration: ("I", "M"),
    dynamic_index: ("k", "l1", "l2"),
    initial_axle_accelerations: ("F", "M", "I", "l1", "l2"),
}
UNITS = {"M": "kg", "l1": "m", "l2": "m", "I": "kg m^2", "k": "m", "F": "N"}
BAD = [(f, name, value) for f, names in FUNCTIONS.items() for name in names
       for value in (0.0, -1.0, float("nan"), float("inf"), True, "1")
       if not (name == "F" and value in (0.0, -1.0))]  # a force may be zero or negative


@pytest.mark.parametrize("func, name, value", BAD,
                         ids=[f"{f.__name__}-{n}-{v!r}" for f, n, v in BAD])
def test_bad_input_raises_value_error_naming_parameter_value_and_unit(func, name, value):
    kwargs = {n: GOOD[n] for n in FUNCTIONS[func]}
    kwargs[name] = value
    with pytest.raises(ValueError) as err:
        func(**kwargs)
    message = str(err.value)
    assert func.__name__ in message
    assert f"{name} = {value!r}" in message
    assert f"[{UNITS[name]}]" in message


def test_force_may_be_zero_or_negative():
    assert initial_axle_accelerations(0.0, 635.0, 1066.8, 1.4, 1.2) == (0.0, 0.0)
    up = initial_axle_accelerations(1000.0, 635.0, 1066.8, 1.4, 1.2)
    down = initial_axle_accelerations(-1000.0, 635.0, 1066.8, 1.4, 1.2)
    assert down == pytest.approx(tuple(-a for a in up), rel=RTOL)


# -- explorer ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def explorer():
    return InertiaExplorer()


def test_explorer_defaults_are_the_report_car(explorer):
    v = data.load_parameter_set("half_car").values
    assert explorer.values() == pytest.approx({"M": v["Mb"], "l1": v["a"], "l2": v["b"],
                                               "DI": 1.0})
    assert explorer.image.value[:8] == b"\x89PNG\r\n\x1a\n"


def extremes():
    e = InertiaExplorer()
    cases = []
    for name, control in e.controls.items():
        for end in (control.min, control.max):
            cases.append({name: end})
    # every corner of the slider box as well
    names = list(e.controls)
    for corner in range(2 ** len(names)):
        cases.append({n: (e.controls[n].max if corner >> i & 1 else e.controls[n].min)
                      for i, n in enumerate(names)})
    return cases


@pytest.mark.parametrize("move", extremes(), ids=lambda m: ",".join(f"{k}={v:g}" for k, v in m.items()))
def test_explorer_runs_and_plots_at_every_slider_end(explorer, move):
    values = {n: c.value for n, c in explorer.controls.items()} | move
    fig, n_axes = explorer.fig, len(explorer.fig.axes)
    explorer.update(**values)
    png = explorer.image.value
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 1000
    assert explorer.fig is fig and len(fig.axes) == n_axes  # the figure is reused
    # The drawn data are the library's numbers.
    M, l1, l2, DI = values["M"], values["l1"], values["l2"], values["DI"]
    k = math.sqrt(DI * l1 * l2)
    np.testing.assert_allclose(explorer._dumbbell.get_xdata(), [-k, k], rtol=1e-12)
    np.testing.assert_allclose(explorer._rear_now.get_ydata(), [1 - 1 / DI], rtol=1e-9,
                               atol=1e-12)
    front, rear = explorer._masses
    np.testing.assert_allclose([front.get_xdata()[0], rear.get_xdata()[0]], [l1, -l2], rtol=1e-12)
    # marker area proportional to each lump's own mass
    Mf, Mr = axle_loads(M, l1, l2)
    assert front.get_markersize() ** 2 / rear.get_markersize() ** 2 == pytest.approx(Mf / Mr,
                                                                                   rel=1e-12)
    assert f"I<sub>yy</sub> = {DI * M * l1 * l2:.1f}" in explorer.message.value
    assert "nan" not in explorer.message.value.lower()


def test_explorer_image_changes_with_each_slider(explorer):
    base = {"M": 635.0, "l1": 1.4, "l2": 1.2, "DI": 1.0}
    explorer.update(**base)
    before = explorer.image.value
    for name, value in {"M": 1500.0, "l1": 2.0, "l2": 0.8, "DI": 0.7}.items():
        explorer.update(**(base | {name: value}))
        assert explorer.image.value != before, name
    explorer.update(**base)
    assert explorer.image.value == before  # blitting leaves no trace of earlier frames


def test_explorer_slider_moves_update_the_image():
    e = InertiaExplorer()
    before = e.image.value
    e.controls["DI"].value = 0.8
    assert e.image.value != before
    assert "DI = 0.80" in e.message.value
