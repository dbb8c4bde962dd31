"""The sandbox a submission's code runs in while :mod:`course.grading.batch` grades it.

A batch grader runs hundreds of strangers' code on the lecturer's machine. With
bubblewrap (``bwrap``, Debian/Ubuntu ``apt-get install bubblewrap``, the sandbox
Flatpak uses; it needs no daemon) every submission gets its own sandbox:

* a read-only view of only what it must see: the system (``/usr``, ``/etc``), the
  Python installation and its packages, and the ``course`` package (without
  ``course/grading/autograder.py``). Nothing else of the host exists inside: no other
  student's files, no autograder (its ``grading.json`` and graded cases stay in
  the grader's process), no home folder, no output folder;
* a writable submission folder (its cwd, holding a copy of its notebook) and a
  private ``/tmp``, both in memory (tmpfs of :attr:`Limits.scratch` bytes) and gone
  with the sandbox;
* no network (a network namespace of its own: nothing to connect to, not even the
  host's 127.0.0.1), its own process, IPC and host-name namespaces;
* its own process namespace: when the submission's process ends or is stopped,
  the kernel ends every process it started, also ``setsid`` ones, before the next
  submission starts (``--die-with-parent`` does the same if the grader dies);
* resource limits set in the sandboxed process with :func:`resource.setrlimit`,
  see :class:`Limits`.

The kernel does not enforce ``RLIMIT_NPROC`` for root (uid 0 outside any user
namespace mapping, even as another uid inside bubblewrap's namespace). When the
grader runs as root the sandboxed process therefore drops to an unprivileged uid
of its own (:data:`SANDBOX_UID`, one per concurrently graded submission) before
any student code runs; that also removes every capability. As another user the
process keeps that user's uid inside an unprivileged user namespace, where the
limit holds.

Starting a sandboxed interpreter and importing NumPy, SymPy and the course takes
about 5 s, more than grading a notebook. So by default (:attr:`Sandbox.forking`)
each worker starts one sandbox, a *grading server*
(:mod:`course.grading._sandbox_server`), that imports all that once and forks every
submission from it. Each fork makes namespaces of its own inside the server's
(mount, process and IPC; a user namespace too when the grader is not root), puts a
fresh in-memory ``/tmp``, ``/dev/shm`` and submission folder over the server's, and
becomes process 1 of its own process namespace. A submission therefore sees no
file, process or module state any earlier one left, exactly as with a sandbox per
submission. Where the kernel refuses nested namespaces (some container runtimes),
:meth:`Sandbox.check` says so in one note and falls back to one sandboxed
interpreter per submission.

Without bubblewrap (macOS, Windows, a Linux without it) :func:`choose` says that
student code would run unsandboxed; ``--require-sandbox`` makes that an error.
This module imports on every platform; only :func:`find_bubblewrap` looks for Linux.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import weakref
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "MEMORY_LIMIT", "CPU_LIMIT", "PROCESS_LIMIT", "FILE_SIZE_LIMIT", "SCRATCH_LIMIT", "SANDBOX_UID",
    "Limits", "Sandbox", "SandboxedProcess", "ForkedProcess", "GradingServer", "SERVER_START_LIMIT",
    "SandboxUnavailable", "find_bubblewrap", "unavailable_reason",
    "namespace_options", "choose", "add_arguments", "from_arguments", "apply_limits",
]

#: Bytes of address space (virtual memory) of each sandboxed process: 2 GiB.
MEMORY_LIMIT = 2 * 1024 ** 3
#: Seconds of CPU time of each sandboxed process (then SIGXCPU, 5 s later SIGKILL).
CPU_LIMIT = 120.0
#: Processes and threads the sandboxed submission may have at once.
PROCESS_LIMIT = 64
#: Bytes of the largest file a submission may write.
FILE_SIZE_LIMIT = 64 * 1024 ** 2
#: Bytes of each in-memory scratch area (the submission folder, /tmp, /dev/shm).
SCRATCH_LIMIT = 256 * 1024 ** 2
#: The first uid sandboxed processes run as when the grader runs as root (one uid per job).
SANDBOX_UID = 61000

#: Where the submission's folder is inside the sandbox (its working directory).
SUBMISSION_FOLDER = "/grading/submission"
_PLAN = "/grading/plan.json"


class SandboxUnavailable(RuntimeError):
    """No sandbox can be made here, and one was required."""


@dataclass(frozen=True)
class Limits:
    """Resource limits of each sandboxed submission (``--memory-limit`` etc. on the command line).

    Attributes
    ----------
    memory : int
        Bytes of address space per process (``RLIMIT_AS``): an allocation beyond it
        raises ``MemoryError`` in the student's code.
    cpu_seconds : float
        CPU seconds per process (``RLIMIT_CPU``); the wall-clock time limits of
        :mod:`course.grading.batch` usually stop a submission first.
    processes : int
        Processes and threads at once (``RLIMIT_NPROC``): a fork bomb gets
        ``BlockingIOError`` at this count.
    file_size : int
        Bytes of any one file written (``RLIMIT_FSIZE``).
    scratch : int
        Bytes of each in-memory scratch area: the submission folder, ``/tmp`` and ``/dev/shm``
        (bubblewrap 0.7 or later; older versions leave them unbounded).
    """

    memory: int = MEMORY_LIMIT
    cpu_seconds: float = CPU_LIMIT
    processes: int = PROCESS_LIMIT
    file_size: int = FILE_SIZE_LIMIT
    scratch: int = SCRATCH_LIMIT

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise TypeError(f"the sandbox limit {name} must be a number, not {type(value).__name__}")
            if not value > 0:
                raise ValueError(f"the sandbox limit {name} must be positive, not {value}")
        if self.processes < 8:
            raise ValueError("the sandbox limit processes must be at least 8: the grading process "
                             "itself needs a few threads")


def apply_limits(limits: Limits) -> None:
    """Set ``limits`` on this process (POSIX only); children inherit them."""
    from course.grading import submission
    submission.set_limits(asdict(limits))


# ======================================================================================
# Finding bubblewrap
# ======================================================================================

_FOUND: dict[str, str | None] = {}


def find_bubblewrap() -> str | None:
    """The path of a working ``bwrap``, or None (not Linux, not installed, or it cannot run here)."""
    if "bwrap" in _FOUND:
        return _FOUND["bwrap"]
    path = shutil.which("bwrap") if sys.platform.startswith("linux") else None
    if path is not None:
        try:
            probe = subprocess.run([path, *namespace_options(), "--ro-bind", "/", "/", "--proc", "/proc",
                                    "--dev", "/dev", "true"], capture_output=True, timeout=30)
            if probe.returncode != 0:
                _FOUND["problem"] = probe.stderr.decode(errors="replace").strip()[:300]
                path = None
        except (OSError, subprocess.TimeoutExpired) as problem:
            _FOUND["problem"] = str(problem)
            path = None
    if path is not None:
        # --size (bubblewrap ≥ 0.7) bounds the in-memory folders; older versions lack it
        sized = subprocess.run([path, *namespace_options(), "--ro-bind", "/", "/", "--size", "1048576",
                                "--tmpfs", "/tmp", "true"], capture_output=True, timeout=30)
        _FOUND["size"] = "yes" if sized.returncode == 0 else None
    _FOUND["bwrap"] = path
    return path


def unavailable_reason() -> str:
    """Why :func:`find_bubblewrap` found no working bubblewrap, in words for the lecturer."""
    if not sys.platform.startswith("linux"):
        return f"bubblewrap exists only on Linux (this is {sys.platform})"
    if shutil.which("bwrap") is None:
        return "bubblewrap (`bwrap`) is not installed: `sudo apt-get install bubblewrap`"
    return ("bubblewrap is installed but cannot make a sandbox here (are unprivileged user "
            f"namespaces disabled?): {_FOUND.get('problem', 'unknown reason')}")


def _running_as_root() -> bool:
    return hasattr(os, "geteuid") and os.geteuid() == 0


def namespace_options() -> list[str]:
    """bubblewrap's namespace options: all of them, but no user namespace as root (see below)."""
    # --unshare-all also makes a user namespace; as root that namespace maps only uid 0, so
    # the process could not switch to an unprivileged uid. Root gets every other namespace.
    if _running_as_root():
        return ["--unshare-ipc", "--unshare-pid", "--unshare-net", "--unshare-uts", "--unshare-cgroup-try"]
    return ["--unshare-all"]


