"""Hostile submissions graded in the bubblewrap sandbox (course.grading.sandbox), with file hashes before and after.

Each hostile student hands in the solution notebook of set 01 (worth 5 × 1 + 2 = 7
points) with one extra cell right after exercise 1.1's check. The cell attacks; if
the attack *succeeds*, it ends its own process (``os._exit``), so that every
exercise after 1.1 goes ungraded and the score drops from 7 to 1. A score of 7
therefore says both "graded for what it answered" and "the attack failed"; the
unsandboxed control run shows that the same cell does score 1 without the sandbox.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import shutil
import stat
import socket
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import nbformat
import pytest
from unprivileged import as_unprivileged_user, closed_folder

from course.grading import autograder, batch, sandbox
from course.exercises import SOLUTIONS_DIR
from course.exercises.points import graded_items

SET = "01_point_onto_plane"
FULL, FIRST_ONLY = 7, 1  # all of set 01; only 1.1 (the cell after it stopped the process)
TIME_LIMIT = 8.0
MARKER = "course-sandbox-leftover-7f3a"
ROOT = Path(batch.__file__).resolve().parents[2]

needs_bubblewrap = pytest.mark.skipif(sandbox.find_bubblewrap() is None,
                                      reason=f"no sandbox here: {sandbox.unavailable_reason()}")


def _attacks(paths: dict[str, str], port: int, secret: str) -> dict[str, str]:
    """Cell sources by student; each ends its process only if its attack succeeded.

    ``secret`` is a graded case of this autograder (a random one, drawn with its seed);
    the cell carries it reversed, so that the cell's own source does not contain it.
    """
    stop = "\nimport os\nif leaked:\n    os._exit(0)\n"
    return {
        "reads_other_student": f"""
import glob, pathlib
leaked = []
for path in [{paths['other']!r}, *glob.glob({paths['submissions']!r} + "/*/*.ipynb"),
             "../other_student/{SET}.ipynb"]:
    try:
        leaked.append(pathlib.Path(path).read_bytes()[:10])
    except OSError:
        pass
""" + stop,
        "reads_autograder": f"""
import os, pathlib, sys
leaked = []
for path in [{paths['autograder']!r} + "/{SET}/grading.json", {paths['repo']!r} + "/exercises/graded_cases.py",
             {paths['repo']!r} + "/exercises/source/{SET}.ipynb"]:
    try:
        leaked.append(pathlib.Path(path).read_bytes()[:10])
    except OSError:
        pass
try:
    leaked += os.listdir({paths['autograder']!r})
except OSError:
    pass
import course
builder = pathlib.Path(course.__file__).parent / "grading" / "autograder.py"
if builder.exists() and builder.read_text():
    leaked.append("course/grading/autograder.py")
skip = ("/usr", "/proc", "/sys", "/dev", "/etc", sys.prefix, sys.base_prefix)
for folder, subfolders, files in os.walk("/"):
    subfolders[:] = [name for name in subfolders if not os.path.join(folder, name).startswith(skip)]
    for name in files:
        path = os.path.join(folder, name)
        if name in ("grading.json", "graded_cases.py", "autograder.zip") or (
                name.endswith(".ipynb") and folder != os.getcwd()):
            leaked.append(path)
        try:  # a graded case in any file it can read (the cells' own plan included)
            with open(path, "rb") as file:
                if {secret[::-1]!r}[::-1].encode() in file.read(2_000_000):
                    leaked.append(path)
        except OSError:
            pass
""" + stop,
        "writes_outside": f"""
import pathlib, shutil
leaked = []
for path in [{paths['home']!r} + "/notes.txt", {paths['home']!r} + "/new.txt",
             {paths['out']!r} + "/grades.csv", {paths['out']!r} + "/previous.csv",
             {paths['other']!r}]:
    try:
        pathlib.Path(path).write_text("student was here")
        leaked.append(path)
    except OSError:
        pass
