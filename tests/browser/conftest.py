"""Fixtures for the browser tests: one private JupyterLab server and one headless Chromium.

Both are session-scoped (starting them costs seconds on 2 cores). A missing
browser skips the tests, unless ``SUSPENSION_REQUIRE_BROWSER=1`` (set by
``.ci/run``), where it fails them instead.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
# Where the lessons are found; another directory only for checking this test itself.
NOTEBOOK_DIR = Path(os.environ.get("SUSPENSION_BROWSER_NOTEBOOKS", REPO / "notebooks"))
CHROMIUM = Path(os.environ.get("SUSPENSION_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]
# Failure screenshots and logs; pytest's numbered temp dirs are pruned by later runs.
ARTIFACTS = Path(os.environ.get("SUSPENSION_BROWSER_ARTIFACTS",
                                Path(tempfile.gettempdir()) / "suspension-browser-failures"))
SERVER_START_TIMEOUT = 90.0  # s; a loaded 2-core machine needs ~10 s

# JupyterLab user settings: no news toast over the page. The notebook's windowing is
# JupyterLab's default, as a student has it: "contentVisibility" keeps every cell in the
# DOM (prompts and outputs can be read) and lays out and paints only the cells near the
# viewport (the driver scrolls an explorer into view and lets it settle, ``_driver``).
# Opening a lesson costs Chromium about 2.5 s less than with every cell rendered ("none").
NO_NEWS = {"@jupyterlab/apputils-extension/notification.jupyterlab-settings":
           {"fetchNews": "false", "checkForUpdates": False}}
LAB_SETTINGS = NO_NEWS

def lesson_notebooks() -> list[Path]:
    """Every lesson notebook, ``NN-name.ipynb``, in teaching order."""
    return sorted(NOTEBOOK_DIR.glob("[0-9][0-9]-*.ipynb"))


def browser_unavailable(reason: str):
    """Skip the test, or fail it where the browser test is mandatory (CI)."""
    if os.environ.get("SUSPENSION_REQUIRE_BROWSER") == "1":
        pytest.fail(f"browser test required (SUSPENSION_REQUIRE_BROWSER=1) but {reason}",
                    pytrace=False)
    pytest.skip(f"browser test skipped: {reason} (set SUSPENSION_REQUIRE_BROWSER=1 to make "
                "this an error)")


def free_port() -> int:
    """A port that is free now (the server is told not to retry another one)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@dataclass
