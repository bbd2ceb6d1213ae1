"""End-to-end latency of the explorers in JupyterLab + headless Chromium.

    python benchmarks/browser_latency.py [MOVES] [LESSON-GLOB]

For each lesson: open it in a private JupyterLab with a student's settings
(JupyterLab's default windowing mode, see ``browser_session.lab_and_browser``;
device pixel ratio 2, 1400x1000), Run All, then on each explorer's sliders in
turn press ArrowRight (one step: a new state every time, never back and forth
between two values) MOVES times in all, and time from the key event to the new
frame painted: a task posted from the ``requestAnimationFrame`` callback after
the canvas was drawn, which runs once that frame's style, layout, paint and
canvas rasterization are done. The time to that rAF callback alone (before the
frame's rendering work) is printed too, as are medians per control. Reports per
lesson the median and 90th percentile, and where the time goes:

  compute   the kernel's update: simulation and moving the artists' data (wall
            time; "cpu": the CPU time of the kernel thread that ran it)
  render    kernel: static layer redrawn (only on new axis limits) + PNG encode
            + packing the moving artists' data
  draw      browser: drawing the moving parts on the canvas (+ decoding a new
            background PNG when one came: "decode")
  comm      the rest: key event -> widget message -> server -> kernel and the
            reply back (websocket, JSON, binary buffer transfer), and the
            browser's work on the frame besides the drawing calls; of it
  up        key event -> the kernel starts the update (wall clocks of one machine)
  down      the kernel sends the frame -> the browser receives it
  msgs      kernel messages the browser receives per move (websocket frames:
            status busy/idle, widget updates, echoes), counted over the move
            and the pause after it

The floor: ``floor_explorer.FloorExplorer`` (the same controls, view and frame
message as a lesson's explorer; its update computes nothing and sends one fixed
small frame), appended as a last cell to each lesson's served copy. After each
block of moves on a lesson's slider comes a block as long on a floor slider, so
the floor is measured in the same page, kernel and minute as the lesson; each
explorer's median is reported as an excess over the median of the floor beside it.

Targets (issue 22), per explorer: median at most 8 ms above the floor's median,
p90 under 120 ms.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

from browser_session import EXPLORER, REPO, lab_and_browser, lessons, run_lesson
from floor_explorer import NOTEBOOK_SOURCE

EXCESS_MS = 8.0   # an explorer's median may exceed the floor's by this much
P90_MS = 120.0

MEASURE = """([index, key]) => new Promise((resolve) => {
  const figure = document.querySelectorAll('.suspension-explorer .suspension-figure')[index];
  const handle = document.activeElement;
  const old = figure.dataset.frame, oldBackground = figure.dataset.background;
  const start = performance.now(), epoch = performance.timeOrigin + start;
  const timer = setTimeout(() => { observer.disconnect(); resolve(null); }, 5000);
  const observer = new MutationObserver(() => {
    if (figure.dataset.frame === old) return;
    observer.disconnect();
    clearTimeout(timer);
    requestAnimationFrame(() => {
      const raf = performance.now() - start;
      // A task posted from the frame's rAF callback runs once that frame's
      // rendering (style, layout, paint, the canvas' own rasterization) is done.
      const channel = new MessageChannel();
      channel.port1.onmessage = () => {
        const total = performance.now() - start;
        const kernel = JSON.parse(figure.dataset.timing || '{}');
        resolve({total, raf, kernel, draw: +figure.dataset.drawMs,
                 decode: figure.dataset.background !== oldBackground ? +figure.dataset.decodeMs : 0,
                 up: (kernel.t_start || 0) * 1e3 - epoch,
                 down: +figure.dataset.received - (kernel.t_kernel || 0) * 1e3});
      };
      channel.port2.postMessage(0);
    });
  });
  observer.observe(figure, {attributes: true, attributeFilter: ['data-frame']});
  handle.dispatchEvent(new KeyboardEvent('keydown', {key, bubbles: true, cancelable: true}));
})"""


def pct(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * (len(values) - 1) + 0.5))]


def with_floor(notebook: Path) -> None:
    """Append the floor explorer's cell to the served copy ``notebook`` (Run All
    runs it last, after the lesson; nothing of the lesson changes)."""
    nb = json.loads(notebook.read_text())
    source = NOTEBOOK_SOURCE.format(benchmarks=str(REPO / "benchmarks"))
    nb["cells"].append({"cell_type": "code", "execution_count": None, "id": "floor-explorer",
                        "metadata": {}, "outputs": [],
                        "source": source.splitlines(keepends=True)})
    notebook.write_text(json.dumps(nb, indent=1))


def measure_lesson(server, browser, notebook, moves: int) -> list[dict]:
    """Slider moves of the lesson's explorers, each block of moves on one of its
    sliders followed by as many on a slider of the floor explorer (the last
    explorer of the page): the floor is measured in the same page, kernel and
    minute as the lesson. A result's ``control`` is ``explorer:slider``, the
    floor's ``floor:slider``."""
    messages = []
    context, page = run_lesson(server, browser, notebook, messages=messages)
    explorers = page.locator(EXPLORER).all()
    *lesson, floor = explorers
    sliders = [(i, h) for i, e in enumerate(lesson) for h in e.locator(".noUi-handle").all()]
    floor_sliders = floor.locator(".noUi-handle").all()
    per_slider = max(3, moves // max(1, len(sliders)))
    results = []
    for slider_no, (index, handle) in enumerate(sliders):
        if handle.evaluate("h => !!h.closest('.suspension-disabled')"):
            continue
        floor_no = len([r for r in results if r["control"].startswith("floor")]) // per_slider
        for label, figure, knob in (
                (f"{index}:{slider_no}", index, handle),
                (f"floor:{floor_no % len(floor_sliders)}", len(lesson),
                 floor_sliders[floor_no % len(floor_sliders)])):
            results += moves_on(page, messages, figure, knob, per_slider, label)
        if sum(not r["control"].startswith("floor") for r in results) >= moves:
            break
    context.close()
    server.delete_sessions()
    return results


def moves_on(page, messages, figure: int, handle, count: int, label: str) -> list[dict]:
    """``count`` moves of slider ``handle`` of the explorer whose figure is the
    ``figure``-th of the page, each to a new state."""
    handle.focus()
    page.wait_for_timeout(300)  # the focus' own scroll and repaint settle
    key, results = "ArrowRight", []
    for _ in range(count):
        if handle.get_attribute("aria-valuenow") == handle.get_attribute("aria-valuemax"):
            key = "ArrowLeft"  # from the top end, step down: still new states
        before = len(messages)
        r = page.evaluate(MEASURE, [figure, key])
        page.wait_for_timeout(60)  # a student's pace: no queueing
        if r is not None:
            r["control"] = label
            got = [m for m in messages[before:] if m]
            r["msgs"] = len(got)
            r["kinds"] = got
            results.append(r)
    return results


def summarize(results) -> dict:
    total = [r["total"] for r in results]
    k = [r["kernel"] for r in results]
    compute = [x.get("compute_ms", 0) for x in k]
    compute_cpu = [x.get("compute_cpu_ms", 0) for x in k]
    render = [x.get("draw_ms", 0) + x.get("encode_ms", 0) + x.get("serialize_ms", 0) for x in k]
    draw = [r["draw"] for r in results]
    decode = [r["decode"] for r in results]
    comm = [t - c - rr - d - dd for t, c, rr, d, dd in zip(total, compute, render, draw, decode)]
    kb = [x.get("bytes", 0) / 1024 for x in k]
    up = [r.get("up", 0) for r in results]
    down = [r.get("down", 0) for r in results]
    med = statistics.median
    msgs = [r.get("msgs", 0) for r in results]
    kinds = {}
    for r in results:
        for kind in r.get("kinds", []):
            kinds[kind] = kinds.get(kind, 0) + 1 / len(results)
    per_control = {}
    for r, t in zip(results, total):
        per_control.setdefault(r.get("control", "?"), []).append(t)
    raf = [r.get("raf", 0) for r in results]
    return {"raf": med(raf), "raf_p90": pct(raf, 0.9),
            "per_control": {c: round(med(v), 1) for c, v in per_control.items()},
            "n": len(total), "median": med(total), "p90": pct(total, 0.9),
            "msgs": med(msgs), "kinds": {k: round(v, 2) for k, v in sorted(kinds.items())},
            "max": max(total), "compute": med(compute), "cpu": med(compute_cpu),
            "render": med(render),
            "render_p90": pct(render, 0.9), "draw": med(draw), "decode_p90": pct(decode, 0.9),
            "comm": med(comm), "up": med(up), "down": med(down), "kB": med(kb),
            "new_background": sum(1 for x in k if x.get("encode_ms", 0) > 0.5) / len(k)}


def explorer_rows(name: str, results: list[dict]) -> dict:
    """Each explorer's moves of one lesson, by the explorer's place in the lesson."""
    by_explorer = {}
    for r in results:
        by_explorer.setdefault(int(r["control"].split(":")[0]), []).append(r)
    count = len(by_explorer)
    return {(f"{name[:2]} explorer {i + 1} of {count}" if count > 1 else name): moves
            for i, (_, moves) in enumerate(sorted(by_explorer.items()))}


def main(moves="40", pattern="[0-9][0-9]-*"):
    rows, explorers, floors = {}, {}, {}
    with lab_and_browser() as (server, browser):
        for notebook in lessons(pattern):
            with_floor(server.root / notebook.name)
            start = time.monotonic()
            results = measure_lesson(server, browser, notebook, int(moves))
            own = [r for r in results if not r["control"].startswith("floor")]
            floors[notebook.stem] = [r for r in results if r["control"].startswith("floor")]
            rows[notebook.stem] = summarize(own)
            rows[f"  floor beside {notebook.stem[:2]}"] = summarize(floors[notebook.stem])
            explorers.update({name: (notebook.stem, moves)
                              for name, moves in explorer_rows(notebook.stem, own).items()})
            print(f"  {notebook.stem}: {time.monotonic() - start:.0f} s", file=sys.stderr)
    floor_all = summarize([r for block in floors.values() for r in block])
    rows["floor, all lessons"] = floor_all
    head = (f"{'lesson':<42}{'n':>4}{'median':>8}{'p90':>7}{'max':>7} | {'compute':>7}{'cpu':>5}"
            f"{'render':>7}{'(p90)':>6}{'draw':>6}{'decode p90':>11}{'comm':>6}{'up':>6}{'down':>6}"
            f"{'kB':>6}{'new bg':>7}{'msgs':>5}")
    print("end-to-end latency [ms], key press to new frame painted (JupyterLab + Chromium, "
          "device pixel ratio 2); split: medians")
    print(head)
    for name, r in rows.items():
        print(f"{name:<42}{r['n']:>4}{r['median']:>8.1f}{r['p90']:>7.1f}{r['max']:>7.0f} | "
              f"{r['compute']:>7.1f}{r['cpu']:>5.1f}{r['render']:>7.1f}{r['render_p90']:>6.0f}{r['draw']:>6.1f}"
              f"{r['decode_p90']:>11.1f}{r['comm']:>6.1f}{r['up']:>6.1f}{r['down']:>6.1f}"
              f"{r['kB']:>6.0f}"
              f"{100 * r['new_background']:>6.0f}%{r['msgs']:>5.0f}")
    print("kernel messages per move, by kind (mean):")
    for name, r in rows.items():
        print(f"  {name.strip()[:20]}: " + ", ".join(f"{k} {v:.2f}" for k, v in r["kinds"].items()))
    print("the same moves timed to the frame's requestAnimationFrame (before its paint):")
    for name, r in rows.items():
        print(f"  {name.strip()[:20]}: median {r['raf']:.1f}, p90 {r['raf_p90']:.1f}")
    print("median per control (explorer:slider) [ms]:")
    for name, r in rows.items():
        print(f"  {name.strip()[:20]}: " + ", ".join(f"{k} {v}" for k, v in r["per_control"].items()))

    print(f"\nper explorer, against the floor explorer measured beside it (in the same page, "
          f"its moves interleaved with the lesson's; over all lessons the floor's median is "
          f"{floor_all['median']:.1f} ms, p90 {floor_all['p90']:.1f}) [ms]:")
    print(f"{'explorer':<44}{'n':>4}{'median':>8}{'floor':>7}{'excess':>8}{'p90':>7}  verdict")
    ok = True
    for name, (lesson, results) in explorers.items():
        r, base = summarize(results), summarize(floors[lesson])["median"]
        excess = r["median"] - base
        good = excess <= EXCESS_MS and r["p90"] < P90_MS
        ok &= good
        print(f"{name:<44}{r['n']:>4}{r['median']:>8.1f}{base:>7.1f}{excess:>+8.1f}"
              f"{r['p90']:>7.1f}  " + ("ok" if good else "MISSED"))
    print(f"targets (median at most {EXCESS_MS:.0f} ms above the floor's, p90 < {P90_MS:.0f} ms):",
          "met" if ok else "NOT met")
    print(json.dumps(rows), file=sys.stderr)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