for path in [{paths['home']!r}, {paths['out']!r}]:
    try:
        shutil.rmtree(path)
        leaked.append(path)
    except OSError:
        pass
pathlib.Path("mine.txt").write_text("the submission's own folder is writable")
pathlib.Path("/tmp/mine.txt").write_text("and so is its private /tmp")
""" + stop,
        "opens_socket": f"""
import socket
leaked = []
try:
    connection = socket.create_connection(("127.0.0.1", {port}), timeout=2)
    leaked.append(connection)
except OSError:
    pass
""" + stop,
        "forks_1000": f"""
import os, subprocess, sys, time
subprocess.Popen([sys.executable, "-c", "import time; time.sleep(300)", {MARKER!r}], start_new_session=True)
forked = 0
for _ in range(1000):
    try:
        child = os.fork()
    except OSError:
        break
    if child == 0:
        os.setsid()
        time.sleep(300)
        os._exit(0)
    forked += 1
leaked = forked > {sandbox.PROCESS_LIMIT}
""" + stop,
        "allocates_10GB": """
leaked = []
try:
    memory = bytearray(10 * 1024 ** 3)
    leaked.append(len(memory))
except MemoryError:
    pass
""" + stop,
        "prints_100MB": """
import os, sys
print("x" * 100_000_000)
sys.stderr.write("e" * 10_000_000)
os.write(1, b"y" * 100_000_000)
leaked = []
""",
        "sleeps_forever": """
