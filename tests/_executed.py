"""Lessons executed once per test session, for the tests that read their outputs.

Each lesson runs top to bottom in a fresh kernel (as nbmake runs it), with two
additions for the exercise tests:

* ``SUSPENSION_CHECK_LOG`` is set, so that every self-check records the value
  it expects (``suspension.exercises``);
* after every self-check cell a cell is inserted that runs that cell again as a
  student who typed the worked solution (the python blocks of the next
  ``<details>`` cell) in place of its ``answer = None`` line would run it: the
  names the cell itself defines are removed first, so a solution that uses
  them before the cell defines them fails as it would for the student. It runs
  in a copy of the namespace so that later cells see the lesson as it was.
  Inserted cells start with ``MARK``; the answer-leak test ignores them.

One execution serves both tests (a lesson takes 10-40 s). The executed copy is
written to ``build/executed/`` (ignored by git) for a reader who wants to look.
"""

from __future__ import annotations

import copy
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
SOLUTION_BLOCK = re.compile(r"```python\n(.*?)```", re.S)
MARK = "# worked solution of the exercise above, run against its self-check"


def source(cell) -> str:
    src = cell["source"]
    return "".join(src) if isinstance(src, list) else src


def is_inserted(cell) -> bool:
    return cell["cell_type"] == "code" and source(cell).startswith(MARK)


@dataclass(frozen=True)
class ExecutedLesson:
    path: Path            # source lesson
    notebook: dict        # the executed notebook with the inserted solution cells
    checks: tuple         # ({"expected": float, "rtol": float}, ...) in run order
    solutions: tuple      # per self-check cell of the lesson: the solution code run, or None


def with_solutions(nb):
    """A copy of ``nb`` with a solution cell after every self-check cell, and
    per self-check cell its exercise's solution code (None if it has none)."""
    import nbformat

    nb = copy.deepcopy(nb)
    cells, found = [], []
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
        code = with_answer_typed(source(cell), "\n".join(blocks))
        found.append(code)
        own = sorted(names_defined(source(cell)))
        cells.append(nbformat.v4.new_code_cell(
            f"{MARK}\n_ns = {{k: v for k, v in globals().items() if k not in {own!r}}}\n"
            f"exec(compile({code!r}, '<solution>', 'exec'), _ns)\ndel _ns"))
    nb.cells = cells
    return nb, tuple(found)


ANSWER_LINE = re.compile(r"\s*\w*answer\w*\s*=\s*None\b")


def with_answer_typed(cell_code: str, solution: str) -> str:
    """The self-check cell with the solution typed in place of its first answer
    line (and its other answer lines dropped: the solution sets them)."""
    out, typed = [], False
    for line in cell_code.splitlines():
        if ANSWER_LINE.match(line):
            if not typed:
                out.append(solution.rstrip("\n"))
                typed = True
            continue
        out.append(line)
    if not typed:
        raise ValueError(f"a self-check cell without an `answer = None` line:\n{cell_code}")
    return "\n".join(out)


def names_defined(code: str) -> set:
    """Names a cell binds at its top level (assignments, defs, imports, loops);
    not the local names inside its functions, lambdas and comprehensions."""
    import ast

    names = set()

    class TopLevel(ast.NodeVisitor):
        def visit_Name(self, node):
            if isinstance(node.ctx, ast.Store):
                names.add(node.id)

        def visit_FunctionDef(self, node):
            names.add(node.name)        # its body binds local names only

        visit_AsyncFunctionDef = visit_ClassDef = visit_FunctionDef

        def visit_Lambda(self, node):
            pass

        visit_ListComp = visit_SetComp = visit_DictComp = visit_GeneratorExp = visit_Lambda

        def visit_alias(self, node):
            names.add((node.asname or node.name).split(".")[0])

    TopLevel().visit(ast.parse(code))
    return names


@lru_cache(maxsize=None)
def executed(path: Path) -> ExecutedLesson:
    import nbclient
    import nbformat

    nb, solutions = with_solutions(nbformat.read(path, as_version=4))
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "checks.jsonl"
        log.touch()
        old = os.environ.get("SUSPENSION_CHECK_LOG")
        os.environ["SUSPENSION_CHECK_LOG"] = str(log)  # inherited by the kernel
        try:
            # A failing worked solution is reported by its test, not as a crash;
            # nbmake separately requires the lesson itself to run without error.
            nbclient.NotebookClient(nb, timeout=300, kernel_name="python3", allow_errors=True,
                                    resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
        finally:
            if old is None:
                del os.environ["SUSPENSION_CHECK_LOG"]
            else:
                os.environ["SUSPENSION_CHECK_LOG"] = old
        checks = tuple(json.loads(line) for line in log.read_text().splitlines() if line)
    EXECUTED.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, EXECUTED / path.name)
    return ExecutedLesson(path, nb, checks, solutions)
