"""The student edition and the nbgrader lab edition, built by the README's command.

One session fixture runs the README's editions command once. The slow part,
executing lessons, is three passes run side by side (the machine has two
cores; each pass is one kernel at a time): the student edition under nbmake,
and two nbgrader courses copied from build/lab/, one whose student submits
the source lessons (the worked solutions) and one whose student submits the
release untouched. Each course has its own gradebook, so the two autograde
runs never contend for one SQLite file.
"""

from __future__ import annotations

import ast
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from _readme import readme_command

ROOT = Path(__file__).resolve().parents[1]
LESSONS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
BUILD = ROOT / "build"
DETAILS = re.compile(r"<details>.*?</details>", re.S)
VERDICT = re.compile(r"^(No answer yet|Correct:|Not yet:|Your answer)", re.M)
sys.path.insert(0, str(ROOT))  # the editions package lives at the top of the repository, not in lib/


def _text(cell) -> str:
    src = cell["source"]
    return "".join(src) if isinstance(src, list) else src


def _env() -> dict:
    # nbgrader runs its environment's `alembic` by name: that bin folder goes first on PATH
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    return env


def _check_calls(path: Path) -> int:
    """How many self-checks a lesson runs (its top-level ``check(...)`` calls)."""
    nb = nbformat.read(path, as_version=4)
    return sum(1 for c in nb.cells if c.cell_type == "code" and "check(" in _text(c)
               for node in ast.parse(_text(c)).body
               if isinstance(node, ast.Expr) and isinstance(node.value, ast.Call)
               and getattr(node.value.func, "id", None) == "check")


