"""A submission's side of grading: run its cells in a fresh process, send only data.

:mod:`course.grade` starts one process per submission with :func:`process_context` and
:func:`submission_main`. That process runs the notebook's code cells in order, each check
cell without its check call (:func:`without_check`), and right after each check cell
sends the values of the exercise's answer names as plain data (:mod:`course.wire`).
Then it answers the grader's calls of the student's functions until the grader closes
the connection. It never sees a hidden test, a graded case before the call that uses
it, or the grader's results; this is the process a sandbox wraps.

Messages sent: ``{"cell": i}`` before each cell, ``{"error": …}`` when a cell raises,
``{"exited": i, "status": …}`` when cell i calls ``os._exit`` (the cells after it are not run),
``{"capture": key, "values": […]}`` after each check cell, ``{"done": …}`` at the end;
then ``{"call": f, "id": n, "args": […]}`` is answered with ``{"id": n, "returned": …}``
or ``{"id": n, "raised": [type, message]}``.
"""

from __future__ import annotations

import io
import multiprocessing
import os
import queue
import struct
import signal
import sys
import threading
import time
from collections.abc import Sequence
from typing import Any

from course import wire
from course.points import check_call

__all__ = ["OUTPUT_LIMIT", "PRELOAD", "COMMAND", "process_context", "start", "without_check",
           "run_submission", "submission_main", "StreamChannel", "main", "NotebookExit",
           "leave_terminal_group"]

#: Characters of a submission's printed output kept in its own process (its size is
#: reported to the grader; the text never leaves the process).
OUTPUT_LIMIT = 10_000

#: The module the grading server imports once, before forking a process per submission.
PRELOAD = ["course._grading_server"]

#: A submission's process as a command of its own (``--isolation subprocess`` of
#: course.grade): the job and every message travel over its stdin and stdout, so a
#: sandbox (bubblewrap, a container) can wrap exactly this command.
COMMAND = [sys.executable, "-m", "course.submission"]


