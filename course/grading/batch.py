"""Grade a folder of submitted exercise notebooks: ``python -m course.grade SUBMISSIONS --out OUT``.

``SUBMISSIONS/<student>/<NN_topic>.ipynb`` are graded against the autograders that
``python -m course.exercises autograder AUTOGRADER/`` writes (``--autograder``; without
it they are built first, into ``OUT/autograder/``, with a fresh secret seed). The
grader writes

* ``OUT/grades.csv``: ``student,notebook,exercise,points,max_points,status,message``,
  one row per exercise of each submission (status ``correct``, ``wrong``,
  ``unanswered`` or ``not graded``);
* ``OUT/feedback/<student>/<NN_topic>.md``: each exercise's verdict and hint, and why
  anything was not graded;
* ``OUT/failures.csv``: ``student,notebook,problem`` for submissions that could not
  be graded fully (a corrupt file, a notebook of another set, a time limit, a
  process that ended);
* ``OUT/summary.md``: per exercise the class average and how many students fell
  into each trap (the same text is printed).

How a submission is graded
--------------------------
Each submission runs in its own fresh process, in its own temporary folder, with
its output discarded (:mod:`course.grading.submission`). That process runs the notebook's
code cells in order, each check cell without its check call, and right after a
check cell sends the exercise's answer (the value of the name the autograder
names, e.g. ``a_warm_up``) to the grader as plain data (:mod:`course.grading.wire`). A separate grading
process, which never runs student code, rebuilds the answer, takes the
exercise's given data from the autograder (not from the submission), and calls
the same check of :mod:`course.checks` a student sees in the notebook, so a ✗
comes with the same hint. A function answer stays in the submission's process:
the grader calls it on the hidden cases through the connection, each call under
:data:`FUNCTION_TIME_LIMIT`, and judges what comes back. After the practice
cases of :mod:`course.checks`, a function is also run on the autograder's
graded cases (fixed and seeded random ones), which students do not have.

Student code therefore cannot change its grade: replacing ``checks``' functions,
writing ``grades.csv`` files or printing "TOTAL SCORE" happens in the
submission's process, which the grader only asks for answers; every verdict and
every file of OUT is made on the grader's side.

Limits
------
* :data:`TIME_LIMIT` (60 s, ``--time-limit``): the notebook's cells may run this
  long; then the running cell is interrupted, the exercises reached so far are
  graded and the others get 0 with the reason. A process that does not stop is
  ended :data:`KILL_GRACE` seconds later.
* :data:`FUNCTION_TIME_LIMIT` (2 s, ``--function-time-limit``): one call of a
  student's function on one hidden case.
* Output a submission prints is dropped: the grader never reads it (a submission
  that prints megabytes, or "TOTAL SCORE: 100/100", changes nothing).

Sandbox
-------
Where bubblewrap works (Linux), each submission's process is a fresh interpreter in a
sandbox of its own instead (:mod:`course.grading.sandbox`, ``--sandbox``): a read-only view of
only the system, the interpreter and the package; an in-memory folder and ``/tmp``;
no network; limits on memory, CPU time, processes and file size (``--memory-limit``
etc.); its own process namespace, so nothing it started outlives it. Without
bubblewrap grading warns that student code runs unsandboxed; ``--require-sandbox``
makes that an error.

Parallel and in containers
--------------------------
Submissions are graded ``--jobs`` at a time (default: the number of cores). On
POSIX systems every process is forked from one server process that has already
imported NumPy, SymPy and the course (a fresh, empty process for each
submission that starts in milliseconds); elsewhere each is a new interpreter.
``--isolation subprocess`` starts each as the command ``python -m course.grading.submission``
instead, talking over its stdin and stdout only: the process a sandbox wraps.
``--docker`` grades with otter-grader's ``otter grade`` in Docker containers
(one per submission, the course's autograder zips), which is how a course scales
past one machine; it needs a running Docker daemon and says so when there is none.
"""

from __future__ import annotations

import argparse
import csv
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections import Counter
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import nbformat

from course.grading import sandbox as _sandbox
from course.grading import submission, wire
from course.exercises.points import check_call

__all__ = [
    "TIME_LIMIT", "FUNCTION_TIME_LIMIT", "KILL_GRACE",
    "Row", "Failure", "Gradebook", "grade", "load_autograders", "summary", "trap_name",
    "docker_problem", "main",
]