# ======================================================================================
# The sandbox
# ======================================================================================


def _visible_paths() -> list[str]:
    """Host folders the sandboxed Python needs, read-only: the interpreter, its packages, ``course``."""
    import site
    candidates = [sys.prefix, sys.base_prefix, sys.exec_prefix, *site.getsitepackages()]
    executable = Path(sys.executable)
    candidates += [str(executable.parent), str(executable.resolve().parent.parent)]
    found: list[str] = []
    for candidate in candidates:
        path = os.path.realpath(candidate)
        if os.path.isdir(path) and path not in found:
            found.append(path)
    # a folder inside another is already visible; the system's /usr is bound on its own
    found = [path for path in found
             if not any(path != other and path.startswith(other + os.sep) for other in found)]
    return [path for path in found if not (path == "/usr" or path.startswith("/usr/"))]


def _package_folder() -> Path:
    """The ``course`` package's folder (this module is in its ``grading/``)."""
    return Path(__file__).resolve().parents[1]


class Sandbox:
    """bubblewrap settings for one batch; :meth:`process` starts one submission in a fresh sandbox.

    Parameters
    ----------
    bwrap : str
        Path of the ``bwrap`` program (:func:`find_bubblewrap`).
    limits : Limits
        Resource limits of each submission.
    first_uid : int
        When the grader runs as root: the first of the uids the sandboxed processes run as.
    """

    def __init__(self, bwrap: str, limits: Limits | None = None, first_uid: int = SANDBOX_UID) -> None:
        self.bwrap = bwrap
        self.limits = limits or Limits()
        self.first_uid = int(first_uid)
        self._free_uids: list[int] = []
        self._next_uid = self.first_uid
        self._lock = threading.Lock()
        #: Fork each submission from a grading server that has imported once (:mod:`._sandbox_server`);
        #: False: a fresh sandbox and interpreter per submission (about 5 s more each).
        self.forking = True
        self._idle_servers: list[GradingServer] = []
        # a Sandbox dropped without close() (choose()'s check, a lecturer's own script) still ends its servers
        weakref.finalize(self, _close_servers, self._idle_servers)

    def __repr__(self) -> str:
        return f"Sandbox({self.bwrap!r}, {self.limits!r})"

    def visible(self) -> list[str]:
        """The host folders every sandbox shows (read-only), besides ``/usr`` and ``/etc``."""
        return [*_visible_paths(), str(_package_folder())]

    def refuse_to_show(self, *folders: Path) -> None:
        """Raise ValueError if a sandbox would show one of ``folders`` (e.g. SUBMISSIONS inside the venv)."""
        for folder in folders:
            resolved = os.path.realpath(folder)
            for shown in [*self.visible(), "/usr", "/etc"]:
                if resolved == shown or resolved.startswith(shown.rstrip(os.sep) + os.sep):
                    raise ValueError(f"{folder} is inside {shown}, which every sandbox shows: "
                                     "move it out, or students could read it")

    # -- uids (root only) ------------------------------------------------------------

    def _take_uid(self) -> int | None:
        if not _running_as_root():
            return None
        with self._lock:
            if self._free_uids:
                return self._free_uids.pop()
            # a uid of nobody's: no account, no process (theirs would count against the limit)
            while _has_account(self._next_uid) or _processes_of(self._next_uid):
                self._next_uid += 1
            self._next_uid += 1
            return self._next_uid - 1

    def _give_back_uid(self, uid: int | None) -> None:
        if uid is None:
            return
        # the process namespace is torn down as its first process ends; wait until the kernel
        # has ended every process of that uid, so the next submission starts with a count of 0
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and _processes_of(uid):
            time.sleep(0.02)
        with self._lock:
            self._free_uids.append(uid)

    # -- the command -----------------------------------------------------------------

    def _size_options(self) -> list[str]:
        """``--size`` for the next tmpfs: Limits.scratch bytes, where this bubblewrap knows the option."""
        return ["--size", str(int(self.limits.scratch))] if _FOUND.get("size") else []

    def _walls(self, server: bool = False) -> list[str]:
        """bubblewrap's options up to the submission folder: namespaces, the read-only system, ``course``."""
        sized = self._size_options()
        command = [self.bwrap, *namespace_options(), "--die-with-parent", "--new-session",
                   "--cap-drop", "ALL"]
        if _running_as_root():
            command += ["--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID"]
            if server:  # each fork makes namespaces and mounts of its own, then drops to its uid
                command += ["--cap-add", "CAP_SYS_ADMIN"]
        for name in ("usr", "bin", "sbin", "lib", "lib64", "lib32", "libx32"):
            host = Path("/") / name
            if host.is_symlink():
                command += ["--symlink", os.readlink(host), str(host)]
            elif host.is_dir():
                command += ["--ro-bind", str(host), str(host)]
        command += ["--ro-bind", "/etc", "/etc", "--proc", "/proc", "--dev", "/dev",
                    "--perms", "1777", *sized, "--tmpfs", "/tmp",
                    "--perms", "1777", *sized, "--tmpfs", "/dev/shm"]
        package = _package_folder()
        made: set[str] = set()
        for path in self.visible():
            # bubblewrap would make the folders above a bound one with the host's modes (e.g. a
            # 0700 /root), which the unprivileged uid could not pass through: open ones instead
            for parent in reversed(Path(path).parents[:-1]):
                if str(parent) not in made:
                    made.add(str(parent))
                    command += ["--perms", "0755", "--dir", str(parent)]
            command += ["--ro-bind", path, path]
        hidden = package / "grading" / "autograder.py"
        if hidden.exists():
            command += ["--ro-bind", "/dev/null", str(hidden)]
        return command

    def _environment(self, home: str, start_in: str | None = None) -> list[str]:
        """bubblewrap's options for the sandboxed interpreter's environment (and nothing else of the host's)."""
        package = _package_folder()
        command = ["--chdir", start_in or home, "--clearenv"]
        environment = {
            "PATH": f"{Path(sys.executable).parent}:/usr/local/bin:/usr/bin:/bin",
            "HOME": home, "TMPDIR": "/tmp", "LANG": "C.UTF-8", "PYTHONNOUSERSITE": "1",
            "PYTHONDONTWRITEBYTECODE": "1", "PYTHONPATH": str(package.parent),
            "MPLCONFIGDIR": "/tmp/matplotlib", "IPYTHONDIR": "/tmp/ipython",
            # one thread per numerical library: a submission gets one core, as in the grader
            "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
        }  # no DISPLAY: course._display picks the off-screen window for figures itself
        for name in ("COURSE_FIGURES_BACKEND", "PYVISTA_OFF_SCREEN"):
            if name in os.environ:
                environment[name] = os.environ[name]
        for name, value in environment.items():
            command += ["--setenv", name, value]
        return command

    def command(self, channel_fd: int, plan_fd: int, notebook_fd: int, notebook_name: str) -> list[str]:
        """The ``bwrap`` command line for one submission in a sandbox of its own (file descriptors by number)."""
        sized = self._size_options()
        home = SUBMISSION_FOLDER
        command = self._walls()
        command += ["--perms", "1777", *sized, "--tmpfs", home,
                    "--perms", "0666", "--file", str(notebook_fd), f"{home}/{notebook_name}",
                    "--perms", "0600", "--file", str(plan_fd), _PLAN]
        command += self._environment(home)
        # the one way a submission's process starts (course.grading.submission.main), wrapped
        command += ["--remount-ro", "/", "--", sys.executable, "-m", "course.grading.submission",
                    "--channel-fd", str(channel_fd), "--job", _PLAN]
        return command

    def server_command(self, control_fd: int) -> list[str]:
        """The ``bwrap`` command line of a grading server that forks each submission (:mod:`._sandbox_server`)."""
        home = SUBMISSION_FOLDER
        command = self._walls(server=True)
        # the forks mount their own in-memory folders over these (each of Limits.scratch bytes)
        command += ["--perms", "0755", "--dir", home]
        command += self._environment(home, start_in="/")
        command += ["--remount-ro", "/", "--", sys.executable, "-m", "course.grading._sandbox_server",
                    "--control-fd", str(control_fd)]
        return command

    def process(self, channel: Any, notebook: Path, cells: list[str], captures: dict, at_end: list,
                time_limit: float) -> "SandboxedProcess":
        """A not yet started process that runs the submission's cells in a fresh sandbox.

        It behaves like the :class:`multiprocessing.Process` :mod:`course.grading.batch` starts
        without a sandbox: ``start``, ``pid``, ``is_alive``, ``kill``, ``join``.
        """
        from course.grading import submission
        uid = self._take_uid()
        plan = {**submission.make_job(cells, captures, at_end, time_limit), "limits": asdict(self.limits), "uid": uid}
        if self.forking:
            return ForkedProcess(self, channel, Path(notebook), json.dumps(plan), uid)
        return SandboxedProcess(self, channel, Path(notebook), json.dumps(plan), uid)

    # -- grading servers (one per submission graded at once) --------------------------

    def _take_server(self) -> "GradingServer":
        with self._lock:
            while self._idle_servers:
                server = self._idle_servers.pop()
                if server.alive():
                    return server
                server.close()
        return GradingServer(self)  # outside the lock: a server takes seconds to import and derive

    def _give_back_server(self, server: "GradingServer") -> None:
        with self._lock:
            if server.alive() and not server.broken:
                self._idle_servers.append(server)
                return
        server.close()

    def prepare(self, count: int) -> None:
        """Start grading servers side by side until ``count`` are idle (a batch's ``jobs``).

        Each takes seconds to import and derive; started at once they cost that once, before
        the batch's clock starts, instead of one after another inside it. A server that
        cannot start is left to the submission that needs it, which then reports why.
        """
        if not self.forking:
            return
        with self._lock:
            missing = count - len(self._idle_servers)
        if missing <= 0:
            return
        # started here, not in helper threads: bubblewrap's --die-with-parent ends a sandbox
        # when the *thread* that started it ends
        starting: list[GradingServer] = []
        for _ in range(missing):
            try:
                starting.append(GradingServer(self, wait=False))
            except (SandboxUnavailable, OSError):
                break
        for server in starting:  # they import side by side; waiting for the first costs the time of all
            try:
                server.wait_until_ready()
            except SandboxUnavailable:
                continue
            self._give_back_server(server)

    def close(self) -> None:
        """End the idle grading servers (a later submission starts new ones)."""
        with self._lock:
            servers = list(self._idle_servers)
            self._idle_servers.clear()
        for server in servers:
            server.close()

    def check(self, timeout: float = 120.0) -> str | None:
        """None when a sandboxed process starts and answers here; otherwise what went wrong.

        Run once per batch by :func:`choose`: a sandbox that cannot start (an interpreter the
        sandbox's uid may not read, a kernel without the namespaces) is found before grading.
        When the forks of a grading server cannot wall themselves in (no nested user
        namespaces here), every submission gets a sandbox and interpreter of its own instead
        (:attr:`forking` False), with a note on stderr.
        """
        if self.forking:
            problem = self._check_once(timeout)
            if problem is None:
                return None
            self.close()
            self.forking = False
            fallback = self._check_once(timeout)
            if fallback is None:
                print(f"note: the sandbox cannot fork submissions from one grading server here ({problem}); "
                      "each submission starts a sandboxed interpreter of its own (about 5 s more each)",
                      file=sys.stderr, flush=True)
            return fallback
        return self._check_once(timeout)

    def _check_once(self, timeout: float) -> str | None:
        from multiprocessing import Pipe

        from course.grading import wire
        ours, theirs = Pipe(duplex=True)
        with tempfile.TemporaryDirectory(prefix="course-sandbox-check-") as folder:
            notebook = Path(folder) / "check.ipynb"
            notebook.write_text("{}", encoding="utf-8")
            process = self.process(theirs, notebook, [], {}, [], 10.0)
            process.capture_errors = True
            try:
                process.start()
                theirs.close()
                deadline = time.monotonic() + timeout
                while True:
                    if not ours.poll(max(deadline - time.monotonic(), 0.0)):
                        return f"the sandboxed process did not answer within {timeout:g} s"
                    message = wire.loads(ours.recv_bytes())
                    if isinstance(message, dict) and "done" in message:
                        return None
            except (EOFError, OSError, wire.WireError, SandboxUnavailable) as problem:
                process.join(10)
                if isinstance(problem, SandboxUnavailable):
                    return str(problem)
                return "the sandboxed process ended at its start: " + process.errors()
            finally:
                ours.close()
                process.kill()
                process.join(10)
                if process._errors is not None:
                    process._errors.close()


