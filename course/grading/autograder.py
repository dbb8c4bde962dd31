"""Autograders and the student release, from the same exercise sources.

``python -m course.exercises autograder OUT/ [--seed N] [--no-zip]`` writes, for each set
``exercises/source/NN_topic.ipynb``:

* ``OUT/NN_topic/grading.json``: the exercises, their points, which check of
  :mod:`course.checks` judges each, the names of the answers (e.g. ``a``), the given
  data (recorded by running the solution version), and for each function exercise its
  graded cases (``exercises/graded_cases.py`` with a seed known only to this
  autograder). ``python -m course.grade`` reads it.
* ``OUT/NN_topic/autograder.zip``: the same tests as an otter-grader autograder
  (exception-based test files, ``otter generate``), ready for Gradescope or for
  ``otter run -a autograder.zip NN_topic.ipynb``. Each test calls the same check
  as the notebook's check cell, so a ✗ carries the same hint.
* ``OUT/NN_topic/NN_topic.ipynb``: the matching student notebook (the one in
  ``notebooks/exercises/student/``, its check cells tagged for otter so that each
  test runs where its check cell stands).

``python -m course.exercises release OUT/ [--today YYYY-MM-DD]`` writes what students
get: the lecture notebooks, the student exercise notebooks, the package (``course/``
without this module and the grader) and the project files. It contains no solutions,
no hidden tests and no autograder, except the solutions of a set whose source's
metadata ``course.solutions_release`` date (``"2027-01-15"``) is on or before today.
"""

from __future__ import annotations

import ast
import builtins
import datetime as _datetime
import importlib.util
import json
import math
import os
import re
import secrets
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import nbformat
import numpy as np

from course.grading import wire
from course.exercises.points import check_call, graded_items

__all__ = ["build_autograders", "grading_specification", "release", "judge", "otter_test", "hidden_case_kind",
           "otter_student_notebook", "load_graded_cases", "RELEASE_EXCLUDED"]

ROOT = Path(__file__).resolve().parents[2]
SOURCE_DIR = ROOT / "exercises" / "source"
GRADED_CASES = ROOT / "exercises" / "graded_cases.py"

#: Files and folders of the package (paths within ``course/``) that stay out of the student
#: release: the grading command, the grader and the autograder builder.
RELEASE_EXCLUDED = ("grade", "grading/batch.py", "grading/autograder.py", "grading/_server.py")


def _answer_names(notebook: nbformat.NotebookNode, section_cells: Sequence[int]) -> set[str]:
    """The names a section's solution markers assign (``a = 3  ### SOLUTION``, a function body)."""
    names: set[str] = set()
    for index in section_cells:
        cell = notebook.cells[index]
        if cell.cell_type != "code":
            continue
        lines = cell.source.split("\n")
        for number, line in enumerate(lines):
            if "### SOLUTION" in line and "=" in line:
                target = line.split("=", 1)[0]
                names.update(part.strip() for part in target.split(",") if part.strip().isidentifier())
            if "### BEGIN SOLUTION" in line:
                for previous in reversed(lines[:number]):
                    stripped = previous.strip()
                    if stripped.startswith("def "):
                        names.add(stripped[4:].split("(", 1)[0].strip())
                        break
    return names


def _sections(notebook: nbformat.NotebookNode) -> dict[str, list[int]]:
    import re
    heading = re.compile(r"^##\s+(\d+\.\d+)\s")
    sections: dict[str, list[int]] = {}
    current = None
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type == "markdown":
            match = heading.match(cell.source.split("\n", 1)[0])
            current = match.group(1) if match else (None if cell.source.startswith("## ") else current)
        if current is not None:
            sections.setdefault(current, []).append(index)
    return sections


def _source_paths(names: Sequence[str] = ()) -> list[Path]:
    from course.exercises import folders
    paths = sorted(Path(folders.SOURCE_DIR).glob("*.ipynb"))
    if names:
        wanted = {Path(name).stem for name in names}
        unknown = wanted - {path.stem for path in paths}
        if unknown:
            raise ValueError(f"no exercise source named {', '.join(sorted(unknown))} in exercises/source/")
        paths = [path for path in paths if path.stem in wanted]
    return paths


