"""Stop a process and everything it started, also processes in sessions of their own.

Linux only (it reads ``/proc``); the browser test that uses it is Linux-only too.

JupyterLab starts each kernel in a new session, so killing the server's process
group leaves the kernels running, and once the server is gone they belong to init and
no longer look like its children. :func:`watch` therefore notes the whole tree while
the server lives and, when the process that started it dies by any signal (a CI
timeout, ``kill``, Ctrl-C), stops every process it noted::

    python tests/process_tree.py WATCHED_PID ROOT_PID
"""

from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path

POLL_SECONDS = 0.3
GRACE_SECONDS = 10.0


def _fields(pid: int) -> list[str] | None:
    """/proc/PID/stat from field 3 (state) on; the command name may contain spaces."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def _parent_of(pid: int) -> int | None:
    fields = _fields(pid)
    return int(fields[1]) if fields else None


def started(pid: int) -> int | None:
    """When ``pid`` started (clock ticks since boot): tells a process from a later one
    that got the same number."""
    fields = _fields(pid)
    return int(fields[19]) if fields else None


def alive(pid: int, start: int | None = None) -> bool:
    """Whether ``pid`` runs (a zombie, finished but not yet reaped, counts as stopped),
    and, when ``start`` is given, is the process that started then."""
    fields = _fields(pid)
    if fields is None or fields[0] in ("Z", "X"):
        return False
    return start is None or int(fields[19]) == start


def descendants(pid: int) -> set[int]:
    """Every process below ``pid`` in the process tree, now."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            parent = _parent_of(int(entry.name))
            if parent is not None:
                children.setdefault(parent, []).append(int(entry.name))
    found: set[int] = set()
    todo = [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def stop(pids: dict[int, int | None], grace: float = GRACE_SECONDS) -> None:
    """SIGTERM each process (pid → start time) with its process group, then SIGKILL what
    is left after ``grace``."""
    own_group = os.getpgrp()
    pids = {pid: start for pid, start in pids.items() if pid != os.getpid()}

    def running():
        return [pid for pid, start in pids.items() if alive(pid, start)]

    for sig in (signal.SIGTERM, signal.SIGKILL):
        for pid in running():
            try:
                group = os.getpgid(pid)
                if group != own_group:
                    os.killpg(group, sig)
                os.kill(pid, sig)
            except (ProcessLookupError, PermissionError):
                pass
        deadline = time.monotonic() + grace
        while time.monotonic() < deadline and running():
            time.sleep(0.1)
        if not running():
            return


def tree(root: int) -> dict[int, int | None]:
    """``root`` and every process below it now, each with its start time."""
    return {pid: started(pid) for pid in {root, *descendants(root)}}


def stop_tree(root: int, known: dict[int, int | None] | None = None) -> None:
    """Stop ``root``, every process below it now, and the ``known`` ones it started before."""
    stop({**(known or {}), **tree(root)})


def watch(watched: int, root: int) -> None:
    """Note ``root``'s tree until ``watched`` or ``root`` ends, then stop all of it."""
    known: dict[int, int | None] = {}
    while alive(watched) and alive(root):
        known.update({pid: start for pid, start in tree(root).items() if start is not None})
        time.sleep(POLL_SECONDS)
    stop_tree(root, known)


if __name__ == "__main__":
    watch(int(sys.argv[1]), int(sys.argv[2]))
