"""The student edition and the nbgrader lab edition, built by the README's command.

The build and the autograde passes run in the background from the end of
collection on (``_editions``): nbgrader autogrades each notebook that must be
graded once, in two courses side by side, and the toy class of three students
is graded from those same submissions. The student edition is not executed
again: its code cells and kernel are the lesson's (asserted here), so nbmake's
one run of the lesson (``_executed``) is its run, whose outputs its verdict
test reads.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import nbformat
import pytest

import _editions
from _editions import CLASS, CLASS_STUDENTS, PARTLY
from _executed import PLAIN, nbmake_run

pytestmark = pytest.mark.editions

ROOT = Path(__file__).resolve().parents[1]
LESSONS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
BUILD = ROOT / "build"
DETAILS = re.compile(r"<details>.*?</details>", re.S)
VERDICT = re.compile(r"^(No answer yet|Correct:|Not yet:|Your answer)", re.M)
sys.path.insert(0, str(ROOT))  # the editions package lives at the top of the repository, not in lib/


def _text(cell) -> str:
    src = cell["source"]
    return "".join(src) if isinstance(src, list) else src


def _check_calls(path: Path) -> int:
    """How many self-checks a lesson runs (its top-level ``check(...)`` calls)."""
    nb = nbformat.read(path, as_version=4)
    return sum(1 for c in nb.cells if c.cell_type == "code" and "check(" in _text(c)
               for node in ast.parse(_text(c)).body
               if isinstance(node, ast.Expr) and isinstance(node.value, ast.Call)
               and getattr(node.value.func, "id", None) == "check")


@pytest.fixture(scope="session")
def built():
    """The README's editions command (its build step: the install steps before it are
    the test command's own, already done by whoever runs these tests)."""
    build = _editions.built()
    assert build["steps"][:-1] == build["install"], \
        f"the editions command should install as the test command does: {build['steps']}"
    assert build["argv"][0] == ".venv/bin/python", \
        f"the build step should run .venv/bin/python: {build['build_step']}"
    assert build["returncode"] == 0, f"`{build['build_step']}` failed:\n{build['output']}"
    return {"seconds": build["seconds"], "output": build["output"]}


@pytest.fixture(scope="session")
def runs(built):
    """The two autograde passes; per pass its course folder, exit code, log, seconds."""
    return _editions.autograded()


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
        sorted(p.name for p in (ROOT / "data").iterdir() if p.name != "__pycache__")   # a local cache is not data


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


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.name)
def test_student_edition_runs_under_nbmake_and_every_check_says_no_answer_yet(built, lesson_runs, path):
    """The student edition's notebook is the lesson's program: the same notebook metadata
    (kernel), the same code cells with the same metadata, in order. Its run under nbmake
    is therefore the lesson's (``_executed``): it must pass, and every self-check print
    "No answer yet"."""
    lesson = nbformat.read(path, as_version=4)
    student = nbformat.read(BUILD / "student" / "notebooks" / path.name, as_version=4)
    assert student.metadata == lesson.metadata, f"{path.name}: the student edition's metadata differs"
    code = lambda nb: [(c.source, c.metadata) for c in nb.cells if c.cell_type == "code"]  # noqa: E731
    assert code(student) == code(lesson), f"{path.name}: the student edition's code cells differ"
    run = nbmake_run(path)
    assert run.returncode == 0, f"nbmake failed on {path.name}:\n{run.output[-3000:]}"
    ran = nbformat.read(PLAIN / path.name, as_version=4)
    assert [c.source for c in ran.cells if c.cell_type == "code"] == [s for s, _ in code(student)]
    printed = "".join(o.get("text", "") for c in ran.cells if c.cell_type == "code"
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


def test_a_toy_class_is_graded_per_student_and_per_exercise(runs):
    """Three students, lessons 01 and 02, through `nbgrader autograde` and `generate_feedback`:
    the worked solutions earn every point, the untouched release none, and the partly right
    student exactly the points of the answers PARTLY gives right (a wrong shortcut, a flipped
    damper sign in a derivation and a missing answer earn nothing). The partly right student
    and the one who answered nothing are graded in one course, side by side (_editions)."""
    from nbgrader.api import Gradebook

    for name in {course for course, _ in CLASS_STUDENTS.values()}:
        assert runs[name]["rc"] == 0, f"{name}: autograde or feedback failed:\n{runs[name]['log'][-3000:]}"
    for student, (name, submitted_as) in CLASS_STUDENTS.items():
        course = runs[name]["folder"]
        with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
            for assignment in CLASS:
                nb = nbformat.read(course / "source" / assignment / f"{assignment}.ipynb", as_version=4)
                tests = [c.metadata["nbgrader"]["grade_id"] for c in nb.cells
                         if c.metadata.get("nbgrader", {}).get("grade")]
                assert len(tests) >= 2, assignment
                for test in tests:
                    number = re.fullmatch(r"exercise-(\d+)-test-\w+", test).group(1)
                    grade = gb.find_grade(test, assignment, assignment, submitted_as)
                    plan = PARTLY[assignment].get(number)
                    earns = student == "right" or (student == "partly" and plan == "right")
                    assert grade.score == (1 if earns else 0), (
                        f"{student}, {assignment} {test}: {grade.score} points")
                feedback = course / "feedback" / submitted_as / assignment / f"{assignment}.html"
                assert feedback.is_file(), f"no feedback for {student}, {assignment}"
                score = gb.find_submission(assignment, submitted_as).score
                text = feedback.read_text(encoding="utf-8")
                assert f"Score: {score:g}" in text or f"{score:g} / " in text, (student, assignment)


def _visible_code(nb) -> list[str]:
    return [_text(c) for c in nb.cells if c.cell_type == "code"]


def _check_calls_named_only(code: str) -> list[str]:
    """The check(...) calls of a cell that do more than name their answer and exercise."""
    from IPython.core.inputtransformer2 import TransformerManager

    bad = []
    for node in ast.walk(ast.parse(TransformerManager().transform_cell(code))):  # %magics too
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "check":
            literal = (len(node.args) == 2 and isinstance(node.args[0], ast.Name)
                       and isinstance(node.args[1], ast.Constant) and isinstance(node.args[1].value, str)
                       and all(isinstance(k.value, ast.Constant) and k.arg in ("rtol", "unit", "hint")
                               for k in node.keywords))
            if not literal:
                bad.append(ast.unparse(node))
    return bad


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.name)
def test_no_cell_a_student_sees_computes_or_states_an_answer(built, path):
    """In the lesson, the student edition and the lab release, a self-check names its exercise:
    no `expected=`, no argument but the answer, the id and literal rtol/unit/hint."""
    editions = {"lesson": path, "student edition": BUILD / "student" / "notebooks" / path.name,
                "lab release": BUILD / "lab" / "release" / path.stem / path.name}
    for edition, file in editions.items():
        for i, code in enumerate(_visible_code(nbformat.read(file, as_version=4))):
            assert "expected=" not in code.replace(" ", ""), f"{edition} code cell {i}: expected="
            assert not _check_calls_named_only(code), f"{edition} code cell {i}: {_check_calls_named_only(code)}"