def _record(notebook: nbformat.NotebookNode, expressions: dict[str, list[str]]) -> dict[str, list]:
    """Run a (solution) notebook in a fresh process; the values of ``expressions`` at each check cell."""
    from course.grading import submission
    items = graded_items(notebook)
    cells = [submission.without_check(cell.source) for cell in notebook.cells if cell.cell_type == "code"]
    code_index = {}
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type == "code":
            code_index[index] = len(code_index)
    captures = {code_index[item.cell]: [(item.id, expressions[item.id])] for item in items}
    context = submission.process_context()
    student_end, grader_end = context.Pipe(duplex=True)
    with tempfile.TemporaryDirectory(prefix="course-record-") as workdir:
        process = context.Process(target=submission.start_job, daemon=True,
                                  args=(student_end, submission.make_job(cells, captures, [], 600.0, workdir)))
        submission.start(process)
        student_end.close()
        recorded: dict[str, list] = {}
        errors = []
        while True:
            try:
                message = wire.loads(grader_end.recv_bytes())
            except EOFError:
                break
            if "capture" in message:
                recorded[message["capture"]] = message["values"]
            elif "error" in message:
                errors.append(message)
            elif "done" in message:
                break
        grader_end.close()
        process.join(10)
        if process.is_alive():
            process.kill()
    if errors:
        raise RuntimeError(f"the solution notebook raised while recording its given data: {errors}")
    return recorded


def load_graded_cases():
    """The module ``exercises/graded_cases.py`` of the lecturer's checkout."""
    specification = importlib.util.spec_from_file_location("graded_cases", GRADED_CASES)
    module = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(module)
    return module


def grading_specification(source_path: Path, seed: int) -> dict:
    """The grading specification of one exercise source (what ``grading.json`` holds)."""
    from course.exercises.builder import solution_version
    source = nbformat.read(source_path, as_version=4)
    name = Path(source_path).stem
    solution = solution_version(source, Path(source_path).name)
    items = graded_items(solution)
    sections = _sections(solution)
    calls, expressions = {}, {}
    for item in items:
        call = check_call(solution.cells[item.cell].source)
        calls[item.id] = call
        expressions[item.id] = ([ast.unparse(argument) for argument in call.args]
                                + [ast.unparse(keyword.value) for keyword in call.keywords])
    recorded = _record(solution, expressions)
    cases_module = load_graded_cases()
    exercises = []
    for item in items:
        call = calls[item.id]
        # the solution markers are in the source; the solution version keeps every cell in place
        answers = _answer_names(source, sections.get(item.section, []))
        values = recorded[item.id]
        arguments, keywords = [], {}
        for position, argument in enumerate(call.args):
            if isinstance(argument, ast.Name) and argument.id in answers:
                arguments.append({"answer": argument.id})
            else:
                value = values[position]
                if "missing" in value:
                    raise RuntimeError(f"{name} {item.id}: the given data {ast.unparse(argument)} "
                                       f"could not be recorded: {value['missing']}")
                arguments.append({"given": value["value"], "shown": ast.unparse(argument)})
        for offset, keyword in enumerate(call.keywords):
            keywords[keyword.arg] = {"given": values[len(call.args) + offset]["value"]}
        if not any("answer" in argument for argument in arguments):
            raise RuntimeError(f"{name} {item.id}: no argument of the check cell is an answer "
                               "(a name assigned by a ### SOLUTION line or a solution function)")
        graded = None
        if item.check in cases_module.GENERATORS:
            graded = [{"arguments": wire.encode(tuple(arguments_), []), "description": description}
                      for arguments_, description in cases_module.graded_cases(item.check, seed)]
        exercises.append({"id": item.id, "title": item.title, "points": item.points, "check": item.check,
                          "occurrence": item.occurrence, "arguments": arguments, "keywords": keywords,
                          "graded_cases": graded})
    return {"set": name, "title": source.cells[0].source.split("\n", 1)[0].lstrip("# "),
            "seed": seed, "exercises": exercises}


