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
  into each trap (the same text is printed);
* ``OUT/.grading-journal/``: each submission's result, written as soon as it is graded
  (:class:`Journal`): an interrupted batch (Ctrl-C, SIGTERM) writes everything finished and
  exits 130, and a rerun into the same OUT grades only what is new or changed (``--fresh``:
  everything).

SUBMISSIONS is untrusted input: only regular files ``<student>/<NN_topic>.ipynb`` in real
folders are graded; a symbolic link is never followed, a FIFO, device or socket never
opened, and every other entry is a failures row naming its path and reason (:func:`_scan`).
Text from a submission that reaches OUT is bounded and escaped for CSV and Markdown.

How a submission is graded
--------------------------
Each submission runs in its own fresh process, in its own temporary folder, with
its output discarded (:mod:`course.grading.submission`). That process runs the notebook's
code cells in order, each check cell without its check call, and right after an
exercise's own check cell (found by the answer's name, :func:`_exercise_of`) sends the
exercise's answer (the value of the name the autograder names, e.g. ``a_warm_up``) to the
grader as plain data (:mod:`course.grading.wire`). A separate grading
process, which never runs student code, rebuilds the answer, takes the
exercise's given data from the autograder (not from the submission), and calls
the same check of :mod:`course.checks` a student sees in the notebook, so a ✗
comes with the same hint. A function answer stays in the submission's process:
the grader calls it on the hidden cases through the connection, each call under
:data:`FUNCTION_TIME_LIMIT`, and judges what comes back. After the practice
cases of :mod:`course.checks`, a function is also run on the autograder's
graded cases (fixed and seeded random ones), which students do not have; a failure there
is reported by the case's kind and the hint only, never its data
(:func:`course.grading.autograder.judge`).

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
Where bubblewrap works (Linux), each submission runs in a sandbox of its own instead
(:mod:`course.grading.sandbox`, ``--sandbox``): forked from one sandboxed grading server per job
into namespaces of its own, or, where the kernel refuses nested namespaces, as a fresh
interpreter running ``python -m course.grading.submission``, the same entry point every start
uses. Either way it sees a read-only view of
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
import json
import os
import re
import shutil
import signal
import stat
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

from course import atomic
from course.cli import OneLineParser
from course.atomic import describe_os_error
from course.exercises.points import check_call
from course.grading import sandbox as _sandbox
from course.grading import submission, wire