@pytest.fixture(scope="session")
def built():
    """Run the README's editions command (its build step: the install steps before it are
    the test command's own, already done by whoever runs these tests)."""
    steps = readme_command("editions-command").split(" && ")
    install = readme_command("test-command").split(" && ")[:-1]
    assert steps[:-1] == install, f"the editions command should install as the test command does: {steps}"
    build = shlex.split(steps[-1])
    assert build[0] == ".venv/bin/python", f"the build step should run .venv/bin/python: {steps[-1]}"
    start = time.perf_counter()
    run = subprocess.run([sys.executable, *build[1:]], cwd=ROOT, env=_env(),
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, f"`{steps[-1]}` failed:\n{run.stdout}\n{run.stderr}"
    return {"seconds": time.perf_counter() - start, "output": run.stdout}


def _course_with_submission(tmp: Path, student: str, kind: str) -> Path:
    """A copy of build/lab whose ``student`` submitted every lesson's ``kind`` version."""
    course = tmp / f"lab-{student}"
    shutil.copytree(BUILD / "lab", course)
    for folder in (course / kind).iterdir():
        dest = course / "submitted" / student / folder.name
        dest.mkdir(parents=True)
        for nb in folder.glob("*.ipynb"):
            shutil.copy2(nb, dest / nb.name)
    return course


@pytest.fixture(scope="session")
def runs(built, tmp_path_factory):
    """The three execution passes, side by side; per pass its folder, exit code, log, seconds."""
    tmp = tmp_path_factory.mktemp("editions")
    student = tmp / "student"
    shutil.copytree(BUILD / "student" / "notebooks", student)
    jobs = {
        # --overwrite keeps the outputs in the copy, for the verdict test
        "student": (student, [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q",
                              "-o", "addopts=", "--nbmake", "--nbmake-timeout=300", "--overwrite",
                              str(student)]),
        "solutions": (_course_with_submission(tmp, "solutions", "source"),
                      [sys.executable, "-m", "nbgrader", "autograde", "*"]),
        "unanswered": (_course_with_submission(tmp, "unanswered", "release"),
                       [sys.executable, "-m", "nbgrader", "autograde", "*"]),
    }
    started, procs = time.perf_counter(), {}
    for name, (cwd, cmd) in jobs.items():
        log = open(tmp / f"{name}.log", "w")
        procs[name] = (subprocess.Popen(cmd, cwd=cwd, env=_env(), stdout=log, stderr=subprocess.STDOUT),
                       log, time.perf_counter())
    out = {}
    for name, (proc, log, t0) in procs.items():
        rc = proc.wait(timeout=1800)
        log.close()
        out[name] = {"folder": jobs[name][0], "rc": rc, "seconds": time.perf_counter() - t0,
                     "log": (tmp / f"{name}.log").read_text()}
    out["wall_seconds"] = time.perf_counter() - started
    (BUILD / "editions-test-timing.json").write_text(json.dumps(
        {"build": built["seconds"], "wall": out["wall_seconds"],
         **{k: out[k]["seconds"] for k in jobs}}, indent=1))
    return out


def test_editions_command_builds_every_lesson(built):
    for path in LESSONS:
        assert (BUILD / "student" / "notebooks" / path.name).is_file(), f"student edition lacks {path.name}"
        for kind in ("source", "release"):
            assert (BUILD / "lab" / kind / path.stem / path.name).is_file(), f"lab {kind} lacks {path.name}"
            assert (BUILD / "lab" / kind / path.stem / "notation.md").is_file()
    assert (BUILD / "student" / "notebooks" / "notation.md").is_file()
    assert (BUILD / "lab" / "nbgrader_config.py").is_file()
    # the student edition installs on its own: library, data and pins beside the lessons
    for name in ("environment.txt", "pyproject.toml", "lib/suspension/__init__.py", "README.md"):
        assert (BUILD / "student" / name).is_file(), f"student edition lacks {name}"
    assert sorted(p.name for p in (BUILD / "student" / "data").iterdir()) == \
        sorted(p.name for p in (ROOT / "data").iterdir())


def _distinctive_solution_lines(path: Path) -> list[list[str]]:
    """Per worked solution (<details> block) of the lesson, its lines of at least 20
    characters that occur nowhere else in the lesson."""
    texts = [_text(c) for c in nbformat.read(path, as_version=4).cells]
    rest = "\n".join(DETAILS.sub("", t) for t in texts)
    return [[ln.strip() for ln in block.splitlines() if len(ln.strip()) >= 20 and ln.strip() not in rest]
            for t in texts for block in DETAILS.findall(t)]


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.name)
def test_student_edition_and_lab_release_contain_no_solution_text(built, path):
    per_solution = _distinctive_solution_lines(path)
    assert len(per_solution) >= 3 and all(per_solution), \
        f"{path.name}: every worked solution needs a distinctive line to look for"
    for edition in (BUILD / "student" / "notebooks" / path.name,
                    BUILD / "lab" / "release" / path.stem / path.name):
        text = "\n".join(_text(c) for c in nbformat.read(edition, as_version=4).cells)
        assert "<details>" not in text
        shown = [ln for lines in per_solution for ln in lines if ln in text]
        assert not shown, f"{edition.relative_to(BUILD)} shows worked-solution lines: {shown}"


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.name)
def test_student_edition_keeps_every_code_cell_and_self_check(built, path):
    source = [_text(c) for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"]
    student = nbformat.read(BUILD / "student" / "notebooks" / path.name, as_version=4)
    assert [_text(c) for c in student.cells if c.cell_type == "code"] == source


def test_student_edition_runs_under_nbmake_and_every_check_says_no_answer_yet(runs):
    run = runs["student"]
    assert run["rc"] == 0, f"nbmake failed on the student edition:\n{run['log'][-3000:]}"
    for path in LESSONS:
        nb = nbformat.read(run["folder"] / path.name, as_version=4)
        printed = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code"
                          for o in c.outputs if o.get("output_type") == "stream")
        verdicts = VERDICT.findall(printed)
        assert len(verdicts) == _check_calls(path) >= 3, f"{path.name}: verdicts {verdicts}"
        assert set(verdicts) == {"No answer yet"}, f"{path.name}: verdicts {verdicts}"


def _grades(course: Path, student: str) -> dict:
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        return {path.stem: (gb.find_submission(path.stem, student).score,
                            gb.find_submission(path.stem, student).max_score) for path in LESSONS}


def _errors(course: Path, student: str, path: Path) -> list:
    nb = nbformat.read(course / "autograded" / student / path.stem / path.name, as_version=4)
    return [(c.metadata.get("nbgrader", {}).get("grade_id"), o.get("ename"), o.get("evalue"))
            for c in nb.cells if c.cell_type == "code" for o in c.outputs
            if o.get("output_type") == "error"]


def test_lab_source_lessons_autograde_to_full_marks(runs):
    run = runs["solutions"]
    assert run["rc"] == 0, f"nbgrader autograde failed:\n{run['log'][-3000:]}"
    grades = _grades(run["folder"], "solutions")
    for path in LESSONS:
        score, most = grades[path.stem]
        assert most == _check_calls(path), f"{path.name}: {most} points, one per self-check expected"
        assert score == most, f"{path.name}: the worked solutions score {score} of {most}"
        assert _errors(run["folder"], "solutions", path) == [], path.name