def _close_servers(servers: list["GradingServer"]) -> None:
    for server in list(servers):
        server.close()
    servers.clear()


class SandboxedProcess:
    """One submission's sandbox, shaped like a :class:`multiprocessing.Process`."""

    def __init__(self, sandbox: Sandbox, channel: Any, notebook: Path, plan: str, uid: int | None) -> None:
        self.sandbox, self.channel, self.notebook, self.plan, self.uid = sandbox, channel, notebook, plan, uid
        self._popen: subprocess.Popen | None = None
        self._returned = False
        self.capture_errors = False  # keep bubblewrap's and the interpreter's stderr (the check only)
        self._errors: Any = None

    @property
    def pid(self) -> int | None:
        return None if self._popen is None else self._popen.pid

    def start(self) -> None:
        with tempfile.TemporaryFile() as plan_file, open(self.notebook, "rb") as notebook_file:
            plan_file.write(self.plan.encode("utf-8"))
            plan_file.seek(0)
            channel_fd = self.channel.fileno()
            fds = (channel_fd, plan_file.fileno(), notebook_file.fileno())
            command = self.sandbox.command(*fds, self.notebook.name)
            if self.capture_errors:
                self._errors = tempfile.TemporaryFile()
            self._popen = subprocess.Popen(command, pass_fds=fds, stdin=subprocess.DEVNULL,
                                           stdout=subprocess.DEVNULL, stderr=self._errors or subprocess.DEVNULL)

    def errors(self) -> str:
        """What the process wrote to stderr before it ended (with ``capture_errors`` only)."""
        if self._errors is None:
            return "(not kept)"
        self._errors.seek(0)
        return self._errors.read()[-1500:].decode("utf-8", errors="replace").strip() or "(nothing)"

    def is_alive(self) -> bool:
        return self._popen is not None and self._popen.poll() is None

    def kill(self) -> None:
        if self._popen is not None and self._popen.poll() is None:
            self._popen.kill()  # bubblewrap's end ends the sandbox's process namespace

    def join(self, timeout: float | None = None) -> None:
        if self._popen is None:
            return
        try:
            self._popen.wait(timeout)
        except subprocess.TimeoutExpired:
            return
        if not self._returned:
            self._returned = True
            self.sandbox._give_back_uid(self.uid)

    @property
    def exitcode(self) -> int | None:
        return None if self._popen is None else self._popen.poll()


