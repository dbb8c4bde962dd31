"""The grading server inside one bubblewrap sandbox: it imports once, then forks each submission.

:class:`course.grading.sandbox.Sandbox` starts this module as ``python -m
course.grading._sandbox_server --control-fd N`` inside a sandbox of bubblewrap (read-only
system, no network, no host files, a process namespace of its own). It imports what every
submission needs (:mod:`course.grading._server`: NumPy, SymPy, IPython, the course and its
derivations) and waits. For each submission the grader sends over the control socket a
short request and three file descriptors (the submission's channel, its job, its notebook);
the server forks, and the fork walls itself in further before any student code runs:

1. namespaces of its own: mounts, processes and IPC (and, when the grader is not root, a
   user namespace that maps only the grader's uid, which lets it make the other three);
2. in-memory folders of its own, mounted over the server's: ``/tmp``, ``/dev/shm`` and the
   submission folder (each :attr:`Limits.scratch` bytes), with the notebook copied in;
3. a second fork, the first process of the new process namespace: when it ends, or is
   killed, the kernel ends every process the submission started (``setsid`` ones too),
   and its own ``/proc`` shows no other process of the sandbox;
4. no way back: as root it drops to the submission's own uid (every capability gone),
   otherwise it drops every capability of its user namespace; ``no_new_privs``; then the
   resource limits, and :func:`course.grading.submission.start_job` runs the cells.

That process tells the grader its process id by a message on the control socket (the
kernel writes the sender's pid into it, as the grader's process namespace numbers it),
then closes that socket: the grader kills a submission by that pid. The server answers each
request with ``{"forked": …}`` and, when the submission's processes have ended, ``{"ended":
exit code}``; it grades one submission at a time and keeps nothing of it. Linux only: it
is started only where bubblewrap runs.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import signal
import socket
import sys
from collections.abc import Sequence
from typing import Any

# where the submission's folder is inside the sandbox (its working directory)
from course.grading.sandbox import SUBMISSION_FOLDER


# <sched.h>, <sys/mount.h>, <sys/prctl.h>, <linux/capability.h>: the same numbers on every Linux architecture
_CLONE_NEWNS, _CLONE_NEWIPC, _CLONE_NEWUSER, _CLONE_NEWPID = 0x00020000, 0x08000000, 0x10000000, 0x20000000
_MS_NOSUID, _MS_NODEV, _MS_NOEXEC, _MS_BIND, _MS_REC, _MS_PRIVATE = 2, 4, 8, 4096, 16384, 1 << 18
_PR_SET_PDEATHSIG, _PR_SET_DUMPABLE, _PR_SET_NO_NEW_PRIVS = 1, 4, 38
_CAPABILITY_VERSION_3 = 0x20080522


class SetupError(RuntimeError):
    """A namespace, mount or capability call failed while walling a submission in."""


def _libc() -> Any:
    return ctypes.CDLL(None, use_errno=True)


def _call(result: int, what: str) -> None:
    if result != 0:
        number = ctypes.get_errno()
        raise SetupError(f"{what}: {os.strerror(number)}")


def _mount(libc: Any, source: str, target: str, kind: str | None, flags: int, options: str | None = None) -> None:
    _call(libc.mount(source.encode(), target.encode(), None if kind is None else kind.encode(),
                     ctypes.c_ulong(flags), None if options is None else options.encode()),
          f"mount {kind or source} on {target}")


def _write(path: str, text: str) -> None:
    with open(path, "w", encoding="ascii") as file:
        file.write(text)


def _drop_capabilities(libc: Any) -> None:
    """Every capability of this process's user namespace, gone (``capset`` with empty sets)."""
    class Header(ctypes.Structure):
        _fields_ = [("version", ctypes.c_uint32), ("pid", ctypes.c_int)]

    class Data(ctypes.Structure):
        _fields_ = [("effective", ctypes.c_uint32), ("permitted", ctypes.c_uint32),
                    ("inheritable", ctypes.c_uint32)]

    header = Header(_CAPABILITY_VERSION_3, 0)
    empty = (Data * 2)()
    _call(libc.capset(ctypes.byref(header), empty), "capset")


def _own_namespaces(libc: Any, as_root: bool, scratch: int) -> None:
    """Namespaces and in-memory folders of this process's own (step 1 and 2 of the module's list)."""
    if as_root:
        _call(libc.unshare(_CLONE_NEWNS | _CLONE_NEWPID | _CLONE_NEWIPC), "unshare")
    else:
        uid, gid = os.getuid(), os.getgid()
        _call(libc.unshare(_CLONE_NEWUSER | _CLONE_NEWNS | _CLONE_NEWPID | _CLONE_NEWIPC), "unshare")
        _write("/proc/self/setgroups", "deny")
        _write("/proc/self/uid_map", f"{uid} {uid} 1")
        _write("/proc/self/gid_map", f"{gid} {gid} 1")
    _mount(libc, "none", "/", None, _MS_REC | _MS_PRIVATE)
    for folder in ("/tmp", "/dev/shm", SUBMISSION_FOLDER):
        # what the sandbox shows inside the folder (a checkout or venv under /tmp) stays shown
        kept = [(path, os.open(path, os.O_PATH | os.O_DIRECTORY)) for path in _mounted_below(folder)]
        _mount(libc, "tmpfs", folder, "tmpfs", _MS_NOSUID | _MS_NODEV, f"size={int(scratch)},mode=1777")
        for path, handle in kept:
            os.makedirs(path, mode=0o755, exist_ok=True)
            _mount(libc, f"/proc/self/fd/{handle}", path, None, _MS_BIND | _MS_REC)
            os.close(handle)


