"""Lessons executed once per test session, for the tests that read their outputs.

Each lesson runs top to bottom in a fresh kernel (as nbmake runs it), with
``SUSPENSION_CHECK_LOG`` set so that every self-check records the value it
expects. The executed copy is written to ``build/executed/`` (ignored by git).
"""

from __future__ import annotations

import json
import os
import re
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


SOLUTION_BLOCK = re.compile(r"```python\n(.*?)```", re.S)
MARK = "# worked solution of the exercise above, run against its self-check"


def with_solutions(nb: dict) -> tuple[dict, list]:
    """A copy of ``nb`` in which every self-check cell is followed by a cell
    that runs the exercise's worked solution (the python blocks of the next
    ``<details>`` cell) and then the same check. The solution runs in a copy
    of the namespace so that later cells see the lesson as it was.
    Returns the copy and, per self-check cell, its exercise's solution or None."""
    import copy
    import nbformat

    nb = copy.deepcopy(nb)
    cells, found = [], []
    source = lambda c: "".join(c["source"]) if isinstance(c["source"], list) else c["source"]
    for i, cell in enumerate(nb.cells):
        cells.append(cell)
        if cell.cell_type != "code" or "check(" not in source(cell):
            continue
        details = next((c for c in nb.cells[i + 1:] if c.cell_type == "markdown"
                        and "<details>" in source(c)), None)
        blocks = SOLUTION_BLOCK.findall(source(details)) if details is not None else []
        if not blocks:
            found.append(None)
            continue
        check_code = "\n".join(ln for ln in source(cell).splitlines()
                               if not re.match(r"\s*\w*answer\w*\s*=\s*None\b", ln))
        code = "\n".join(blocks) + "\n" + check_code
        found.append(code)
        cells.append(nbformat.v4.new_code_cell(
            f"{MARK}\n_ns = dict(globals())\nexec(compile({code!r}, '<solution>', 'exec'), _ns)\n"
            "del _ns"))
    nb.cells = cells
    return nb, found


@lru_cache(maxsize=None)
def executed_solutions(path: Path) -> tuple[dict, list]:
    """The lesson with its worked solutions run against their checks, executed."""
    import nbclient
    import nbformat

    nb, found = with_solutions(nbformat.read(path, as_version=4))
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    return nb, found
