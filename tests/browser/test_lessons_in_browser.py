"""Every lesson, run in a real JupyterLab in headless Chromium, with its explorers moved.

nbmake executes the notebooks but never renders a widget. Here, for each
``notebooks/NN-*.ipynb`` (found at collection time, so new lessons join by
themselves), the test

1. opens a copy of the notebook in JupyterLab (``?reset``: a clean workspace)
   and waits until the status bar reads ``Python 3 (ipykernel) | Idle``;
   a Run All clicked before the kernel exists is silently dropped;
2. clicks Run > Run All Cells and waits until every code cell's prompt shows
   ``[n]`` and the kernel is idle again (right after Run All the kernel still
   reads idle while the prompts show ``[*]``);
3. fails on any error output: JupyterLab 4.6 renders a traceback with the same
   stderr mime type as a warning, so it looks for the error mime type, for
   "Traceback" in stderr, for widgets that failed to render, and, decisively,
   for ``output_type: error`` in the notebook as JupyterLab saves it;
4. finds every explorer (an ipywidgets VBox holding controls and an ``Image``)
   and moves each control (``_driver.ExplorerDriver``): a slider's handle gets
   PageUp (PageDown at the top), End and Home, a dropdown every other option.
   After each change it waits for a new, stable, non-blank frame, and fails if
   the update raised (JupyterLab's log console) or no frame came. The control's
   largest change must alter a visible fraction of the figure's pixels (judged
   in the page on its two layers composited, which is checked once per explorer
   against a screenshot); a control that changes nothing in the start
   state is tried again with each other control moved in turn. Every control
   is set back to its start value afterwards.

The time per lesson is printed in the terminal summary.
"""

from __future__ import annotations

import json
import re
import time

import pytest

from ._driver import (IMAGE_TIMEOUT, SHARPNESS, ExplorerDriver, sharpness, static_picture,
                      truncated_labels, wait_for)
from .conftest import NOTEBOOK_DIR, lesson_notebooks

pytestmark = pytest.mark.browser

# Seconds each lesson's test took in CI, two lessons at a time on two busy cores (commit
# 2e698f0); a lesson not listed counts as the median. Only the tests' order depends on them.
CI_SECONDS = {"01": 124, "02": 89, "03": 125, "04": 144, "05": 286, "06": 291, "07": 91,
              "08": 61, "09": 142, "10": 82}