#: Seconds a submission's cells may run in total before the running cell is interrupted.
TIME_LIMIT = 60.0
#: Seconds one call of a student's function on one hidden case may take.
FUNCTION_TIME_LIMIT = 2.0
#: Seconds between interrupting a submission and ending its process.
KILL_GRACE = 5.0

#: Seconds a submission's process may take to start before its cells' time runs.
_STARTUP_LIMIT = 60.0


# ======================================================================================
# Results
# ======================================================================================


@dataclass
class Row:
    """One exercise of one submission: a row of ``grades.csv``."""

    student: str
    notebook: str
    exercise: str
    points: float
    max_points: float
    status: str
    message: str


@dataclass
class Failure:
    """A submission that could not be graded fully, and why."""

    student: str
    notebook: str
    problem: str


@dataclass
class Gradebook:
    """Everything a batch produced, as written to OUT."""

    rows: list[Row] = field(default_factory=list)
    failures: list[Failure] = field(default_factory=list)
    seconds: float = 0.0
    submissions: int = 0
    #: (student, notebook, process start, total) seconds of each submission: the fork and its
    #: shell, then everything (cells run, answers judged)
    timings: list[tuple[str, str, float, float]] = field(default_factory=list)


# ======================================================================================
# The grader's side (never runs student code)
# ======================================================================================


class _SubmissionGone(Exception):
    """The submission's process ended or was stopped; its functions cannot be called."""


def _exception_named(name: Any) -> type[BaseException]:
    """The built-in exception of that name (SystemExit, ZeroDivisionError, …), else a stand-in."""
    import builtins
    text = "".join(character for character in str(name) if character.isalnum() or character == "_")[:40]
    built_in = getattr(builtins, text, None)
    if (isinstance(built_in, type) and issubclass(built_in, BaseException)
            and built_in not in (KeyboardInterrupt, GeneratorExit)):
        return built_in
    return type(text or "Exception", (Exception,), {})


class _Submission:
    """The grader's end of the connection to a submission's process."""

    def __init__(self, channel: Any, process_id: int, function_time_limit: float, backstop: float = 0.0) -> None:
        self.channel = channel
        self.process_id = process_id
        self.function_time_limit = function_time_limit
        self.wait = function_time_limit + backstop
        self.gone: str | None = None
        self.lock = threading.Lock()
        self.calls = 0

    def stop(self, reason: str) -> None:
        if self.gone is None:
            self.gone = reason
        try:
            os.kill(self.process_id, getattr(signal, "SIGKILL", signal.SIGTERM))
        except OSError:
            pass

    def receive(self, timeout: float) -> Any:
        """The next message, None at the end of the connection, or TimeoutError."""
        if not self.channel.poll(max(timeout, 0.0)):
            raise TimeoutError
        try:
            return wire.loads(self.channel.recv_bytes())
        except (EOFError, OSError):
            return None

    def function(self, index: int) -> Any:
        submission = self

        def call(*arguments: Any) -> Any:
            with submission.lock:
                if submission.gone is not None:
                    raise _SubmissionGone(submission.gone)
                submission.calls += 1
                call_id = submission.calls
                try:
                    submission.channel.send_bytes(wire.dumps(
                        {"id": call_id, "call": index, "args": wire.encode(list(arguments))}))
                    deadline = time.monotonic() + submission.wait
                    reply = submission.receive(submission.wait)
                    # a late reply to an earlier, abandoned call is skipped
                    while isinstance(reply, dict) and reply.get("id") != call_id:
                        reply = submission.receive(deadline - time.monotonic())
                except TimeoutError:
                    limit = f"{submission.function_time_limit:g}"
                    submission.stop(f"your function took longer than {limit} s on an earlier case")
                    raise _exception_named("TimeoutError")(
                        f"your function took longer than {limit} s: is there an endless loop?") from None
                except (OSError, EOFError):
                    reply = None
                if reply is None:
                    submission.stop("the notebook's process ended while your function ran")
                    raise _SubmissionGone("the notebook's process ended while your function ran "
                                          "(os._exit or a crash)")
            if not isinstance(reply, dict):
                raise _SubmissionGone("the notebook's process sent something that is not an answer")
            if "raised" in reply:
                name, message = reply["raised"]
                raise _exception_named(name)(message)
            return wire.decode(reply.get("returned"))

        call.__name__ = f"student_function_{index}"
        return call


