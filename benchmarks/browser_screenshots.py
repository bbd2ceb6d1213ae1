"""Screenshots of every explorer in JupyterLab: start state and after its extremes.

    python benchmarks/browser_screenshots.py [OUTDIR] [LESSON-GLOB]

For each lesson and each screen (1400x1000 and 1280x720, device pixel ratio 2):
the explorer scrolled to the top of the notebook area at its start, then with
every slider at its top end, then at its bottom end (and each dropdown option
in turn). Files: OUTDIR/NN-lesson_WxH_state.png (default OUTDIR /tmp/explorer-shots).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from browser_session import EXPLORER, lab_and_browser, lessons, run_lesson

SCREENS = ((1400, 1000), (1280, 720))


def settle(page, seconds=1.2):
    page.wait_for_timeout(seconds * 1000)


def set_all(explorer, key: str) -> None:
    for handle in explorer.locator(".noUi-handle").all():
        if handle.evaluate("h => h.closest('[disabled]') === null && "
                           "!h.closest('.widget-slider').classList.contains('disabled')"):
            handle.focus()
            handle.press(key)
            explorer.page.wait_for_timeout(150)


def shoot(page, explorer, path: Path) -> None:
    explorer.evaluate("e => e.scrollIntoView({block: 'start'})")
    settle(page, 0.6)
    page.mouse.move(1, 1)
    page.screenshot(path=str(path))


def main(outdir="/tmp/explorer-shots", pattern="[0-9][0-9]-*"):
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    with lab_and_browser() as (server, browser):
        for notebook in lessons(pattern):
            for screen in SCREENS:
                start = time.monotonic()
                context, page = run_lesson(server, browser, notebook, screen)
                stem = f"{notebook.stem}_{screen[0]}x{screen[1]}"
                for i, explorer in enumerate(page.locator(EXPLORER).all()):
                    tag = f"{stem}_{i}" if i else stem
                    shoot(page, explorer, out / f"{tag}_start.png")
                    set_all(explorer, "End")
                    settle(page)
                    shoot(page, explorer, out / f"{tag}_ends-high.png")
                    set_all(explorer, "Home")
                    settle(page)
                    shoot(page, explorer, out / f"{tag}_ends-low.png")
                    for select in explorer.locator("select").all():
                        for option in select.locator("option").all()[1:]:
                            value = option.get_attribute("value")
                            select.select_option(value)
                            settle(page)
                            shoot(page, explorer, out / f"{tag}_option-{value}.png")
                context.close()
                server.delete_sessions()
                print(f"{stem}: {time.monotonic() - start:.0f} s", flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
