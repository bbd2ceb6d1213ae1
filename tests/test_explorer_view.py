"""The explorers' browser side, tested in the kernel: typed values, serialized moving
artists, the static picture for renderers without a kernel, labels and disabling."""

import base64

import numpy as np
import pytest
from matplotlib.figure import Figure

from suspension.explorers._base import STATIC_CAPTION
from suspension.explorers._controls import parse_number, unit_html
from suspension.explorers._view import serialize
from suspension.explorers.half_car import HalfCarExplorer
from suspension.explorers.oscillator import OscillatorExplorer
from suspension.explorers.rough_road import RoughRoadExplorer


@pytest.mark.parametrize("text, value", [("0.5", 0.5), ("0,5", 0.5), (" -1.25 ", -1.25),
                                         ("\u22122", -2.0), ("1e3", 1000.0), ("1 200", 1200.0)])
def test_parse_number_reads_numbers_and_a_decimal_comma(text, value):
    assert parse_number(text)[0] == value
    assert ("comma" in parse_number(text)[1]) == ("," in text)


@pytest.mark.parametrize("text", ["abc", "1,200.5", "1.2.3", "nan", "inf", ""])
def test_parse_number_refuses_what_is_not_a_number(text):
    value, note = parse_number(text)
    assert value is None and note


def test_typed_values_are_applied_or_visibly_refused():
    e = OscillatorExplorer()
    row = e.rows["x0"]
    row.text.value = "0,02"
    assert e.controls["x0"].value == pytest.approx(0.02)
    assert "comma" in e.notice.value
    row.text.value = "abc"
    assert e.controls["x0"].value == pytest.approx(0.02)  # kept
    assert "cannot read" in e.notice.value and row.text.value == "0.020"
    row.text.value = "5"
    assert e.controls["x0"].value == e.controls["x0"].max
    assert "outside" in e.notice.value


def test_road_class_accepts_a_typed_letter():
    e = RoughRoadExplorer()
    e.rows["road_class"].text.value = "e"
    assert e.controls["road_class"].value == "E"
    e.rows["road_class"].text.value = "Q"
    assert e.controls["road_class"].value == "E" and "refused" in e.notice.value


def test_labels_carry_full_words_and_typeset_units():
    e = HalfCarExplorer()
    assert e.rows["Iyy"].label.value == ("pitch inertia I<sub>yy</sub> "
                                         "<span class='suspension-unit'>[kg m²]</span>")
    assert e.rows["a"].label.value.startswith("front lever arm l<sub>f</sub> ")
    assert "^" not in "".join(r.label.value for r in e.rows.values())
    assert unit_html("m/s^2") == "m/s²"
    assert OscillatorExplorer().rows["m"].text.value == "260"  # no e-notation


def test_unused_controls_are_disabled_with_a_word_why():
    e = HalfCarExplorer(road="front step")
    assert e.controls["speed"].disabled and e.controls["length"].disabled
    assert "nothing for the road" in e.notice.value
    e.controls["road"].value = "bump at speed"
    assert not e.controls["speed"].disabled and not e.controls["length"].disabled
    e.controls["road"].value = "step at speed"
    assert e.controls["length"].disabled and not e.controls["speed"].disabled


def test_half_car_warns_on_the_plot_and_in_the_status():
    e = HalfCarExplorer()
    e.update(**(e.values() | {"Cdf": 0.0, "Cdr": 0.0}))
    assert "tire leaves the road" in e.lift_note.get_text()
    for words in ("leaves the road", "suspension travel", "undamped modes"):
        assert words in e.message.value


def test_serialize_gives_figure_pixels_from_the_top_left():
    fig = Figure(figsize=(4, 2), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    (line,) = ax.plot([0, 1], [0, 1], "--o", lw=2)
    text = ax.text(0.5, 0.5, "note", bbox={"boxstyle": "round", "fc": "white"})
    shapes, points = serialize([line, text], fig)
    xy = np.frombuffer(points, "<f4").reshape(-1, 2)
    np.testing.assert_allclose(xy, [[0, 200], [400, 0]], atol=1e-3)
    assert shapes[0]["marker"] == "o" and shapes[0]["dash"]
    assert shapes[0]["lw"] == pytest.approx(2 * 100 / 72)
    assert shapes[1]["text"] == "note" and shapes[1]["box"]["round"]
    assert (shapes[1]["x"], shapes[1]["y"]) == pytest.approx((200, 100))


def _distance_to_polyline(points, line):
    """Distance [px] of each of ``points`` to the nearest segment of ``line``."""
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,kij->ki", ab, points[:, None, :] - a[None]) /
                np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1)