def _given(argument: dict) -> Any:
    return wire.decode(argument["given"])


def _judge(exercise: dict, values: list, submission: _Submission) -> tuple[str, str]:
    from course.grading import autograder
    answers = iter(values)
    arguments, keywords = [], {}
    for argument in exercise["arguments"]:
        if "answer" in argument:
            captured = next(answers)
            if "missing" in captured:
                return "wrong", (f"your answer `{argument['answer']}` could not be read when its check "
                                 f"cell was reached: {captured['missing']}.")
            arguments.append(wire.decode(captured["value"], submission.function))
        else:
            arguments.append(_given(argument))
    for name, argument in exercise.get("keywords", {}).items():
        keywords[name] = _given(argument)
    return autograder.judge(exercise, arguments, keywords)


def _grading_main(channel: Any, results: Any, autograder: dict, process_id: int,
                  time_limit: float, function_time_limit: float) -> None:
    """Collect a submission's answers, then judge each exercise; stream the verdicts."""
    try:
        _grade_answers(channel, results, autograder, process_id, time_limit, function_time_limit)
    except BaseException:  # noqa: BLE001 - reported to the coordinator, never silent
        try:
            results.send_bytes(wire.dumps({"grader_error": traceback.format_exc()[-2000:]}))
        except OSError:
            pass
    finally:
        os._exit(0)


def _grade_answers(channel: Any, results: Any, autograder: dict, process_id: int,
                   time_limit: float, function_time_limit: float) -> None:
    from course import checks
    backstop = 0.0
    if hasattr(checks, "TIME_LIMIT"):
        # the check times each call itself (and says so); the connection's wait is the backstop
        checks.TIME_LIMIT = function_time_limit
        backstop = 1.0
    submission = _Submission(channel, process_id, function_time_limit, backstop)
    captured: dict[str, list] = {}
    last_cell, errors, ended, stopped, started_at = None, [], None, None, None
    deadline = time.monotonic() + time_limit + KILL_GRACE + _STARTUP_LIMIT
    while True:
        try:
            message = submission.receive(deadline - time.monotonic())
            if last_cell is None and isinstance(message, dict) and "cell" in message:
                # the process has started (a sandbox starts a fresh interpreter): now the cells' time runs
                deadline = time.monotonic() + time_limit + KILL_GRACE
        except TimeoutError:
            submission.stop(f"the notebook did not stop within {time_limit + KILL_GRACE:g} s")
            ended = f"the time limit of {time_limit:g} s was reached in code cell {last_cell}, and the process did not stop"
            break
        except wire.WireError:
            continue
        if message is None:
            submission.gone = "the notebook's process ended"
            ended = f"the notebook's process ended in code cell {last_cell} (os._exit, exit() or a crash)"
            break
        if not isinstance(message, dict):
            continue
        if "cell" in message:
            last_cell = int(message["cell"]) + 1 if isinstance(message["cell"], int) else None  # 1 = the first
        elif "error" in message:
            number = message.get("error")
            number = number + 1 if isinstance(number, int) else "?"
            errors.append(f"code cell {number} raised {message.get('type')}: {message.get('message')}")
        elif "capture" in message and isinstance(message.get("values"), list):
            captured.setdefault(str(message["capture"]), message["values"])
        elif "done" in message:
            done = message["done"] if isinstance(message["done"], dict) else {}
            stopped, started_at = done.get("stopped_at"), done.get("started_at")
            break
    if stopped is not None:
        ended = f"the time limit of {time_limit:g} s was reached in code cell {last_cell}; the cell was interrupted"
    results.send_bytes(wire.dumps({"log": {"errors": errors[:20], "ended": ended, "started_at": started_at}}))
    for exercise in autograder["exercises"]:
        key = exercise["id"]
        if key not in captured:
            reason = (f"not reached: {ended}" if ended else
                      "its check cell was not found in the notebook")
            verdict = ("not graded", reason)
        else:
            answers = [value for value in captured[key] if isinstance(value, dict)]
            wanted = sum(1 for argument in exercise["arguments"] if "answer" in argument)
            if len(answers) != wanted:
                verdict = ("not graded", "the answer sent for this exercise is not in the format")
            else:
                try:
                    verdict = _judge(exercise, answers, submission)
                except (wire.WireError, KeyError, TypeError, ValueError) as problem:
                    verdict = ("wrong", f"your answer could not be read: {type(problem).__name__}: {problem}")
        results.send_bytes(wire.dumps({"exercise": key, "status": verdict[0], "message": verdict[1]}))
    submission.stop("graded")
    results.send_bytes(wire.dumps({"finished": True}))