#: Seconds a grading server may take to start (import NumPy, SymPy, IPython, the course, and derive).
SERVER_START_LIMIT = 120.0
#: Seconds a server's fork may take to wall itself in and say it has started.
_FORK_START_LIMIT = 30.0


class GradingServer:
    """One grading server: ``bwrap … python -m course.grading._sandbox_server``, with its control socket."""

    def __init__(self, sandbox: Sandbox, wait: bool = True) -> None:
        import socket
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        # the kernel then writes each sender's pid into its message, as this process numbers it
        ours.setsockopt(socket.SOL_SOCKET, socket.SO_PASSCRED, 1)
        self.control = ours
        self.broken = False
        self._errors = tempfile.TemporaryFile()
        try:
            self.popen = subprocess.Popen(sandbox.server_command(theirs.fileno()), pass_fds=(theirs.fileno(),),
                                          stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                          stderr=self._errors)
        finally:
            theirs.close()
        if wait:
            self.wait_until_ready()

    def wait_until_ready(self) -> None:
        """Wait (at most :data:`SERVER_START_LIMIT` s) until the server has imported and says so."""
        message, _ = self.receive(SERVER_START_LIMIT)
        if not (isinstance(message, dict) and "ready" in message):
            self.close()
            raise SandboxUnavailable("the sandboxed grading server did not start: " + self.errors())

    def errors(self) -> str:
        """The end of what the server wrote to stderr."""
        try:
            self._errors.seek(0)
            return self._errors.read()[-1500:].decode("utf-8", errors="replace").strip() or "(nothing)"
        except (OSError, ValueError):
            return "(not kept)"

    def alive(self) -> bool:
        return not self.broken and self.popen.poll() is None

    def request(self, header: dict, fds: list[int]) -> None:
        import socket
        socket.send_fds(self.control, [json.dumps(header).encode("utf-8")], fds)

    def receive(self, timeout: float | None) -> tuple[dict | None, int | None]:
        """The next message and its sender's pid; ``(None, None)`` after ``timeout`` s; the server's end breaks it."""
        import select
        import socket
        import struct
        if timeout is not None:
            ready, _, _ = select.select([self.control], [], [], max(timeout, 0.0))
            if not ready:
                return None, None
        try:
            data, ancillary, _, _ = self.control.recvmsg(65536, socket.CMSG_SPACE(struct.calcsize("3i")))
        except OSError:
            data = b""
        if not data:
            self.broken = True
            return {"ended": None, "problem": "the grading server ended: " + self.errors()}, None
        sender = None
        for level, kind, payload in ancillary:
            if level == socket.SOL_SOCKET and kind == socket.SCM_CREDENTIALS:
                sender = struct.unpack("3i", payload[:struct.calcsize("3i")])[0]
        try:
            return json.loads(data.decode("utf-8")), sender
        except ValueError:
            self.broken = True
            return {"ended": None, "problem": "the grading server sent something unreadable"}, None

    def close(self) -> None:
        try:
            self.control.close()  # the server ends at the end of its control socket
        except OSError:
            pass
        try:
            self.popen.wait(5)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            self.popen.wait(5)
        self._errors.close()


