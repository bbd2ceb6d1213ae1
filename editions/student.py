"""Student edition: every lesson without its worked solutions, self-checks kept.

The edition is a course folder a student can install and open on its own::

    build/student/
        README.md            how to install and open it
        environment.txt      the course's pins (the same as the repository's)
        pyproject.toml lib/  the course library the lessons import
        data/                the parameter sets the library reads
        notebooks/           NN-*.ipynb without <details> blocks, and notation.md

The lessons' markdown loses its ``<details>`` blocks (the worked solutions:
their prose and their code, the only place a lesson keeps solution code); a
markdown cell left empty is dropped. Code cells, the self-checks among them,
are kept as they are, so every exercise still prints its verdict.
"""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import nbformat

from .lessons import ROOT, exercises, lessons, solutions_removed, source, with_edition_note

NOTE = ("Student edition: the worked solutions are not included. Each self-check still tells "
        "you whether your answer is right.")
COPIED = ("lib/suspension", "data", "pyproject.toml", "environment.txt")
README = """# Passive Suspension Dynamics, in Jupyter: student edition

The course's lessons with the exercises' worked solutions left out. Every exercise's
self-check still tells you whether your answer is right. Generated from the course
repository (`python -m editions`); do not edit it, edit the lessons there.

Install and open (Python 3.11):

```bash
python3 -m venv .venv && .venv/bin/pip install -r environment.txt && .venv/bin/jupyter lab notebooks/
```

The symbols and units of every lesson: `notebooks/notation.md`.
"""


def student_notebook(nb, name: str = "lesson"):
    """A copy of lesson ``nb`` without worked solutions (checks that it has them)."""
    exercises(nb, name)  # a lesson whose exercises break the layout stops the build here
    nb = copy.deepcopy(nb)
    cells = []
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            text = with_edition_note(solutions_removed(source(cell)), NOTE)
            if not text.strip():
                continue
            cell.source = text
        cells.append(cell)
    nb.cells = cells
    return nb


def _ignore(_folder, names):
    return [n for n in names if n in ("__pycache__", ".ipynb_checkpoints") or n.endswith(".egg-info")]


def build_student(out: Path, root: Path = ROOT) -> list[Path]:
    """Write the student edition to ``out`` (replacing it); returns the notebooks written."""
    if out.exists():
        shutil.rmtree(out)
    (out / "notebooks").mkdir(parents=True)
    for name in COPIED:
        src, dest = root / name, out / name
        if src.is_dir():
            shutil.copytree(src, dest, ignore=_ignore)
        else:
            shutil.copy2(src, dest)
    shutil.copy2(root / "notebooks" / "notation.md", out / "notebooks" / "notation.md")
    (out / "README.md").write_text(README, encoding="utf-8")
    written = []
    for path in lessons(root / "notebooks"):
        nb = student_notebook(nbformat.read(path, as_version=4), path.name)
        dest = out / "notebooks" / path.name
        nbformat.write(nb, dest)
        written.append(dest)
    return written