# --------------------------------------------------------------------------------------
# otter-grader
# --------------------------------------------------------------------------------------


def _test_name(exercise_id: str) -> str:
    return "ex" + exercise_id.replace(".", "_")


_TEST_FILE = '''\
"""Exercise {id}: {title} (generated by python -m course.exercises autograder)."""

from otter.test_files import test_case

OK_FORMAT = False

name = "{name}"
points = {points}

EXERCISE = {exercise}


@test_case(points={points}, hidden=False)
def test_{name}(env):
    from course.grading.autograder import otter_test
    otter_test(env, EXERCISE)
'''


def _verdict(feedback: Any) -> tuple[str, str]:
    status = getattr(feedback, "status", None)
    message = getattr(feedback, "message", None)
    if status not in {"correct", "wrong", "unanswered"} or not isinstance(message, str):
        return "wrong", f"the check gave no verdict: {feedback!r}"[:300]
    return status, message


#: How the feedback names the i-th hidden case while the check runs (replaced afterwards).
_HIDDEN = "hidden case #{index}"
_HIDDEN_FOUND = re.compile(r"hidden case #(\d+)")
_NUMBER = re.compile(r"(?<![\w.])[−-]?\d+(?:\.\d+)?(?:e[+−-]?\d+)?(?![\w.])")


def _flat_numbers(value: Any) -> list[float]:
    try:
        return [float(item) for item in np.asarray(value, dtype=float).ravel()]
    except (TypeError, ValueError):
        return []


def _direction_of(vector: Any) -> np.ndarray:
    return np.asarray(vector, dtype=float)[:3]


def hidden_case_kind(check: str, arguments: Sequence[Any]) -> str:
    """What kind of case a hidden case is, in the lecture's words, without any of its values.

    Feedback on a failed hidden (graded) case names only this, e.g. "a plane with D ≠ 0"
    or "the eye inside the sphere": a student learns what to think about, never the case.
    """
    parts: list[str] = []
    try:
        if check == "project_point_function":
            P, plane = np.asarray(arguments[0], float), np.asarray(arguments[1], float)
            normal, D = plane[:3], plane[3]
            parts.append("a plane with D = 0" if D == 0 else "a plane with D ≠ 0")
            if not math.isclose(float(np.linalg.norm(normal)), 1.0):
                parts.append("a normal (A, B, C) that is not a unit vector")
            if abs(float(normal @ P + D)) < 1e-12:
                parts.append("P on the plane")
        elif check == "image_length_function":
            P, u, length, plane = arguments
            u, plane = np.asarray(u, float), np.asarray(plane, float)
            normal = plane[:3]
            parts.append("û of length 1" if math.isclose(float(np.linalg.norm(u)), 1.0)
                         else "a direction u that is not a unit vector")
            if abs(float(u @ normal)) < 1e-12:
                parts.append("a segment parallel to the plane")
            parts.append("a plane with D = 0" if plane[3] == 0 else "a plane with D ≠ 0")
        elif check == "perspective_point_function":
            P, camera, screen = (np.asarray(item, float) for item in arguments)
            normal, D = screen[:3], screen[3]
            towards_screen = -np.sign(normal @ camera + D) * normal
            parts.append("P behind the camera" if (P - camera) @ towards_screen < 0 else "P in front of the camera")
            if np.count_nonzero(normal) > 1:
                parts.append("a screen that is not perpendicular to an axis")
        elif check == "sphere_point_function":
            centre, r, theta, phi = arguments
            parts.append("θ > π/2 (below the equator)" if float(theta) > math.pi / 2 else "θ ≤ π/2")
            if not 0 <= float(phi) < 2 * math.pi:
                parts.append("φ outside [0, 2π)")
            if np.any(np.asarray(centre, float) != 0):
                parts.append("a centre off the origin")
        elif check == "visible_distance_function":
            E, v, centre, r = arguments
            E, v, centre, r = np.asarray(E, float), np.asarray(v, float), np.asarray(centre, float), float(r)
            f = E - centre
            a, b, c = float(v @ v), float(2 * v @ f), float(f @ f - r * r)
            if c < 0:
                parts.append("the eye inside the sphere")
            elif b * b - 4 * a * c < 0:
                parts.append("a ray that misses the sphere")
            elif b > 0:
                parts.append("the sphere behind the eye")
            else:
                parts.append("a ray that hits the sphere in front of the eye")
            if not math.isclose(math.sqrt(a), 1.0):
                parts.append("a direction v that is not a unit vector")
            if math.sqrt(f @ f) > 100 * r:
                parts.append("a far, small sphere")
    except (TypeError, ValueError, IndexError):
        pass
    if any(isinstance(argument, (list, tuple)) for argument in arguments[:1]):
        parts.append("given as lists")
    return ", ".join(parts) or "a case of its own"