def process_context() -> multiprocessing.context.BaseContext:
    """Fork every process from one server that has imported the course (POSIX), else spawn."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(PRELOAD)
        return context
    return multiprocessing.get_context("spawn")


_STARTING = threading.Lock()


def start(process: Any) -> None:
    """Start a process of :func:`process_context` without it re-running the caller's main script.

    multiprocessing starts a forkserver or spawn child by running the parent's ``__main__``
    again (a lecturer's script, ``python -m course.grade`` itself); the children need only
    what the server preloaded, so the main module is anonymous while they start.
    """
    main = sys.modules.get("__main__")
    with _STARTING:
        saved = {name: main.__dict__[name] for name in ("__spec__", "__file__")
                 if main is not None and name in main.__dict__}
        try:
            if main is not None:
                main.__dict__["__spec__"] = None
                main.__dict__.pop("__file__", None)
            process.start()
        finally:
            if main is not None:
                main.__dict__.update(saved)


def without_check(source: str) -> str:
    """A check cell's code without its ``checks.<name>(…)`` call: the grader judges, not the cell."""
    call = check_call(source)
    if call is None:
        return source
    lines = source.split("\n")
    return "\n".join(lines[: call.lineno - 1] + lines[call.end_lineno:])


class _BoundedOutput(io.TextIOBase):
    """A stream that keeps the first ``limit`` characters and counts the rest."""

    def __init__(self, limit: int) -> None:
        self.kept: list[str] = []
        self.size = 0
        self.limit = limit

    def writable(self) -> bool:
        return True

    def write(self, text: Any) -> int:
        text = str(text)
        if self.size < self.limit:
            self.kept.append(text[: self.limit - self.size])
        self.size += len(text)
        return len(text)

    def flush(self) -> None:
        pass


def leave_terminal_group() -> None:
    """Leave the grader's process group (POSIX): a Ctrl-C at the terminal reaches the grader only.

    The grader then ends its submissions itself and keeps their results apart: a submission
    interrupted by the lecturer's Ctrl-C is not a submission that reached its time limit.
    """
    if hasattr(os, "setpgid"):
        try:
            os.setpgid(0, 0)
        except OSError:
            pass


class NotebookExit(BaseException):
    """Raised by ``os._exit`` in a submission's cells: the notebook ends, its process stays.

    The process must stay to run the student's functions on the grader's cases; the
    cells after the one that called it are not run, as in Jupyter, and the grader says so.
    """

    def __init__(self, status: Any = 0) -> None:
        super().__init__(status)
        self.status = status


#: The real ``os._exit``, for this module's own end of a process.
_real_exit = os._exit


def _exit_in_cell(status: Any = 0) -> None:
    raise NotebookExit(status)


def _capture(expressions: Sequence[str], namespace: dict, functions: list) -> list:
    values = []
    for expression in expressions:
        try:
            value = eval(expression, namespace)  # the autograder's answer name, e.g. "a"
        except BaseException as problem:  # noqa: BLE001 - anything the answer's code raises
            values.append({"missing": f"{type(problem).__name__}: {problem}"[:500]})
            continue
        try:
            values.append({"value": wire.encode(value, functions)})
        except BaseException as problem:  # noqa: BLE001
            values.append({"missing": f"the answer could not be read: {type(problem).__name__}"})
    return values


def run_submission(channel: Any, cells: Sequence[str], captures: dict[int, list[tuple[str, list[str]]]],
                    at_end: list[tuple[str, list[str]]], workdir: str, time_limit: float) -> None:
    """Run a submission's cells in this (fresh) process; answer the grader's calls.

    ``cells`` are the code cells (check calls removed), ``captures[i]`` the (exercise,
    answer names) to send after cell i, ``at_end`` those whose check cell is missing,
    ``time_limit`` the seconds all cells may take before the running one is interrupted.
    """
    try:
        os.chdir(workdir)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        stdin = os.open(os.devnull, os.O_RDONLY)
        os.dup2(stdin, 0)
    except OSError:
        pass
    # Interrupting a cell at the time limit is a SIGINT to this thread. It must have Python's
    # handler: a process started with SIGINT ignored (a background job) keeps it ignored, and
    # pid 1 of a process namespace (a sandbox) ignores every signal it has no handler for.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    leave_terminal_group()
    os._exit = _exit_in_cell
    output = _BoundedOutput(OUTPUT_LIMIT)
    sys.stdout = sys.stderr = output
    sys.stdin = io.StringIO()
    send = channel.send_bytes

    from IPython.core.interactiveshell import InteractiveShell
    shell = InteractiveShell.instance(colors="nocolor")
    namespace = shell.user_ns
    # exit() and quit() raise SystemExit, as in plain Python (IPython's would only ask to stop)
    namespace["exit"] = namespace["quit"] = sys.exit
    functions: list = []
    started_at = time.time()  # the process and its shell are ready: the rest is the notebook's work

    interrupted = threading.Event()

    def interrupt() -> None:
        interrupted.set()
        if hasattr(signal, "pthread_kill"):  # a real SIGINT also wakes a sleeping main thread
            signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)
        else:
            import _thread
            _thread.interrupt_main()

    watchdog = threading.Timer(time_limit, interrupt)
    watchdog.daemon = True
    watchdog.start()
    stopped_at = None
    try:
        for index, source in enumerate(cells):
            if interrupted.is_set():
                stopped_at = index
                break
            send(wire.dumps({"cell": index}))
            if source.strip():
                result = shell.run_cell(source, store_history=False, silent=False)
                error = result.error_in_exec or result.error_before_exec
                if interrupted.is_set():
                    stopped_at = index
                    break
                if isinstance(error, NotebookExit):
                    send(wire.dumps({"exited": index, "status": str(error.status)[:40]}))
                    break
                if error is not None:
                    send(wire.dumps({"error": index, "type": type(error).__name__,
                                     "message": str(error)[:300]}))
            for key, expressions in captures.get(index, []):
                send(wire.dumps({"capture": key, "values": _capture(expressions, namespace, functions)}))
    except KeyboardInterrupt:
        stopped_at = -1 if stopped_at is None else stopped_at
    watchdog.cancel()
    for key, expressions in at_end:
        send(wire.dumps({"capture": key, "values": _capture(expressions, namespace, functions)}))
    send(wire.dumps({"done": {"stopped_at": stopped_at, "output_size": output.size, "started_at": started_at}}))
    _serve_calls(channel, functions)