def in_two_queues(notebooks: list) -> list:
    """The lessons in the order for two pytest-xdist workers under ``--dist worksteal``,
    which hands each worker one half of the list, in order, and lets a worker whose half is
    done take the end of the other's queue: the lessons by their CI time, longest first,
    dealt to the two halves in turn (0, 1, 1, 0, 0, 1, ...), each half longest first. Each
    worker starts on a long lesson and ends on short ones the other can take; in teaching
    order, lesson 05 (with 06 the longest, 16 controls each) ran last on one worker while
    the other had nothing left to do."""
    median = sorted(CI_SECONDS.values())[len(CI_SECONDS) // 2]
    ranked = sorted(notebooks, key=lambda nb: -CI_SECONDS.get(nb.name[:2], median))
    halves = ([], [])
    for i, nb in enumerate(ranked):
        halves[(i + 1) // 2 % 2].append(nb)
    return halves[0] + halves[1]


NOTEBOOKS = in_two_queues(lesson_notebooks())

KERNEL_START_TIMEOUT = 120.0  # s, page load and kernel start on a loaded machine
RUN_ALL_TIMEOUT = 300.0       # s, lessons run in well under a minute under nbmake

STATUS_BAR = "#jp-main-statusbar"
KERNEL_IDLE = "Python 3 (ipykernel) | Idle"
PROMPT = ".jp-Notebook .jp-CodeCell .jp-InputPrompt"
EXPLORER = ".jp-OutputArea-output .suspension-explorer"
ERROR_OUTPUTS = ('.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.error"]',
                 '.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"]'
                 ':has-text("Traceback")',
                 '.jp-OutputArea-output:has-text("Error displaying widget")',
                 '.jp-OutputArea-output:has-text("Error rendering output")')


def kernel_idle(page) -> bool:
    return KERNEL_IDLE in page.locator(STATUS_BAR).inner_text()


def code_cell_count(notebook) -> int:
    cells = json.loads(notebook.read_text())["cells"]
    return sum(cell["cell_type"] == "code" for cell in cells)


def hidden_input_count(notebook) -> int:
    """Code cells stored with their input collapsed: JupyterLab shows a placeholder
    there, whose prompt carries no execution count."""
    cells = json.loads(notebook.read_text())["cells"]
    return sum(cell["cell_type"] == "code" and cell["metadata"].get("jupyter", {}).get("source_hidden", False)
               for cell in cells)


def dom_errors(page) -> list[str]:
    """Texts of the error outputs visible in the page."""
    return [text for selector in ERROR_OUTPUTS
            for text in page.locator(selector).all_inner_texts()]


# --- opening and running -------------------------------------------------------
def open_notebook(page, server, name: str) -> None:
    page.goto(server.lab_url(name))
    wait_for(lambda: kernel_idle(page), KERNEL_START_TIMEOUT, f"kernel idle for {name}")


# Run All's progress, read in one call with the page's own queries. A Playwright
# locator searches the whole document and every shadow root in script (JupyterLab's
# toolbars are web components): 20-25 ms per locator in a lesson page of some 18,000
# elements, and the poll below runs every 50 ms; this takes a few ms. Error outputs as
# ERROR_OUTPUTS finds them (dom_errors, which reports them, still uses those); the text of
# other outputs is not read here (an animation's output holds megabytes of frames).
_RUN_STATE = """([prompt, idle]) => {
    const prompts = [...document.querySelectorAll(prompt)].map((p) => p.textContent);
    const error = [...document.querySelectorAll('.jp-OutputArea-output')].some((o) => {
        const mime = o.dataset.mimeType || '';
        if (mime === 'application/vnd.jupyter.error') return true;
        if (mime === 'application/vnd.jupyter.stderr') return o.textContent.includes('Traceback');
        if (mime.startsWith('text/html') || mime.startsWith('image/')) return false;
        const text = o.textContent;
        return text.includes('Error displaying widget') || text.includes('Error rendering output');
    });
    const bar = document.querySelector('#jp-main-statusbar');
    return {prompts, error, idle: !!bar && bar.innerText.includes(idle)};
}"""


def run_all_cells(page, n_code_cells: int, n_hidden: int = 0) -> list[str]:
    """Run All; return the prompts once the run has ended (stopped by an error or not).
    ``n_hidden`` cells have collapsed inputs, whose prompts stay unnumbered: the saved
    notebook's execution counts tell whether they ran (``saved_errors``)."""
    page.locator("#jp-MainMenu .lm-MenuBar-itemLabel", has_text=re.compile(r"^Run$")).click()
    page.locator(".lm-Menu-itemLabel", has_text=re.compile(r"^Run All Cells$")).click()

    def finished():
        now = page.evaluate(_RUN_STATE, [PROMPT, KERNEL_IDLE])
        prompts = now["prompts"]  # also for cells skipped by content-visibility
        numbered = sum(bool(re.fullmatch(r"\[\d+\]:", p.strip())) for p in prompts) >= len(prompts) - n_hidden
        running = any("*" in p for p in prompts)
        # An error cancels the cells after it: their prompts stay "[ ]".
        done = (numbered or (now["error"] and not running)) and now["idle"]
        # A cell JupyterLab has not attached yet has no prompt: wait for it.
        done = done and len(prompts) >= n_code_cells
        return prompts if done else None

    prompts = wait_for(finished, RUN_ALL_TIMEOUT, "Run All to finish (all prompts [n], idle)")
    assert len(prompts) == n_code_cells, f"{len(prompts)} prompts for {n_code_cells} code cells"
    return prompts


def saved_errors(page, server, name: str) -> list[str]:
    """Save the notebook in JupyterLab and return the tracebacks in the saved file."""
    def modified():  # content=0: a stat, not a read
        return server.api("GET", f"/api/contents/{name}?content=0")["last_modified"]

    before = modified()
    page.locator('.jp-NotebookPanel-toolbar [data-command="docmanager:save"]').click()
    # Read only once the save has ended (the tab is no longer dirty): a read during
    # the write makes the server set the half-written file aside as *.invalid.
    dirty = page.locator("#jp-main-dock-panel .lm-TabBar-tab.jp-mod-dirty")
    wait_for(lambda: dirty.count() == 0 and modified() != before, 60.0,
             f"JupyterLab to save {name}")
    cells = server.api("GET", f"/api/contents/{name}")["content"]["cells"]
    return ([f"{out['ename']}: {out['evalue']}" for cell in cells
             for out in cell.get("outputs", []) if out["output_type"] == "error"]
            + [f"code cell {i} did not run" for i, cell in enumerate(cells)
               if cell["cell_type"] == "code" and cell.get("execution_count") is None])


# --- the test ------------------------------------------------------------------
@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=[nb.stem for nb in NOTEBOOKS])
def test_lesson_in_browser(notebook, lab_page, lab_server, record_timing):
    page = lab_page
    page.set_default_timeout(IMAGE_TIMEOUT * 1000)
    start = time.monotonic()
    open_notebook(page, lab_server, notebook.name)
    # The served copy: the original may have been edited since the session began.
    served = lab_server.root / notebook.name
    prompts = run_all_cells(page, code_cell_count(served), hidden_input_count(served))
    errors = ([f"in the page:\n{text}" for text in dom_errors(page)]
              + [f"in the saved notebook: {text}"
                 for text in saved_errors(page, lab_server, notebook.name)])
    if errors:
        pytest.fail(f"{notebook.name} shows errors after Run All:\n" + "\n".join(errors),
                    pytrace=False)
    assert sum(bool(re.fullmatch(r"\[\d+\]:", p.strip())) for p in prompts) \
        >= len(prompts) - hidden_input_count(served), prompts
    ran = time.monotonic()

    explorers = page.locator(EXPLORER).all()
    assert explorers, f"{notebook.name}: no explorer (VBox with sliders and an Image) shown"
    controls, notes = 0, []
    for explorer in explorers:
        driver = ExplorerDriver(page, lab_server, notebook.name, explorer)
        driver.check_composite()  # the moves are judged on this composite
        sharp = sharpness(explorer)
        assert min(sharp.values()) >= SHARPNESS, (
            f"{notebook.name}: plot not sharp at device pixel ratio 2: {sharp}")
        assert not truncated_labels(explorer), (
            f"{notebook.name}: truncated control labels: {truncated_labels(explorer)}")
        # The start picture for static renderers follows the explorer as an image
        # output; live, the explorer hides it (shown once, not twice).
        picture = static_picture(explorer)
        assert picture == {"live": True, "picture": True, "hidden": True}, (
            f"{notebook.name}: the static start picture after the explorer: {picture}")
        moved = driver.exercise_all()
        assert moved, f"{notebook.name}: an explorer without sliders or dropdowns"
        controls, notes = controls + moved, notes + driver.notes
    done = time.monotonic()
    record_timing(done - start, f"open + Run All {ran - start:.1f} s, {len(explorers)} "
                                f"explorer(s), {controls} controls moved in {done - ran:.1f} s"
                                + "".join(f"; {note}" for note in notes))


# After the lessons' tests, so that the two halves of the lessons are the workers' queues.
def test_lesson_notebooks_exist():
    assert NOTEBOOKS, f"no lesson notebooks ({NOTEBOOK_DIR}/NN-*.ipynb) to test in the browser"
