"""The README's documented commands, read where the tests need them.

Each command sits in the fenced block right after its marker line
(``<!-- test-command -->``, ``<!-- site-command -->``, ...), so that the tests run
exactly what the README tells a reader to run.
"""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def readme_command(marker: str) -> str:
    """The command in the fenced block right after ``<!-- marker -->``."""
    after = README.read_text(encoding="utf-8").split(f"<!-- {marker} -->", 1)
    if len(after) != 2:
        raise AssertionError(f"README has no <!-- {marker} --> marker")
    block = re.match(r"\s*```(?:bash|sh)?\n(.+?)\n```", after[1], re.S)
    if not block:
        raise AssertionError(f"no fenced command block right after <!-- {marker} -->")
    return block.group(1).strip()
