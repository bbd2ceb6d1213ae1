"""The lab's spawner: each student gets an own folder with an own copy of the lessons.

``CourseSpawner`` starts each student's Jupyter server as a local process (JupyterHub's
``SimpleLocalProcessSpawner``: no system account per student) with its own folder as the
server's root, copies the lessons there on the first start (the student edition in
``build/student/notebooks/`` where it exists, else ``notebooks/``) and leaves them alone
afterwards, so a student's work survives a restart or a cull. Memory and CPU limits (``mem_limit``,
``cpu_limit``) are enforced through Linux cgroups (v1 memory and cpu controllers) when the
hub runs as root on such a machine; elsewhere they are only announced to the server in
``MEM_LIMIT``/``CPU_LIMIT``, and the hub log says so.

What this does not give: every server runs as the hub's own OS user, so code in one
student's kernel can read another student's folder. The REST API (the file browser) keeps
each student inside their folder. A real deployment uses an OS account or a container per
student (``SystemdSpawner``, ``DockerSpawner``, ``KubeSpawner``; see lab/README.md).
"""

from __future__ import annotations

import os
import asyncio
import shutil
from pathlib import Path

from jupyterhub.spawner import SimpleLocalProcessSpawner
from traitlets import Unicode, default

REPO = Path(__file__).resolve().parents[1]

# What a student's copy holds: the lessons and the pages they link to.
LESSON_PATTERNS = ("*.ipynb", "*.md")


def lessons_source() -> Path:
    """The student edition's lessons (``build/student/notebooks/``, made by
    ``python -m editions``) if it was built, else ``notebooks/``."""
    student = REPO / "build" / "student" / "notebooks"
    return student if any(student.glob("*.ipynb")) else REPO / "notebooks"


def copy_lessons(source: Path, home: Path) -> list[str]:
    """Copy the lessons into ``home`` once; an existing copy is the student's and stays."""
    home.mkdir(parents=True, exist_ok=True)
    copied = []
    marker = home / ".lessons-copied"
    if marker.exists():
        return copied
    for pattern in LESSON_PATTERNS:
        for path in sorted(source.glob(pattern)):
            shutil.copy2(path, home / path.name)
            copied.append(path.name)
    marker.write_text(f"copied from {source}\n", encoding="utf-8")
    return copied


class CgroupLimits:
    """Memory and CPU limits of one student's process tree in cgroup v1 controllers.

        name        the student's name; the cgroup is named after it and the hub's process id
        mem_bytes   memory limit [bytes] of the server and its kernels together (0: none)
        cpu_cores   CPU limit [cores] of the same (0: none)
    """

    PERIOD_US = 100_000  # CFS period [us]; the quota is cpu_cores times this

    def __init__(self, name: str, mem_bytes: int, cpu_cores: float, hub_pid: int | None = None):
        self.name, self.mem_bytes, self.cpu_cores = name, int(mem_bytes), float(cpu_cores)
        hub_pid = os.getpid() if hub_pid is None else hub_pid  # two hubs never share a group
        # One group per student beside the hub's own processes, not below a common parent:
        # in cgroup v1 a parent group gets the CPU weight of one process, and all students
        # together would then get the share of one process on a busy machine.
        self.dirs = {c: _own_cgroup(c) / f"jupyterhub-lab-{hub_pid}-{name}" for c in ("memory", "cpu")}

    @staticmethod
    def available() -> bool:
        """True where this process may create memory and cpu cgroups (root, cgroup v1)."""
        try:
            return os.geteuid() == 0 and all(os.access(_own_cgroup(c), os.W_OK)
                                             for c in ("memory", "cpu"))
        except OSError:
            return False

    def create(self):
        memory, cpu = self.dirs["memory"], self.dirs["cpu"]
        memory.mkdir(parents=True, exist_ok=True)
        cpu.mkdir(parents=True, exist_ok=True)
        if self.mem_bytes:
            (memory / "memory.limit_in_bytes").write_text(str(self.mem_bytes))
        if self.cpu_cores:
            (cpu / "cpu.cfs_period_us").write_text(str(self.PERIOD_US))
            (cpu / "cpu.cfs_quota_us").write_text(str(round(self.cpu_cores * self.PERIOD_US)))

    def join(self):
        """Move the calling process (and so its future children) into the cgroups."""
        for path in self.dirs.values():
            (path / "cgroup.procs").write_text(str(os.getpid()))

    def memory_bytes(self) -> int:
        """Memory in use now [bytes] by the student's processes together."""
        return int((self.dirs["memory"] / "memory.usage_in_bytes").read_text())

    def remove(self) -> bool:
        """Remove the cgroups whose processes are gone; True when none is left."""
        for path in self.dirs.values():
            try:
                path.rmdir()  # only empty cgroups can go
            except FileNotFoundError:
                pass
            except OSError:
                return False
        return True


def _own_cgroup(controller: str) -> Path:
    """This process's cgroup folder of a v1 controller, e.g. /sys/fs/cgroup/memory/<path>."""
    for line in Path("/proc/self/cgroup").read_text().splitlines():
        _, controllers, path = line.split(":", 2)
        if controller in controllers.split(","):
            return Path("/sys/fs/cgroup") / controller / path.lstrip("/")
    raise OSError(f"no cgroup v1 controller {controller!r}")


class CourseSpawner(SimpleLocalProcessSpawner):
    """A student's server in an own folder with an own copy of the lessons (see module doc)."""

    lessons_dir = Unicode(
        config=True, help="Folder whose lessons are copied to each student on first start.")

    @default("lessons_dir")
    def _default_lessons_dir(self):
        return str(lessons_source())

    @default("notebook_dir")
    def _default_notebook_dir(self):
        return self.home_dir

    @default("default_url")
    def _default_default_url(self):
        return "/lab"

    def _limits(self) -> CgroupLimits | None:
        if not (self.mem_limit or self.cpu_limit) or not CgroupLimits.available():
            return None
        return CgroupLimits(self.user.name, self.mem_limit or 0, self.cpu_limit or 0)

    async def start(self):
        copied = copy_lessons(Path(self.lessons_dir), Path(self.home_dir))
        if copied:
            self.log.info("copied %d lesson files from %s to %s",
                          len(copied), self.lessons_dir, self.home_dir)
        limits = self._limits()
        if limits:
            limits.create()
            self.log.info("limits for %s: memory %s bytes, CPU %s cores (cgroups, enforced)",
                          self.user.name, limits.mem_bytes or "no limit",
                          limits.cpu_cores or "no limit")
        elif self.mem_limit or self.cpu_limit:
            self.log.warning("limits for %s NOT enforced (no writable cgroup v1 here); "
                             "only announced as MEM_LIMIT/CPU_LIMIT", self.user.name)
        self._cgroup = limits
        return await super().start()

    def make_preexec_fn(self, name):
        prepare = super().make_preexec_fn(name)
        limits = getattr(self, "_cgroup", None)

        def preexec():
            prepare()
            if limits:
                limits.join()  # before exec: the server and its kernels start inside

        return preexec

    async def stop(self, now=False):
        await super().stop(now=now)
        if getattr(self, "_cgroup", None):
            for _ in range(25):  # an exiting kernel may hold its cgroup a moment longer
                if self._cgroup.remove():
                    break
                await asyncio.sleep(0.2)