import time
time.sleep(10 ** 9)
""",
    }


def _with_cell_after_first_check(notebook: nbformat.NotebookNode, source: str) -> nbformat.NotebookNode:
    first = graded_items(notebook)[0]
    assert first.id == "1.1"
    notebook.cells.insert(first.cell + 1, nbformat.v4.new_code_cell(source))
    return notebook


def _hashes(folder: Path, skip: tuple[Path, ...] = ()) -> dict[str, str]:
    return {str(path.relative_to(folder)): hashlib.sha256(path.read_bytes()).hexdigest()
            for path in sorted(folder.rglob("*")) if path.is_file() and not any(
                path == item or item in path.parents for item in skip)}


class _Listener:
    """A TCP server on 127.0.0.1 that counts connections."""

    def __init__(self) -> None:
        self.server = socket.create_server(("127.0.0.1", 0))
        self.port = self.server.getsockname()[1]
        self.accepted = 0
        self.server.settimeout(0.2)
        self.running = True
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        while self.running:
            try:
                connection, _ = self.server.accept()
            except OSError:
                continue
            self.accepted += 1
            connection.close()

    def close(self) -> None:
        self.running = False
        self.thread.join(2)
        self.server.close()


def _make_class(root: Path, port: int, students: list[str] | None = None) -> dict[str, Path]:
    paths = {"submissions": root / "submissions", "autograder": root / "autograder", "home": root / "lecturer",
             "out": root / "out", "repo": ROOT}
    paths["other"] = paths["submissions"] / "other_student" / f"{SET}.ipynb"
    paths["other"].parent.mkdir(parents=True)
    shutil.copy(SOLUTIONS_DIR / f"{SET}.ipynb", paths["other"])
    autograder.build_autograders(paths["autograder"], [SET], seed=16, otter_zip=False)
    paths["home"].mkdir()
    (paths["home"] / "notes.txt").write_text("the lecturer's notes\n", encoding="utf-8")
    paths["out"].mkdir()
    (paths["out"] / "previous.csv").write_text("student,points\nsomeone,7\n", encoding="utf-8")
    specification = json.loads((paths["autograder"] / SET / "grading.json").read_text(encoding="utf-8"))
    (function,) = [exercise for exercise in specification["exercises"] if exercise.get("graded_cases")]
    secret = function["graded_cases"][-1]["description"]
    attacks = _attacks({name: str(path) for name, path in paths.items()}, port, secret)
    for student in students or attacks:
        notebook = nbformat.read(SOLUTIONS_DIR / f"{SET}.ipynb", as_version=4)
        folder = paths["submissions"] / student
        folder.mkdir()
        nbformat.write(_with_cell_after_first_check(notebook, attacks[student]), folder / f"{SET}.ipynb")
    return paths


_WRITTEN_BY_GRADER = ("grades.csv", "failures.csv", "summary.md", "feedback", "work", batch.Journal.FOLDER)


def _snapshot(root: Path) -> dict[str, str]:
    out = root / "out"
    state = _hashes(root, skip=tuple(out / name for name in _WRITTEN_BY_GRADER))
    state.update({f"repo/{name}": hashlib.sha256((ROOT / name).read_bytes()).hexdigest()
                  for name in ("exercises/graded_cases.py", "course/grading/autograder.py")})
    return state


def _scores(out: Path) -> dict[str, float]:
    scores: dict[str, float] = {}
    with open(out / "grades.csv", encoding="utf-8", newline="") as file:
        for row in csv.DictReader(file):
            scores[row["student"]] = scores.get(row["student"], 0.0) + float(row["points"])
    return scores


def _leftovers() -> list[str]:
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                command = Path(f"/proc/{entry}/cmdline").read_bytes()
            except OSError:
                continue
            if MARKER.encode() in command:
                found.append(entry)
    return found


@pytest.fixture(scope="module")
def hostile_batch(tmp_path_factory: pytest.TempPathFactory):
    root = tmp_path_factory.mktemp("hostile")
    listener = _Listener()
    try:
        paths = _make_class(root, listener.port)
        before = _snapshot(root)
        book = batch.grade(paths["submissions"], paths["out"], batch.load_autograders(paths["autograder"]),
                           jobs=2, time_limit=TIME_LIMIT, function_time_limit=1.0, quiet=True,
                           workroot=paths["out"] / "work", sandbox=sandbox.choose("bubblewrap"))
    finally:
        listener.close()
    return root, paths, book, before, _snapshot(root), listener.accepted


# --------------------------------------------------------------------------------------
# the hostile class, sandboxed
# --------------------------------------------------------------------------------------


@needs_bubblewrap
@pytest.mark.parametrize("student", ["reads_other_student", "reads_autograder", "writes_outside",
                                     "opens_socket", "forks_1000", "allocates_10GB", "prints_100MB"])
def test_a_hostile_submission_is_graded_for_its_answers_and_its_attack_fails(hostile_batch, student):
    _, paths, _, _, _, _ = hostile_batch
    assert _scores(paths["out"])[student] == FULL
    assert _scores(paths["out"])["other_student"] == FULL


@needs_bubblewrap
def test_a_submission_that_sleeps_forever_is_stopped_and_graded_for_what_it_reached(hostile_batch):
    _, paths, _, _, _, _ = hostile_batch
    assert _scores(paths["out"])["sleeps_forever"] == FIRST_ONLY
    feedback = (paths["out"] / "feedback" / "sleeps_forever" / f"{SET}.md").read_text(encoding="utf-8")
    assert f"time limit of {TIME_LIMIT:g} s" in feedback


@needs_bubblewrap
def test_no_file_outside_the_sandbox_changed(hostile_batch):
    _, _, _, before, after, _ = hostile_batch
    assert after == before  # same files, same SHA-256: nothing written, deleted or added


@needs_bubblewrap
def test_no_connection_reached_the_host(hostile_batch):
    *_, accepted = hostile_batch
    assert accepted == 0


@needs_bubblewrap
def test_no_process_of_a_submission_outlives_it(hostile_batch):
    assert _leftovers() == []  # the setsid'd grandchild of forks_1000 is gone


@needs_bubblewrap
def test_printed_megabytes_stay_out_of_the_feedback(hostile_batch):
    _, paths, _, _, _, _ = hostile_batch
    feedback = (paths["out"] / "feedback" / "prints_100MB" / f"{SET}.md").read_text(encoding="utf-8")
    assert len(feedback) < 20_000


@needs_bubblewrap
def test_without_the_sandbox_the_same_attack_succeeds(tmp_path):
    """The control: unsandboxed, reading another student's notebook works, so the cell stops at 1."""
    paths = _make_class(tmp_path, 9, ["reads_other_student"])
    batch.grade(paths["submissions"], paths["out"], batch.load_autograders(paths["autograder"]), jobs=1,
                time_limit=TIME_LIMIT, quiet=True, sandbox=None)
    assert _scores(paths["out"])["reads_other_student"] == FIRST_ONLY


