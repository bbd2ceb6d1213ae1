"""Screenshots of every explorer in JupyterLab: start state and after its extremes.

    python benchmarks/browser_screenshots.py [OUTDIR] [LESSON-GLOB]

For each lesson, at device pixel ratio 1 and 2 (one page each, run once), and
on each screen (1400x1000 and 1280x720: the page is resized, as a student
resizes the window): every explorer scrolled to the top of the notebook area at
its start, then with every slider at its top end, then at its bottom end, then
with each other option of each dropdown. Files (look at them; never commit
them): OUTDIR/NN-lesson_WxH@Rx[_explorer]_state.png (default OUTDIR
/tmp/explorer-shots). For each picture one line: does the explorer fit the
notebook area in height, is its canvas drawn at the screen's pixel ratio, and
which labels are cut short (none expected).
"""

from __future__ import annotations

import json
import re
import sys
import time
from pathlib import Path

from browser_session import EXPLORER, lab_and_browser, lessons, run_lesson

from tests.browser._driver import sharpness, truncated_labels

SCREENS = ((1400, 1000), (1280, 720))
RATIOS = (1, 2)
NOTEBOOK_AREA = ".jp-NotebookPanel-notebook"


def settle(page, seconds=1.2):
    page.wait_for_timeout(seconds * 1000)


def set_all(explorer, key: str) -> None:
    for handle in explorer.locator(".noUi-handle").all():
        if handle.evaluate("h => h.closest('[disabled]') === null && "
                           "!h.closest('.suspension-disabled') && "
                           "!h.closest('.widget-slider').classList.contains('disabled')"):
            handle.focus()
            handle.press(key)
            explorer.page.wait_for_timeout(150)


def shoot(page, explorer, path: Path, ratio: int) -> None:
    explorer.evaluate("e => e.scrollIntoView({block: 'start'})")
    settle(page, 0.6)
    page.mouse.move(1, 1)
    page.screenshot(path=str(path))
    room = page.locator(NOTEBOOK_AREA).first.evaluate("e => e.getBoundingClientRect().height")
    height = explorer.evaluate("e => e.getBoundingClientRect().height")
    sharp = sharpness(explorer)
    check = {"fits": height <= room, "height": round(height), "room": round(room),
             "canvas_ratio": round(sharp["canvas"], 2), "image_ratio": round(sharp["image"], 2),
             "sharp": sharp["canvas"] >= ratio - 0.01 and sharp["image"] >= 1.8,
             "truncated": truncated_labels(explorer)}
    print(f"  {path.name}: {json.dumps(check)}", flush=True)


def main(outdir="/tmp/explorer-shots", pattern="[0-9][0-9]-*"):
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    with lab_and_browser() as (server, browser):
        for notebook in lessons(pattern):
            for ratio in RATIOS:
                start = time.monotonic()
                context, page = run_lesson(server, browser, notebook, SCREENS[0], ratio)

                def shots(explorer, tag, state):
                    for width, height in SCREENS:
                        page.set_viewport_size({"width": width, "height": height})
                        settle(page, 0.4)
                        # An option's label may hold "/" or ":" (units, ratios).
                        safe = re.sub(r"[^\w.,=+-]+", "-", state).strip("-")
                        name = f"{notebook.stem}_{width}x{height}@{ratio}x{tag}_{safe}.png"
                        shoot(page, explorer, out / name, ratio)

                for i, explorer in enumerate(page.locator(EXPLORER).all()):
                    tag = f"_{i}" if i else ""
                    shots(explorer, tag, "start")
                    set_all(explorer, "End")
                    settle(page)
                    shots(explorer, tag, "ends-high")
                    set_all(explorer, "Home")
                    settle(page)
                    shots(explorer, tag, "ends-low")
                    for select in explorer.locator("select").all():
                        for option in select.locator("option").all()[1:]:
                            value = option.get_attribute("value")
                            select.select_option(value)
                            settle(page)
                            shots(explorer, tag, f"option-{value}")
                context.close()
                server.delete_sessions()
                print(f"{notebook.stem} @{ratio}x: {time.monotonic() - start:.0f} s", flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
