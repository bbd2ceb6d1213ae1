"""The half-car lessons' views (05, 06): the half-car explorer, the car drawing and its animations."""

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from suspension import GRAVITY, HalfCar, roads
from suspension.animation import (HalfCarDrawing, Layout, animate_half_car, animate_modes,
                                  damper_outline, draw_mode_shapes,
                                  mode_result, zigzag)
from suspension.explorers.half_car import DT, EVERY, ROADS, HalfCarExplorer, make_road

# FuncAnimations returned unrendered (html=False) warn when collected; intended here.
pytestmark = pytest.mark.filterwarnings("ignore:Animation was deleted")


@pytest.fixture(scope="module")
def car():
    return HalfCar.seed()


@pytest.fixture(scope="module")
def explorer():
    return HalfCarExplorer()


@pytest.fixture(scope="module")
def bump_run(car):
    # 2.6 m wheelbase at 13 m/s: the rear wheel is exactly 200 samples behind.
    speed = 13.0
    road = roads.bump(0.08, 0.6, start=1.3).at_speed(speed)
    return speed, car.simulate(road, speed=speed, t_end=1.5, dt=1e-3)


# --- explorer -----------------------------------------------------------------
def _lines_finite(explorer):
    from matplotlib.lines import Line2D
    for line in explorer._dynamic:
        if not isinstance(line, Line2D) or line is explorer.l_lift:
            continue  # the notes and the fixed lift-off line
        x, y = line.get_data()
        assert len(x) == len(y) > 100
        assert np.all(np.isfinite(y))


def test_every_slider_extreme_updates_and_plots(explorer):
    base = explorer.values()
    for name, control in explorer.controls.items():
        if name == "road":
            continue
        for value in (control.min, control.max):
            for road in (["front step"] if name not in ("speed", "length", "height")
                         else ROADS.values()):
                explorer.update(**(base | {name: value, "road": road}))
                _lines_finite(explorer)
                assert "modes:" in explorer.message.value
                assert bytes(explorer.png()).startswith(b"\x89PNG")
    explorer.update(**base)


def test_explorer_draws_what_the_library_computes(explorer, car):
    values = explorer.values() | {"road": "bump at speed", "height": 0.07, "length": 0.8,
                                  "speed": 12.0, "Cdr": 1600.0}
    explorer.update(**values)
    params = {name: values[name] for name in car.parameter_names()}
    res = HalfCar(**params).simulate(**make_road("bump at speed", 0.07, 0.8, 12.0),
                                     t_end=explorer.t[-1], dt=DT)
    np.testing.assert_allclose(explorer.l_zb.get_ydata(), 1e3 * res["Zb"][::EVERY], rtol=1e-12)
    np.testing.assert_allclose(explorer.l_theta.get_ydata(), np.degrees(res["theta"][::EVERY]),
                               rtol=1e-12)
    np.testing.assert_allclose(explorer.l_zur.get_ydata(), 1e3 * res["Zur"][::EVERY], rtol=1e-12)
    Mf, _ = car.corner_masses()
    np.testing.assert_allclose(explorer.l_tf.get_ydata(),
                               res["tire_force_front"][::EVERY] / ((Mf + car.Muf) * GRAVITY),
                               rtol=1e-12)
    # the rear road is the front road one wheelbase later
    assert "rear wheel 217 ms after the front" in explorer.message.value
    explorer.update(**(explorer.values() | {"road": "front step"}))


def test_front_step_leaves_the_rear_corner_still(explorer):
    """The report's car has dynamic index 1: a front step never moves the rear corner."""
    explorer.update(**(explorer.values() | {"road": "front step"}))
    zsr = explorer.l_zsr.get_ydata()
    zsf = explorer.l_zsf.get_ydata()
    assert np.max(np.abs(zsf)) > 100.0          # mm: the front corner rises by the step
    assert np.max(np.abs(zsr)) < 1e-9           # mm


