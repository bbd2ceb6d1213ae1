"""Shared by the browser scripts: a private JupyterLab, headless Chromium, a lesson run.

Reuses the browser tests' server (``tests/browser/conftest.running_lab``) and
their way of opening a notebook and running it (``test_lessons_in_browser``).
"""

from __future__ import annotations

import contextlib
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tests.browser.conftest import CHROMIUM, CHROMIUM_ARGS, running_lab  # noqa: E402
from tests.browser.test_lessons_in_browser import (EXPLORER, code_cell_count,  # noqa: E402
                                                   open_notebook, run_all_cells)

__all__ = ["lab_and_browser", "run_lesson", "EXPLORER", "lessons"]


def lessons(pattern: str = "[0-9][0-9]-*") -> list[Path]:
    """Lesson notebooks whose name matches ``pattern`` (e.g. "01-*", "*half-car*")."""
    return sorted(p for p in (REPO / "notebooks").glob(f"{pattern}.ipynb")
                  if p.name[:2].isdigit())


@contextlib.contextmanager
def lab_and_browser():
    """``(server, browser)``: one JupyterLab serving copies of the lessons, one Chromium."""
    from playwright.sync_api import sync_playwright
    with tempfile.TemporaryDirectory(prefix="suspension-browser-") as base, \
            running_lab(Path(base), REPO / "notebooks") as server, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), headless=True,
                                     args=CHROMIUM_ARGS)
        try:
            yield server, browser
        finally:
            browser.close()


def run_lesson(server, browser, notebook: Path, viewport=(1400, 1000), scale: float = 2.0):
    """Open ``notebook`` in a fresh page, Run All; return ``(context, page)``."""
    context = browser.new_context(viewport={"width": viewport[0], "height": viewport[1]},
                                  device_scale_factor=scale)
    page = context.new_page()
    page.set_default_timeout(60_000)
    open_notebook(page, server, notebook.name)
    run_all_cells(page, code_cell_count(server.root / notebook.name))
    page.mouse.move(1, 1)
    return context, page