__all__ = [
    "TIME_LIMIT", "FUNCTION_TIME_LIMIT", "KILL_GRACE",
    "Row", "Failure", "Gradebook", "grade", "load_autograders", "summary", "trap_name",
    "docker_problem", "main", "AutograderError", "GradingInterrupted", "Journal", "check_folders",
    "feedback_text", "write_gradebook",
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
    #: submissions whose result is in OUT (graded now or taken from the journal), and of those
    #: taken from the journal (unchanged since an earlier run)
    graded: int = 0
    resumed: int = 0
    #: True when grading was interrupted: OUT holds only the ``graded`` submissions
    interrupted: bool = False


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
    submission.leave_terminal_group()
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
    last_cell, errors, ended, stopped, started_at, exited = None, [], None, None, None, None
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
        elif "exited" in message:
            number = message["exited"] + 1 if isinstance(message["exited"], int) else "?"
            exited = (f"the notebook called os._exit({_bounded(message.get('status'), 40)}) in code cell "
                      f"{number}; the cells after it were not run")
        elif "capture" in message and isinstance(message.get("values"), list):
            captured.setdefault(str(message["capture"]), message["values"])
        elif "done" in message:
            done = message["done"] if isinstance(message["done"], dict) else {}
            stopped, started_at = done.get("stopped_at"), done.get("started_at")
            break
    if stopped is not None:
        ended = f"the time limit of {time_limit:g} s was reached in code cell {last_cell}; the cell was interrupted"
    elif exited is not None and ended is None:
        ended = exited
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
                calls_function = any(isinstance(answer.get("value"), dict) and "function" in answer["value"]
                                     for answer in answers)
                if calls_function and submission.gone is not None:
                    verdict = ("not graded", f"your function was defined, but it could not be called on "
                                             f"the cases: {ended or submission.gone}")
                else:
                    try:
                        verdict = _judge(exercise, answers, submission)
                    except (wire.WireError, KeyError, TypeError, ValueError) as problem:
                        verdict = ("wrong", f"your answer could not be read: {type(problem).__name__}")
                    if calls_function and "_SubmissionGone" in verdict[1]:
                        # the process ended while the cases ran: that, not the function, stopped it
                        verdict = ("not graded", f"the notebook's process ended while your function was "
                                                 f"being called on the cases ({submission.gone})")
        results.send_bytes(wire.dumps({"exercise": key, "status": verdict[0], "message": verdict[1]}))
    submission.stop("graded")
    results.send_bytes(wire.dumps({"finished": True}))


# ======================================================================================
# The coordinator
# ======================================================================================


class AutograderError(ValueError):
    """A folder that is not an autograder of ``python -m course.exercises autograder``."""


def load_autograders(directory: Path) -> dict[str, dict]:
    """The autograders written by ``python -m course.exercises autograder``, by set name.

    Raises
    ------
    AutograderError
        (a ValueError) when the folder holds none, or a ``grading.json`` that is not
        valid JSON or not an autograder's; the message names the file.
    """
    import json
    directory = Path(directory)
    if not directory.is_dir():
        raise AutograderError(f"the autograder folder {directory} does not exist (or is a file): "
                              f"run `python -m course.exercises autograder {directory}`")
    found = {}
    for path in sorted(directory.glob("*/grading.json")):
        try:
            specification = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as problem:
            raise AutograderError(f"{path} is not valid JSON (line {problem.lineno}, column "
                                  f"{problem.colno}): rebuild the autograder") from None
        except (OSError, UnicodeDecodeError) as problem:
            raise AutograderError(f"{path} cannot be read: {problem}") from None
        if not (isinstance(specification, dict) and isinstance(specification.get("set"), str)
                and isinstance(specification.get("exercises"), list)
                and all(isinstance(exercise, dict) and {"id", "check", "arguments", "points"} <= exercise.keys()
                        for exercise in specification["exercises"])):
            raise AutograderError(f"{path} is not a grading.json of `python -m course.exercises autograder` "
                                  "(it needs a set and its exercises): rebuild the autograder")
        found[specification["set"]] = specification
    if not found:
        raise AutograderError(f"no autograders in {directory}: run `python -m course.exercises autograder "
                              f"{directory}`")
    return found


def _answer_names(exercise: dict) -> list[str]:
    return [argument["answer"] for argument in exercise["arguments"] if "answer" in argument]


def _names_bound(source: str) -> set[str]:
    """The names a cell assigns or defines (``a = …``, ``def f``, ``import x as a``, ``for a in``)."""
    import ast
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return set()
    bound = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            bound.add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            bound.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            bound.update((alias.asname or alias.name).split(".")[0] for alias in node.names)
    return bound


def _exercise_of(call: Any, exercises: Sequence[dict], taken: set[str]) -> dict | None:
    """The exercise a check call belongs to: by its check and the names of its answers.

    ``checks.distance_to_plane(a_long_normal, P, plane)`` is exercise 1.2 wherever the cell
    stands, copied, moved below another exercise or after a deleted one. Only a call whose
    answer names match no exercise falls back to the first exercise of that check not yet found.
    """
    import ast
    name = call.func.attr
    passed = [argument.id if isinstance(argument, ast.Name) else None for argument in call.args]
    same_check = [exercise for exercise in exercises if exercise["check"] == name]
    for exercise in same_check:
        positions = [index for index, argument in enumerate(exercise["arguments"]) if "answer" in argument]
        if positions and all(index < len(passed) and passed[index] == exercise["arguments"][index]["answer"]
                             for index in positions):
            return exercise
    named = {answer for exercise in exercises for answer in _answer_names(exercise)}
    if any(item in named for item in passed):
        return None  # another exercise's answer passed to this check: not a guess of ours
    return next((exercise for exercise in same_check if exercise["id"] not in taken), None)


def _plan(notebook: nbformat.NotebookNode, autograder: dict) -> tuple[list[str], dict, list, bool]:
    """The code cells to run, where to capture each exercise's answer, and whether any was found.

    An exercise's answer is captured right after its own check cell has run (without its
    check call): the values the check would have been given, whatever later cells do to the
    names. Its check cell is found by the answer's name (:func:`_exercise_of`), so a copied or
    moved cell changes nothing. An exercise whose check cell is missing is captured after
    the last cell that assigns its answer's name, else at the end.
    """
    cells = [cell.source for cell in notebook.cells if cell.get("cell_type") == "code"
             and isinstance(cell.get("source"), str)]
    exercises = autograder["exercises"]
    captures: dict[int, list] = {}
    found: set[str] = set()
    for index, source in enumerate(cells):
        call = check_call(source)
        if call is None:
            continue
        cells[index] = submission.without_check(source)  # the grader judges, never the cell
        exercise = _exercise_of(call, exercises, found)
        if exercise is not None and exercise["id"] not in found:
            captures.setdefault(index, []).append((exercise["id"], _answer_names(exercise)))
            found.add(exercise["id"])
    at_end = []
    for exercise in exercises:
        if exercise["id"] in found:
            continue
        names = set(_answer_names(exercise))
        defining = [index for index, source in enumerate(cells) if names & _names_bound(source)]
        if defining:
            captures.setdefault(defining[-1], []).append((exercise["id"], _answer_names(exercise)))
        else:
            at_end.append((exercise["id"], _answer_names(exercise)))
    return cells, captures, at_end, bool(found)


def _grade_one(context: Any, student: str, path: Path, autograders: dict, limits: dict,
               workroot: Path, data: Any = None) -> tuple[list[Row], list[Failure], str, tuple[float, float] | None]:
    name = path.stem
    autograder = autograders.get(name)
    if autograder is None:
        duplicate = _DUPLICATE_NAME.match(name)
        if duplicate and duplicate.group("base") in autograders:
            base = duplicate.group("base")
            problem = (f"{_shown_path(student + '/' + path.name)}: not graded: it looks like a duplicate "
                       f"upload of {base}.ipynb (a second copy, named by the upload or a file manager); "
                       f"keep one file named {base}.ipynb")
        else:
            problem = (f"no autograder for a set named {_bounded(name, 120)!r} "
                       f"(known: {', '.join(sorted(autograders))})")
        return [], [Failure(student, name, problem)], "", None

    def rows_all(status: str, message: str) -> list[Row]:
        return [Row(student, name, exercise["id"], 0, exercise["points"], status, message)
                for exercise in autograder["exercises"]]

    if data is None:
        try:
            data = _read_submission(path)
        except _Unreadable as problem:
            data = problem
    if isinstance(data, _Unreadable):
        reason = f"{_shown_path(student + '/' + path.name)}: not graded: {data}"
        return rows_all("not graded", reason), [Failure(student, name, reason)], "", None
    try:
        text = data.decode("utf-8")
        json.loads(text)  # its own error says where (nbformat's NotJSONError would quote the bytes)
        notebook = nbformat.reads(text, as_version=4)
        cells, captures, at_end, found = _plan(notebook, autograder)
    except Exception as problem:  # noqa: BLE001 - any unreadable file
        reason = f"the file is not a readable notebook (.ipynb): {_why_unreadable(problem)}"
        return rows_all("not graded", reason), [Failure(student, name, reason)], "", None
    failures = []
    if not found:
        failures.append(Failure(student, name, f"none of the check cells of {name} are in this notebook: "
                                               "is it another set's notebook, or were the checks deleted?"))
    workdir = tempfile.mkdtemp(prefix="grade-", dir=workroot)
    copy = Path(workdir) / path.name
    copy.write_bytes(data)  # the bytes read, never the path again: it may have changed since
    student_end, grader_end = context.Pipe(duplex=True)
    results_receive, results_send = context.Pipe(duplex=False)
    if limits.get("sandbox") is not None:  # a fresh sandbox (course.grading.sandbox) for this submission only
        process = limits["sandbox"].process(student_end, copy, cells, captures, at_end, limits["time"])
    elif limits.get("isolation") == "subprocess":
        process = _SubprocessSubmission(student_end, cells, captures, at_end, workdir, limits["time"])
    else:
        process = context.Process(target=submission.start_job, daemon=True, args=(
            student_end, submission.make_job(cells, captures, at_end, limits["time"], workdir)))
    grader = None
    launched = time.time()
    verdicts: dict[str, tuple[str, str]] = {}
    log: dict = {}
    active = limits.get("active", set())
    lock = limits.get("lock") or threading.Lock()
    stopping = limits.get("stopping")

    def start(child: Any) -> None:
        # under the lock of _end_all: a process is either started and known, or never started
        with lock:
            if stopping is not None and stopping.is_set():
                raise _Stopped
            active.add(child)
            submission.start(child)

    try:
        start(process)
        if not isinstance(process, _SubprocessSubmission):  # there the relay keeps it
            student_end.close()
        grader = context.Process(target=_grading_main, daemon=True,
                                 args=(grader_end, results_send, autograder, process.pid,
                                       limits["time"], limits["function"]))
        start(grader)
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
        with lock:
            active.discard(process)
            active.discard(grader)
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


class _Stopped(Exception):
    """Grading is being interrupted: a submission not yet started is not started."""


class _SubprocessSubmission:
    """A submission's process started as ``python -m course.grading.submission`` (a command a sandbox
    can wrap), relayed to the grading process's connection; used like a multiprocessing Process."""

    def __init__(self, connection: Any, cells: Sequence[str], captures: dict, at_end: list,
                 workdir: str, time_limit: float) -> None:
        self.connection = connection
        self.job = submission.make_job(cells, captures, at_end, time_limit, workdir)
        self.workdir = workdir
        self.popen: subprocess.Popen | None = None

    @property
    def pid(self) -> int:
        return self.popen.pid

    def start(self) -> None:
        self.popen = subprocess.Popen(submission.COMMAND, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                      stderr=subprocess.DEVNULL, cwd=self.workdir,
                                      start_new_session=hasattr(os, "setsid"))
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


#: Bytes of the largest notebook file read from SUBMISSIONS (a real exercise notebook is < 2 MiB).
_NOTEBOOK_SIZE_LIMIT = 64 * 1024 ** 2

#: ``01_point_onto_plane (1)``, ``01_point_onto_plane - Copy``, ``01_point_onto_plane(2)``:
#: the names a second upload or a file manager's copy gets.
_DUPLICATE_NAME = re.compile(r"^(?P<base>.+?)(?:\s*\(\d+\)|\s*-\s*copy(?:\s*\(\d+\))?|\s+copy)$",
                             re.IGNORECASE)


def _kind_of(mode: int) -> str | None:
    """What a non-regular, non-folder entry is, in words (None for a regular file or a folder)."""
    if stat.S_ISLNK(mode):
        return "a symbolic link (it is never followed: grading reads only files inside SUBMISSIONS)"
    if stat.S_ISFIFO(mode):
        return "a named pipe (FIFO), not a file (never opened)"
    if stat.S_ISSOCK(mode):
        return "a socket, not a file (never opened)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device, not a file (never opened)"
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return None
    return "not a regular file (never opened)"


def _shown_path(relative: str) -> str:
    return _bounded(relative, 200)


def _scan(folder: Path) -> tuple[list[tuple[str, Path]], list[Failure]]:
    """The submissions to grade, and a failures row for every other entry of SUBMISSIONS.

    Only ``SUBMISSIONS/<student>/<name>.ipynb`` that are regular files in real folders are
    graded. Nothing is followed or opened here: entries are looked at with ``lstat``, so a
    symbolic link (to ``/etc/passwd``, to another student's notebook, a student folder that
    links elsewhere), a FIFO, a device or a socket is reported by its path and kind only.
    """
    found: list[tuple[str, Path]] = []
    skipped: list[Failure] = []
    folder = Path(folder)
    students: list[str] = []
    for entry in sorted(os.scandir(folder), key=lambda item: item.name):
        mode = entry.stat(follow_symlinks=False).st_mode
        kind = _kind_of(mode)
        shown = _shown_path(entry.name)
        if kind is not None:
            skipped.append(Failure(entry.name, "", f"{shown}: not graded: {kind}"))
            continue
        if not stat.S_ISDIR(mode):
            reason = ("a notebook at the top level of SUBMISSIONS: it belongs in a folder named after "
                      "its student (SUBMISSIONS/<student>/<NN_topic>.ipynb)"
                      if entry.name.lower().endswith(".ipynb") else
                      "a file at the top level of SUBMISSIONS, not a student's folder")
            skipped.append(Failure("", entry.name, f"{shown}: not graded: {reason}"))
            continue
        students.append(entry.name)
        for inner in sorted(os.scandir(entry.path), key=lambda item: item.name):
            inner_mode = inner.stat(follow_symlinks=False).st_mode
            inner_kind = _kind_of(inner_mode)
            relative = f"{entry.name}/{inner.name}"
            shown = _shown_path(relative)
            if inner_kind is not None:
                skipped.append(Failure(entry.name, inner.name, f"{shown}: not graded: {inner_kind}"))
            elif stat.S_ISDIR(inner_mode):
                skipped.append(Failure(entry.name, inner.name, (
                    f"{shown}: not graded: a folder inside a student's folder (only "
                    "SUBMISSIONS/<student>/<NN_topic>.ipynb is graded; move its notebooks up, "
                    "or make it a student folder of its own)")))
            elif inner.name.endswith(".ipynb"):
                found.append((entry.name, Path(inner.path)))
            elif inner.name.lower().endswith(".ipynb"):
                skipped.append(Failure(entry.name, inner.name, (
                    f"{shown}: not graded: the name ends in {inner.name[-6:]!r}, not '.ipynb' "
                    "(rename it)")))
            else:
                skipped.append(Failure(entry.name, inner.name, f"{shown}: not graded: not a notebook (.ipynb)"))
    by_folded: dict[str, list[str]] = {}
    for student in students:
        by_folded.setdefault(student.casefold(), []).append(student)
    for same in by_folded.values():
        if len(same) > 1:
            names = ", ".join(_bounded(name, 60) for name in same)
            for student in same:
                skipped.append(Failure(student, "", (
                    f"warning: the student folders {names} differ only in upper and lower case: "
                    "graded as different students (on Windows and macOS they would be one folder)")))
    return found, skipped


def _submissions(folder: Path) -> list[tuple[str, Path]]:
    """``(student, notebook path)`` of every submission :func:`_scan` grades."""
    return _scan(folder)[0]


class _Unreadable(Exception):
    """A submission's file that is not read (not a regular file, too large, a link)."""


def _read_submission(path: Path) -> bytes:
    """The bytes of a submitted notebook: a regular file, opened without following a link.

    ``O_NOFOLLOW`` refuses a symbolic link put in place after the folder was listed, and
    ``O_NONBLOCK`` keeps a FIFO from blocking the open; ``fstat`` then refuses anything that
    is not a regular file before one byte is read.
    """
    if os.path.islink(path.parent) or os.path.islink(path):
        raise _Unreadable("a symbolic link (never followed)")
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        descriptor = os.open(path, flags)
    except OSError as problem:
        raise _Unreadable(f"the file could not be opened ({describe_os_error(problem)})") from None
    try:
        status = os.fstat(descriptor)
        kind = _kind_of(status.st_mode)
        if kind is not None or not stat.S_ISREG(status.st_mode):
            raise _Unreadable(kind or "not a regular file")
        if status.st_size > _NOTEBOOK_SIZE_LIMIT:
            raise _Unreadable(f"the file has {status.st_size} bytes, more than any exercise notebook "
                              f"({_NOTEBOOK_SIZE_LIMIT // 1024 ** 2} MiB at most)")
        chunks, size = [], 0
        while size <= _NOTEBOOK_SIZE_LIMIT:
            chunk = os.read(descriptor, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        return b"".join(chunks)[: _NOTEBOOK_SIZE_LIMIT + 1]
    finally:
        os.close(descriptor)


def _why_unreadable(problem: BaseException) -> str:
    """Why a file is not a notebook, without quoting a byte of it (it may be anything)."""
    import json
    if isinstance(problem, json.JSONDecodeError):
        return f"not valid JSON (line {problem.lineno}, column {problem.colno})"
    if isinstance(problem, UnicodeDecodeError):
        return "not text in UTF-8"
    return f"not in the notebook format ({type(problem).__name__})"


_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f\u2028\u2029]")


def _bounded(text: Any, limit: int = 1000) -> str:
    """``text`` on one line, control characters replaced, at most ``limit`` characters."""
    text = _CONTROL.sub(" ", str(text))
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _csv_cell(text: str) -> str:
    """A cell a spreadsheet shows as text: never a formula (``=``, ``+``, ``-``, ``@`` first)."""
    text = _bounded(text)
    return "'" + text if text[:1] in ("=", "+", "-", "@") else text


def _markdown(text: str) -> str:
    """Text inside a Markdown table cell or line: no table break, no HTML, one line."""
    text = _bounded(text)
    return (text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace("|", "\\|"))


class _Progress:
    """A one-line progress bar on stderr (plain lines when stderr is not a terminal)."""

    def __init__(self, total: int, quiet: bool) -> None:
        self.total, self.done, self.quiet = total, 0, quiet
        self.start = time.monotonic()
        self.lock = threading.Lock()
        self.terminal = sys.stderr.isatty()

    def finish(self) -> None:
        """End the bar's line (after an interruption too)."""
        with self.lock:
            if self.terminal and not self.quiet and 0 < self.done < self.total:
                print(file=sys.stderr, flush=True)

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
          sandbox: Any = "auto", fresh: bool = False) -> Gradebook:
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
        :data:`course.grading.submission.COMMAND` talking over its stdin and stdout (it
        imports and derives afresh: about 5 s more per notebook). A sandbox decides for
        itself (:attr:`course.grading.sandbox.Sandbox.forking`).
    sandbox : "auto", "bubblewrap", "none", a course.grading.sandbox.Sandbox or None
        Where each submission runs: ``"auto"`` is :func:`course.grading.sandbox.choose`'s default
        (bubblewrap where it works, else a warning); None or ``"none"``: unsandboxed. A
        sandbox starts each submission's process itself (``isolation`` is then not used).
    fresh : bool
        Grade every submission again; by default a submission whose notebook, autograder and
        time limits are those of a result in OUT's journal keeps that result (:class:`Journal`).

    Raises
    ------
    KeyboardInterrupt, GradingInterrupted
        Re-raised after the running submissions were ended and OUT was written with every
        finished result; a rerun into the same OUT grades the rest.
    ValueError, TypeError
        A bad limit or number of jobs, a missing SUBMISSIONS, an OUT that is a file or holds
        a gradebook this grader did not write (:func:`check_folders`).
    """
    _check_limits(jobs, time_limit, function_time_limit)
    if isolation not in ("fork", "subprocess"):
        raise ValueError(f"isolation must be 'fork' or 'subprocess', not {isolation!r}")
    submissions, out = Path(submissions), Path(out)
    check_folders(submissions, out)
    work, skipped = _scan(submissions)
    if not work and not skipped:
        raise ValueError(f"the submissions folder {submissions} is empty: it should hold "
                         "<student>/<NN_topic>.ipynb")
    jobs = jobs or os.cpu_count() or 1
    if isinstance(sandbox, str):
        sandbox = _sandbox.choose(sandbox)
    if sandbox is not None:
        sandbox.refuse_to_show(submissions, out)
    context = submission.process_context()
    journal = Journal(out, fresh=fresh)
    stopping = threading.Event()
    limits = {"time": time_limit, "function": function_time_limit, "isolation": isolation, "sandbox": sandbox,
              "active": set(), "lock": threading.Lock(), "stopping": stopping}
    book = Gradebook(submissions=len(work))
    book.failures.extend(skipped)
    progress = _Progress(len(work), quiet)
    notes: dict[tuple[str, str], str] = {}
    if sandbox is not None and hasattr(sandbox, "prepare"):
        sandbox.prepare(min(jobs, len(work)))  # its grading servers start side by side, once per batch
    started = time.monotonic()
    settings = {"time_limit": time_limit, "function_time_limit": function_time_limit}
    if workroot is not None:
        Path(workroot).mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="course-grade-", dir=workroot) as workroot:
        def one(item: tuple[str, Path]) -> tuple | None:
            student, path = item
            if stopping.is_set():
                return None
            try:
                data: bytes | _Unreadable = _read_submission(path)
            except _Unreadable as problem:
                data = problem
            key = journal.key(data, autograders.get(path.stem), settings)
            recorded = journal.load(student, path.stem, key)
            if recorded is not None:
                progress.step(f"{student}/{path.name} (graded before)")
                return (*recorded, student, path.stem, True)
            try:
                rows, failures, note, timing = _grade_one(context, student, path, autograders, limits,
                                                          Path(workroot), data)
            except Exception as problem:  # noqa: BLE001 - one bad submission never stops the batch
                if stopping.is_set():
                    return None
                rows, failures, note, timing = [], [Failure(student, path.stem, (
                    f"internal error: {_bounded(repr(problem), 300)}"))], "", None
                progress.step(f"{student}/{path.name}")
                return rows, failures, note, timing, student, path.stem, False
            if stopping.is_set():  # stopped half-way by the interruption: not a result
                return None
            journal.record(student, path.stem, key, rows, failures, note, timing)
            progress.step(f"{student}/{path.name}")
            return rows, failures, note, timing, student, path.stem, False

        def collect(result: tuple | None) -> None:
            if result is None:
                return
            rows, failures, note, timing, student, name, resumed = result
            book.rows.extend(rows)
            book.failures.extend(failures)
            notes[(student, name)] = note
            book.resumed += resumed
            book.graded += 1
            if timing is not None:
                book.timings.append((student, name, *timing))

        pool = ThreadPoolExecutor(max_workers=jobs)
        futures: list = []
        collected: set[int] = set()
        try:
            futures = [pool.submit(one, item) for item in work]
            for index, future in enumerate(futures):
                collect(future.result())
                collected.add(index)
        except BaseException:
            # Ctrl-C or SIGTERM (GradingInterrupted from main's handler): no new submission
            # starts, the running ones are ended, and every finished result is written
            stopping.set()
            _end_all(limits)
            pool.shutdown(wait=True, cancel_futures=True)
            for index, future in enumerate(futures):
                if (index not in collected and future.done() and not future.cancelled()
                        and future.exception() is None):
                    collect(future.result())
            progress.finish()
            book.seconds = time.monotonic() - started
            book.interrupted = True
            write_gradebook(_in_order(book, work), out, notes)
            raise
        finally:
            if sandbox is not None and hasattr(sandbox, "close"):
                sandbox.close()  # its idle grading servers; a later batch starts new ones
        pool.shutdown(wait=True)
    progress.finish()
    book.seconds = time.monotonic() - started
    write_gradebook(_in_order(book, work), out, notes)
    return book


def _in_order(book: Gradebook, work: Sequence[tuple[str, Path]]) -> Gradebook:
    """The rows in the order of the submissions (results arrive as their jobs finish)."""
    order = {(student, path.stem): index for index, (student, path) in enumerate(work)}
    book.rows.sort(key=lambda row: order.get((row.student, row.notebook), -1))
    return book


def _end_all(limits: dict) -> None:
    """End every running submission's processes (their threads then return at once).

    Called after ``limits["stopping"]`` is set: under the lock no process starts any more.
    """
    with limits["lock"]:
        for child in list(limits["active"]):
            try:
                if child.is_alive():
                    child.kill()
            except (OSError, ValueError, AttributeError):
                pass


class GradingInterrupted(Exception):
    """SIGTERM (or SIGHUP) while grading; Ctrl-C is KeyboardInterrupt. Raised by :func:`main`'s handler."""