def _printed_forms(value: float) -> set[str]:
    """How a number is written with 3 to 6 significant digits, at the unit scales a student
    converts without thinking."""
    import numpy as np

    forms = set()
    for scale in (1.0, 1e3, 1e-3, 1e6, 1e-6, 100.0):
        v = abs(value) * scale
        for digits in range(3, 7):
            forms.add(f"{v:.{digits}g}")
            forms.add(np.format_float_positional(v, precision=digits, unique=False, fractional=False,
                                                 trim="-"))
    def significant(form: str) -> int:
        # "1200" is 12.04 rounded to 3 digits, and also any round number: its zeros do not count
        digits = form.split("e")[0].replace(".", "") if "." in form else form.split("e")[0].rstrip("0")
        return sum(ch.isdigit() for ch in digits.lstrip("0"))

    return {f for f in forms if significant(f) >= 3}


def _answers_in(folders, values) -> list[str]:
    """Every place in the files under ``folders`` where a numeric answer of ``values``
    is written (see the test below)."""
    forms = {}   # printed form -> the exercises whose answer it is
    for ex, v in values.items():
        if v["kind"] == "number":
            for form in _printed_forms(v["value"]):
                forms.setdefault(form, []).append(ex)
    # A number not glued to a name or to more digits (a cell id "ec5a4360", a format "20.3f",
    # a version "sympy==1.14.0"). One pattern for all forms, longest first: at any place at
    # most one form can end on such a boundary (a shorter one would be glued to the rest),
    # so one pass finds what a pass per exercise would, 30 times faster.
    pattern = re.compile(r"(?<![\w.])(?:" + "|".join(
        re.escape(f) for f in sorted(forms, key=len, reverse=True)) + r")(?!\w|\.\d)")
    hits = []
    for folder in folders:
        files = [f for f in folder.rglob("*") if f.is_file()]
        assert files, folder
        for file in files:
            text = file.read_text(encoding="utf-8", errors="replace")
            for m in pattern.finditer(text):
                hits += [f"{file.relative_to(folder.parent)}: {ex} as {m.group(0)!r}: "
                         f"...{text[max(m.start() - 50, 0):m.end() + 30]!r}..."
                         for ex in forms[m.group(0)]]
    return hits


def test_the_answer_search_finds_an_answer_in_any_form(tmp_path):
    values = {"98.1": {"kind": "number", "value": 0.0436123, "rtol": 0.01, "unit": "m"},
              "98.2": {"kind": "number", "value": 43.6123, "rtol": 0.01, "unit": "mm"}}
    folder = tmp_path / "edition"
    folder.mkdir()
    (folder / "a.md").write_text("A = 43.6 mm, or 0.0436 m; cell id ec43.61x, format 43.6f\n")
    (folder / "b.py").write_text("x = 4.36e-05  # km\ny = 4361.2  # percent\n")
    hits = _answers_in([folder], values)
    assert any("98.1 as '0.0436'" in h for h in hits) and any("98.2 as '43.6'" in h for h in hits)
    assert any("98.1 as '4.36e-05'" in h for h in hits) and any("98.2 as '4361.2'" in h for h in hits)
    # The two answers are the same length in m and mm: 43.6, 0.0436 and 4.36e-05 name both
    # exercises, 4361.2 (percent) only 98.2; nothing in "ec43.61x" or "43.6f".
    assert len(hits) == 7, hits


