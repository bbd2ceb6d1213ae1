"""One notation for the whole course (notebooks/notation.md).

The formulas of every lesson are searched for the symbols the notation page
retired: the report's k for the radius of gyration, a and b or l_1, l_2 for
lever arms, x for the one-mass coordinate, C_df and C_dr for the half-car
dampers, F_u for the road-input matrix and H_f, H_r for road heights. Their
code names (``HalfCar(a=..., b=...)``, ``Cdf``, ``Hf``) stay, in code.
"""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LESSONS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
RETIRED = {
    r"\bl_\{?[12]\}?": "lever arms are l_f and l_r",
    r"\bC_\{?d[fr]\}?": "half-car dampers are b_sf and b_sr",
    r"\bF_\{?u\}?(?![a-z])": "road-input matrices are F_r and F_rdot (u means unsprung)",
    r"\bH_\{?[fr]\}?\b": "road heights are Z_rf and Z_rr",
    r"\bM\s*k\^\{?2": "the radius of gyration is r_g (I = M r_g^2)",
    r"\\ddot\{?x\}?|\\dot\{?x\}?|\bx_\{?0\}?\b|\bx\(t\)": "the one-mass coordinate is z",
}


def _math(text):
    return re.findall(r"\$\$.*?\$\$|\$[^$\n]+\$", text, flags=re.S)


@pytest.mark.parametrize("path", LESSONS, ids=lambda p: p.name)
def test_formulas_use_the_course_notation(path):
    bad = []
    for i, cell in enumerate(json.loads(path.read_text(encoding="utf-8"))["cells"]):
        if cell["cell_type"] != "markdown":
            continue
        text = "".join(cell["source"])
        text = "\n".join(ln for ln in text.splitlines() if not ln.lstrip().startswith(">"))
        for formula in _math(text):
            for pattern, rule in RETIRED.items():
                if re.search(pattern, formula):
                    bad.append(f"cell {i}: {formula[:60]!r}: {rule}")
    assert not bad, f"{path.name} (quotations of the report go in '>' lines):\n" + "\n".join(bad)


def test_every_lesson_links_the_notation_page():
    assert (ROOT / "notebooks" / "notation.md").exists()
    for path in LESSONS:
        assert "notation.md" in path.read_text(encoding="utf-8"), path.name