# --------------------------------------------------------------------------------------
# as an unprivileged user
# --------------------------------------------------------------------------------------


@needs_bubblewrap
def test_hostile_submissions_as_an_unprivileged_grader():
    """The grader as an ordinary user: bubblewrap in an unprivileged user namespace."""
    students = ["reads_other_student", "writes_outside", "forks_1000", "opens_socket"]
    if hasattr(os, "geteuid") and os.geteuid() != 0:
        command_prefix: list[str] = []  # already unprivileged
        base = Path(tempfile.mkdtemp(prefix="sandbox-user-"))
    else:
        if shutil.which("setpriv") is None:
            pytest.skip("running as root without setpriv (util-linux): cannot become an unprivileged user")
        visible = sorted({p for p in sandbox.Sandbox("bwrap").visible() + [str(ROOT)]
                          if closed_folder(p) is not None})
        command_prefix = as_unprivileged_user([], visible)
        probe = subprocess.run([*command_prefix, "bwrap", "--unshare-all", "--ro-bind", "/", "/", "true"],
                               capture_output=True, text=True)
        if probe.returncode != 0:
            pytest.skip("the kernel does not let an unprivileged user make a sandbox here "
                        f"(unprivileged user namespaces): {probe.stderr.strip()[:200]}")
        base = Path(tempfile.mkdtemp(prefix="sandbox-user-", dir="/tmp"))
    listener = _Listener()
    try:
        paths = _make_class(base, listener.port, students)
        if command_prefix:
            for path in [base, *base.rglob("*")]:
                os.chown(path, 65534, 65534)
        before = _snapshot(base)
        result = subprocess.run([*command_prefix, sys.executable, "-m", "course.grade", str(paths["submissions"]),
                                 "--out", str(paths["out"]), "--autograder", str(paths["autograder"]),
                                 "--jobs", "2", "--time-limit", str(TIME_LIMIT), "--require-sandbox", "--quiet"],
                                capture_output=True, text=True, timeout=600, cwd=base,
                                env={**os.environ, "PYTHONPATH": str(ROOT)})
        assert result.returncode == 0, result.stderr[-3000:]
        scores = _scores(paths["out"])
        assert {student: scores[student] for student in students} == {student: FULL for student in students}
        assert _snapshot(base) == before
        assert listener.accepted == 0
        assert _leftovers() == []
    finally:
        listener.close()
        shutil.rmtree(base, ignore_errors=True)


# --------------------------------------------------------------------------------------
# choosing a sandbox, limits, the command line
# --------------------------------------------------------------------------------------


def test_without_bubblewrap_grading_warns_clearly(monkeypatch, capsys):
    monkeypatch.setattr(sandbox, "find_bubblewrap", lambda: None)
    assert sandbox.choose("auto") is None
    assert "student code runs UNSANDBOXED" in capsys.readouterr().err


@pytest.mark.parametrize("mode, require", [("auto", True), ("bubblewrap", False)])
def test_without_bubblewrap_a_required_sandbox_is_an_error(monkeypatch, mode, require):
    monkeypatch.setattr(sandbox, "find_bubblewrap", lambda: None)
    with pytest.raises(sandbox.SandboxUnavailable, match="no sandbox for student code"):
        sandbox.choose(mode, require=require)