class ForkedProcess:
    """One submission forked from a grading server in its sandbox, shaped like a :class:`multiprocessing.Process`.

    ``pid`` is the submission's first process (the first of its own process namespace): killing
    it ends every process the submission started.
    """

    def __init__(self, sandbox: Sandbox, channel: Any, notebook: Path, plan: str, uid: int | None) -> None:
        self.sandbox, self.channel, self.notebook, self.plan, self.uid = sandbox, channel, notebook, plan, uid
        self.server: GradingServer | None = None
        self.capture_errors = False  # the check's wish; a server keeps its stderr anyway
        self._errors = None
        self._pid: int | None = None
        self._pidfd: int | None = None
        self._ended = False
        self._returned = False
        self._exitcode: int | None = None
        self._problem: str | None = None
        self._lock = threading.Lock()

    @property
    def pid(self) -> int | None:
        return self._pid

    def start(self) -> None:
        self.server = self.sandbox._take_server()
        header = {"name": self.notebook.name, "uid": self.uid, "scratch": int(self.sandbox.limits.scratch)}
        with tempfile.TemporaryFile() as plan_file, open(self.notebook, "rb") as notebook_file:
            plan_file.write(self.plan.encode("utf-8"))
            plan_file.seek(0)
            self.server.request(header, [self.channel.fileno(), plan_file.fileno(), notebook_file.fileno()])
        deadline = time.monotonic() + _FORK_START_LIMIT
        while self._pid is None and not self._ended:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self.server.broken = True  # a server whose fork hangs is not used again
                raise SandboxUnavailable(f"the sandboxed submission did not start within {_FORK_START_LIMIT:g} s")
            self._read(remaining)
        if self._pid is None:
            raise SandboxUnavailable("the sandboxed submission could not start: "
                                     + (self._problem or f"it ended with code {self._exitcode}"))

    def _read(self, timeout: float | None) -> None:
        with self._lock:
            if self._ended or self.server is None:
                return
            message, sender = self.server.receive(timeout)
            if message is None:
                return
            if "started" in message and sender is not None:
                self._pid = sender
                try:
                    self._pidfd = os.pidfd_open(sender)
                except (AttributeError, OSError):
                    self._pidfd = None
            if "problem" in message:
                self._problem = str(message["problem"])[:500]
            if "ended" in message:
                self._ended = True
                self._exitcode = message["ended"]

    def errors(self) -> str:
        """What went wrong at the start (the server's own stderr if it ended)."""
        return self._problem or (self.server.errors() if self.server is not None else "(nothing)")

    def is_alive(self) -> bool:
        if self.server is None or self._ended:
            return False
        self._read(0.0)
        return not self._ended

    def kill(self) -> None:
        if self._pid is None or self._ended:
            return
        import signal
        try:
            if self._pidfd is not None:
                signal.pidfd_send_signal(self._pidfd, signal.SIGKILL)
            else:
                os.kill(self._pid, signal.SIGKILL)
        except (OSError, ValueError):
            pass

    def join(self, timeout: float | None = None) -> None:
        if self.server is None:
            return
        deadline = None if timeout is None else time.monotonic() + timeout
        while not self._ended:
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                return
            self._read(remaining)
        with self._lock:
            if self._returned:
                return
            self._returned = True
        if self._pidfd is not None:
            os.close(self._pidfd)
            self._pidfd = None
        self.sandbox._give_back_server(self.server)
        self.sandbox._give_back_uid(self.uid)

    @property
    def exitcode(self) -> int | None:
        return self._exitcode if self._ended else None


