"""Build the student edition and the nbgrader lab edition: ``python -m editions``."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .lab import build_lab
from .lessons import ROOT, LayoutError
from .student import build_student


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m editions", description=__doc__)
    parser.add_argument("--out", type=Path, default=ROOT / "build",
                        help="folder that receives student/ and lab/ (default: build/)")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    try:
        student = build_student(args.out / "student")
        lab = build_lab(args.out / "lab")
    except LayoutError as err:
        parser.exit(2, f"editions: a lesson's exercises cannot be converted: {err}\n")
    except RuntimeError as err:
        parser.exit(2, f"editions: {err}\n")
    print(f"student edition: {len(student)} lessons in {args.out / 'student'}")
    print(f"lab edition: {len(lab)} assignments in {args.out / 'lab'} (source/, release/)")
    print(f"built in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
