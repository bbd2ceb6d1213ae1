"""Lessons executed once per test session, for the tests that read their outputs.

Each lesson runs top to bottom in a fresh kernel (as nbmake runs it), with
``SUSPENSION_CHECK_LOG`` set so that every self-check records the value it
expects. The executed copy is written to ``build/executed/`` (ignored by git).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
LESSONS = sorted(NOTEBOOKS.glob("[0-9][0-9]-*.ipynb"))
EXECUTED = ROOT / "build" / "executed"


@dataclass(frozen=True)
class ExecutedLesson:
    path: Path            # source lesson
    notebook: dict        # the executed notebook (nbformat node)
    checks: tuple         # ({"expected": float, "rtol": float}, ...) in run order


@lru_cache(maxsize=None)
def executed(path: Path) -> ExecutedLesson:
    import nbclient
    import nbformat

    nb = nbformat.read(path, as_version=4)
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "checks.jsonl"
        log.touch()
        old = os.environ.get("SUSPENSION_CHECK_LOG")
        os.environ["SUSPENSION_CHECK_LOG"] = str(log)  # inherited by the kernel
        try:
            nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                    resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
        finally:
            if old is None:
                del os.environ["SUSPENSION_CHECK_LOG"]
            else:
                os.environ["SUSPENSION_CHECK_LOG"] = old
        checks = tuple(json.loads(line) for line in log.read_text().splitlines() if line)
    EXECUTED.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, EXECUTED / path.name)
    return ExecutedLesson(path, nb, checks)
