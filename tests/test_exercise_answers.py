"""Exercises test: no exercise's answer is shown before the exercise asks for it.

Every lesson is executed once (``_executed``); each self-check there records
the value it expects. For the n-th check, every number a student reads in the
lesson before that check's cell (markdown, code comments and printed outputs,
earlier solutions included) is compared with the expected value, also after
the unit changes a student makes without thinking (milli, kilo, micro, mega,
percent). A number within the check's own tolerance is a leak: the student
could copy it instead of working it out. Numeric literals in code are the
inputs of a computation, not its results, and are not searched; neither is
the plain-text stand-in of a figure or a widget, which the student never sees.
"""

from __future__ import annotations

import html
import re

import pytest

from _executed import LESSONS, executed, is_inserted

VERDICT = re.compile(r"^(No answer yet|Correct:|Not yet:|Your answer)", re.M)
# A number not glued to a name (x0, Ex1, H2 and 1e-3's exponent are not numbers).
NUMBER = re.compile(r"(?<![\w.^])[-+\u2212]?(?:\d{1,3}(?:,\d{3})+(?!\d)|\d+)(?:\.\d+)?(?:[eE][-+]?\d+)?")
SCALES = {"": 1.0, "x1e3": 1e3, "x1e-3": 1e-3, "x1e6": 1e6, "x1e-6": 1e-6,
          "percent": 1e-2, "x100": 1e2}
# Outputs a student sees as a picture or a control, not as their text stand-in.
RICH = ("image/png", "image/svg+xml", "image/jpeg", "application/vnd.jupyter.widget-view+json")


def _source(cell) -> str:
    src = cell["source"]
    return "".join(src) if isinstance(src, list) else src


def _visible_text(cell) -> str:
    """What a student reads in a cell: its source and its text outputs."""
    if cell["cell_type"] != "code":
        return _source(cell)
    parts = [m.group(0) for m in re.finditer(r"#[^\n]*", _source(cell))]  # comments
    for out in cell.get("outputs", []):
        if out.get("output_type") == "stream":
            parts.append(out.get("text", ""))
        data = out.get("data", {})
        if any(kind in data for kind in RICH):
            continue
        for kind in ("text/plain", "text/markdown", "text/latex"):
            if kind in data:
                parts.append("".join(data[kind]))
        if "text/html" in data and "text/plain" not in data:
            page = "".join(data["text/html"])
            page = re.sub(r"<(script|style)\b.*?</\1>", " ", page, flags=re.S | re.I)
            page = re.sub(r"data:[\w/+.-]+;base64,[A-Za-z0-9+/=]+", " ", page)
            parts.append(html.unescape(re.sub(r"<[^>]+>", " ", page)))
    return "\n".join(parts)


def _numbers(text: str):
    for m in NUMBER.finditer(text):
        token = m.group(0).replace("\u2212", "-").replace(",", "")
        try:
            yield abs(float(token)), m
        except ValueError:
            continue


def _check_cells(cells):
    """Index of the cell holding each verdict, in order."""
    where = []
    for i, cell in enumerate(cells):
        for out in cell.get("outputs", []):
            if out.get("output_type") == "stream":
                where += [i] * len(VERDICT.findall(out.get("text", "")))
    return where


def _exercise_title(cells, index) -> str:
    for cell in reversed(cells[:index + 1]):
        if cell["cell_type"] == "markdown":
            m = re.search(r"^#+\s*(Exercise[^\n]*)", _source(cell), re.M)
            if m:
                return m.group(1)
    return "(no exercise heading)"