def _without_case_values(text: str, arguments: Sequence[Any]) -> str:
    """``text`` with every number that is a value of the case replaced by "…" (0..4 stay)."""
    values = [value for argument in arguments for value in _flat_numbers(argument)]

    def hide(match: re.Match) -> str:
        number = float(match.group(0).replace("−", "-"))
        if number.is_integer() and abs(number) <= 4:
            return match.group(0)
        if any(math.isclose(abs(number), abs(value), rel_tol=1e-3, abs_tol=1e-9) for value in values):
            return "…"
        return match.group(0)

    return _NUMBER.sub(hide, text)


def _hidden_feedback(message: str, kind: str, arguments: Sequence[Any]) -> str:
    """A ✗ on hidden case i, rewritten to say only that a hidden case of this kind failed, and the hint.

    Nothing of what the check said about the case's values, and nothing the student's function
    returned, raised or printed, is kept: those could carry the case's data out.
    """
    head = f"your function fails a hidden case ({kind})"
    found = _HIDDEN_FOUND.search(message)
    rest = message[found.end():].lstrip(",: ") if found else ""
    if "took longer than" in message and rest.startswith("is there an endless loop"):
        limit = re.search(r"longer than ([0-9.]+) s", message)
        return f"{head}: it took longer than {limit.group(1) if limit else '?'} s. Is there an endless loop?"
    raised = re.match(r"your function raised (\w+)", rest)
    if raised:
        name = raised.group(1)
        if name == "_SubmissionGone":
            return "the notebook's process ended while your function ran (_SubmissionGone)"
        if name == "TimeoutError":
            return f"{head}: it took too long. Is there an endless loop?"
        built_in = isinstance(getattr(builtins, name, None), type) and issubclass(getattr(builtins, name), BaseException)
        return f"{head}: it raised {name if built_in else 'an exception'}."
    if rest.startswith("your function called exit()"):
        return f"{head}: it called exit(); a function ends with return and its answer."
    if rest.startswith("your function returned nan:"):
        return f"{head}: it returned nan; " + _without_case_values(rest.partition(":")[2].strip(), arguments)
    if rest.startswith("your function returned "):
        after = rest[len("your function returned "):]
        cuts = [(after.find(separator), separator) for separator in (". ", ", but ", ", which is not ")]
        cuts = [(position, separator) for position, separator in cuts if position >= 0]
        if cuts:
            position, separator = min(cuts)
            tail = _without_case_values(after[position + len(separator):], arguments)
            if separator == ". ":
                return f"{head}: it returned a wrong value. {tail}"
            return f"{head}: it returned a value{separator}{tail}"
        return f"{head}: it returned a wrong value."
    return f"{head}: what it returned could not be read as an answer."


