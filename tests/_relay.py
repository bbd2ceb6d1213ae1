"""The browser tests of the lessons, run by a pytest of their own beside the other tests.

They drive one JupyterLab and one Chromium for several minutes, about one core;
the other tests need the other core. So when a session collects them together
with other tests, ``conftest.py`` starts them in a child ``pytest`` right after
collection (the same test ids, the same fixtures, each lesson in its own kernel
as before; two pytest-xdist workers, each with its own JupyterLab and Chromium) and puts in their place items that wait for the child's report of
each and pass, fail or skip as it did, with its failure text, screenshots and
server log included. Run alone (``pytest tests/browser/test_lessons_in_browser.py``),
or with ``SUSPENSION_BROWSER_IN_PROCESS=1``, they run in the session itself.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RELAYED = "tests/browser/test_lessons_in_browser.py::"
CHILD = "SUSPENSION_RELAY_LOG"   # set in the child: where it writes its reports
CHILD_TIMEOUT = 3600  # s
WORKERS = "SUSPENSION_BROWSER_WORKERS"   # how many browsers run the lessons at once (default 2)


def wanted(config, items) -> bool:
    """Relay when the browser tests share the session with other tests."""
    if os.environ.get(CHILD) or os.environ.get("SUSPENSION_BROWSER_IN_PROCESS") == "1":
        return False
    relayed = [i for i in items if i.nodeid.startswith(RELAYED)]
    return bool(relayed) and len(relayed) < len(items)


def watch_parent() -> None:
    """In the child: if the session that started it ends without stopping it, interrupt
    this pytest (its fixtures still stop JupyterLab and Chromium)."""
    if not os.environ.get(CHILD):
        return
    parent = os.getppid()

    def watch():
        while os.getppid() == parent:
            time.sleep(2)
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=watch, name="relay-parent-watch", daemon=True).start()


def write_report(report) -> None:
    """In the child: one JSON line per report that decides a test's outcome."""
    path = os.environ.get(CHILD)
    if not path or (report.when != "call" and report.passed):
        return
    if report.skipped and isinstance(report.longrepr, tuple):
        text = str(report.longrepr[2])
    else:
        text = report.longreprtext
    for title, content in report.sections:
        if not title.startswith("Captured"):
            text += f"\n--- {title}\n{content}"
    with open(path, "a", encoding="utf-8") as f:
        f.write(json.dumps({"nodeid": report.nodeid, "when": report.when,
                            "outcome": report.outcome, "text": text}) + "\n")


class Child:
    """The child pytest and the reports it has written so far."""

    def __init__(self, nodeids: list[str], environ: dict):
        folder = ROOT / "build" / "browser-tests"
        folder.mkdir(parents=True, exist_ok=True)
        self.reports = folder / f"{os.getpid()}.jsonl"
        self.log = folder / f"{os.getpid()}.log"
        self.reports.write_text("")
        self.nodeids = list(nodeids)
        # Two workers (pytest-xdist), each with its own JupyterLab and Chromium, take the
        # lessons one at a time as they finish (worksteal): a browser test is mostly
        # waiting for the page and the kernel, so two overlap well on two cores.
        workers = min(int(os.environ.get(WORKERS, "2")), len(nodeids))
        parallel = ["-p", "xdist", "-n", str(workers), "--dist", "worksteal"] if workers > 1 else []
        command = [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", "-o", "addopts=-ra",
                   *parallel, *nodeids]
        self._log_file = open(self.log, "w")
        self.process = subprocess.Popen(command, cwd=ROOT, env=dict(environ, **{CHILD: str(self.reports)}),
                                        stdout=self._log_file, stderr=subprocess.STDOUT)
        self._lock = threading.Lock()

    def _read(self) -> list[dict]:
        text = self.reports.read_text(encoding="utf-8")
        return [json.loads(line) for line in text.splitlines() if line.endswith("}")]

    def outcome(self, nodeid: str) -> list[dict]:
        """The child's reports of ``nodeid`` once it has one from the call or a failed setup
        (waits; after the child's end, whatever it wrote)."""
        deadline = time.monotonic() + CHILD_TIMEOUT
        while True:
            done = self.process.poll() is not None
            mine = [r for r in self._read() if r["nodeid"] == nodeid]
            if any(r["when"] == "call" or r["outcome"] != "passed" for r in mine) or done:
                return mine
            if time.monotonic() > deadline:
                self.stop()
                return mine
            time.sleep(0.5)

    def stop(self) -> None:
        """Let the child end as pytest does (its fixtures stop JupyterLab and Chromium): with
        every report written it only tears down; else it is interrupted (SIGINT: pytest still
        tears down), and killed only if that does not end it."""
        reported = {r["nodeid"] for r in self._read() if r["when"] == "call" or r["outcome"] != "passed"}
        steps = [(None, 120.0 if reported >= set(self.nodeids) else 0.0),
                 (signal.SIGINT, 60.0), (signal.SIGKILL, 10.0)]
        for signal_to_send, wait in steps:
            if self.process.poll() is not None:
                break
            if signal_to_send is not None:
                self.process.send_signal(signal_to_send)
            try:
                self.process.wait(timeout=wait)
            except subprocess.TimeoutExpired:
                continue
        if not self._log_file.closed:
            self._log_file.close()

    def timings(self) -> list[str]:
        """The child's "browser test timings" section."""
        lines = self.log.read_text(errors="replace").splitlines() if self.log.exists() else []
        start = next((i for i, line in enumerate(lines) if "browser test timings" in line), None)
        if start is None:
            return []
        return [line for line in lines[start + 1:] if re.match(r"\s*\d+\.\d s  ", line)]


class RelayFailure(Exception):
    pass


class RelayedItem(pytest.Item):
    """Stands for one browser test that the child runs."""

    def __init__(self, *, child: Child, original, **kwargs):
        super().__init__(**kwargs)
        self.funcargs = {}  # no fixtures here (tests/browser/conftest.py's report hook looks)
        self.child = child
        self.original_location = original.location
        for marker in original.own_markers:
            if marker.name != "parametrize":
                self.add_marker(marker)

    def runtest(self):
        reports = self.child.outcome(self.nodeid)
        failed = [r for r in reports if r["outcome"] == "failed"]
        if failed:
            raise RelayFailure("\n\n".join(f"({r['when']} in the browser tests' own pytest)\n{r['text']}"
                                           for r in failed))
        skipped = [r for r in reports if r["outcome"] == "skipped"]
        if skipped:
            pytest.skip(skipped[0]["text"].removeprefix("Skipped: "))
        if not any(r["when"] == "call" for r in reports):
            raise RelayFailure(f"the browser tests' own pytest gave no result for this test "
                               f"(exit code {self.child.process.poll()}); its log: {self.child.log}")

    def repr_failure(self, excinfo, style=None):
        if isinstance(excinfo.value, RelayFailure):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self):
        return self.original_location


def relay(session) -> Child:
    """Start the child for the session's browser tests and put waiting items in their place."""
    items = session.items
    nodeids = [i.nodeid for i in items if i.nodeid.startswith(RELAYED)]
    child = Child(nodeids, dict(os.environ))
    relayed = [RelayedItem.from_parent(i.parent, name=i.name, child=child, original=i)
               for i in items if i.nodeid.startswith(RELAYED)]
    # the others first: the waiting items come last, when the child is far along
    items[:] = [i for i in items if not i.nodeid.startswith(RELAYED)] + relayed
    return child
