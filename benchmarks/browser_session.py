"""Shared by the browser scripts: a private JupyterLab, headless Chromium, a lesson run.

Reuses the browser tests' server (``tests/browser/conftest.running_lab``) and
their way of opening a notebook and running it (``test_lessons_in_browser``).
"""

from __future__ import annotations

import contextlib
import json
import struct
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tests.browser.conftest import CHROMIUM, CHROMIUM_ARGS, running_lab  # noqa: E402
from tests.browser.test_lessons_in_browser import (EXPLORER, code_cell_count,  # noqa: E402
                                                   hidden_input_count, open_notebook,
                                                   run_all_cells)

__all__ = ["lab_and_browser", "run_lesson", "EXPLORER", "lessons", "message_kind"]


def lessons(pattern: str = "[0-9][0-9]-*") -> list[Path]:
    """Lesson notebooks whose name matches ``pattern`` (e.g. "01-*", "*half-car*")."""
    return sorted(p for p in (REPO / "notebooks").glob(f"{pattern}.ipynb")
                  if p.name[:2].isdigit())


@contextlib.contextmanager
def lab_and_browser():
    """``(server, browser)``: one JupyterLab serving copies of the lessons, one Chromium.
    JupyterLab has the browser tests' settings, which are a student's (its default
    windowing mode, "contentVisibility": the browser skips the layout and paint of
    cells off screen)."""
    from playwright.sync_api import sync_playwright
    with tempfile.TemporaryDirectory(prefix="suspension-browser-") as base, \
            running_lab(Path(base), REPO / "notebooks") as server, \
            sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), headless=True,
                                     args=CHROMIUM_ARGS)
        try:
            yield server, browser
        finally:
            browser.close()


def message_kind(payload) -> str | None:
    """What a websocket frame from the server is: "status", "comm_msg update"
    (with its method: update, echo_update) and so on; None if not a kernel message.

    JupyterLab 4 speaks the binary v1 kernel protocol: a count of offsets, the
    offsets, then channel, header, parent header, metadata, content, buffers.
    """
    try:
        if isinstance(payload, str):
            message = json.loads(payload)
            header, content = message["header"], message["content"]
        else:
            n = struct.unpack_from("<Q", payload, 0)[0]
            offsets = struct.unpack_from(f"<{n}Q", payload, 8)
            parts = [payload[offsets[i]:offsets[i + 1]] for i in range(n - 1)]
            header, content = json.loads(parts[1]), json.loads(parts[4])
    except (ValueError, KeyError, struct.error, IndexError):
        return None
    kind = header["msg_type"]
    if kind == "comm_msg":
        kind += f" {content.get('data', {}).get('method')}"
    return kind


def run_lesson(server, browser, notebook: Path, viewport=(1400, 1000), scale: float = 2.0,
               messages: list | None = None):
    """Open ``notebook`` in a fresh page, Run All; return ``(context, page)``.
    ``messages``: a list to which each kernel message the page receives is
    appended as ``message_kind`` names it."""
    context = browser.new_context(viewport={"width": viewport[0], "height": viewport[1]},
                                  device_scale_factor=scale)
    page = context.new_page()
    if messages is not None:
        def listen(socket):
            socket.on("framereceived", lambda payload: messages.append(message_kind(payload)))
        page.on("websocket", listen)
    page.set_default_timeout(60_000)
    open_notebook(page, server, notebook.name)
    served = server.root / notebook.name
    run_all_cells(page, code_cell_count(served), hidden_input_count(served))
    page.mouse.move(1, 1)
    return context, page
