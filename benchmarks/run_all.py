"""Run every benchmark (``bench_*.py`` beside this file) and print their figures.

The explorer benchmarks time one slider move each; ``bench_09_nonlinear.py`` times
the nonlinear simulations themselves (5 s runs with every part, issue 11).

    .venv/bin/python benchmarks/run_all.py
"""

import runpy
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # the bench scripts import common.py from this folder

for script in sorted(HERE.glob("bench_*.py")):
    print(f"== {script.name}")
    runpy.run_path(str(script), run_name="__main__")