# ======================================================================================
# The coordinator
# ======================================================================================


def load_autograders(directory: Path) -> dict[str, dict]:
    """The autograders written by ``python -m course.exercises autograder``, by set name."""
    import json
    directory = Path(directory)
    found = {}
    for path in sorted(directory.glob("*/grading.json")):
        specification = json.loads(path.read_text(encoding="utf-8"))
        found[specification["set"]] = specification
    if not found:
        raise SystemExit(f"no autograders in {directory}: run `python -m course.exercises autograder {directory}`")
    return found


def _plan(notebook: nbformat.NotebookNode, autograder: dict) -> tuple[list[str], dict, list, bool]:
    """The code cells to run, where to capture each exercise's answer, and whether any was found.

    An answer is captured right after its check cell has run (without its check call):
    the values the check would have been given, whatever later cells do to the names.
    """
    cells = [cell.source for cell in notebook.cells if cell.get("cell_type") == "code"
             and isinstance(cell.get("source"), str)]
    wanted = {(exercise["check"], exercise["occurrence"]): exercise for exercise in autograder["exercises"]}
    captures: dict[int, list] = {}
    seen: Counter = Counter()
    found = set()
    for index, source in enumerate(cells):
        call = check_call(source)
        if call is None:
            continue
        name = call.func.attr
        exercise = wanted.get((name, seen[name]))
        seen[name] += 1
        if exercise is not None:
            expressions = [argument["answer"] for argument in exercise["arguments"] if "answer" in argument]
            captures.setdefault(index, []).append((exercise["id"], expressions))
            found.add(exercise["id"])
            cells[index] = submission.without_check(source)
    at_end = [(exercise["id"], [argument["answer"] for argument in exercise["arguments"] if "answer" in argument])
              for exercise in autograder["exercises"] if exercise["id"] not in found]
    return cells, captures, at_end, bool(found)


def _grade_one(context: Any, student: str, path: Path, autograders: dict, limits: dict,
               workroot: Path) -> tuple[list[Row], list[Failure], str, tuple[float, float] | None]:
    name = path.stem
    autograder = autograders.get(name)
    if autograder is None:
        return [], [Failure(student, name, f"no autograder for a set named {name!r} "
                                           f"(known: {', '.join(sorted(autograders))})")], "", None

    def rows_all(status: str, message: str) -> list[Row]:
        return [Row(student, name, exercise["id"], 0, exercise["points"], status, message)
                for exercise in autograder["exercises"]]

    try:
        notebook = nbformat.read(path, as_version=4)
        cells, captures, at_end, found = _plan(notebook, autograder)
    except Exception as problem:  # noqa: BLE001 - any unreadable file
        reason = f"the file is not a readable notebook (.ipynb): {type(problem).__name__}: {str(problem)[:200]}"
        return rows_all("not graded", reason), [Failure(student, name, reason)], "", None
    failures = []
    if not found:
        failures.append(Failure(student, name, f"none of the check cells of {name} are in this notebook: "
                                               "is it another set's notebook, or were the checks deleted?"))
    workdir = tempfile.mkdtemp(prefix="grade-", dir=workroot)
    shutil.copy(path, Path(workdir) / path.name)
    student_end, grader_end = context.Pipe(duplex=True)
    results_receive, results_send = context.Pipe(duplex=False)
    if limits.get("sandbox") is not None:  # a fresh sandbox (course.grading.sandbox) for this submission only
        process = limits["sandbox"].process(student_end, path, cells, captures, at_end, limits["time"])
    elif limits.get("isolation") == "subprocess":
        process = _SubprocessSubmission(student_end, cells, captures, at_end, workdir, limits["time"])
    else:
        process = context.Process(target=submission.submission_main, daemon=True,
                                  args=(student_end, cells, captures, at_end, workdir, limits["time"]))
    grader = None
    launched = time.time()
    verdicts: dict[str, tuple[str, str]] = {}
    log: dict = {}
    try:
        submission.start(process)
        if not isinstance(process, _SubprocessSubmission):  # there the relay keeps it
            student_end.close()
        grader = context.Process(target=_grading_main, daemon=True,
                                 args=(grader_end, results_send, autograder, process.pid,
                                       limits["time"], limits["function"]))
        submission.start(grader)
        grader_end.close()
        results_send.close()
        # the grader's own limit: the cells' time, then every function call at its limit
        # (a function exercise: its graded cases and at most about 40 practice cases)
        cases = sum(len(exercise["graded_cases"]) + 40 for exercise in autograder["exercises"]
                    if exercise.get("graded_cases"))
        deadline = (time.monotonic() + limits["time"] + 2 * KILL_GRACE + 60 + _STARTUP_LIMIT
                    + cases * limits["function"])
        grader_problem = None
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0 or not results_receive.poll(remaining):
                grader_problem = "grading this notebook took longer than the grader's own limit"
                break
            try:
                message = wire.loads(results_receive.recv_bytes())
            except (EOFError, OSError):
                grader_problem = "the grading process ended unexpectedly"
                break
            if "log" in message:
                log = message["log"]
            elif "exercise" in message:
                verdicts[message["exercise"]] = (message["status"], message["message"])
            elif "grader_error" in message:
                grader_problem = "internal error in the grader: " + message["grader_error"]
                break
            elif "finished" in message:
                break
    finally:
        for child in (grader, process):
            if child is not None and child.is_alive():
                child.kill()
        for child in (grader, process):
            if child is not None:
                child.join(5)
        results_receive.close()
        shutil.rmtree(workdir, ignore_errors=True)
    rows = []
    for exercise in autograder["exercises"]:
        status, message = verdicts.get(exercise["id"], ("not graded", grader_problem or "not graded"))
        points = exercise["points"] if status == "correct" else 0
        rows.append(Row(student, name, exercise["id"], points, exercise["points"], status, message))
    if log.get("ended"):
        failures.append(Failure(student, name, log["ended"]))
    if grader_problem:
        failures.append(Failure(student, name, grader_problem))
    notes = "\n".join(f"- {error}" for error in log.get("errors", []))
    started_at = log.get("started_at")
    timing = None
    if isinstance(started_at, (int, float)):
        timing = (max(started_at - launched, 0.0), time.time() - launched)
    return rows, failures, notes, timing