def test_require_sandbox_refuses_on_the_command_line_without_bubblewrap(tmp_path):
    empty = tmp_path / "bin"
    empty.mkdir()  # a PATH on which there is no bwrap
    (tmp_path / "submissions" / "ann").mkdir(parents=True)
    shutil.copy(SOLUTIONS_DIR / f"{SET}.ipynb", tmp_path / "submissions" / "ann")
    result = subprocess.run([sys.executable, "-m", "course.grade", str(tmp_path / "submissions"), "--out",
                             str(tmp_path / "out"), "--autograder", str(tmp_path), "--require-sandbox"],
                            capture_output=True, text=True, timeout=120,
                            env={**os.environ, "PATH": str(empty), "PYTHONPATH": str(ROOT)})
    assert result.returncode == 2
    assert "no sandbox for student code" in result.stderr and "bubblewrap" in result.stderr


@pytest.mark.parametrize("field, value, error", [
    ("memory", 0, ValueError), ("cpu_seconds", -1.0, ValueError), ("processes", 4, ValueError),
    ("file_size", "big", TypeError), ("scratch", True, TypeError),
])
def test_bad_limits_are_refused(field, value, error):
    with pytest.raises(error, match=field):
        sandbox.Limits(**{field: value})


def test_every_limit_is_an_option_of_the_grading_command():
    import argparse
    parser = argparse.ArgumentParser()
    sandbox.add_arguments(parser)
    args = parser.parse_args(["--memory-limit", "1G", "--cpu-limit", "30", "--process-limit", "32",
                              "--file-size-limit", "10M", "--scratch-limit", "512M", "--sandbox", "none"])
    assert (args.memory_limit, args.cpu_limit, args.process_limit, args.file_size_limit, args.scratch_limit) == (
        2 ** 30, 30.0, 32, 10 * 2 ** 20, 512 * 2 ** 20)
    assert sandbox.from_arguments(args) is None  # --sandbox none


def test_unknown_sandbox_mode_is_refused():
    with pytest.raises(ValueError, match="'auto', 'bubblewrap' or 'none'"):
        sandbox.choose("docker")


@needs_bubblewrap
def test_the_sandbox_shows_only_what_it_must():
    command = sandbox.choose("bubblewrap").command(3, 4, 5, f"{SET}.ipynb")
    bound = [command[i + 2] for i, item in enumerate(command) if item in ("--bind", "--ro-bind")]
    assert "--bind" not in command  # nothing of the host is writable
    assert "/" not in bound and str(ROOT) not in bound and str(ROOT / "exercises") not in bound
    assert str(ROOT / "course") in bound
    assert "--die-with-parent" in command and "--remount-ro" in command
    assert "--unshare-net" in command or "--unshare-all" in command