def test_redrawing_only_the_rescaled_axes_matches_a_full_redraw(explorer):
    """Limit changes redraw single axes into the static layer: the image must be
    pixel for pixel the one a full redraw gives."""
    import io

    from PIL import Image
    base = explorer.values()
    before, partial = explorer.rescaled_axes, explorer.partial_redraws
    for change in ({"height": 0.02}, {"height": 0.2},
                   {"road": "bump at speed", "height": 0.05, "speed": 30.0}):
        explorer.update(**(base | change))
    assert explorer.rescaled_axes > before  # the moves did change axis limits
    assert explorer.partial_redraws > partial  # and took the single-axes path
    partial = np.asarray(Image.open(io.BytesIO(bytes(explorer.png()))))
    # A full redraw runs the layout again; compare at the same layout.
    engine = explorer.fig.get_layout_engine()
    explorer.fig.set_layout_engine("none")
    try:
        explorer.redraw_all()
        explorer.update(**(base | change))
        full = np.asarray(Image.open(io.BytesIO(bytes(explorer.png()))))
    finally:
        explorer.fig.set_layout_engine(engine)
    np.testing.assert_array_equal(partial, full)
    explorer.update(**base)


def test_rescaling_falls_back_to_a_full_redraw_when_labels_reach_a_neighbour(explorer):
    import io

    from matplotlib.transforms import Bbox
    from PIL import Image
    base = explorer.values()
    explorer.update(**base)
    # Pretend the pitch axes' decorations cover the whole figure, then rescale
    # only the body axes: its redraw would cut into the pitch axes.
    explorer._extents[explorer.ax_pitch] = Bbox.from_bounds(0, 0, 1e4, 1e4)
    full, partial = explorer.full_redraws, explorer.partial_redraws
    explorer._fit(explorer.ax_body, -1000.0, 1000.0)
    explorer._render()
    assert explorer.full_redraws == full + 1 and explorer.partial_redraws == partial
    shown = np.asarray(Image.open(io.BytesIO(bytes(explorer.png()))))
    explorer.redraw_all()
    explorer._render()
    np.testing.assert_array_equal(shown, np.asarray(Image.open(io.BytesIO(bytes(explorer.png())))))
    explorer.update(**base)


def test_make_road_rejects_unknown_roads_and_bad_values():
    with pytest.raises(ValueError, match="unknown road"):
        make_road("pothole", 0.1, 0.5, 10.0)
    with pytest.raises(ValueError, match="speed"):
        make_road("bump at speed", 0.1, 0.5, -3.0)


# --- drawing primitives ----------------------------------------------------------
def test_zigzag_and_damper_end_where_asked():
    xs, ys = zigzag(0.4, 0.3, 1.1)
    assert (xs[0], ys[0], xs[-1], ys[-1]) == (0.4, 0.3, 0.4, 1.1)
    assert np.all(np.diff(ys) > 0)
    (cx, cy), (rx, ry) = damper_outline(0.2, 0.3, 1.0)
    assert (cx[0], cy[0]) == (0.2, 0.3) and (rx[-1], ry[-1]) == (0.2, 1.0)
    # the piston is inside the cylinder
    assert cy[2] < ry[0] < cy[3]
    (cx, cy), (rx, ry) = damper_outline(0.2, 0.3, 3.0)  # stretched: piston stays in
    assert cy[2] < ry[0] <= cy[3]


@pytest.mark.parametrize("scale", [1.0, 4.0])
def test_drawing_follows_the_result(car, bump_run, scale):
    _, res = bump_run
    ax = Figure().add_subplot()
    d = HalfCarDrawing(car, ax, scale=scale)
    lay = Layout()
    for i in (0, 400, 700, 1100):
        state = {k: float(res[k][i]) for k in ("Zb", "Zsf", "Zsr", "Zuf", "Zur", "Hf", "Hr")}
        d.draw(**state)
        zsf, zsr = d.mount_heights()
        assert zsf == pytest.approx(state["Zsf"], abs=1e-12)
        assert zsr == pytest.approx(state["Zsr"], abs=1e-12)
        for wheel, spring, x_axle, zu in ((d.wheels[0], d.springs[0], car.a, state["Zuf"]),
                                         (d.wheels[1], d.springs[1], -car.b, state["Zur"])):
            assert wheel.center == pytest.approx((x_axle, lay.wheel_radius + scale * zu), abs=1e-12)
            ys = spring.get_ydata()
            xs = spring.get_xdata()
            assert ys[0] == pytest.approx(lay.wheel_radius + scale * zu, abs=1e-12)
            assert ys[-1] == pytest.approx(float(d.mount_line(xs[-1], state["Zsf"], state["Zsr"])),
                                           abs=1e-12)
        assert d.cg.get_ydata()[0] == pytest.approx(d.mount0 + scale * state["Zb"] + 0.22, abs=1e-12)