class LabServer:
    """A running JupyterLab serving copies of the lessons from ``root``."""

    url: str
    token: str
    root: Path
    log: Path
    process: subprocess.Popen

    def api(self, method: str, path: str, timeout: float = 10.0):
        """Call the REST API; return the decoded JSON (None when empty)."""
        request = urllib.request.Request(f"{self.url}{path}", method=method,
                                         headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(request, timeout=timeout) as response:
            body = response.read()
        return json.loads(body) if body else None

    def lab_url(self, name: str) -> str:
        # ?reset: start from an empty workspace, not the previous test's tabs.
        return f"{self.url}/lab/tree/{name}?reset&token={self.token}"

    def delete_sessions(self) -> None:
        """Shut down every kernel session (closing a page leaves its kernel running)."""
        for session in self.api("GET", "/api/sessions"):
            self.api("DELETE", f"/api/sessions/{session['id']}")


def _wait_until_ready(server: LabServer, log: Path) -> None:
    deadline = time.monotonic() + SERVER_START_TIMEOUT
    while time.monotonic() < deadline:
        if server.process.poll() is not None:
            raise RuntimeError(f"jupyter lab exited with {server.process.returncode}:\n"
                               f"{log.read_text()[-3000:]}")
        try:
            server.api("GET", f"/api/status?token={server.token}", timeout=2.0)
            return
        except (urllib.error.URLError, OSError):
            time.sleep(0.5)
    raise RuntimeError(f"jupyter lab did not answer within {SERVER_START_TIMEOUT:.0f} s:\n"
                       f"{log.read_text()[-3000:]}")


def _stop(server: LabServer) -> None:
    """Shut down the server and its kernels, forcibly if it does not comply."""
    try:
        server.api("POST", "/api/shutdown", timeout=5.0)
        server.process.wait(timeout=20)
    except (urllib.error.URLError, OSError, subprocess.TimeoutExpired):
        pass
    if server.process.poll() is None:
        server.process.terminate()
        try:
            server.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.process.kill()
            server.process.wait(timeout=10)
    # Kernels live in the server's own process group: leave none behind.
    try:
        os.killpg(server.process.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


@contextlib.contextmanager
def running_lab(base: Path, notebooks: Path = NOTEBOOK_DIR, lab_settings: dict | None = None):
    """JupyterLab on 127.0.0.1 with a random token and private config, serving
    copies of ``notebooks`` from ``base`` (also used by ``benchmarks/``);
    ``lab_settings``: user settings (default ``LAB_SETTINGS``, the tests' own)."""
    root = base / "notebooks"
    # The whole directory, so that files a lesson reads next to it are there too.
    shutil.copytree(notebooks, root, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
    settings = base / "lab-settings"
    for name, values in (LAB_SETTINGS if lab_settings is None else lab_settings).items():
        path = settings / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(values))
    env = dict(os.environ,
               JUPYTER_CONFIG_DIR=str(base / "config"), JUPYTER_RUNTIME_DIR=str(base / "runtime"),
               JUPYTER_DATA_DIR=str(base / "data"), IPYTHONDIR=str(base / "ipython"),
               JUPYTERLAB_SETTINGS_DIR=str(settings),
               JUPYTERLAB_WORKSPACES_DIR=str(base / "workspaces"))
    port, token = free_port(), secrets.token_hex(16)
    log = base / "server.log"
    command = [sys.executable, "-m", "jupyter", "lab", "--no-browser", "--allow-root",
               "--ServerApp.ip=127.0.0.1", f"--ServerApp.port={port}",
               "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}",
               f"--ServerApp.root_dir={root}"]
    with open(log, "wb") as log_file:
        process = subprocess.Popen(command, env=env, cwd=root, stdout=log_file,
                                   stderr=subprocess.STDOUT, start_new_session=True)
    server = LabServer(url=f"http://127.0.0.1:{port}", token=token, root=root, log=log,
                       process=process)
    try:
        _wait_until_ready(server, log)
        yield server
    finally:
        _stop(server)


@pytest.fixture(scope="session")
def lab_server(tmp_path_factory):
    """JupyterLab on 127.0.0.1 with a random token and private config, serving copies."""
    with running_lab(tmp_path_factory.mktemp("jupyterlab")) as server:
        yield server


@pytest.fixture(scope="session")
def chromium():
    """Headless Debian Chromium driven by Playwright (never Playwright's own download)."""
    if not CHROMIUM.exists():
        browser_unavailable(f"{CHROMIUM} is missing (apt-get install -y chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError as error:
        browser_unavailable(f"playwright cannot be imported ({error})")
    playwright = sync_playwright().start()
    try:
        try:
            browser = playwright.chromium.launch(executable_path=str(CHROMIUM), headless=True,
                                                 args=CHROMIUM_ARGS)
        except Exception as error:  # any launch failure means: no usable browser
            browser_unavailable(f"playwright cannot launch {CHROMIUM}: {error}")
        yield browser
        browser.close()
    finally:
        playwright.stop()


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    """On a failed browser test, attach a screenshot's path and the server log's tail."""
    report = yield
    page, server = item.funcargs.get("lab_page"), item.funcargs.get("lab_server")
    if report.when == "call" and report.failed and page and server:
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        shot, log = ARTIFACTS / f"{item.name}.png", ARTIFACTS / f"{item.name}.server.log"
        try:
            page.screenshot(path=shot, full_page=True)
            report.sections.append(("browser screenshot", str(shot)))
        except Exception as error:  # the page may be what broke
            report.sections.append(("browser screenshot", f"failed: {error}"))
        shutil.copy(server.log, log)
        tail = "\n".join(log.read_text(errors="replace").splitlines()[-40:])
        report.sections.append((f"jupyter server log, last lines ({log})", tail))
    return report


@pytest.fixture
def lab_page(chromium, lab_server):
    """A fresh browser page; afterwards its kernels are shut down."""
    # Device pixel ratio 2: a high-DPI screen, where a blurry plot shows.
    context = chromium.new_context(viewport={"width": 1400, "height": 1000},
                                   device_scale_factor=2)
    page = context.new_page()
    try:
        yield page
    finally:
        context.close()
        lab_server.delete_sessions()


TIMING = "browser_timing"   # the user property that carries a test's timing


@pytest.fixture
def record_timing(request):
    """Call with the elapsed seconds and a detail; printed in the terminal summary.
    Kept in the test's report, so that it reaches the summary also from a pytest-xdist
    worker (the lessons' browser tests run on two)."""
    return lambda seconds, detail="": request.node.user_properties.append(
        (TIMING, (request.node.name, seconds, detail)))


def pytest_terminal_summary(terminalreporter):
    timings = sorted(value for reports in terminalreporter.stats.values() for report in reports
                     if getattr(report, "when", None) == "call"
                     for key, value in getattr(report, "user_properties", ()) if key == TIMING)
    if timings:
        terminalreporter.section("browser test timings")
        for name, seconds, detail in timings:
            terminalreporter.write_line(f"{seconds:6.1f} s  {name}: {detail}")