def _check_limits(jobs: Any, time_limit: Any, function_time_limit: Any) -> None:
    import math
    for name, value in (("time_limit", time_limit), ("function_time_limit", function_time_limit)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"{name} must be a number of seconds, not {type(value).__name__}")
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"the time limits must be positive numbers of seconds: {name} is {value!r}")
    if jobs is not None:
        if isinstance(jobs, bool) or not isinstance(jobs, int):
            raise TypeError(f"jobs must be a whole number of submissions at a time, not {type(jobs).__name__}")
        if jobs < 1:
            raise ValueError(f"jobs must be at least 1 submission at a time (None: one per core), not {jobs}")


#: The longest path of a Unix socket (macOS allows 104 bytes, Linux 108), less the names
#: multiprocessing adds under the temporary folder: "/pymp-XXXXXXXX/listener-XXXXXXXX".
_SOCKET_PATH_ROOM = 104 - len("/pymp-XXXXXXXX/listener-XXXXXXXX") - 1


def _check_socket_folder() -> None:
    """Refuse a temporary folder whose path leaves no room for the grading server's socket.

    The forkserver that starts every submission listens on a Unix socket inside the
    temporary folder (TMPDIR); a longer path makes every submission fail to start.
    """
    import multiprocessing
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return
    folder = tempfile.gettempdir()
    if len(os.fsencode(folder)) > _SOCKET_PATH_ROOM:
        raise ValueError(f"the temporary folder {folder} has a path of {len(os.fsencode(folder))} "
                         f"bytes, too long for the grading server's socket (at most "
                         f"{_SOCKET_PATH_ROOM}): set TMPDIR to a shorter folder, e.g. TMPDIR=/tmp")