def test_animation_frames_follow_the_result(car, bump_run):
    speed, res = bump_run
    anim = animate_half_car(res, car, speed=speed, frames=25, html=False)
    idx = anim.frame_indices
    assert len(idx) == 25 and idx[0] == 0 and idx[-1] == res.t.size - 1
    d = anim.drawing
    for k in (0, 8, 16, 24):
        anim.update(k)
        i = idx[k]
        assert d.mount_heights() == pytest.approx((res["Zsf"][i], res["Zsr"][i]), abs=1e-12)
        rx, rz = d.road.get_data()
        # the road under each wheel is that wheel's road height at this instant
        assert np.interp(car.a, rx, rz) == pytest.approx(res["Hf"][i], abs=1e-12)
        assert np.interp(-car.b, rx, rz) == pytest.approx(res["Hr"][i], abs=1e-12)
    html = animate_half_car(res, car, speed=speed, frames=12)
    assert html.count("data:image/png;base64") == 12
    assert "<script" in html


def test_animation_without_speed_draws_road_pads(car):
    res = car.simulate(roads.step(0.15, 0.05), t_end=0.6, dt=1e-3)
    anim = animate_half_car(res, car, frames=10, html=False)
    anim.update(9)
    rx, rz = anim.drawing.road.get_data()
    assert max(rz) == pytest.approx(0.15) and min(rz) == 0.0
    assert anim.drawing.mount_heights()[1] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("bad", [-1.0, 0.0, math.nan])
def test_animation_rejects_bad_speed(car, bump_run, bad):
    _, res = bump_run
    with pytest.raises(ValueError, match=r"speed .* \[m/s\]"):
        animate_half_car(res, car, speed=bad, frames=5)


def test_animation_rejects_too_few_frames(car, bump_run):
    with pytest.raises(ValueError, match="frames"):
        animate_half_car(bump_run[1], car, frames=1)


# --- modes and free-body diagrams ----------------------------------------------------
def test_mode_result_is_one_period_of_the_shape(car):
    for mode in car.modes():
        res = mode_result(car, mode, amplitude=0.05, samples=41)
        assert res.t[-1] == pytest.approx(1.0 / mode.natural_frequency)
        k = 10  # a quarter period: the largest deflection
        for name in ("Zb", "theta", "Zuf", "Zur"):
            assert res[name][k] == pytest.approx(0.05 * mode.shape[name], abs=1e-12)
        np.testing.assert_allclose(res["Zsf"], res["Zb"] + car.a * res["theta"], atol=1e-15)
        np.testing.assert_allclose(res["Zsr"], res["Zb"] - car.b * res["theta"], atol=1e-15)


def test_body_modes_of_the_report_car_pivot_about_an_axle(car):
    """Dynamic index 1: in each body mode one corner stands still (drawn at rest)."""
    ax = Figure().subplots(2, 2).ravel()
    modes = draw_mode_shapes(car, ax)
    assert len(modes) == 4
    for mode in modes[:2]:
        res = mode_result(car, mode, amplitude=0.1)
        still = min(np.max(np.abs(res["Zsf"])), np.max(np.abs(res["Zsr"])))
        assert still < 1e-9


def test_mode_animation_builds_every_frame(car):
    anim = animate_modes(car, frames=8, html=False)
    anim.update(2)  # a quarter period: every drawing at its largest deflection
    for d, res in zip(anim.drawings, anim.results):
        assert d.mount_heights() == pytest.approx((res["Zsf"][2], res["Zsr"][2]), abs=1e-12)
    assert animate_modes(car, frames=6).count("data:image/png;base64") == 6


def test_animation_html_needs_no_network(car, bump_run):
    # The player's buttons must read without the CDN icon font (offline labs, saved pages).
    speed, res = bump_run
    html = animate_half_car(res, car, speed=speed, frames=5)
    assert "font-awesome" not in html and "https://" not in html
    assert 'class="fa ' not in html and "&#9654;" in html
