"""The editions, built once per test session with the README's command, and autograded.

The build runs the README's editions command (its build step: the install steps
before it are the test command's own, already done by whoever runs the tests).
Executing submissions is nbgrader's job and cannot be skipped, so each notebook
that must be graded is autograded once, in two nbgrader courses copied from
``build/lab/`` and run side by side (each course has its own gradebook, so the
two never contend for one SQLite file; each pass is one kernel at a time):

* ``solutions``: student ``solutions`` submitted every lesson's source version
  (the worked solutions);
* ``unanswered``: student ``unanswered`` submitted every lesson's release untouched,
  and student ``partly`` lessons 01 and 02 with PARTLY's answers (right, wrong or
  missing): eleven notebooks to grade in each course, so the two passes end together.

The passes run at a lower CPU priority (``nice``) than the rest of the session: they
are needed only by the editions' tests, so they take the cores the other work leaves
and finish the session's work, on both cores, instead of holding back the site, whose
tests would otherwise wait for them on one core.

The toy class of the tests (three students, lessons 01 and 02, graded and given
feedback) is ``solutions`` (the right student), ``partly`` and ``unanswered``
(the student who answered nothing): their submissions of 01 and 02 are the ones
the class had, graded once instead of twice. The student edition is not
executed here: its code cells are the lesson's, whose one nbmake run
(``_executed``) its test reads.
"""

from __future__ import annotations

import copy
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import Future
from pathlib import Path

from _readme import readme_command

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build"
LESSONS = sorted((ROOT / "notebooks").glob("[0-9][0-9]-*.ipynb"))
WORK = BUILD / "editions-test"
CLASS = ("01-damped-oscillation", "02-moment-of-inertia-and-radius-of-gyration")
# The class's students: where each one's submissions are graded (course, student).
CLASS_STUDENTS = {"right": ("solutions", "solutions"), "partly": ("unanswered", "partly"),
                  "nothing": ("unanswered", "unanswered")}
# The partly right student's answers, by lesson and exercise: the worked solution ("right"),
# a planted mistake (code), or nothing (None). Each is asserted by its points in the tests.
PARTLY = {
    "01-damped-oscillation": {
        "1": "right",
        "2": "answer = math.log(peak_1 / peak_2) / (2 * math.pi)   # the small-damping shortcut",
        "3": None,
        "4": "right",
        "5": "answer = sm.Eq(m * z.diff(t, 2), -k * (z - y) + b * (z.diff(t) - y.diff(t)) - m * g)",
    },
    "02-moment-of-inertia-and-radius-of-gyration": {"1": "right"},
}
# Autograde every submission, then feedback for the class's lessons only.
PASS = ("import subprocess, sys\n"
        "code = subprocess.call([sys.executable, '-m', 'nbgrader', 'autograde', '*'])\n"
        "for assignment in sys.argv[1:]:\n"
        "    code = code or subprocess.call([sys.executable, '-m', 'nbgrader', 'generate_feedback',"
        " assignment])\n"
        "sys.exit(code)\n")
PASS_TIMEOUT = 1800  # s; about 3-4 min each on 2 busy cores
# CPU priority of the passes (added to the session's; see the module docstring). nice 10
# would leave them 10 % of a core while the rest runs; 5 leaves them about a quarter.
PASS_NICE = 5


_ENVIRON: dict = {}


