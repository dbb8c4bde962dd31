"""Running a command as an unprivileged user (uid 65534) from a root test, shared by tests.

A checkout that other users cannot reach (under /root, or cloned into a 0700 ``mktemp``
folder, as CI does) would make such a command fail with "No module named 'course'"
instead of testing what it should. bubblewrap then replaces the closed folder by an
empty one in which only the paths the command needs are bound, read-only.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

__all__ = ["NOBODY", "closed_folder", "as_unprivileged_user"]

NOBODY = 65534


def closed_folder(path: str) -> Path | None:
    """The outermost folder above ``path`` that other users cannot pass (no o+x), if any."""
    for parent in reversed(Path(path).parents):
        if parent != Path("/") and not os.stat(parent).st_mode & stat.S_IXOTH:
            return parent
    return None


def as_unprivileged_user(command: list[str], visible: list[str], user: int = NOBODY) -> list[str]:
    """``command`` run as ``user`` (root only), with ``visible`` made reachable first.

    Without a closed folder above any of ``visible`` this is plain ``setpriv``; otherwise
    the closed folder is replaced by an empty one (bubblewrap), the folders down to each
    visible path are made passable in it, and the path itself is bound read-only.
    """
    switch = ["setpriv", "--reuid", str(user), "--regid", str(user), "--clear-groups", "--"]
    closed_paths = [path for path in visible if closed_folder(path) is not None]
    if not closed_paths:
        return [*switch, *command]
    outer = ["bwrap", "--dev-bind", "/", "/"]
    for closed in sorted({str(closed_folder(path)) for path in closed_paths}):
        outer += ["--tmpfs", closed]
    for path in closed_paths:
        closed = closed_folder(path)
        for parent in reversed(Path(path).parents):
            if parent != closed and closed in parent.parents:
                outer += ["--perms", "0755", "--dir", str(parent)]
        outer += ["--ro-bind", path, path]
    return [*outer, *switch, *command]