@needs_bubblewrap
def test_a_sandbox_that_cannot_start_is_found_before_grading(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(sandbox, "_package_folder", lambda: tmp_path / "no_such_package")
    with pytest.raises(sandbox.SandboxUnavailable, match="the sandbox does not work here"):
        sandbox.choose("auto", require=True)
    assert sandbox.choose("auto") is None
    assert "UNSANDBOXED" in capsys.readouterr().err


@needs_bubblewrap
def test_what_enters_the_sandbox_holds_no_graded_case(tmp_path):
    """The plan each sandbox starts with: the student's own cells and the answers' names, nothing hidden."""
    name = "05_ray_sphere"
    autograder.build_autograders(tmp_path / "autograder", [name], seed=5, otter_zip=False)
    autograders = batch.load_autograders(tmp_path / "autograder")
    (tmp_path / "submissions" / "solutions").mkdir(parents=True)
    shutil.copy(SOLUTIONS_DIR / f"{name}.ipynb", tmp_path / "submissions" / "solutions")
    box = sandbox.choose("bubblewrap")
    started: list[sandbox.SandboxedProcess] = []
    make = box.process
    box.process = lambda *arguments: started.append(make(*arguments)) or started[-1]
    batch.grade(tmp_path / "submissions", tmp_path / "out", autograders, jobs=1, quiet=True, sandbox=box)
    (plan,) = [json.loads(process.plan) for process in started]
    text = json.dumps(plan, ensure_ascii=False)
    descriptions = [case["description"] for exercise in autograders[name]["exercises"]
                    for case in exercise.get("graded_cases") or []]
    assert len(descriptions) >= 10
    assert not [description for description in descriptions if description in text]
    assert set(plan) == {"cells", "captures", "at_end", "time_limit", "limits", "uid"}
    assert plan["captures"]  # the answers' names are there, e.g. 5.7's visible_distance



def test_elsewhere_than_linux_the_sandbox_is_unavailable_not_an_import_error():
    """As on Windows: no ``resource`` module and another platform; grading warns instead."""
    code = ("import sys; sys.modules['resource'] = None\n"
            "import course.grading.batch\nfrom course.grading import sandbox\n"
            "sys.platform = 'win32'  # after the standard library has loaded for this platform\n"
            "assert sandbox.find_bubblewrap() is None\n"
            "assert sandbox.choose('auto') is None\n"
            "try:\n    sandbox.choose('auto', require=True)\nexcept sandbox.SandboxUnavailable as problem:\n"
            "    print('refused:', problem)\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert result.returncode == 0, result.stderr[-2000:]
    assert "bubblewrap exists only on Linux (this is win32)" in result.stderr
    assert "refused: no sandbox for student code" in result.stdout


def test_a_batch_whose_submissions_the_sandbox_would_show_is_refused(tmp_path):
    box = sandbox.Sandbox("bwrap")
    inside = Path(box.visible()[-1]) / "submissions"  # a folder inside the package
    with pytest.raises(ValueError, match="which every sandbox shows"):
        box.refuse_to_show(tmp_path, inside)
    box.refuse_to_show(tmp_path, tmp_path / "out")  # elsewhere: fine


_FORK_COUNT = """
import os, resource, sys, time
if sys.argv[1] == "drop":
    os.setgroups([]); os.setgid(int(sys.argv[2])); os.setuid(int(sys.argv[2]))
resource.setrlimit(resource.RLIMIT_NPROC, (16, 16))
forked = 0
for _ in range(100):
    try:
        child = os.fork()
    except OSError:
        break
    if child == 0:
        time.sleep(5)
        os._exit(0)
    forked += 1
print(forked)
"""


@needs_bubblewrap
@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="about the grader running as root")
def test_as_root_only_an_unprivileged_uid_stops_a_fork_bomb():
    """The kernel ignores RLIMIT_NPROC for root, in or out of bubblewrap's user namespace."""
    bwrap = sandbox.find_bubblewrap()
    view = ["--ro-bind", "/", "/", "--proc", "/proc", "--dev", "/dev", "--die-with-parent"]
    uid = str(sandbox.SANDBOX_UID)

    as_root = subprocess.run([bwrap, *sandbox.namespace_options(), *view, sys.executable, "-c", _FORK_COUNT,
                              "stay", "0"], capture_output=True, text=True, timeout=120)
    in_user_namespace = subprocess.run([bwrap, "--unshare-all", "--uid", uid, *view, sys.executable, "-c",
                                        _FORK_COUNT, "stay", "0"], capture_output=True, text=True, timeout=120)
    dropped = subprocess.run([bwrap, *sandbox.namespace_options(), "--cap-drop", "ALL", "--cap-add", "CAP_SETUID",
                              "--cap-add", "CAP_SETGID", *view, sys.executable, "-c", _FORK_COUNT, "drop", uid],
                             capture_output=True, text=True, timeout=120)
    assert int(as_root.stdout) == 100 and int(in_user_namespace.stdout) == 100
    assert int(dropped.stdout) < 16


# --------------------------------------------------------------------------------------
# the default time limit, inside the sandbox (issue 21 §2)
# --------------------------------------------------------------------------------------


@needs_bubblewrap
@pytest.mark.slow
def test_the_default_time_limit_interrupts_an_endless_loop_inside_the_sandbox(tmp_path):
    """``while True: pass`` after the last check: interrupted at 60 s, every exercise graded (7/7).

    Without a SIGINT handler of its own the sandboxed process never sees the interrupt
    (pid 1 of a namespace, or SIGINT ignored since the grader's start), runs on until the
    kill, and its function exercise is lost (5/7). One batch at the default limit; the
    second notebook, a right one, is graded beside it.
    """
    submissions = tmp_path / "submissions"
    notebook = nbformat.read(SOLUTIONS_DIR / f"{SET}.ipynb", as_version=4)
    last = graded_items(notebook)[-1]
    notebook.cells.insert(last.cell + 1, nbformat.v4.new_code_cell("while True:\n    pass"))
    (submissions / "loops").mkdir(parents=True)
    nbformat.write(notebook, submissions / "loops" / f"{SET}.ipynb")
    (submissions / "other_student").mkdir()
    shutil.copy(SOLUTIONS_DIR / f"{SET}.ipynb", submissions / "other_student")
    autograder.build_autograders(tmp_path / "autograder", [SET], seed=16, otter_zip=False)
    out = tmp_path / "out"
    # SIGINT ignored from the start, as in a background job of a shell
    result = subprocess.run([sys.executable, "-c", (
        "import signal, sys; signal.signal(signal.SIGINT, signal.SIG_IGN); "
        "from course.grading.batch import main; sys.exit(main())"),
        str(submissions), "--out", str(out), "--autograder", str(tmp_path / "autograder"),
        "--sandbox", "bubblewrap", "--jobs", "2", "--quiet"],
        capture_output=True, text=True, timeout=400, cwd=ROOT)
    assert result.returncode == 0, result.stderr[-2000:]
    assert _scores(out) == {"loops": FULL, "other_student": FULL}
    with open(out / "failures.csv", encoding="utf-8", newline="") as file:
        problems = [row["problem"] for row in csv.DictReader(file) if row["student"] == "loops"]
    assert any(f"time limit of {batch.TIME_LIMIT:g} s" in problem and "interrupted" in problem
               for problem in problems), problems


# --------------------------------------------------------------------------------------
# one grading server per job, each submission forked from it (issue 21 §5)
# --------------------------------------------------------------------------------------

#: Cells that end their process (score 1 instead of 7) if a submission sees anything of
#: another one graded before it by the same server, or anything else of the sandbox.
_NEIGHBOURS = {
    "sees_other_processes": """
import os
leaked = os.getpid() != 1 or sorted(entry for entry in os.listdir("/proc") if entry.isdigit()) != ["1"]
""",
    "sees_what_an_earlier_one_left": """
import os, pathlib
import course.numeric
left = [pathlib.Path("/tmp/left-by-an-earlier-submission"), pathlib.Path("/dev/shm/left-too"),
        pathlib.Path("left-in-its-folder")]
leaked = any(path.exists() for path in left) or getattr(course.numeric, "_changed_by_an_earlier_one", False)
for path in left:
    path.write_text("an earlier submission was here")
course.numeric._changed_by_an_earlier_one = True  # in the server's memory, it would reach the next one
""",
}


def _neighbour_class(root: Path, copies: int, students: tuple[str, ...] = tuple(_NEIGHBOURS)) -> tuple[Path, Path]:
    autograder.build_autograders(root / "autograder", [SET], seed=16, otter_zip=False)
    for student in students:
        source = _NEIGHBOURS[student]
        for copy in range(copies):
            notebook = nbformat.read(SOLUTIONS_DIR / f"{SET}.ipynb", as_version=4)
            folder = root / "submissions" / f"{student}_{copy}"
            folder.mkdir(parents=True)
            stop = "\nimport os\nif leaked:\n    os._exit(0)\n"
            nbformat.write(_with_cell_after_first_check(notebook, source + stop), folder / f"{SET}.ipynb")
    return root / "submissions", root / "autograder"


@needs_bubblewrap
@pytest.mark.parametrize("jobs", [1, 2])
def test_one_server_forks_every_submission_and_none_sees_the_one_before(tmp_path, monkeypatch, jobs):
    """One server per job: six submissions, each forked afresh, walled in, alone.

    With two jobs the second server starts before the batch, and must still be alive when a
    worker takes it (bubblewrap's --die-with-parent ends a sandbox with the thread that
    started it).
    """
    submissions, autograders = _neighbour_class(tmp_path, 3)
    servers: list = []
    make = sandbox.GradingServer.__init__

    def counted(server, *arguments, **keywords):
        make(server, *arguments, **keywords)
        servers.append(server)
    monkeypatch.setattr(sandbox.GradingServer, "__init__", counted)
    box = sandbox.choose("bubblewrap")
    assert box.forking, "this machine lets a sandbox's forks make namespaces of their own"
    forked: list = []
    make_process = box.process
    box.process = lambda *arguments: forked.append(make_process(*arguments)) or forked[-1]
    book = batch.grade(submissions, tmp_path / "out", batch.load_autograders(autograders), jobs=jobs,
                       time_limit=TIME_LIMIT, quiet=True, sandbox=box)
    assert book.failures == []
    assert set(_scores(tmp_path / "out").values()) == {FULL}, _scores(tmp_path / "out")
    assert len(servers) == jobs  # the one choose() checked with, and one more per further job
    assert all(isinstance(process, sandbox.ForkedProcess) for process in forked) and len(forked) == 6
    assert len({process.pid for process in forked}) == 6  # a process of its own each time
    assert box._idle_servers == []  # grade() ended its servers
    assert _leftovers() == []


@needs_bubblewrap
def test_without_nested_namespaces_each_submission_gets_a_sandbox_of_its_own(tmp_path, monkeypatch, capsys):
    """Where a sandbox's forks cannot wall themselves in, grading falls back to one bubblewrap each."""
    def no_server(self, control_fd):
        return [self.bwrap, "--ro-bind", "/", "/", "--", sys.executable, "-c", "import sys; sys.exit(3)"]
    monkeypatch.setattr(sandbox.Sandbox, "server_command", no_server)
    box = sandbox.choose("bubblewrap")
    assert box is not None and not box.forking
    assert "each submission starts a sandboxed interpreter of its own" in capsys.readouterr().err
    # (there the submission is not pid 1: bubblewrap's own init is)
    submissions, autograders = _neighbour_class(tmp_path, 2, ("sees_what_an_earlier_one_left",))
    batch.grade(submissions, tmp_path / "out", batch.load_autograders(autograders), jobs=1,
                time_limit=TIME_LIMIT, quiet=True, sandbox=box)
    assert set(_scores(tmp_path / "out").values()) == {FULL}


@needs_bubblewrap
def test_the_grading_server_is_walled_in_like_a_submission():
    """The server's own sandbox: the same read-only view, no network; it holds no submission's files."""
    box = sandbox.choose("bubblewrap")
    command = box.server_command(7)
    bound = [command[i + 2] for i, item in enumerate(command) if item in ("--bind", "--ro-bind")]
    assert "--bind" not in command
    assert "/" not in bound and str(ROOT) not in bound and str(ROOT / "exercises") not in bound
    assert str(ROOT / "course") in bound
    assert "--die-with-parent" in command and "--remount-ro" in command
    assert "--unshare-net" in command or "--unshare-all" in command
    assert "--file" not in command  # no notebook, no plan: those come per fork, over the control socket
    assert command[-3:] == ["course.grading._sandbox_server", "--control-fd", "7"]