def env() -> dict:
    """The environment as the background work began (a test running meanwhile may set
    variables of its own); nbgrader runs its environment's `alembic` by name: that bin
    folder goes first on PATH."""
    out = dict(_ENVIRON or os.environ)
    out["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), out.get("PATH", "")])
    return out


def answer_cells(nb) -> dict:
    """``{exercise number: cell}`` of a lab notebook's answer cells."""
    return {re.fullmatch(r"exercise-(\d+)-answer", c.metadata["nbgrader"]["grade_id"]).group(1): c
            for c in nb.cells if c.cell_type == "code"
            and re.fullmatch(r"exercise-\d+-answer", c.metadata.get("nbgrader", {}).get("grade_id", ""))}


def _submit(course: Path, student: str, lessons, version) -> None:
    """``student`` submits, per lesson stem, the notebook ``version(stem)`` returns."""
    import nbformat

    for stem in lessons:
        dest = course / "submitted" / student / stem
        dest.mkdir(parents=True)
        nbformat.write(version(stem), dest / f"{stem}.ipynb")


def _read(course: Path, kind: str, stem: str):
    import nbformat

    return nbformat.read(course / kind / stem / f"{stem}.ipynb", as_version=4)


def partly_answered(course: Path, stem: str):
    """The release of ``stem`` with PARTLY's answers typed into its answer cells."""
    solved = {n: re.search(r"### BEGIN SOLUTION\n(.*?)### END SOLUTION", c.source, re.S).group(1)
              for n, c in answer_cells(_read(course, "source", stem)).items()}
    partly = copy.deepcopy(_read(course, "release", stem))
    for n, cell in answer_cells(partly).items():
        plan = PARTLY[stem].get(n)
        if plan is not None:
            cell.source += "\n" + (solved[n] if plan == "right" else plan)
    return partly


def courses(tmp: Path) -> dict:
    """The two courses (copies of build/lab) with their students' submissions."""
    stems = [p.stem for p in LESSONS]
    made = {}
    for name in ("solutions", "unanswered"):
        course = tmp / f"lab-{name}"
        shutil.copytree(BUILD / "lab", course)
        made[name] = course
    sol, una = made["solutions"], made["unanswered"]
    _submit(sol, "solutions", stems, lambda stem: _read(sol, "source", stem))
    _submit(una, "unanswered", stems, lambda stem: _read(una, "release", stem))
    _submit(una, "partly", CLASS, lambda stem: partly_answered(una, stem))
    return made


def _build() -> dict:
    steps = readme_command("editions-command").split(" && ")
    install = readme_command("test-command").split(" && ")[:-1]
    build = shlex.split(steps[-1])
    result = {"steps": steps, "install": install, "build_step": steps[-1], "argv": build}
    if steps[:-1] != install or build[0] != ".venv/bin/python":
        return result | {"returncode": None, "output": "", "seconds": 0.0}
    start = time.perf_counter()
    run = subprocess.run([sys.executable, *build[1:]], cwd=ROOT, env=env(),
                         capture_output=True, text=True, timeout=600)
    return result | {"returncode": run.returncode, "output": run.stdout + run.stderr,
                     "seconds": time.perf_counter() - start}


def _autograde(built: dict) -> dict:
    if built["returncode"] != 0:
        return {"error": "the editions build failed"}
    WORK.mkdir(parents=True, exist_ok=True)
    for old in WORK.glob("editions-*"):  # earlier sessions' courses (a running one's are in use)
        if time.time() - old.stat().st_mtime > 3 * PASS_TIMEOUT:
            shutil.rmtree(old, ignore_errors=True)
    tmp = Path(tempfile.mkdtemp(prefix="editions-", dir=WORK))
    made = courses(tmp)
    started, procs = time.perf_counter(), {}
    for name, course in made.items():
        log = open(tmp / f"{name}.log", "w")
        niced = ["nice", "-n", str(PASS_NICE)] if shutil.which("nice") else []
        procs[name] = (subprocess.Popen([*niced, sys.executable, "-c", PASS, *CLASS], cwd=course, env=env(),
                                        stdout=log, stderr=subprocess.STDOUT), log, time.perf_counter())
    out, ended = {}, {}
    while len(ended) < len(procs):  # each pass's own end (a wait in turn would time the later)
        for name, (proc, _, t0) in procs.items():
            if name not in ended and proc.poll() is not None:
                ended[name] = time.perf_counter() - t0
            elif name not in ended and time.perf_counter() - t0 > PASS_TIMEOUT:
                proc.kill()
        time.sleep(0.5)
    for name, (proc, log, _) in procs.items():
        log.close()
        out[name] = {"folder": made[name], "rc": proc.wait(), "seconds": ended[name],
                     "log": (tmp / f"{name}.log").read_text()}
    out["wall_seconds"] = time.perf_counter() - started
    (BUILD / "editions-test-timing.json").write_text(json.dumps(
        {"build": built["seconds"], "wall": out["wall_seconds"],
         **{k: out[k]["seconds"] for k in made}}, indent=1))
    return out


_LOCK = threading.Lock()
_FUTURES: dict = {}


def _background(name: str, work) -> Future:
    with _LOCK:
        if not _ENVIRON:
            _ENVIRON.update(os.environ)
        if name not in _FUTURES:
            future = _FUTURES[name] = Future()

            def run():
                try:
                    future.set_result(work())
                except BaseException as err:  # noqa: BLE001 - handed to the waiting test
                    future.set_exception(err)

            threading.Thread(target=run, name=f"editions-{name}", daemon=True).start()
        return _FUTURES[name]


def start() -> None:
    """Build the editions and start the autograde passes, in the background (once)."""
    _background("build", _build)
    _background("autograde", lambda: _autograde(built()))


def built() -> dict:
    return _background("build", _build).result()


def autograded() -> dict:
    start()
    return _FUTURES["autograde"].result()