def _serve_calls(channel: Any, functions: list) -> None:
    while True:
        try:
            request = wire.loads(channel.recv_bytes())
        except (EOFError, OSError):
            break
        call_id = request.get("id") if isinstance(request, dict) else None
        try:
            function = functions[int(request["call"])]
            arguments = wire.decode(request["args"])
        except Exception as problem:  # noqa: BLE001 - a grader bug, reported back
            channel.send_bytes(wire.dumps({"id": call_id, "raised": ["GraderError", str(problem)]}))
            continue
        try:
            returned = function(*arguments)
            reply = {"id": call_id, "returned": wire.encode(returned, [])}
        except BaseException as problem:  # noqa: BLE001 - SystemExit and KeyboardInterrupt too
            reply = {"id": call_id, "raised": [type(problem).__name__, str(problem)[:500]]}
        channel.send_bytes(wire.dumps(reply))
    _real_exit(0)


def submission_main(channel: Any, cells: Sequence[str], captures: dict, at_end: list,
                    workdir: str, time_limit: float) -> None:
    """The target of a submission's process: :func:`run_submission`, then the process ends."""
    try:
        run_submission(channel, cells, captures, at_end, workdir, time_limit)
    finally:
        _real_exit(0)


class StreamChannel:
    """Messages over two byte streams (a process's stdin and stdout): length, then bytes.

    It has the three methods the grader uses on a multiprocessing connection
    (``send_bytes``, ``recv_bytes``, ``poll``); a reader thread makes ``poll`` work with
    pipes on every OS.
    """

    _FRAME = struct.Struct(">I")

    def __init__(self, reading: Any, writing: Any) -> None:
        self._writing = writing
        self._lock = threading.Lock()
        self._frames: queue.Queue = queue.Queue()
        self._pending: list = []
        self._reader = threading.Thread(target=self._read, args=(reading,), daemon=True)
        self._reader.start()

    def _read(self, reading: Any) -> None:
        try:
            while True:
                header = reading.read(self._FRAME.size)
                if len(header) < self._FRAME.size:
                    break
                (size,) = self._FRAME.unpack(header)
                data = reading.read(size)
                if len(data) < size:
                    break
                self._frames.put(data)
        except (OSError, ValueError):
            pass
        self._frames.put(None)

    def send_bytes(self, data: bytes) -> None:
        with self._lock:
            self._writing.write(self._FRAME.pack(len(data)) + data)
            self._writing.flush()

    def poll(self, timeout: float = 0.0) -> bool:
        if self._pending:
            return True
        try:
            self._pending.append(self._frames.get(timeout=max(timeout, 0.0)))
        except queue.Empty:
            return False
        return True

    def recv_bytes(self) -> bytes:
        data = self._pending.pop() if self._pending else self._frames.get()
        if data is None:
            self._pending.append(None)  # stays at its end
            raise EOFError
        return data

    def close(self) -> None:
        try:
            self._writing.close()
        except OSError:
            pass


def main() -> None:
    """``python -m course.submission``: read one job from stdin, run it, answer over stdout."""
    # the channel keeps its own copies of stdin and stdout; run_submission then points
    # the standard streams at the null device, so nothing the notebook prints reaches them
    reading = os.fdopen(os.dup(0), "rb", buffering=0)
    writing = os.fdopen(os.dup(1), "wb")
    channel = StreamChannel(reading, writing)
    job = wire.loads(channel.recv_bytes())
    captures = {int(index): [tuple(item) for item in items] for index, items in job["captures"].items()}
    at_end = [tuple(item) for item in job["at_end"]]
    submission_main(channel, job["cells"], captures, at_end, job["workdir"], float(job["time_limit"]))


if __name__ == "__main__":
    main()