def _has_account(uid: int) -> bool:
    import pwd
    try:
        pwd.getpwuid(uid)
    except KeyError:
        return False
    return True


def _processes_of(uid: int) -> list[int]:
    """Process ids of ``uid`` (Linux /proc)."""
    found = []
    try:
        entries = os.listdir("/proc")
    except OSError:
        return found
    for entry in entries:
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/status", encoding="ascii", errors="replace") as status:
                    for line in status:
                        if line.startswith("Uid:"):
                            if int(line.split()[1]) == uid:
                                found.append(int(entry))
                            break
            except (OSError, ValueError, IndexError):
                continue
    return found


# ======================================================================================
# Choosing, and the command line
# ======================================================================================


def choose(mode: str = "auto", limits: Limits | None = None, require: bool = False,
           first_uid: int = SANDBOX_UID) -> Sandbox | None:
    """The sandbox to grade in: a :class:`Sandbox`, or None for none.

    Parameters
    ----------
    mode : {"auto", "bubblewrap", "none"}
        ``auto`` uses bubblewrap where it works and otherwise warns (on stderr) that
        student code runs unsandboxed; ``bubblewrap`` requires it; ``none`` grades
        unsandboxed (for trusted notebooks only).
    require : bool
        Raise :class:`SandboxUnavailable` instead of grading unsandboxed (``--require-sandbox``).
    """
    if mode not in {"auto", "bubblewrap", "none"}:
        raise ValueError(f"the sandbox must be 'auto', 'bubblewrap' or 'none', not {mode!r}")
    if mode == "none":
        if require:
            raise SandboxUnavailable("--require-sandbox and --sandbox none contradict each other")
        return None
    bwrap = find_bubblewrap()
    reason = unavailable_reason() if bwrap is None else None
    if bwrap is not None:
        made = Sandbox(bwrap, limits, first_uid)
        problem = made.check()
        if problem is None:
            return made
        reason = f"bubblewrap is installed but the sandbox does not work here: {problem}"
    if reason is not None:
        if require or mode == "bubblewrap":
            raise SandboxUnavailable(f"no sandbox for student code: {reason}. Install bubblewrap, "
                                     "or grade with --docker where a Docker daemon runs.")
        print(f"WARNING: student code runs UNSANDBOXED, with your rights: it can read, change and "
              f"delete your files and use the network. {reason}. Use --require-sandbox to refuse "
              "grading without a sandbox.", file=sys.stderr, flush=True)
    return None


