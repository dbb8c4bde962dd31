"""Writing files so that a full disk or a kill never leaves half a file under its real name.

Every file the workbook writes (notebooks, exported pages, grades, feedback, journals) goes
through these functions: the bytes are written to a temporary file in the target's own
folder, flushed and synced, and only then renamed over the target. A rename inside one
folder is atomic on Linux, macOS and Windows (``os.replace``), so a reader sees either the
old file or the whole new one, never a truncated one.

A write that fails (the disk is full, the folder is read-only) removes its temporary file
and raises :class:`AtomicWriteError`, a ``OSError`` whose message is one line that names
the file and the reason ("disk full", "permission denied", ...), so that a command can
print it as it is.

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> target = write_text(folder / "grades.csv", "student,points\\n")
>>> target.read_text()
'student,points\\n'
>>> sorted(path.name for path in folder.iterdir())   # no temporary file is left behind
['grades.csv']
"""

from __future__ import annotations

import errno
import json
import os
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["AtomicWriteError", "TEMPORARY_PREFIX", "write_bytes", "write_text", "write_json",
           "write_notebook", "is_temporary", "describe_os_error"]

#: Temporary files start with this prefix (and end in ``.tmp``), so that a tool that lists a
#: folder can skip what an interrupted write left behind.
TEMPORARY_PREFIX = ".course-partial-"


class AtomicWriteError(OSError):
    """A file could not be written; the message is one line naming the file and the reason."""


def describe_os_error(error: OSError) -> str:
    """A short reason for ``error`` in words a user knows ("disk full", "permission denied")."""
    reasons = {
        errno.ENOSPC: "disk full",
        errno.EDQUOT: "disk quota exceeded",
        errno.EACCES: "permission denied",
        errno.EPERM: "permission denied",
        errno.EROFS: "read-only file system",
        errno.ENOTDIR: "a part of the path is a file, not a folder",
        errno.EISDIR: "it is a folder",
        errno.ENOENT: "the folder does not exist",
        errno.ENAMETOOLONG: "the name is too long",
    }
    return reasons.get(error.errno, error.strerror or type(error).__name__)


def is_temporary(path: str | os.PathLike[str]) -> bool:
    """True for a temporary file that one of these functions writes before its rename."""
    name = Path(path).name
    return name.startswith(TEMPORARY_PREFIX) and name.endswith(".tmp")


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, then rename).

    Parameters
    ----------
    path
        The target file. Its folder must exist; an existing file is replaced as a whole.
    data
        The file's complete contents.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    AtomicWriteError
        The file could not be written (the disk is full, the folder is missing or
        read-only, ...). The target is then unchanged and no temporary file is left.
    """
    target = Path(path)
    folder = target.parent
    try:
        descriptor, temporary = tempfile.mkstemp(prefix=TEMPORARY_PREFIX, suffix=".tmp",
                                                 dir=folder)
    except OSError as error:
        raise AtomicWriteError(error.errno,
                               f"cannot write {target}: {describe_os_error(error)}") from None
    try:
        with os.fdopen(descriptor, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        _keep_mode(target, temporary)
        os.replace(temporary, target)
    except BaseException as error:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        if isinstance(error, OSError):
            raise AtomicWriteError(error.errno,
                                   f"cannot write {target}: {describe_os_error(error)}") from None
        raise
    return target


def write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; see :func:`write_bytes`.

    Newlines are written as they are (``\\n``) on every platform, so that a file written on
    Windows is byte-identical to one written on Linux.
    """
    return write_bytes(path, text.encode(encoding))


def write_json(path: str | os.PathLike[str], value: Any, *, indent: int | None = 1,
               ensure_ascii: bool = False, sort_keys: bool = False) -> Path:
    """Write ``value`` as JSON (with a final newline) to ``path`` atomically."""
    text = json.dumps(value, indent=indent, ensure_ascii=ensure_ascii, sort_keys=sort_keys)
    return write_text(path, text + "\n")


def write_notebook(path: str | os.PathLike[str], notebook: Any) -> Path:
    """Write a notebook (an ``nbformat.NotebookNode``) to ``path`` atomically.

    The text is what ``nbformat.write`` would write, so a notebook written here is
    byte-identical to one written by nbformat or JupyterLab.
    """
    import nbformat  # only the writers of notebooks pay for it

    return write_text(path, nbformat.writes(notebook) + "\n")


def _keep_mode(target: Path, temporary: str) -> None:
    """Give the new file the old file's permissions, or the usual ones for a new file.

    ``mkstemp`` creates files readable by their owner only; a file the workbook writes
    should have the permissions any other new file in that folder would get.
    """
    try:
        mode = target.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    try:
        os.chmod(temporary, mode)
    except OSError:
        pass