def judge(exercise: dict, arguments: Sequence[Any], keywords: dict[str, Any]) -> tuple[str, str]:
    """(status, message) of one exercise: its check of :mod:`course.checks` on the answers.

    ``exercise`` is one entry of ``grading.json``; ``arguments`` are the check's arguments
    (the student's answers and the autograder's given data, in the check cell's order).
    A function exercise is judged on the practice cases first (the hint the student saw
    while working), then, if it passed them, on the autograder's graded cases.
    """
    from course import checks
    if not isinstance(exercise, dict) or not {"check", "arguments"} <= exercise.keys():
        raise ValueError("exercise must be one exercise of a grading.json (with its check and arguments), "
                         f"not {str(exercise)[:80]}")
    check = getattr(checks, str(exercise["check"]), None)
    if not callable(check) or str(exercise["check"]).startswith("_"):
        raise ValueError(f"exercise {exercise.get('id', '?')}: no check named {exercise['check']!r} in course.checks")
    feedback = check(*arguments, **keywords)
    graded = exercise.get("graded_cases")
    if (exercise["check"] in checks.FUNCTION_CHECKS and graded and getattr(feedback, "passed", False)
            and len(arguments) == 1 and not keywords):
        decoded = [tuple(wire.decode(case["arguments"])) for case in graded]
        # each case is named only by its number while the check runs: its description in
        # grading.json holds its values, which feedback never shows (§ hidden cases)
        cases = [checks.Case(case_arguments, _HIDDEN.format(index=index), float(case.get("rtol", checks.RELATIVE)))
                 for index, (case_arguments, case) in enumerate(zip(decoded, graded))]
        with checks.cases_replaced(exercise["check"], cases):
            feedback = check(*arguments)
        status, message = _verdict(feedback)
        if status == "correct":
            return status, message
        found = _HIDDEN_FOUND.search(message)
        index = int(found.group(1)) if found and int(found.group(1)) < len(decoded) else None
        case_arguments = decoded[index] if index is not None else ()
        kind = hidden_case_kind(exercise["check"], case_arguments) if index is not None else "a hidden case"
        return status, _hidden_feedback(message, kind, case_arguments)
    return _verdict(feedback)


def otter_test(env: dict, exercise: dict) -> None:
    """An otter test: judge one exercise with the answers in ``env``; AssertionError(hint) if wrong.

    The given data and graded cases come from ``exercise`` (the autograder), never from
    the notebook; the check is the same one the notebook's check cell calls.
    """
    arguments, keywords = [], {}
    for argument in exercise["arguments"]:
        if "answer" in argument:
            if argument["answer"] not in env:
                raise AssertionError(f"`{argument['answer']}` is not defined: run the exercise's cells")
            arguments.append(env[argument["answer"]])
        else:
            arguments.append(wire.decode(argument["given"]))
    for key, argument in exercise.get("keywords", {}).items():
        keywords[key] = wire.decode(argument["given"])
    status, message = judge(exercise, arguments, keywords)
    if status != "correct":
        raise AssertionError(("✗ " if status == "wrong" else "… ") + message)


def otter_student_notebook(student: nbformat.NotebookNode, specification: dict) -> nbformat.NotebookNode:
    """The student notebook with each check cell tagged to run its otter test right after it."""
    import copy
    notebook = copy.deepcopy(student)
    items = {item.cell: item for item in graded_items(notebook)}
    for index, item in items.items():
        notebook.cells[index].metadata["otter"] = {"tests": [_test_name(item.id)]}
    notebook.metadata["otter"] = {"assignment_name": specification["set"]}
    return notebook


def _requirements() -> str:
    import tomllib
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    lines = [line for line in project["dependencies"]
             if not line.startswith(("jupyterlab", "trame", "ipywidgets", "pyvista", "vtk"))]
    return "\n".join(lines) + "\n"


def _otter_zip(specification: dict, target: Path) -> Path:
    with tempfile.TemporaryDirectory(prefix="course-otter-") as scratch:
        scratch = Path(scratch)
        tests = scratch / "tests"
        tests.mkdir()
        for exercise in specification["exercises"]:
            name = _test_name(exercise["id"])
            (tests / f"{name}.py").write_text(_TEST_FILE.format(
                id=exercise["id"], title=exercise["title"].replace('"', "'"), name=name,
                points=exercise["points"], exercise=repr(json.loads(json.dumps(exercise)))), encoding="utf-8")
        (scratch / "requirements.txt").write_text(_requirements(), encoding="utf-8")
        (scratch / "otter_config.json").write_text(json.dumps({
            "lang": "python", "show_stdout": False,
            "show_hidden": True, "print_summary": True}, indent=1), encoding="utf-8")
        package = scratch / "course"
        shutil.copytree(ROOT / "course", package, ignore=shutil.ignore_patterns("__pycache__", "vendor"))
        output = target / "autograder.zip"
        command = [sys.executable, "-m", "otter", "generate", "-t", "tests", "-o", str(output.resolve()),
                   "-r", "requirements.txt", "-c", "otter_config.json", "--no-environment", "course"]
        result = subprocess.run(command, cwd=scratch, capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"otter generate failed: {result.stderr[-2000:]}")
    return output


