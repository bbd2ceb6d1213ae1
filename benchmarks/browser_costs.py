"""Where an explorer's time goes in the browser: floor explorers with one cost added.

    python benchmarks/browser_costs.py [MOVES]

One notebook with variants of ``floor_explorer.FloorExplorer``, each adding one
of the costs a lesson's explorer has (a changing status line, lines of 1001 or
1251 points, a busy update), and the plain floor explorer last; measured as
``browser_latency.py`` measures a lesson (each block of moves on a variant's
slider followed by one on the floor's), reported as excess over the floor.
"""

from __future__ import annotations

import json
import sys

from browser_latency import measure_lesson, summarize
from browser_session import REPO, lab_and_browser
from floor_explorer import NOTEBOOK_SOURCE

VARIANTS = {
    "status line changing": "status=True",
    "3 lines x 1001 points, 1.8 pt": "lines=3, points=1001, lw=1.8",
    "3 lines x 1001 points, 0.8 pt": "lines=3, points=1001, lw=0.8",
    "4 lines x 1251 points, 1.0 pt": "lines=4, points=1251, lw=1.0",
    "busy update 1 ms": "compute_ms=1",
    "busy update 3 ms": "compute_ms=3",
    "busy update 6 ms": "compute_ms=6",
    "busy update 10 ms": "compute_ms=10",
    "busy update 15 ms": "compute_ms=15",
}


def notebook_source() -> dict:
    # The floor notebook's own first lines (all but its last, the plain explorer).
    setup = NOTEBOOK_SOURCE.format(benchmarks=str(REPO / "benchmarks")).rsplit("\n", 2)[0]
    cells = [setup] + [f"FloorExplorer({args})" for args in VARIANTS.values()] + ["FloorExplorer()"]
    return {"cells": [{"cell_type": "code", "execution_count": None, "id": f"c{i}",
                       "metadata": {}, "outputs": [], "source": src}
                      for i, src in enumerate(cells)],
            "nbformat": 4, "nbformat_minor": 5,
            "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3",
                                        "language": "python"}}}


def main(moves="36"):
    with lab_and_browser() as (server, browser):
        notebook = server.root / "00-costs.ipynb"
        notebook.write_text(json.dumps(notebook_source()))
        results = measure_lesson(server, browser, notebook, int(moves) * len(VARIANTS))
    floor = summarize([r for r in results if r["control"].startswith("floor")])
    print(f"floor explorer beside them: median {floor['median']:.1f} ms, p90 {floor['p90']:.1f}"
          f" (n {floor['n']})")
    print(f"{'variant':<34}{'n':>4}{'median':>8}{'excess':>8}{'p90':>7}{'draw':>6}{'comm':>6}")
    for i, name in enumerate(VARIANTS):
        own = summarize([r for r in results if r["control"].split(":")[0] == str(i)])
        print(f"{name:<34}{own['n']:>4}{own['median']:>8.1f}{own['median'] - floor['median']:>+8.1f}"
              f"{own['p90']:>7.1f}{own['draw']:>6.1f}{own['comm']:>6.1f}")


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