def leaks(cells, checks):
    """``[(exercise, expected, rtol, cell, scale, context)]`` for every leak."""
    where = _check_cells(cells)
    assert len(where) == len(checks), (
        f"{len(checks)} self-checks ran but {len(where)} verdicts were printed")
    found = []
    texts = [_visible_text(c) for c in cells]
    for check, index in zip(checks, where):
        expected, rtol = abs(check["expected"]), check["rtol"]
        if expected == 0 or is_inserted(cells[index]):
            continue  # a worked solution's own check (inserted by the test) is not an exercise
        for j in range(index):
            if is_inserted(cells[j]):
                continue
            for value, m in _numbers(texts[j]):
                for scale_name, scale in SCALES.items():
                    if abs(value * scale - expected) <= rtol * expected:
                        a, b = max(m.start() - 60, 0), m.end() + 40
                        found.append((_exercise_title(cells, index), check["expected"], rtol, j,
                                      scale_name, texts[j][a:b].replace("\n", " ")))
                        break
    return found


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.name)
def test_no_exercise_answer_appears_before_its_exercise(path):
    lesson = executed(path)
    cells = lesson.notebook["cells"]
    # The run allows errors (so that a failing worked solution is reported by its
    # own test); an error in the lesson's own cells must still fail here.
    broken = [(i, o.get("ename"), o.get("evalue")) for i, c in enumerate(cells)
              if c["cell_type"] == "code" and not is_inserted(c)
              for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not broken, f"{path.name}: cells that raised: {broken}"
    assert len(lesson.checks) >= 3, "a lesson has at least three self-checks"
    found = leaks(cells, lesson.checks)
    assert not found, f"{path.name}: answers shown before their exercise:\n" + "\n".join(
        f"  {ex}: expects {exp:.6g} (rtol {rtol:g}); cell {j} shows {scale or 'it'}: ...{ctx}..."
        for ex, exp, rtol, j, scale, ctx in found)


def test_the_leak_finder_finds_a_leak_and_passes_a_clean_lesson():
    def md(text):
        return {"cell_type": "markdown", "source": text}

    def code(src, printed):
        return {"cell_type": "code", "source": src,
                "outputs": [{"output_type": "stream", "name": "stdout", "text": printed}]}

    checks = [{"expected": 1648.2, "rtol": 0.01}]
    leaking = [md("# Lesson"), code("print(b)", "zeta = 0.3: b = 1,648 N s/m\n"),
               md("### Exercise 1"), code("check(answer, b)", "No answer yet: ...\n")]
    found = leaks(leaking, checks)
    assert len(found) == 1 and found[0][0] == "Exercise 1" and found[0][3] == 1
    in_km = [md("a damping of 1.65 kN s/m"), code("check(answer, b)", "No answer yet\n")]
    assert leaks(in_km, checks)[0][4] == "x1e3"
    clean = [md("a damping of 1200 N s/m; x1648 is a name"),
             code("check(answer, b)", "No answer yet\n")]
    assert leaks(clean, checks) == []
    # A later solution is not a leak; a mismatch of checks and verdicts is an error.
    after = clean + [md("<details>b = 1648 N s/m</details>")]
    assert leaks(after, checks) == []
    with pytest.raises(AssertionError, match="2 self-checks ran but 1 verdicts"):
        leaks(clean, checks * 2)


def test_the_leak_finder_reads_comments_and_outputs_not_code_literals():
    checks = [{"expected": 0.2658, "rtol": 0.01}]
    cells = [{"cell_type": "code", "source": "plt.plot(x, y, lw=0.2658)\n# zeta 0.266 here",
              "outputs": [{"output_type": "display_data",
                           "data": {"image/png": "...", "text/plain": "<Figure 0.2658>"}}]},
             {"cell_type": "code", "source": "check(answer, zeta)",
              "outputs": [{"output_type": "stream", "text": "No answer yet\n"}]}]
    found = leaks(cells, checks)
    assert len(found) == 1 and "zeta 0.266" in found[0][5]
    cells[0]["source"] = "plt.plot(x, y, lw=0.2658)"
    assert leaks(cells, checks) == []


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.name)
def test_worked_solutions_pass_their_own_self_checks(path):
    """Every exercise's worked solution, run as a student would paste it, gets "Correct"."""
    lesson = executed(path)
    missing = [i + 1 for i, code in enumerate(lesson.solutions) if code is None]
    assert not missing, (f"{path.name}: self-checks number {missing} have no runnable worked "
                         "solution (a ```python block setting `answer` in the next <details>)")
    verdicts = []
    for cell in lesson.notebook.cells:
        if is_inserted(cell):
            text = "".join(o.get("text", "") for o in cell.outputs if o.get("output_type") == "stream")
            errors = [o for o in cell.outputs if o.get("output_type") == "error"]
            verdicts.append("error: " + errors[0]["evalue"] if errors else text.strip())
    assert len(verdicts) == len(lesson.solutions)
    wrong = [(i + 1, v) for i, v in enumerate(verdicts) if not v.startswith("Correct")]
    assert not wrong, f"{path.name}: worked solutions that fail their own check: {wrong}"


def test_the_leak_finder_skips_the_worked_solutions_the_test_inserts():
    from _executed import MARK

    checks = [{"expected": 0.2658, "rtol": 0.01}, {"expected": 0.2658, "rtol": 0.01}]
    cells = [{"cell_type": "code", "source": "check(answer, zeta)",
              "outputs": [{"output_type": "stream", "text": "No answer yet\n"}]},
             {"cell_type": "code", "source": MARK + "\n...",
              "outputs": [{"output_type": "stream", "text": "0.2658\nCorrect: 0.2658.\n"}]}]
    assert leaks(cells, checks) == []