def test_unanswered_release_autogrades_to_zero_without_errors(runs):
    run = runs["unanswered"]
    assert run["rc"] == 0, f"nbgrader autograde failed:\n{run['log'][-3000:]}"
    grades = _grades(run["folder"], "unanswered")
    for path in LESSONS:
        score, most = grades[path.stem]
        assert (score, most) == (0, _check_calls(path)), f"{path.name}: scored {score} of {most}"
        # only the hidden tests fail, each by its assertion: no lesson cell raises
        errors = _errors(run["folder"], "unanswered", path)
        assert len(errors) == most and all(
            gid.startswith("exercise-") and "-test-" in gid and name == "AssertionError"
            for gid, name, _ in errors), f"{path.name}: {errors}"


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.name)
def test_release_contains_none_of_the_hidden_tests(built, path):
    def tests(kind):
        nb = nbformat.read(BUILD / "lab" / kind / path.stem / path.name, as_version=4)
        return {c.metadata["nbgrader"]["grade_id"]: _text(c) for c in nb.cells
                if c.metadata.get("nbgrader", {}).get("grade")}

    source, release = tests("source"), tests("release")
    assert list(release) == list(source) and len(source) == _check_calls(path)
    whole = (BUILD / "lab" / "release" / path.stem / path.name).read_text(encoding="utf-8")
    for grade_id, text in source.items():
        hidden = re.search(r"### BEGIN HIDDEN TESTS\n(.*?)### END HIDDEN TESTS", text, re.S)
        assert hidden and "assert " in hidden.group(1), f"{grade_id}: no hidden test in the source"
        asserted = next(ln for ln in hidden.group(1).splitlines() if ln.startswith("assert "))
        assert asserted not in whole and asserted not in release[grade_id]
    for marker in ("BEGIN HIDDEN TESTS", "BEGIN SOLUTION", "_grading"):
        assert marker not in whole, f"{path.name}: the release contains {marker!r}"


def _toy_lesson():
    md, code = nbformat.v4.new_markdown_cell, nbformat.v4.new_code_cell
    return nbformat.v4.new_notebook(cells=[
        md("# Lesson 99: toy\n\n## Summary\n\ntext\n\n## Exercises\n\n### Exercise 1: a square"),
        code("answer = None  # the square of x0 [m^2]\nx0 = 2.0\n"
             "check(answer, expected=x0**2, rtol=0.01, unit=\"m^2\")"),
        md("<details><summary>Solution</summary>\n\n```python\nanswer = x0 * x0\n```\n"
           "Squares grow fast.\n</details>\n\n### Exercise 2: next"),
    ])


def _run_lab_cells(nb, answer_code=None):
    """Execute the toy lab notebook's code cells; ``answer_code`` replaces the answer cell."""
    from suspension.exercises import check

    ns = {"check": check}
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        grade_id = cell.metadata["nbgrader"]["grade_id"]
        is_answer = re.fullmatch(r"exercise-\d+-answer", grade_id)
        exec(answer_code if answer_code is not None and is_answer else cell.source, ns)
    return ns


def test_lab_conversion_of_a_toy_lesson_grades_right_and_wrong_answers(capsys):
    from editions.lab import lab_notebook
    from editions.student import student_notebook

    student = student_notebook(_toy_lesson())
    assert "Squares grow fast" not in str(student) and "### Exercise 2: next" in student.cells[2].source
    lab = lab_notebook(_toy_lesson())
    kinds = [c.metadata["nbgrader"]["grade_id"] for c in lab.cells if c.cell_type == "code"]
    assert kinds == ["exercise-1-given", "exercise-1-answer", "exercise-1-self-check",
                     "exercise-1-test-answer"]
    _run_lab_cells(lab)                                     # the worked solution passes
    _run_lab_cells(lab, "answer = 4.03")                    # inside the lesson's 1 %
    for wrong in ("answer = 4.05", "answer = None", "answer = 1.0\nx0 = 1.0"):  # last: tampering
        with pytest.raises(AssertionError, match="Exercise 1: `answer`"):
            _run_lab_cells(lab, wrong)
    capsys.readouterr()


def test_a_lesson_whose_exercise_breaks_the_layout_is_named():
    from editions.lessons import LayoutError, exercises

    nb = _toy_lesson()
    nb.cells[2].source = "no worked solution here"
    with pytest.raises(LayoutError, match=r"toy.ipynb cell 1: Exercise 1 has no <details>"):
        exercises(nb, "toy.ipynb")
    nb = _toy_lesson()
    nb.cells[1].source = "answer = None\nx0 = answer\ncheck(answer, expected=4.0)"
    with pytest.raises(LayoutError, match="given code uses the answer"):
        exercises(nb, "toy.ipynb")