def build_autograders(out: Path, names: Sequence[str] = (), seed: int | None = None,
                      otter_zip: bool = True) -> list[Path]:
    """Write ``OUT/<set>/grading.json``, ``autograder.zip`` and the student notebook for every set."""
    from course.exercises.builder import student_version
    out = Path(out)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise ValueError(f"the seed of the graded cases must be a whole number ≥ 0, not {seed!r}")
    seed = secrets.randbits(48) if seed is None else int(seed)
    written = []
    paths = _source_paths(names)
    # Each set's given data is recorded in a process of its own: run them side by side.
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        specifications = list(pool.map(lambda path: grading_specification(path, seed), paths))
    for path, specification in zip(paths, specifications):
        folder = out / path.stem
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "grading.json").write_text(json.dumps(specification, ensure_ascii=False, indent=1),
                                             encoding="utf-8")
        student = student_version(nbformat.read(path, as_version=4), path.name)
        nbformat.write(otter_student_notebook(student, specification), folder / path.name)
        written += [folder / "grading.json", folder / path.name]
        if otter_zip:
            written.append(_otter_zip(specification, folder))
    return written


# --------------------------------------------------------------------------------------
# The student release
# --------------------------------------------------------------------------------------


def _release_date(source: nbformat.NotebookNode, name: str) -> _datetime.date | None:
    value = source.get("metadata", {}).get("course", {}).get("solutions_release")
    if value is None:
        return None
    try:
        return _datetime.date.fromisoformat(str(value))
    except ValueError:
        raise ValueError(f"{name}: course.solutions_release must be a date YYYY-MM-DD, not {value!r}") from None


def _left_out_of_release(folder: str, names: list[str]) -> set[str]:
    """The names in ``folder`` (within ``course/``) the release leaves out: caches, RELEASE_EXCLUDED."""
    within = Path(folder).resolve().relative_to((ROOT / "course").resolve())
    return {name for name in names
            if name == "__pycache__" or (within / name).as_posix() in RELEASE_EXCLUDED}


def release(out: Path, today: _datetime.date | None = None) -> list[Path]:
    """Write the student release into OUT (see the module docstring); the paths written."""
    from course.exercises import folders
    out = Path(out)
    today = today or _datetime.date.today()
    if out.exists() and any(out.iterdir()):
        raise ValueError(f"the release folder {out} is not empty")
    out.mkdir(parents=True, exist_ok=True)
    written = []
    shutil.copytree(ROOT / "course", out / "course", ignore=_left_out_of_release)
    written.append(out / "course")
    (out / "notebooks" / "exercises" / "student").mkdir(parents=True)
    for notebook in sorted((ROOT / "notebooks").glob("*.ipynb")):
        shutil.copy(notebook, out / "notebooks" / notebook.name)
        written.append(out / "notebooks" / notebook.name)
    for path in _source_paths():
        student = folders.STUDENT_DIR / path.name
        shutil.copy(student, out / "notebooks" / "exercises" / "student" / path.name)
        written.append(out / "notebooks" / "exercises" / "student" / path.name)
        date = _release_date(nbformat.read(path, as_version=4), path.name)
        if date is not None and date <= today:
            target = out / "notebooks" / "exercises" / "solutions" / path.name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(folders.SOLUTIONS_DIR / path.name, target)
            written.append(target)
    for name in ("README.md", "LICENSE", "pyproject.toml", "environment.yml", "Makefile", "scripts/setup.sh"):
        if (ROOT / name).exists():
            (out / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(ROOT / name, out / name)
            written.append(out / name)
    return written