def check_folders(submissions: Path, out: Path) -> None:
    """Raise ValueError unless SUBMISSIONS is a folder and OUT is (or can be) the grader's folder.

    Checked before the first notebook runs, so that no work is lost to a wrong path. OUT
    must not be a file, nor hold a ``grades.csv`` the grader did not write (a lecturer's own
    gradebook is never overwritten: the grader's OUT has its journal, see :class:`Journal`).
    """
    submissions, out = Path(submissions), Path(out)
    _check_socket_folder()
    if not submissions.exists():
        raise ValueError(f"the submissions folder {submissions} does not exist")
    if not submissions.is_dir():
        raise ValueError(f"the submissions folder {submissions} is a file, not a folder of "
                         "<student>/<NN_topic>.ipynb")
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file, not a folder")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"--out {out} cannot be made: {parent} is a file")
            break
    if out.is_dir() and not (out / Journal.FOLDER).is_dir():
        theirs = [name for name in ("grades.csv", "failures.csv", "summary.md") if (out / name).exists()]
        if theirs:
            raise ValueError(f"{out} already holds {', '.join(theirs)} that this grader did not write "
                             "(no grading journal): choose another --out, or move them away first")
    if out.is_dir() and not os.access(out, os.W_OK):
        raise ValueError(f"--out {out} cannot be written (permission denied)")
    try:
        resolved_out, resolved_in = out.resolve(), submissions.resolve()
    except OSError:
        return
    if resolved_out == resolved_in or resolved_in in resolved_out.parents:
        raise ValueError(f"--out {out} is inside the submissions folder {submissions}: choose a folder outside it")