class _SubprocessSubmission:
    """A submission's process started as ``python -m course.grading.submission`` (a command a sandbox
    can wrap), relayed to the grading process's connection; used like a multiprocessing Process."""

    def __init__(self, connection: Any, cells: Sequence[str], captures: dict, at_end: list,
                 workdir: str, time_limit: float) -> None:
        self.connection = connection
        self.job = {"cells": list(cells), "captures": {str(index): items for index, items in captures.items()},
                    "at_end": at_end, "workdir": workdir, "time_limit": time_limit}
        self.workdir = workdir
        self.popen: subprocess.Popen | None = None

    @property
    def pid(self) -> int:
        return self.popen.pid

    def start(self) -> None:
        self.popen = subprocess.Popen(submission.COMMAND, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                      stderr=subprocess.DEVNULL, cwd=self.workdir)
        stream = submission.StreamChannel(self.popen.stdout, self.popen.stdin)
        stream.send_bytes(wire.dumps(self.job))
        connection = self.connection
        # the coordinator keeps its end of the pipe open for the relay (close() is a no-op)
        self.connection = None

        def to_grader() -> None:
            try:
                while True:
                    connection.send_bytes(stream.recv_bytes())
            except (EOFError, OSError):
                pass
            connection.close()

        def to_submission() -> None:
            try:
                while True:
                    stream.send_bytes(connection.recv_bytes())
            except (EOFError, OSError, ValueError):
                pass
            stream.close()

        threading.Thread(target=to_grader, daemon=True).start()
        threading.Thread(target=to_submission, daemon=True).start()

    def is_alive(self) -> bool:
        return self.popen is not None and self.popen.poll() is None

    def kill(self) -> None:
        if self.popen is not None:
            self.popen.kill()

    def join(self, timeout: float | None = None) -> None:
        if self.popen is not None:
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                return
            for stream in (self.popen.stdin, self.popen.stdout):
                try:
                    stream.close()
                except (OSError, ValueError):
                    pass


def _submissions(folder: Path) -> list[tuple[str, Path]]:
    found = []
    for student in sorted(path for path in Path(folder).iterdir() if path.is_dir()):
        for notebook in sorted(student.glob("*.ipynb")):
            found.append((student.name, notebook))
    return found