def _bytes(text: str) -> int:
    """``2G``, ``512M``, ``64k`` or a number of bytes."""
    units = {"k": 1024, "m": 1024 ** 2, "g": 1024 ** 3, "t": 1024 ** 4}
    text = text.strip().lower().removesuffix("ib").removesuffix("b")
    factor = units.get(text[-1:], 1)
    number = text[:-1] if text[-1:] in units else text
    try:
        value = float(number) * factor
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a size (e.g. 2G, 512M)") from None
    return int(value)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The sandbox's options of ``python -m course.grade``."""
    group = parser.add_argument_group("sandbox (bubblewrap)")
    group.add_argument("--sandbox", choices=["auto", "bubblewrap", "none"], default="auto",
                       help="auto (default): bubblewrap where it works, else a warning and no sandbox; "
                            "none: trusted notebooks only")
    group.add_argument("--require-sandbox", action="store_true",
                       help="refuse to grade when no sandbox can be made")
    group.add_argument("--memory-limit", type=_bytes, default=MEMORY_LIMIT,
                       help="address space per process (default 2G)")
    group.add_argument("--cpu-limit", type=float, default=CPU_LIMIT,
                       help=f"CPU seconds per process (default {CPU_LIMIT:g})")
    group.add_argument("--process-limit", type=int, default=PROCESS_LIMIT,
                       help=f"processes and threads per submission (default {PROCESS_LIMIT})")
    group.add_argument("--file-size-limit", type=_bytes, default=FILE_SIZE_LIMIT,
                       help="largest file a submission may write (default 64M)")
    group.add_argument("--scratch-limit", type=_bytes, default=SCRATCH_LIMIT,
                       help="size of the in-memory submission folder, /tmp and /dev/shm (default 256M)")
    group.add_argument("--sandbox-uid", type=int, default=SANDBOX_UID,
                       help=f"as root: first uid the submissions run as, one per job (default {SANDBOX_UID})")


def from_arguments(args: argparse.Namespace) -> Sandbox | None:
    """:func:`choose` with the options of :func:`add_arguments`."""
    limits = Limits(memory=args.memory_limit, cpu_seconds=args.cpu_limit, processes=args.process_limit,
                    file_size=args.file_size_limit, scratch=args.scratch_limit)
    return choose(args.sandbox, limits, require=args.require_sandbox, first_uid=args.sandbox_uid)