def test_long_lines_are_sent_simplified_as_matplotlib_draws_them():
    t = np.linspace(0.0, 10.0, 1251)
    y = np.sin(2 * np.pi * 0.7 * t) + 0.05 * np.sin(2 * np.pi * 9.0 * t)
    y[600:610] = np.nan  # a gap stays a gap
    fig = Figure(figsize=(4, 2), dpi=200)
    ax = fig.add_axes((0.1, 0.1, 0.8, 0.8), xlim=(0, 10), ylim=(-1.5, 1.5))
    (line,) = ax.plot(t, y)
    (dots,) = ax.plot(t[:200], y[:200], "o")  # markers: every point is drawn
    shapes, points = serialize([line, dots], fig)
    xy = np.frombuffer(points, "<f4").reshape(-1, 2).astype(float)
    sent, sent_dots = xy[:shapes[0]["count"]], xy[shapes[0]["count"]:]
    assert len(sent) < 0.8 * len(t) and len(sent_dots) == 200
    gaps = np.flatnonzero(np.isnan(sent[:, 0]))
    assert len(gaps) == 1
    full = line.get_transform().transform(np.column_stack([t, y]))
    full[:, 1] = fig.bbox.height - full[:, 1]
    for piece, original in ((sent[:gaps[0]], full[:600]), (sent[gaps[0] + 1:], full[610:])):
        # every point of the line lies on the simplified one within a quarter of
        # a device pixel (matplotlib merges within about 1/9 px; measured 0.16),
        # and the ends are kept
        assert _distance_to_polyline(original, piece).max() < 0.25
        np.testing.assert_allclose(piece[[0, -1]], original[[0, -1]], atol=1e-3)


def test_static_renderers_get_a_captioned_start_picture(monkeypatch):
    import suspension.explorers._base as base
    shown = []
    monkeypatch.setattr(base, "display", lambda data, metadata, raw: shown.append((data,
                                                                                  metadata)))
    e = OscillatorExplorer()
    e._ipython_display_()
    (widget, _), (picture, metadata) = shown  # two outputs: the widget, then the picture
    assert "application/vnd.jupyter.widget-view+json" in widget
    assert "image/png" not in widget  # shown once, as its own output
    assert "application/vnd.jupyter.widget-view+json" not in picture
    png = base64.b64decode(picture["image/png"])
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert metadata["image/png"]["width"] == e.view.width
    assert "running kernel" in picture["text/plain"] and "running kernel" in STATIC_CAPTION


def test_background_is_twice_the_displayed_size_and_sent_only_when_it_changes():
    e = OscillatorExplorer()
    assert e.view.figure_width == 2 * e.view.width
    first = e.view.background_id
    e.controls["x0"].value = 0.045  # same axes: only the moving artists are sent
    assert e.view.background_id == first
    e.controls["x0"].value = -0.1   # larger response: new limits, new background
    assert e.view.background_id == first + 1


def test_road_class_change_reuses_a_static_layer_drawn_in_advance():
    e = RoughRoadExplorer()
    assert sorted(e._layers) == list("ABCDE")
    first = e.view.background_id
    e.controls["road_class"].value = "E"
    assert e.view.background_id != first              # the class's own axes ...
    assert e.view.timing["draw_ms"] < 20.0            # ... without drawing them again
    e.controls["road_class"].value = "C"              # the same picture: the same id,
    assert e.view.background_id == first              # so the browser shows its copy
    low = e.ax_road.get_ylim()
    e.controls["road_class"].value = "A"
    assert e.ax_road.get_ylim()[1] < low[1] / 4       # class A: a smaller road
    assert e.png()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("explorer, name", [(OscillatorExplorer, "b"), (HalfCarExplorer, "Cdf"),
                                            (RoughRoadExplorer, "road_class")])
def test_a_slider_move_from_the_browser_sends_one_message(monkeypatch, explorer, name):
    """The frame carries status line and value boxes; no echo of the slider."""
    import ipywidgets

    e = explorer()
    control = e.controls[name]
    sent = []
    monkeypatch.setattr(ipywidgets.Widget, "_send",
                        lambda self, msg, buffers=None: sent.append((self, msg)))
    old_status, old_text = e.message.value, e.rows[name].text.value
    frame = e.view.frame
    if name == "road_class":
        control.set_state({"index": control.index + 1})  # what a browser update does
    else:
        control.set_state({"value": control.value + 5 * control.step})
    assert [w for w, _ in sent] == [e.view], [(type(w).__name__, m) for w, m in sent]
    state = sent[0][1]["state"]
    assert state["frame"] == frame + 1
    # The kernel holds the new values, and the frame takes them to the browser.
    assert e.rows[name].text.value != old_text and e.message.value != old_status
    assert state["mirror"][e.rows[name].text.model_id] == {"value": e.rows[name].text.value}
    assert state["mirror"][e.message.model_id] == {"value": e.message.value}