class _Progress:
    """A one-line progress bar on stderr (plain lines when stderr is not a terminal)."""

    def __init__(self, total: int, quiet: bool) -> None:
        self.total, self.done, self.quiet = total, 0, quiet
        self.start = time.monotonic()
        self.lock = threading.Lock()
        self.terminal = sys.stderr.isatty()

    def step(self, label: str) -> None:
        with self.lock:
            self.done += 1
            if self.quiet:
                return
            width = 30
            filled = int(width * self.done / max(self.total, 1))
            elapsed = time.monotonic() - self.start
            rate = self.done / elapsed * 60 if elapsed > 0 else 0.0
            line = (f"grading [{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} "
                    f"notebooks, {rate:.0f}/min  {label}")
            if self.terminal:
                print("\r" + line[:120].ljust(120), end="" if self.done < self.total else "\n",
                      file=sys.stderr, flush=True)
            else:
                print(line, file=sys.stderr, flush=True)


def grade(submissions: Path, out: Path, autograders: dict[str, dict], jobs: int | None = None,
          time_limit: float = TIME_LIMIT, function_time_limit: float = FUNCTION_TIME_LIMIT,
          quiet: bool = False, workroot: Path | None = None, isolation: str = "fork",
          sandbox: Any = "auto") -> Gradebook:
    """Grade every ``SUBMISSIONS/<student>/<NN_topic>.ipynb`` and write OUT (see the module docstring).

    Parameters
    ----------
    submissions, out : folders
        ``SUBMISSIONS/<student>/<NN_topic>.ipynb`` in; grades.csv, failures.csv,
        feedback/ and summary.md out.
    autograders : dict
        :func:`load_autograders` of a folder written by ``course.exercises autograder``.
    jobs : int, optional
        Submissions graded at a time; default the number of cores.
    time_limit, function_time_limit : float
        Seconds for a notebook's cells, and for one call of a student's function.
    quiet : bool
        No progress bar.
    workroot : folder, optional
        Where the temporary folders of the submissions are made (default: the system's).
    isolation : {"fork", "subprocess"}
        How a submission's process starts: forked from the preloaded server (fast; a
        fresh interpreter where the OS cannot fork), or as the command
        :data:`course.grading.submission.COMMAND` talking over its stdin and stdout, which a
        sandbox can wrap (it imports and derives afresh: about 5 s more per notebook).
    sandbox : "auto", "bubblewrap", "none", a course.grading.sandbox.Sandbox or None
        Where each submission runs: ``"auto"`` is :func:`course.grading.sandbox.choose`'s default
        (bubblewrap where it works, else a warning); None or ``"none"``: unsandboxed. A
        sandbox starts each submission's process itself (``isolation`` is then not used).
    """
    if time_limit <= 0 or function_time_limit <= 0:
        raise ValueError("the time limits must be positive numbers of seconds")
    if isolation not in ("fork", "subprocess"):
        raise ValueError(f"isolation must be 'fork' or 'subprocess', not {isolation!r}")
    submissions, out = Path(submissions), Path(out)
    if not submissions.is_dir():
        raise ValueError(f"the submissions folder {submissions} does not exist")
    work = _submissions(submissions)
    jobs = jobs or os.cpu_count() or 1
    context = submission.process_context()
    if isinstance(sandbox, str):
        sandbox = _sandbox.choose(sandbox)
    if sandbox is not None:
        sandbox.refuse_to_show(submissions, out)
    limits = {"time": time_limit, "function": function_time_limit, "isolation": isolation, "sandbox": sandbox}
    book = Gradebook(submissions=len(work))
    progress = _Progress(len(work), quiet)
    notes: dict[tuple[str, str], str] = {}
    started = time.monotonic()
    if workroot is not None:
        Path(workroot).mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="course-grade-", dir=workroot) as workroot:
        def one(item: tuple[str, Path]) -> tuple:
            student, path = item
            try:
                rows, failures, note, timing = _grade_one(context, student, path, autograders, limits,
                                                          Path(workroot))
            except Exception as problem:  # noqa: BLE001 - one bad submission never stops the batch
                rows, failures, note, timing = [], [Failure(student, path.stem, f"internal error: {problem!r}")], "", None
            progress.step(f"{student}/{path.name}")
            return rows, failures, note, timing, student, path.stem

        with ThreadPoolExecutor(max_workers=jobs) as pool:
            for rows, failures, note, timing, student, name in pool.map(one, work):
                book.rows.extend(rows)
                book.failures.extend(failures)
                notes[(student, name)] = note
                if timing is not None:
                    book.timings.append((student, name, *timing))
    book.seconds = time.monotonic() - started
    _write(book, out, notes)
    return book


