"""A submission's side of grading: run its cells in a fresh process, send only data.

:mod:`course.grading.batch` starts one process per submission: forked (:func:`process_context`), as
the command :data:`COMMAND`, or that command inside a sandbox; each start hands the same job
(:func:`make_job`) to the one entry point :func:`start_job`. That process runs the notebook's code cells in order, each check
cell without its check call (:func:`without_check`), and right after each check cell
sends the values of the exercise's answer names as plain data (:mod:`course.grading.wire`).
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

from course.grading import wire

__all__ = ["OUTPUT_LIMIT", "PRELOAD", "COMMAND", "process_context", "start", "without_check",
           "run_submission", "submission_main", "StreamChannel", "main", "NotebookExit",
           "leave_terminal_group", "make_job", "start_job", "confine", "set_limits"]

#: Characters of a submission's printed output kept in its own process (its size is
#: reported to the grader; the text never leaves the process).
OUTPUT_LIMIT = 10_000

#: The module the grading server imports once, before forking a process per submission.
PRELOAD = ["course.grading._server"]

#: A submission's process as a command of its own (``--isolation subprocess`` of
#: course.grade): the job and every message travel over its stdin and stdout, so a
#: sandbox (bubblewrap, a container) can wrap exactly this command.
COMMAND = [sys.executable, "-m", "course.grading.submission"]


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
    from course.exercises.points import check_call  # the grader's side only: a submission never imports nbformat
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


def make_job(cells: Sequence[str], captures: dict[int, list], at_end: list, time_limit: float,
             workdir: str | None = None) -> dict:
    """A submission's job as plain data: the one thing every start of its process receives.

    ``cells``: the code cells (check calls removed); ``captures[i]``: the (exercise, answer
    names) to send after cell i; ``at_end``: those sent after the last cell; ``time_limit``:
    seconds for all cells; ``workdir``: the folder to run in (default: the current one). A
    sandbox adds ``limits`` and ``uid`` (:func:`confine`).
    """
    job: dict[str, Any] = {"cells": list(cells), "captures": {str(index): items for index, items in captures.items()},
                           "at_end": list(at_end), "time_limit": float(time_limit)}
    if workdir is not None:
        job["workdir"] = str(workdir)
    return job


def set_limits(limits: dict) -> None:
    """Resource limits on this process (POSIX), children included; see :class:`course.grading.sandbox.Limits`."""
    import resource

    def cap(kind: int, soft: int, hard: int | None = None) -> None:
        hard = soft if hard is None else hard
        _, current_hard = resource.getrlimit(kind)
        if current_hard != resource.RLIM_INFINITY:
            soft, hard = min(soft, current_hard), min(hard, current_hard)
        resource.setrlimit(kind, (soft, hard))

    cap(resource.RLIMIT_AS, int(limits["memory"]))
    cpu = max(int(limits["cpu_seconds"]), 1)
    cap(resource.RLIMIT_CPU, cpu, cpu + 5)
    cap(resource.RLIMIT_NPROC, int(limits["processes"]))
    cap(resource.RLIMIT_FSIZE, int(limits["file_size"]))
    cap(resource.RLIMIT_CORE, 0)


def confine(uid: int | None, limits: dict | None) -> None:
    """Drop to ``uid`` (the grader runs as root) and set ``limits``, before any student code runs.

    What every submission uses is imported first, with the grader's rights (an unprivileged
    uid may not be able to read every file of the installation).
    """
    import IPython.core.interactiveshell  # noqa: F401
    import numpy  # noqa: F401
    import sympy  # noqa: F401
    if uid is not None:
        os.setgroups([])
        os.setgid(uid)
        os.setuid(uid)  # from root to another uid: every capability is gone too
        if os.getuid() != uid or os.geteuid() != uid:
            raise SystemExit("the sandbox could not drop root's rights")
    if limits:
        set_limits(limits)


def start_job(channel: Any, job: dict) -> None:
    """The one start of a submission's process, however it was started; then the process ends.

    Forked from the grading server (``course.grading.batch``), started as the command
    ``python -m course.grading.submission`` (:func:`main`), or that same command inside a sandbox
    (``course.grading.sandbox`` wraps it and adds ``uid`` and ``limits`` to the job): all come here.
    """
    try:
        if job.get("uid") is not None or job.get("limits"):
            confine(None if job.get("uid") is None else int(job["uid"]), job.get("limits"))
        captures = {int(index): [(item[0], list(item[1])) for item in items]
                    for index, items in job["captures"].items()}
        at_end = [(item[0], list(item[1])) for item in job["at_end"]]
        run_submission(channel, job["cells"], captures, at_end, job.get("workdir") or os.getcwd(),
                       float(job["time_limit"]))
    finally:
        _real_exit(0)


def submission_main(channel: Any, cells: Sequence[str], captures: dict, at_end: list,
                    workdir: str, time_limit: float) -> None:
    """:func:`start_job` of a job given by its parts (kept for callers of the earlier form)."""
    start_job(channel, make_job(cells, captures, at_end, time_limit, workdir))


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


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m course.grading.submission [--channel-fd N --job FILE]``: one submission's process.

    Without arguments the job is the first message on stdin and every message travels over
    stdin and stdout (:class:`StreamChannel`). With ``--channel-fd`` the messages travel over
    an inherited socket and the job is read from FILE: the form a sandbox starts.
    """
    import argparse
    import json
    parser = argparse.ArgumentParser(prog="python -m course.grading.submission")
    parser.add_argument("--channel-fd", type=int, default=None, help="an inherited socket for the messages")
    parser.add_argument("--job", default=None, help="the job (JSON) when --channel-fd is given")
    args = parser.parse_args(argv)
    if args.channel_fd is not None:
        from multiprocessing.connection import Connection
        with open(args.job, encoding="utf-8") as file:
            job = json.load(file)
        start_job(Connection(args.channel_fd), job)
        return
    # the channel keeps its own copies of stdin and stdout; run_submission then points
    # the standard streams at the null device, so nothing the notebook prints reaches them
    reading = os.fdopen(os.dup(0), "rb", buffering=0)
    writing = os.fdopen(os.dup(1), "wb")
    channel = StreamChannel(reading, writing)
    start_job(channel, wire.loads(channel.recv_bytes()))


if __name__ == "__main__":
    main()