class Journal:
    """``OUT/.grading-journal/``: each graded submission's result, written as soon as it is graded.

    One JSON file per submission, written atomically (:mod:`course.atomic`), keyed by the
    SHA-256 of the notebook's bytes, of its set's autograder and of the time limits. A rerun
    into the same OUT takes the result of every submission whose key is unchanged instead of
    grading it again; ``fresh=True`` (``--fresh``) forgets them all. Its presence also marks
    OUT as the grader's own (:func:`check_folders`).
    """

    FOLDER = ".grading-journal"
    VERSION = 1

    def __init__(self, out: Path, fresh: bool = False) -> None:
        self.folder = Path(out) / self.FOLDER
        if fresh and self.folder.is_dir():
            shutil.rmtree(self.folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def key(self, data: Any, autograder: dict | None, settings: dict) -> str:
        import hashlib
        import json
        digest = hashlib.sha256()
        digest.update(data if isinstance(data, bytes) else f"unreadable: {data}".encode())
        digest.update(json.dumps([autograder, settings, self.VERSION], sort_keys=True, default=str).encode())
        return digest.hexdigest()

    def _path(self, student: str, notebook: str) -> Path:
        import hashlib
        return self.folder / (hashlib.sha256(f"{student}\0{notebook}".encode()).hexdigest()[:40] + ".json")

    def load(self, student: str, notebook: str, key: str) -> tuple | None:
        import json
        try:
            entry = json.loads(self._path(student, notebook).read_text(encoding="utf-8"))
            if entry.get("key") != key or entry.get("student") != student or entry.get("notebook") != notebook:
                return None
            rows = [Row(**row) for row in entry["rows"]]
            failures = [Failure(**failure) for failure in entry["failures"]]
            timing = tuple(entry["timing"]) if entry.get("timing") else None
            return rows, failures, str(entry.get("note", "")), timing
        except (OSError, ValueError, TypeError, KeyError, AttributeError):
            return None

    def record(self, student: str, notebook: str, key: str, rows: list[Row], failures: list[Failure],
               note: str, timing: tuple | None) -> None:
        from dataclasses import asdict
        atomic.write_json(self._path(student, notebook), {
            "key": key, "student": student, "notebook": notebook, "rows": [asdict(row) for row in rows],
            "failures": [asdict(failure) for failure in failures], "note": note,
            "timing": list(timing) if timing else None})


# ======================================================================================
# Writing OUT
# ======================================================================================

_SYMBOL = {"correct": "✓", "wrong": "✗", "unanswered": "…", "not graded": "–"}


def _csv_text(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    import io
    buffer = io.StringIO(newline="")
    writer = csv.writer(buffer)
    writer.writerow(header)
    for row in rows:
        writer.writerow([_csv_cell(item) if isinstance(item, str) else item for item in row])
    return buffer.getvalue()


def feedback_text(notebook: str, rows: Sequence[Row], problems: Sequence[str], note: str) -> str:
    """The Markdown feedback of one submission; every text from the submission is escaped."""
    total = sum(row.points for row in rows)
    most = sum(row.max_points for row in rows)
    lines = [f"# {_markdown(notebook)}: {total:g} / {most:g} points", ""]
    for problem in problems:
        lines.append(f"**Note:** {_markdown(problem)}.")
        lines.append("")
    lines += ["| exercise | points | verdict |", "|---|---|---|"]
    for row in rows:
        lines.append(f"| {_markdown(row.exercise)} | {row.points:g} / {row.max_points:g} | "
                     f"{_SYMBOL.get(row.status, '?')} {_markdown(row.message)} |")
    if note:
        lines += ["", "Cells that raised an error while grading:", ""]
        lines += [f"- {_markdown(line.removeprefix('- '))}" for line in note.split("\n")[:20]]
    return "\n".join(lines) + "\n"


def write_gradebook(book: Gradebook, out: Path, notes: dict[tuple[str, str], str]) -> None:
    """Write ``grades.csv``, ``failures.csv``, ``summary.md`` and the feedback files into ``out``.

    Every file is written atomically (course.atomic): a full disk raises AtomicWriteError
    and leaves no cut-off file under a real name.
    """
    out.mkdir(parents=True, exist_ok=True)
    atomic.write_text(out / "grades.csv", _csv_text(
        ["student", "notebook", "exercise", "points", "max_points", "status", "message"],
        [[row.student, row.notebook, row.exercise, f"{row.points:g}", f"{row.max_points:g}", row.status,
          row.message] for row in book.rows]))
    atomic.write_text(out / "failures.csv", _csv_text(
        ["student", "notebook", "problem"],
        [[failure.student, failure.notebook, failure.problem] for failure in book.failures]))
    by_submission: dict[tuple[str, str], list[Row]] = {}
    for row in book.rows:
        by_submission.setdefault((row.student, row.notebook), []).append(row)
    problems: dict[tuple[str, str], list[str]] = {}
    for failure in book.failures:
        problems.setdefault((failure.student, failure.notebook), []).append(failure.problem)
    for (student, notebook), rows in by_submission.items():
        folder = out / "feedback" / student
        folder.mkdir(parents=True, exist_ok=True)
        atomic.write_text(folder / f"{notebook}.md", feedback_text(
            notebook, rows, problems.get((student, notebook), []), notes.get((student, notebook), "")))
    atomic.write_text(out / "summary.md", summary(book))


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
        lines.append(f"| {_markdown(notebook)} | {_markdown(exercise)} | {average:.2f} / {rows[0].max_points:g} | "
                     f"{count['correct']} | {count['wrong']} | {count['unanswered']} | {count['not graded']} | "
                     f"{_markdown(shown)} |")
    lines.append("")
    if book.failures:
        lines += [f"## Failures ({len(book.failures)})", ""]
        lines += [f"- {_markdown(failure.student)}/{_markdown(failure.notebook)}: {_markdown(failure.problem)}"
                  for failure in book.failures]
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


#: Written into ``OUT/autograder/`` when the grader has built it completely.
_BUILT_MARKER = ".built-by-course-grade"


def _autograder_in(out: Path, docker: bool, fresh: bool) -> Path:
    """``OUT/autograder/``, built (whole, or not at all) unless an earlier run built it."""
    from course.grading import autograder as builder
    folder = out / "autograder"
    if folder.exists() and not (folder / _BUILT_MARKER).is_file():
        raise AutograderError(f"{folder} exists but was not built by this grader (or only half-way): "
                              "pass it with --autograder if it is one, or remove it to build a new one")
    if folder.exists() and fresh:
        shutil.rmtree(folder)
    if folder.exists():
        return folder
    out.mkdir(parents=True, exist_ok=True)
    partial = Path(tempfile.mkdtemp(prefix=".autograder-partial-", dir=out))
    try:
        builder.build_autograders(partial, otter_zip=docker)
        atomic.write_text(partial / _BUILT_MARKER, "built by python -m course.grade\n")
        os.replace(partial, folder)  # the whole autograder appears at once, or none
    finally:
        shutil.rmtree(partial, ignore_errors=True)
    return folder


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value == 0:
        return 0  # one per core, said in --help
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} submissions at a time: it must be at least 1 "
                                         "(0 means one per core)")
    return value