def _mounted_below(folder: str) -> list[str]:
    """The outermost mount points strictly inside ``folder`` (``/proc/self/mountinfo``)."""
    found: list[str] = []
    with open("/proc/self/mountinfo", encoding="utf-8", errors="replace") as table:
        for line in table:
            fields = line.split()
            if len(fields) > 4:
                # the kernel writes a space in a path as \040
                point = fields[4].replace("\\040", " ")
                if point.startswith(folder.rstrip("/") + "/"):
                    found.append(point)
    found.sort(key=len)
    outermost: list[str] = []
    for point in found:
        if not any(point == other or point.startswith(other + "/") for other in outermost):
            outermost.append(point)
    return outermost


def _close_all_but(keep: Sequence[int]) -> None:
    highest = os.sysconf("SC_OPEN_MAX") if hasattr(os, "sysconf") else 1024
    low = 3
    for fd in sorted(keep):
        os.closerange(low, fd)
        low = fd + 1
    os.closerange(low, highest)


def _submission(control: socket.socket, request: dict, fds: list[int]) -> None:
    """The fork of one submission (never returns): namespaces, folders, then its cells."""
    from multiprocessing.connection import Connection

    from course.grading import submission
    channel_fd, job_fd, notebook_fd = fds
    libc = _libc()
    as_root = request.get("uid") is not None
    _own_namespaces(libc, as_root, int(request["scratch"]))
    first = os.fork()
    if first != 0:
        # this process stays in the server's process namespace only to report the end
        _close_all_but([])
        _, status = os.waitpid(first, 0)
        os._exit(os.waitstatus_to_exitcode(status) & 0xFF)
    # the first process of the submission's own process namespace
    _call(libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0), "prctl(PDEATHSIG)")
    _mount(libc, "proc", "/proc", "proc", _MS_NOSUID | _MS_NODEV | _MS_NOEXEC)
    with os.fdopen(job_fd, "rb") as job_file:
        job = json.loads(job_file.read().decode("utf-8"))
    name = os.path.basename(str(request["name"]))
    target = os.path.join(SUBMISSION_FOLDER, name)
    with os.fdopen(notebook_fd, "rb") as source, open(target, "wb") as copy:
        while True:
            block = source.read(1 << 20)
            if not block:
                break
            copy.write(block)
    os.chmod(target, 0o666)
    job["workdir"] = SUBMISSION_FOLDER
    control.send(json.dumps({"started": True}).encode())  # the kernel adds this process's pid
    control.close()
    _close_all_but([channel_fd])
    _call(libc.prctl(_PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0), "prctl(NO_NEW_PRIVS)")
    if not as_root:
        _drop_capabilities(libc)
        _call(libc.prctl(_PR_SET_DUMPABLE, 0, 0, 0, 0), "prctl(DUMPABLE)")
    # as root, start_job's confine() drops to the submission's uid (and so every capability)
    submission.start_job(Connection(channel_fd), job)


def serve(control: socket.socket) -> None:
    """Answer requests until the grader closes the control socket."""
    import course.grading._server  # noqa: F401 - imported and derived once, for every fork
    libc = _libc()
    # no submission may read or write this process's memory through /proc (nor ptrace it)
    _call(libc.prctl(_PR_SET_DUMPABLE, 0, 0, 0, 0), "prctl(DUMPABLE)")
    control.send(json.dumps({"ready": os.getpid()}).encode())
    while True:
        try:
            message, fds, _, _ = socket.recv_fds(control, 65536, 8)
        except OSError:
            return
        if not message:
            for fd in fds:
                os.close(fd)
            return
        request = json.loads(message.decode("utf-8"))
        if len(fds) != 3:
            for fd in fds:
                os.close(fd)
            control.send(json.dumps({"ended": 70, "problem": "a request without its three files"}).encode())
            continue
        child = os.fork()
        if child == 0:
            code = 70
            try:
                _submission(control, request, fds)
            except BaseException as problem:  # noqa: BLE001 - reported, then this fork ends
                try:
                    control.send(json.dumps({"problem": f"{type(problem).__name__}: {problem}"[:500]}).encode())
                except OSError:
                    pass
            finally:
                os._exit(code)
        for fd in fds:
            os.close(fd)
        control.send(json.dumps({"forked": child}).encode())
        _, status = os.waitpid(child, 0)
        control.send(json.dumps({"ended": os.waitstatus_to_exitcode(status)}).encode())


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m course.grading._sandbox_server --control-fd N`` (started by the sandbox only)."""
    parser = argparse.ArgumentParser(prog="python -m course.grading._sandbox_server")
    parser.add_argument("--control-fd", type=int, required=True, help="the grader's control socket")
    args = parser.parse_args(argv)
    control = socket.socket(fileno=args.control_fd)
    serve(control)
    sys.exit(0)


if __name__ == "__main__":
    main()
