"""Self-check cells for the exercises.

A self-check compares the student's answer with a value the notebook computes
from the library (never a typed-in number) and prints a verdict without
giving the answer away::

    answer = None          # your value of the damping ratio [-]
    check(answer, expected=osc.zeta, rtol=0.01, unit="-")

An answer may be any real number: a Python int or float, a NumPy scalar, a
SymPy number or a numeric SymPy expression such as ``0.3*2*sm.sqrt(29000*260)``.

For the course's own tests, a self-check also appends what it expected to the
file named by the environment variable ``SUSPENSION_CHECK_LOG`` when that is
set (one JSON line per check, in the order the checks run: expected value and
tolerance). The answer-leak test pairs the n-th line with the n-th verdict
printed in the executed lesson and searches the text before it.
"""

from __future__ import annotations

import json
import math
import os
from numbers import Real

__all__ = ["check"]


def _as_real(value):
    """``value`` as a float, or a string saying why it is not a real number."""
    if isinstance(value, bool):
        return f"{value!r} is a truth value, not a number"
    if isinstance(value, Real):
        return float(value)
    if isinstance(value, str):
        return f"{value!r} is text; type the number without quotes (a decimal point, not a comma)"
    try:
        import sympy
    except ImportError:  # pragma: no cover - sympy is a course dependency
        sympy = None
    if sympy is not None and isinstance(value, sympy.Basic):
        if value.free_symbols:
            names = ", ".join(sorted(str(s) for s in value.free_symbols))
            return f"{value} still contains the symbol(s) {names}; substitute numbers first"
        number = complex(sympy.N(value, 17))
        if number.imag != 0.0:
            return f"{value} is complex, not a real number"
        return number.real
    try:  # NumPy scalars and 0-d arrays
        import numpy as np
        array = np.asarray(value)
        if array.shape == () and np.isrealobj(array) and array.dtype.kind in "iuf":
            return float(array)
    except (TypeError, ValueError):
        pass
    return f"{value!r} is not a real number"


def _log(expected: float, rtol: float) -> None:
    path = os.environ.get("SUSPENSION_CHECK_LOG")
    if not path:
        return
    with open(path, "a", encoding="utf-8") as f:
        f.write(json.dumps({"expected": expected, "rtol": rtol}) + "\n")


def check(answer, expected, *, rtol: float = 1e-2, unit: str = "",
          hint: str = "") -> bool | None:
    """Print whether ``answer`` is within ``rtol`` of ``expected``.

    answer    the student's value (any real number, see the module docstring), or
              None while the exercise is not answered
    expected  the value the lesson computes [unit]
    rtol      relative tolerance [-]
    unit      unit printed with the verdict ("-" for a pure number)
    hint      printed with a wrong answer

    Returns True (right), False (wrong) or None (no answer yet), so a
    notebook that runs top to bottom with unanswered exercises still passes.
    """
    target = _as_real(expected)
    if isinstance(target, str) or not math.isfinite(target):
        raise ValueError(f"check: the expected value must be a finite real number, got {expected!r}")
    if not (isinstance(rtol, Real) and 0 < rtol < 1):
        raise ValueError(f"check: rtol = {rtol!r} [-] must be between 0 and 1")
    _log(target, float(rtol))
    shown_unit = f" {unit}" if unit and unit != "-" else ""
    if answer is None or answer is ...:
        print("No answer yet: replace None with your value and run this cell again.")
        return None
    value = _as_real(answer)
    if isinstance(value, str):
        print(f"Your answer {value}.")
        return False
    if not math.isfinite(value):
        print(f"Your answer {value!r} is not a finite number.")
        return False
    scale = max(abs(target), 1e-300)
    if abs(value - target) <= rtol * scale:
        print(f"Correct: {value:.4g}{shown_unit}.")
        return True
    print(f"Not yet: {value:.4g}{shown_unit} is off by more than {100 * rtol:.2g} %."
          + (f" Hint: {hint}" if hint else ""))
    return False