def test_no_file_of_the_student_edition_or_the_lab_release_holds_an_answer(built):
    """Every file of build/student and build/lab/release (lessons, library, data, key) is
    searched for every numeric answer of the answer values, as printed with 3 to 6
    significant digits and scaled by 1e3, 1e-3, 1e6, 1e-6 and 100; the values file and the
    graded lab's source are the only places they may be."""
    from suspension import _answer_key

    values = _answer_key.unseal((ROOT / "editions" / "answer_values.txt").read_text(encoding="ascii"))
    assert sum(v["kind"] == "number" for v in values.values()) >= 30
    hits = _answers_in([BUILD / "student", BUILD / "lab" / "release"], values)
    assert not hits, f"{len(hits)} answers found:\n" + "\n".join(hits[:40])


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


TOY_VALUES = {"99.1": {"kind": "number", "value": 4.0, "rtol": 0.01, "unit": "m^2"}}


def _toy_lesson():
    md, code = nbformat.v4.new_markdown_cell, nbformat.v4.new_code_cell
    return nbformat.v4.new_notebook(cells=[
        md("# Lesson 99: toy\n\n## Summary\n\ntext\n\n## Exercises\n\n### Exercise 1: a square"),
        code("answer = None  # the square of x0 [m^2]\nx0 = 2.0\n"
             "check(answer, \"99.1\", rtol=0.01, unit=\"m^2\")"),
        md("<details><summary>Solution</summary>\n\n```python\nanswer = x0 * x0\n```\n"
           "Squares grow fast.\n</details>\n\n### Exercise 2: next"),
    ])


@pytest.fixture
def toy_key(tmp_path, monkeypatch):
    """A verdict key holding the toy lesson's exercise, in place of the course's."""
    from suspension import _answer_key

    key = {ex: _answer_key.number_entry(ex, v["value"], v["rtol"], v["unit"]) for ex, v in TOY_VALUES.items()}
    path = tmp_path / "toy_key.txt"
    path.write_text(_answer_key.seal(key), encoding="ascii")
    monkeypatch.setenv("SUSPENSION_ANSWER_KEY", str(path))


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


def test_lab_conversion_of_a_toy_lesson_grades_right_and_wrong_answers(capsys, toy_key):
    from editions.lab import lab_notebook
    from editions.student import student_notebook

    student = student_notebook(_toy_lesson())
    assert "Squares grow fast" not in str(student) and "### Exercise 2: next" in student.cells[2].source
    lab = lab_notebook(_toy_lesson(), values=TOY_VALUES)
    kinds = [c.metadata["nbgrader"]["grade_id"] for c in lab.cells if c.cell_type == "code"]
    assert kinds == ["exercise-1-given", "exercise-1-answer", "exercise-1-self-check",
                     "exercise-1-test-answer"]
    _run_lab_cells(lab)                                     # the worked solution passes
    _run_lab_cells(lab, "answer = 4.03")                    # inside the lesson's 1 %
    for wrong in ("answer = 4.05", "answer = None", "answer = 1.0\nx0 = 1.0"):  # last: tampering
        with pytest.raises(AssertionError, match="Exercise 99.1: `answer`"):
            _run_lab_cells(lab, wrong)
    capsys.readouterr()


def test_a_lesson_whose_exercise_breaks_the_layout_is_named():
    from editions.lessons import LayoutError, exercises

    nb = _toy_lesson()
    nb.cells[2].source = "no worked solution here"
    with pytest.raises(LayoutError, match=r"toy.ipynb cell 1: Exercise 1 has no <details>"):
        exercises(nb, "toy.ipynb")
    nb = _toy_lesson()
    nb.cells[1].source = "answer = None\nx0 = answer\ncheck(answer, \"99.1\", rtol=0.01)"
    with pytest.raises(LayoutError, match="given code uses the answer"):
        exercises(nb, "toy.ipynb")
    for computed in ("check(answer, expected=4.0)", "check(answer, \"99.1\", expected=4.0)",
                     "check(answer, 2.0 ** 2)"):
        nb.cells[1].source = "answer = None\n" + computed
        with pytest.raises(LayoutError, match="names its exercise and nothing else"):
            exercises(nb, "99-toy.ipynb")
    nb.cells[1].source = "answer = None\ncheck(answer, \"99.2\", rtol=0.01)"
    with pytest.raises(LayoutError, match="names exercise '99.2', not 1 of this lesson"):
        exercises(nb, "99-toy.ipynb")
