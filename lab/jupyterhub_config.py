"""JupyterHub configuration of the course lab: N students on one machine, loopback only.

Start it from the top of the repository (see README, instructor section):

    .venv/bin/jupyterhub -f lab/jupyterhub_config.py

Settings come from environment variables, with lab defaults:

    LAB_PORT            public port of the proxy on 127.0.0.1 [-] (8000)
    LAB_STATE_DIR       hub database, secrets, students' folders (lab/state)
    LAB_STUDENTS        number of student accounts student01 ... studentNN (30)
    LAB_PASSWORD        the shared student password, >= 8 characters (default: made once
                        and stored in LAB_STATE_DIR/password, printed at start)
    LAB_MEM_LIMIT       memory per student, server and kernels together (1G)
    LAB_CPU_LIMIT       CPU cores per student (1.0)
    LAB_IDLE_TIMEOUT    a server idle this long is stopped by the culler [s] (3600)
    LAB_CULL_EVERY      how often the culler looks [s] (300)
    LAB_ACTIVITY_EVERY  how often servers and proxy report activity to the hub [s] (300)
    LAB_ADMIN_TOKEN     if set: an API token for the service "lab-admin" (load tests, scripts)
    LAB_HUB_PORT, LAB_PROXY_API_PORT   internal ports on 127.0.0.1 (8081, 8001)
"""

import os
import secrets
import sys
from pathlib import Path

LAB = Path(__file__).resolve().parent
sys.path.insert(0, str(LAB))  # course_spawner.py beside this file

from course_spawner import CourseSpawner  # noqa: E402

c = get_config()  # noqa: F821  (provided by JupyterHub when it loads this file)

state = Path(os.environ.get("LAB_STATE_DIR", LAB / "state")).resolve()
state.mkdir(parents=True, exist_ok=True)
students = int(os.environ.get("LAB_STUDENTS", "30"))
bin_dir = Path(sys.executable).parent  # the course environment (.venv) runs everything


def _password() -> str:
    given = os.environ.get("LAB_PASSWORD")
    if given:
        return given
    stored = state / "password"
    if not stored.exists():
        stored.write_text(secrets.token_urlsafe(9) + "\n", encoding="utf-8")
        stored.chmod(0o600)
    password = stored.read_text(encoding="utf-8").strip()
    print(f"lab: student password (shared) is in {stored}: {password}", flush=True)
    return password


# --- network: loopback only -------------------------------------------------------------
c.JupyterHub.ip = "127.0.0.1"
c.JupyterHub.port = int(os.environ.get("LAB_PORT", "8000"))
c.JupyterHub.hub_ip = "127.0.0.1"
c.JupyterHub.hub_port = int(os.environ.get("LAB_HUB_PORT", "8081"))
c.ConfigurableHTTPProxy.api_url = f"http://127.0.0.1:{os.environ.get('LAB_PROXY_API_PORT', '8001')}"
# configurable-http-proxy from npm: `npm ci --prefix lab` puts it into lab/node_modules.
c.ConfigurableHTTPProxy.command = [str(LAB / "node_modules" / ".bin" / "configurable-http-proxy")]

# --- state ------------------------------------------------------------------------------
c.JupyterHub.db_url = f"sqlite:///{state / 'jupyterhub.sqlite'}"
c.JupyterHub.cookie_secret_file = str(state / "jupyterhub_cookie_secret")
c.JupyterHub.pid_file = str(state / "jupyterhub.pid")
c.ConfigurableHTTPProxy.pid_file = str(state / "jupyterhub-proxy.pid")
c.JupyterHub.cleanup_servers = True  # a stopped hub leaves no student server running

# --- who may log in: a class list and one shared password (fit for a lab room) ------------
c.JupyterHub.authenticator_class = "shared-password"
c.SharedPasswordAuthenticator.user_password = _password()
c.Authenticator.allowed_users = {f"student{i:02d}" for i in range(1, students + 1)}

# --- each student's server ----------------------------------------------------------------
c.JupyterHub.spawner_class = CourseSpawner
c.CourseSpawner.home_dir_template = str(state / "users" / "{username}")
c.Spawner.cmd = [str(bin_dir / "jupyterhub-singleuser")]
c.Spawner.default_url = "/lab"
c.Spawner.mem_limit = os.environ.get("LAB_MEM_LIMIT", "1G")
c.Spawner.cpu_limit = float(os.environ.get("LAB_CPU_LIMIT", "1.0"))
# A class arriving at once on a small machine: 30 servers import JupyterLab together.
c.Spawner.start_timeout = 300
c.Spawner.http_timeout = 300
activity_every = int(os.environ.get("LAB_ACTIVITY_EVERY", "300"))
c.Spawner.environment = {
    "PATH": f"{bin_dir}:{os.environ.get('PATH', '/usr/bin:/bin')}",
    # a server tells the hub when its student last used it (the culler judges by this)
    "JUPYTERHUB_ACTIVITY_INTERVAL": str(activity_every),
}
c.JupyterHub.last_activity_interval = activity_every
# No terminals: the course needs none, and they would run as the hub's OS user.
c.Spawner.args = ["--ServerApp.terminals_enabled=False"]
if os.geteuid() == 0:  # e.g. a container or this course's CI; servers run as the hub's user
    c.Spawner.args.append("--allow-root")

# --- idle culler: stops servers nobody used for LAB_IDLE_TIMEOUT seconds ------------------
c.JupyterHub.services = [{
    "name": "idle-culler",
    # SIGINT restored first: a hub started in the background (`&`) passes SIGINT on as
    # ignored, and the hub's stop would then wait 30 s for the culler.
    "command": [sys.executable, "-c", "import signal; signal.signal(signal.SIGINT, "
                "signal.default_int_handler); import jupyterhub_idle_culler as c; c.main()",
                f"--timeout={int(os.environ.get('LAB_IDLE_TIMEOUT', '3600'))}",
                f"--cull-every={int(os.environ.get('LAB_CULL_EVERY', '300'))}"],
}]
c.JupyterHub.load_roles = [{
    "name": "idle-culler",
    "scopes": ["list:users", "read:users:activity", "read:servers", "delete:servers"],
    "services": ["idle-culler"],
}]
if os.environ.get("LAB_ADMIN_TOKEN"):
    c.JupyterHub.services.append({"name": "lab-admin",
                                  "api_token": os.environ["LAB_ADMIN_TOKEN"]})
    c.JupyterHub.load_roles.append({"name": "admin", "services": ["lab-admin"]})