def test_typed_values_still_reach_the_browser_when_the_slider_stays(monkeypatch):
    import ipywidgets

    e = OscillatorExplorer()
    row = e.rows["x0"]
    sent = []
    monkeypatch.setattr(ipywidgets.Widget, "_send",
                        lambda self, msg, buffers=None: sent.append((self, msg)))
    row.text.set_state({"value": "abc"})  # refused: the box shows the value again
    assert row.text.value == format(e.controls["x0"].value, row.fmt)
    assert any(w is row.text and m["state"].get("value") == row.text.value for w, m in sent)
    sent.clear()
    row.text.set_state({"value": "0,07"})  # applied: the frame brings the new text
    assert row.text.value == "0.070"
    frames = [m for w, m in sent if w is e.view]
    assert frames and frames[-1]["state"]["mirror"][row.text.model_id] == {"value": "0.070"}


def _picture(e):
    """The moving artists' data and texts, and the status line."""
    data = [a.get_xydata() if hasattr(a, "get_xydata") else a.get_text() for a in e._dynamic]
    return data, e.message.value


@pytest.mark.parametrize("make, moves", [
    ("rough", [("seed", 3), ("road_class", "E"), ("damping", 0.5), ("road_class", "B"),
               ("speed", 31.0), ("seed", 7)]),
    ("design", [("f_n", 1.5), ("road_class", "E"), ("zeta", 0.6), ("speed", 33.0),
                ("f_n", 0.9)]),
])
def test_reused_results_give_the_picture_of_a_fresh_explorer(make, moves):
    """What the explorers reuse between moves (the class A ride scaled by the
    class, the reference car's runs) gives exactly what a fresh explorer computes."""
    from suspension.explorers.design import DesignExplorer

    kind = {"rough": RoughRoadExplorer, "design": DesignExplorer}[make]

    class Fresh(kind):
        """Compared by its moving artists' data and status line only: its static
        layer (axes, ticks, labels; the rough road's five, drawn ahead) is not
        drawn, which took most of a fresh explorer's time."""

        def _draw_static_layer(self):
            self._background, self._background_changed = "not drawn", False

    e = kind()
    for name, value in moves:
        e.controls[name].value = value
        values = e.values()
        if make == "rough":
            fresh = Fresh(**values)
        else:  # its sliders start from the reference car: set them after
            fresh = Fresh(road_class=values["road_class"], speed=values["speed"])
            fresh.controls["f_n"].value, fresh.controls["zeta"].value = values["f_n"], values["zeta"]
        (d1, m1), (d2, m2) = _picture(e), _picture(fresh)
        assert m1 == m2
        for x, y in zip(d1, d2, strict=True):
            np.testing.assert_array_equal(x, y)


def test_updates_from_two_threads_run_one_at_a_time():
    """JupyterLab hands widget messages to kernel subshells, so two controls' moves
    may be handled on two threads at once; their updates must not overlap (two
    draws into one Agg canvas corrupt its memory)."""
    import threading
    import time

    e = OscillatorExplorer()
    inside, overlaps, draw = [0], [], e._draw

    def slow_draw(**values):
        inside[0] += 1
        overlaps.append(inside[0])
        time.sleep(0.02)  # long enough for the other thread to try
        try:
            return draw(**values)
        finally:
            inside[0] -= 1

    e._draw = slow_draw
    names = list(e.controls)[:2]

    def move(name):
        control = e.controls[name]
        for k in range(4):
            control.value = control.min + (k + 1) / 5 * (control.max - control.min)

    threads = [threading.Thread(target=move, args=(name,)) for name in names]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert overlaps and max(overlaps) == 1, f"updates overlapped: {overlaps}"
    # The last update drew the final values of both controls.
    assert e._drawn == e.values()


def test_design_explorer_traces_stay_inside_their_fixed_panels():
    """The random-road panel has fixed limits (new limits would redraw the whole
    figure, ~0.2 s per move): every design of the sliders' ranges, at every
    speed, keeps both traces inside them, and its dot on the trade-off panel."""
    import itertools

    from suspension.explorers.design import ROAD_LIMIT, DesignExplorer

    e = DesignExplorer()
    f_n, zeta, speed = (e.controls[name] for name in ("f_n", "zeta", "speed"))
    for f, z, v in itertools.product(np.linspace(f_n.min, f_n.max, 7),
                                     np.linspace(zeta.min, zeta.max, 5),
                                     np.linspace(speed.min, speed.max, 4)):
        e._draw(f_n=float(f), zeta=float(z), road_class="C", speed=float(v))
        for line in (e.road_line, e.road_ref):
            assert np.max(np.abs(line.get_ydata())) < ROAD_LIMIT
        (x,), (y,) = e.par_mark.get_data()
        (x0, x1), (y0, y1) = e.ax_par.get_xlim(), e.ax_par.get_ylim()
        assert x0 < x < x1 and y0 < y < y1, (f, z, v, x, y)