def _seconds(text: str) -> float:
    import math
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text} seconds: it must be a positive number")
    return value


def _terminated(signal_number: int, frame: Any) -> None:
    raise GradingInterrupted(signal.Signals(signal_number).name)


def main(argv: Sequence[str] | None = None) -> int:
    parser = OneLineParser(prog="python -m course.grade", description=__doc__.splitlines()[0])
    parser.add_argument("submissions", type=Path, help="folder of <student>/<NN_topic>.ipynb")
    parser.add_argument("--out", type=Path, required=True, help="folder for grades.csv, feedback/, summary.md")
    parser.add_argument("--autograder", type=Path, default=None,
                        help="folder written by `python -m course.exercises autograder` "
                             "(default: build one into OUT/autograder with a fresh seed)")
    parser.add_argument("--jobs", type=_count, default=0,
                        help="submissions graded at a time (default 0: one per core)")
    parser.add_argument("--time-limit", type=_seconds, default=TIME_LIMIT,
                        help=f"seconds a notebook's cells may run (default {TIME_LIMIT:g})")
    parser.add_argument("--function-time-limit", type=_seconds, default=FUNCTION_TIME_LIMIT,
                        help=f"seconds per call of a student's function (default {FUNCTION_TIME_LIMIT:g})")
    parser.add_argument("--isolation", choices=("fork", "subprocess"), default="fork",
                        help="start each submission's process forked from a preloaded server (default), "
                             "or as `python -m course.grading.submission` over stdin/stdout (for a sandbox to wrap)")
    parser.add_argument("--fresh", action="store_true",
                        help="grade everything again (default: a rerun into the same OUT keeps the results "
                             "of unchanged submissions and grades the rest)")
    parser.add_argument("--docker", action="store_true",
                        help="grade in Docker containers with otter-grader's `otter grade` (needs a daemon)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    _sandbox.add_arguments(parser)
    args = parser.parse_args(argv)
    jobs = args.jobs or None
    try:
        # every path is checked before anything runs: no work is lost to a wrong one
        check_folders(args.submissions, args.out)
        work, skipped = _scan(args.submissions)
        if not work and not skipped:
            raise ValueError(f"the submissions folder {args.submissions} is empty: it should hold "
                             "<student>/<NN_topic>.ipynb")
        sandbox = None if args.docker else _sandbox.from_arguments(args)
        if args.autograder is not None:
            load_autograders(args.autograder)
        elif (args.out / "autograder").exists() and not (args.out / "autograder" / _BUILT_MARKER).is_file():
            raise AutograderError(f"{args.out / 'autograder'} exists but was not built by this grader (or only "
                                  "half-way): pass it with --autograder if it is one, or remove it to build a new one")
    except (_sandbox.SandboxUnavailable, ValueError) as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    previous = {name: signal.getsignal(getattr(signal, name)) for name in ("SIGTERM", "SIGHUP")
                if hasattr(signal, name)}
    for name in previous:
        signal.signal(getattr(signal, name), _terminated)
    try:
        autograder_dir = args.autograder or _autograder_in(args.out, args.docker, args.fresh)
        if args.docker:
            return _grade_with_docker(args.submissions, args.out, autograder_dir, jobs or os.cpu_count() or 1)
        book = grade(args.submissions, args.out, load_autograders(autograder_dir), jobs=jobs,
                     time_limit=args.time_limit, function_time_limit=args.function_time_limit,
                     quiet=args.quiet, isolation=args.isolation, sandbox=sandbox, fresh=args.fresh)
    except (KeyboardInterrupt, GradingInterrupted) as stop:
        how = "Ctrl-C" if isinstance(stop, KeyboardInterrupt) else str(stop)
        if (args.out / Journal.FOLDER).is_dir() and (args.out / "grades.csv").is_file():
            kept = (f"{args.out / 'grades.csv'} holds the submissions graded so far; rerun the same command "
                    "to grade the rest")
        else:
            kept = "nothing was graded yet (no partial autograder is kept); rerun the same command"
        print(f"\ninterrupted ({how}): {kept}", file=sys.stderr)
        return 130
    except atomic.AtomicWriteError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 1
    except ValueError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    finally:
        for name, handler in previous.items():
            signal.signal(getattr(signal, name), handler)
    if book.resumed:
        print(f"{book.resumed} of {book.submissions} submissions were graded before with the same notebook "
              f"and autograder: their results in {args.out} were kept (--fresh grades them again)",
              file=sys.stderr)
    if not args.quiet:
        print(summary(book))
        print(f"wrote {args.out / 'grades.csv'}, {args.out / 'feedback'}/, {args.out / 'summary.md'}")
    return 0


if __name__ == "__main__":
    # Run the importable copy of this module: child processes find its functions by
    # name (course.grading.batch._grading_main), not as functions of a script.
    from course.grading.batch import main as _main
    sys.exit(_main())