# ======================================================================================
# Writing OUT
# ======================================================================================

_SYMBOL = {"correct": "✓", "wrong": "✗", "unanswered": "…", "not graded": "–"}


def _write(book: Gradebook, out: Path, notes: dict[tuple[str, str], str]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "grades.csv", "w", newline="", encoding="utf-8") as file:
        writer = csv.writer(file)
        writer.writerow(["student", "notebook", "exercise", "points", "max_points", "status", "message"])
        for row in book.rows:
            writer.writerow([row.student, row.notebook, row.exercise, f"{row.points:g}",
                             f"{row.max_points:g}", row.status, row.message])
    with open(out / "failures.csv", "w", newline="", encoding="utf-8") as file:
        writer = csv.writer(file)
        writer.writerow(["student", "notebook", "problem"])
        for failure in book.failures:
            writer.writerow([failure.student, failure.notebook, failure.problem])
    by_submission: dict[tuple[str, str], list[Row]] = {}
    for row in book.rows:
        by_submission.setdefault((row.student, row.notebook), []).append(row)
    problems: dict[tuple[str, str], list[str]] = {}
    for failure in book.failures:
        problems.setdefault((failure.student, failure.notebook), []).append(failure.problem)
    for (student, notebook), rows in by_submission.items():
        folder = out / "feedback" / student
        folder.mkdir(parents=True, exist_ok=True)
        total = sum(row.points for row in rows)
        most = sum(row.max_points for row in rows)
        lines = [f"# {notebook}: {total:g} / {most:g} points", ""]
        for problem in problems.get((student, notebook), []):
            lines.append(f"**Note:** {problem}.")
            lines.append("")
        lines += ["| exercise | points | verdict |", "|---|---|---|"]
        for row in rows:
            message = row.message.replace("|", "\\|").replace("\n", " ")
            lines.append(f"| {row.exercise} | {row.points:g} / {row.max_points:g} | "
                         f"{_SYMBOL.get(row.status, '?')} {message} |")
        note = notes.get((student, notebook))
        if note:
            lines += ["", "Cells that raised an error while grading:", "", note]
        (folder / f"{notebook}.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    (out / "summary.md").write_text(summary(book), encoding="utf-8")


def trap_name(message: str) -> str:
    """A wrong answer's hint, shortened to its first clause: the trap it names."""
    for separator in (": ", "; ", ". "):
        head, found, _ = message.partition(separator)
        if found and len(head) >= 12:
            return head[:90]
    return message[:90]


def summary(book: Gradebook, traps_shown: int = 3) -> str:
    """Per exercise: the class average and the most frequent ✗ hints (the traps students fell into)."""
    by_exercise: dict[tuple[str, str], list[Row]] = {}
    for row in book.rows:
        by_exercise.setdefault((row.notebook, row.exercise), []).append(row)
    students = len({row.student for row in book.rows})
    lines = [f"# Class summary: {book.submissions} notebooks of {students} students "
             f"graded in {book.seconds:.1f} s", ""]
    lines += ["| set | exercise | average | ✓ | ✗ | not answered | not graded | traps fallen into (students) |",
              "|---|---|---|---|---|---|---|---|"]
    for (notebook, exercise), rows in sorted(by_exercise.items()):
        count = Counter(row.status for row in rows)
        average = sum(row.points for row in rows) / len(rows)
        traps = Counter(trap_name(row.message) for row in rows if row.status == "wrong")
        shown = "; ".join(f"{name} ({number})" for name, number in traps.most_common(traps_shown))
        lines.append(f"| {notebook} | {exercise} | {average:.2f} / {rows[0].max_points:g} | {count['correct']} | "
                     f"{count['wrong']} | {count['unanswered']} | {count['not graded']} | "
                     f"{shown.replace('|', '/')} |")
    lines.append("")
    if book.failures:
        lines += [f"## Failures ({len(book.failures)})", ""]
        lines += [f"- {failure.student}/{failure.notebook}: {failure.problem}" for failure in book.failures]
    else:
        lines.append("No failures.")
    return "\n".join(lines) + "\n"


# ======================================================================================
# Docker (otter grade)
# ======================================================================================


def docker_problem() -> str | None:
    """None when a Docker daemon answers; otherwise why not."""
    if shutil.which("docker") is None:
        return "the `docker` command is not installed"
    try:
        result = subprocess.run(["docker", "info", "--format", "{{.ServerVersion}}"],
                                capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired) as problem:
        return f"`docker info` failed: {problem}"
    if result.returncode != 0:
        return "no Docker daemon answers (`docker info` failed: " + result.stderr.strip()[:200] + ")"
    return None


def _grade_with_docker(submissions: Path, out: Path, autograder_dir: Path, jobs: int) -> int:
    problem = docker_problem()
    if problem is not None:
        print(f"error: --docker needs a running Docker daemon, and {problem}. Grade without --docker "
              "(a fresh process per submission on this machine), or start Docker.", file=sys.stderr)
        return 2
    status = 0
    for zip_path in sorted(Path(autograder_dir).glob("*/autograder.zip")):
        name = zip_path.parent.name
        notebooks = sorted(Path(submissions).glob(f"*/{name}.ipynb"))
        if not notebooks:
            continue
        target = Path(out) / "otter" / name
        target.mkdir(parents=True, exist_ok=True)
        command = [sys.executable, "-m", "otter", "grade", "-a", str(zip_path), "-o", str(target),
                   "-n", name, "--containers", str(jobs), "--timeout", str(int(TIME_LIMIT * 2)),
                   *map(str, notebooks)]
        print(" ".join(command), file=sys.stderr)
        status |= subprocess.run(command).returncode
    return status


# ======================================================================================
# Command line
# ======================================================================================


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m course.grade", description=__doc__.splitlines()[0])
    parser.add_argument("submissions", type=Path, help="folder of <student>/<NN_topic>.ipynb")
    parser.add_argument("--out", type=Path, required=True, help="folder for grades.csv, feedback/, summary.md")
    parser.add_argument("--autograder", type=Path, default=None,
                        help="folder written by `python -m course.exercises autograder` "
                             "(default: build one into OUT/autograder with a fresh seed)")
    parser.add_argument("--jobs", type=int, default=None, help="submissions graded at a time (default: cores)")
    parser.add_argument("--time-limit", type=float, default=TIME_LIMIT,
                        help=f"seconds a notebook's cells may run (default {TIME_LIMIT:g})")
    parser.add_argument("--function-time-limit", type=float, default=FUNCTION_TIME_LIMIT,
                        help=f"seconds per call of a student's function (default {FUNCTION_TIME_LIMIT:g})")
    parser.add_argument("--isolation", choices=("fork", "subprocess"), default="fork",
                        help="start each submission's process forked from a preloaded server (default), "
                             "or as `python -m course.grading.submission` over stdin/stdout (for a sandbox to wrap)")
    parser.add_argument("--docker", action="store_true",
                        help="grade in Docker containers with otter-grader's `otter grade` (needs a daemon)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    _sandbox.add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        sandbox = None if args.docker else _sandbox.from_arguments(args)
    except (_sandbox.SandboxUnavailable, ValueError) as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    autograder_dir = args.autograder
    if autograder_dir is None:
        from course.grading import autograder as builder
        autograder_dir = args.out / "autograder"
        if not (autograder_dir.is_dir() and any(autograder_dir.glob("*/grading.json"))):
            builder.build_autograders(autograder_dir, otter_zip=args.docker)
    if args.docker:
        if docker_problem() is not None:
            return _grade_with_docker(args.submissions, args.out, autograder_dir, args.jobs or 1)
        return _grade_with_docker(args.submissions, args.out, autograder_dir, args.jobs or os.cpu_count() or 1)
    try:
        book = grade(args.submissions, args.out, load_autograders(autograder_dir), jobs=args.jobs,
                     time_limit=args.time_limit, function_time_limit=args.function_time_limit,
                     quiet=args.quiet, isolation=args.isolation, sandbox=sandbox)
    except ValueError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    if not args.quiet:
        print(summary(book))
        print(f"wrote {args.out / 'grades.csv'}, {args.out / 'feedback'}/, {args.out / 'summary.md'}")
    return 0


if __name__ == "__main__":
    # Run the importable copy of this module: child processes find its functions by
    # name (course.grading.batch._grading_main), not as functions of a script.
    from course.grading.batch import main as _main
    sys.exit(_main())
