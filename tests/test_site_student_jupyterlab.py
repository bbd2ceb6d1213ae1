"""nbgrader's tools are off in a student's JupyterLab and on for an instructor (issue 23, item 4).

The course environment (``environment.txt``) installs ``jupyter-settings/``, whose data
files turn nbgrader's JupyterLab extension and server extensions off in the
environment's ``etc/jupyter``; an instructor starts JupyterLab with
``JUPYTER_CONFIG_PATH=jupyter-settings/instructor``, which turns them on again. Both
are checked on a real JupyterLab server: its page config (what the browser loads) and
the formgrader's URL.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = ROOT / "jupyter-settings"
TOKEN = "course-settings-test"
NBGRADER = "@jupyter/nbgrader"


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def jupyterlab(tmp_path: Path, instructor: bool):
    """A JupyterLab server as the course's run command starts it (a clean user config);
    yields a function that waits until it answers and gives its URL."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("JUPYTER")}
    env.update(JUPYTER_CONFIG_DIR=str(tmp_path / "user-config"),
               JUPYTER_RUNTIME_DIR=str(tmp_path / "runtime"))
    if instructor:
        env["JUPYTER_CONFIG_PATH"] = str(SETTINGS / "instructor")
    port = _port()
    log = (tmp_path / f"lab-{instructor}.log").open("w")
    server = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", f"--ServerApp.port={port}",
         "--ServerApp.ip=127.0.0.1", f"--IdentityProvider.token={TOKEN}",
         f"--ServerApp.root_dir={tmp_path}", "--allow-root"],
        env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"

    def ready() -> str:
        deadline = time.monotonic() + 120
        while True:
            try:
                urllib.request.urlopen(f"{url}/api/status?token={TOKEN}", timeout=5).close()
                return url
            except OSError:
                if server.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError("JupyterLab did not start:\n" + Path(log.name).read_text())
                time.sleep(0.3)

    try:
        yield ready
    finally:
        server.terminate()
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
        log.close()


def page_config(url: str) -> dict:
    page = urllib.request.urlopen(f"{url}/lab?token={TOKEN}", timeout=30).read().decode()
    data = re.search(r'<script id="jupyter-config-data" type="application/json">(.*?)</script>',
                     page, re.S)
    assert data, "no page config in JupyterLab's page"
    return json.loads(data.group(1))


def status(url: str, path: str) -> int:
    try:
        with urllib.request.urlopen(f"{url}{path}?token={TOKEN}", timeout=30) as response:
            return response.status
    except urllib.error.HTTPError as err:
        return err.code


def test_the_course_environment_installs_the_student_settings():
    pins = (ROOT / "environment.txt").read_text(encoding="utf-8").split()
    assert "./jupyter-settings" in pins, "environment.txt does not install jupyter-settings/"
    etc = Path(sys.prefix) / "etc" / "jupyter"
    lab = Path(sys.prefix) / "share" / "jupyter" / "lab" / "settings"
    for source, target in (("page_config.json",
                            etc / "labconfig/page_config.d/suspension-course.json"),
                           ("jupyter_server_config.json",
                            etc / "jupyter_server_config.d/suspension-course.json"),
                           ("lab-overrides.json", lab / "overrides.d/suspension-course.json")):
        assert target.is_file(), f"{target} not installed: run pip install -r environment.txt"
        assert json.loads(target.read_text()) == json.loads(
            (SETTINGS / "student" / source).read_text()), f"{target} is not the checkout's"


@pytest.fixture(scope="module")
def servers(tmp_path_factory):
    """A student's and an instructor's JupyterLab, started together."""
    with contextlib.ExitStack() as stack:
        started = {role: stack.enter_context(jupyterlab(tmp_path_factory.mktemp(role),
                                                        instructor=role == "instructor"))
                   for role in ("student", "instructor")}
        yield {role: ready() for role, ready in started.items()}


def test_a_students_jupyterlab_has_no_grading_tools(servers):
    url = servers["student"]
    config = page_config(url)
    assert NBGRADER in config["disabledExtensions"], config["disabledExtensions"]
    # the extension itself is installed (an instructor needs it), only switched off
    assert NBGRADER in [e["name"] for e in config["federated_extensions"]]
    assert status(url, "/formgrader") == 404, "the formgrader is served to a student"
    assert status(url, "/lab") == 200


def test_a_students_notebook_toolbar_has_no_kernel_indicator(servers):
    """The course's default (jupyter-settings/student/lab-overrides.json) as JupyterLab
    serves it: the notebook toolbar's item "executionProgress" (the kernel's busy/idle
    circle and its progress ring) is disabled; the status bar still names the state."""
    url = servers["student"]
    with urllib.request.urlopen(f"{url}/lab/api/settings/@jupyterlab/notebook-extension:panel"
                                f"?token={TOKEN}", timeout=30) as response:
        setting = json.loads(response.read())
    # JupyterLab applies overrides to the schema's defaults, which the page then uses.
    default = setting["schema"]["properties"]["toolbar"]["default"]
    assert {"name": "executionProgress", "disabled": True} in default, default
    names = [item["name"] for item in setting["schema"]["jupyter.lab.toolbars"]["Notebook"]]
    assert "executionProgress" in names, names  # the item the setting names still exists


def test_an_instructors_jupyterlab_has_them(servers):
    url = servers["instructor"]
    config = page_config(url)
    assert NBGRADER not in config["disabledExtensions"], config["disabledExtensions"]
    assert status(url, "/formgrader") != 404, "no formgrader for the instructor"


@pytest.mark.parametrize("edition", ["student", "instructor"])
def test_the_settings_name_every_nbgrader_server_extension(edition):
    """nbgrader enables four server extensions (its own etc/jupyter); the settings turn
    exactly those off for students and on for instructors."""
    shipped = json.loads((Path(sys.prefix) / "etc" / "jupyter" / "jupyter_server_config.d"
                          / "nbgrader.json").read_text())["ServerApp"]["jpserver_extensions"]
    folder = SETTINGS / edition
    ours = json.loads((folder / "jupyter_server_config.json").read_text())["ServerApp"][
        "jpserver_extensions"]
    assert set(ours) == set(shipped)
    assert set(ours.values()) == {edition == "instructor"}
