"""The exercise commands, round 2: one clear line for bad input, nothing lost on a full disk.

``python -m course.exercises build | check | autograder | release`` (``copy`` and the
grading and export commands have tests of their own):

1. every bad argument gets one line on stderr and exit status 2, before any work starts,
   and names the argument: an output folder that is a file, a missing source folder, a
   bad seed, a date that is no date; as an unprivileged user, a read-only folder too;
2. a full disk (a 2 MiB tmpfs, as root; a failing ``fsync`` elsewhere) leaves no cut-off
   notebook under its real name and is reported as "disk full" in one line;
3. an interrupted build (Ctrl-C, SIGINT) says so in one line, exits 130, and leaves every
   notebook either as it was or fully built; ``check`` then fails, and it fails for a
   notebook whose outputs are missing too.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat
import pytest
from unprivileged import as_unprivileged_user, closed_folder
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from course import exercises

ROOT = Path(__file__).resolve().parents[1]
NOBODY = 65534


def _source(number: int, slow: bool = False) -> nbformat.NotebookNode:
    notebook = new_notebook()
    notebook.cells = [new_markdown_cell(f"# Set {number}\n\nGiven P and the plane, find a.")]
    if slow:
        notebook.cells.append(new_code_cell("import time\ntime.sleep(120)"))
    notebook.cells += [new_code_cell("answer = 19 / 3  ### SOLUTION"), new_code_cell("answer")]
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                       "language": "python"}
    return notebook


def _workbook(folder: Path, slow: tuple[int, ...] = (), numbers=(91, 92)) -> dict[str, Path]:
    folders = {"source_dir": folder / "exercises" / "source",
               "solutions_dir": folder / "notebooks" / "exercises" / "solutions",
               "student_dir": folder / "notebooks" / "exercises" / "student"}
    folders["source_dir"].mkdir(parents=True)
    for number in numbers:
        nbformat.write(_source(number, number in slow), folders["source_dir"] / f"{number}_set.ipynb")
    return folders


def _folder_args(folders: dict[str, Path]) -> list[str]:
    return ["--source", str(folders["source_dir"]), "--solutions", str(folders["solutions_dir"]),
            "--student", str(folders["student_dir"])]


def _exercises(*arguments: str, user: int | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "course.exercises", *arguments]
    if user is not None:
        # The checkout may lie in a folder the user cannot pass (CI clones into a 0700 folder).
        command = as_unprivileged_user(command, [str(ROOT)], user)
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def _one_line_refusal(result: subprocess.CompletedProcess, *phrases: str, status: int = 2) -> str:
    assert result.returncode == status, (result.returncode, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, f"not one line on stderr:\n{result.stderr}"
    assert "Traceback" not in result.stderr
    for phrase in phrases:
        assert phrase in lines[0], f"{phrase!r} not in: {lines[0]}"
    return lines[0]


def _readable_notebooks(folder: Path) -> list[Path]:
    """Every *.ipynb under folder, each of which must be a whole notebook."""
    paths = sorted(folder.rglob("*.ipynb"))
    for path in paths:
        nbformat.read(path, as_version=4)      # raises on a cut-off file
    return paths


# --------------------------------------------------------------------------------------
# 1. Bad arguments: one line, exit 2, before any work
# --------------------------------------------------------------------------------------


@pytest.fixture
def small_workbook(tmp_path):
    return tmp_path, _workbook(tmp_path / "book")


def test_build_into_a_file_is_refused_in_one_line(small_workbook):
    tmp_path, folders = small_workbook
    a_file = tmp_path / "a_file"
    a_file.write_text("mine\n")
    for option in ("--student", "--solutions"):
        arguments = _folder_args(folders)
        arguments[arguments.index(option) + 1] = str(a_file)
        line = _one_line_refusal(_exercises("build", "--no-execute", *arguments), option, "a file")
        assert str(a_file) in line
    assert a_file.read_text() == "mine\n"
    assert not folders["solutions_dir"].exists() and not folders["student_dir"].exists()


@pytest.mark.parametrize("command", ["build", "check"])
def test_a_missing_source_folder_is_named_not_called_stale(small_workbook, command):
    tmp_path, folders = small_workbook
    arguments = _folder_args(folders)
    arguments[arguments.index("--source") + 1] = str(tmp_path / "missing")
    line = _one_line_refusal(_exercises(command, *arguments), "--source", "does not exist")
    assert "stale" not in line


def test_a_missing_root_is_named(tmp_path):
    _one_line_refusal(_exercises("check", "--root", str(tmp_path / "nowhere")), "--root",
                      "does not exist")


@pytest.mark.parametrize("command", ["autograder", "release"])
def test_autograder_and_release_into_a_file_are_refused(tmp_path, command):
    a_file = tmp_path / "out"
    a_file.write_text("mine\n")
    extra = ["--no-zip"] if command == "autograder" else []
    _one_line_refusal(_exercises(command, str(a_file), *extra), "a file")
    assert a_file.read_text() == "mine\n"


@pytest.mark.parametrize("seed", ["-1", "abc", "1.5"])
def test_a_bad_seed_is_named(tmp_path, seed):
    out = tmp_path / "out"
    _one_line_refusal(_exercises("autograder", str(out), "--no-zip", "--seed", seed), "--seed", seed)
    assert not out.exists()


@pytest.mark.parametrize("day", ["2027-13-45", "tomorrow", "2027-02-30"])
def test_a_date_that_is_no_date_is_named(tmp_path, day):
    out = tmp_path / "out"
    _one_line_refusal(_exercises("release", str(out), "--today", day), "--today", day)
    assert not out.exists()


def test_an_unknown_option_gets_one_line_too(small_workbook):
    _, folders = small_workbook
    _one_line_refusal(_exercises("build", "--no-such-option", *_folder_args(folders)),
                      "--no-such-option")


def test_build_takes_one_name_as_a_string_not_as_its_letters(small_workbook):
    _, folders = small_workbook
    written = exercises.build("91_set", execute=False, **folders)
    assert sorted(path.name for path in written) == ["91_set.ipynb", "91_set.ipynb"]
    assert not (folders["student_dir"] / "92_set.ipynb").exists()


@pytest.fixture
def unprivileged_folders():
    """A world-readable workbook and a folder an unprivileged user cannot write in."""
    if os.geteuid() != 0 or shutil.which("setpriv") is None:
        pytest.skip("needs root and setpriv to become an unprivileged user")
    if closed_folder(str(ROOT)) is not None and shutil.which("bwrap") is None:
        pytest.skip("the checkout lies in a folder other users cannot pass, and bubblewrap "
                    "(which would open a way to it) is not installed")
    top = Path(tempfile.mkdtemp(prefix="round2-"))
    try:
        top.chmod(0o755)
        folders = _workbook(top / "book")
        for path in [top / "book", *(top / "book").rglob("*")]:
            path.chmod(0o755 if path.is_dir() else 0o644)
        (top / "book" / "notebooks").mkdir()
        os.chown(top / "book" / "notebooks", NOBODY, NOBODY)   # the user's own output folder
        closed = top / "closed"
        closed.mkdir(mode=0o755)                     # root's: read-only for everybody else
        yield folders, closed
    finally:
        shutil.rmtree(top)


def test_a_read_only_folder_is_refused_for_an_unprivileged_user(unprivileged_folders):
    folders, closed = unprivileged_folders
    arguments = _folder_args(folders)
    arguments[arguments.index("--student") + 1] = str(closed / "student")
    _one_line_refusal(_exercises("build", "--no-execute", *arguments, user=NOBODY),
                      "--student", "permission denied")
    for command, extra in (("autograder", ["--no-zip"]), ("release", [])):
        _one_line_refusal(_exercises(command, str(closed / "out"), *extra, user=NOBODY),
                          "permission denied")
    assert list(closed.iterdir()) == []


# --------------------------------------------------------------------------------------
# 2. A full disk: no cut-off notebook under a real name, "disk full" in one line
# --------------------------------------------------------------------------------------


@pytest.fixture
def full_disk():
    """A 2 MiB tmpfs, nearly filled (root only; unmounted afterwards)."""
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    mount_point = Path(tempfile.mkdtemp(prefix="round2-disk-"))
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount_point)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        mount_point.rmdir()
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.strip()}")
    try:
        yield mount_point
    finally:
        subprocess.run(["umount", str(mount_point)], check=True)
        mount_point.rmdir()


def _fill(folder: Path, leave: int) -> None:
    """Fill the disk of ``folder`` until about ``leave`` bytes are free."""
    free = shutil.disk_usage(folder).free
    (folder / "filler").write_bytes(b"\0" * max(0, free - leave))


def test_build_on_a_full_disk_says_disk_full_and_leaves_no_cut_off_notebook(full_disk):
    folders = _workbook(full_disk / "book", numbers=(91,))
    # The real sources, so that the notebooks are large enough to fill what is left.
    for source in sorted(exercises.SOURCE_DIR.glob("*.ipynb")):
        shutil.copy(source, folders["source_dir"] / source.name)
    _fill(full_disk, leave=60_000)
    result = _exercises("build", "--no-execute", *_folder_args(folders))
    _one_line_refusal(result, "disk full")
    written = _readable_notebooks(full_disk / "book" / "notebooks")
    assert len(written) < 12, "the disk should have filled before every notebook was written"
    assert not [path for path in full_disk.rglob("*") if path.name.startswith(".course-partial-")]
    # check reads what is there without crashing, and fails for what is missing.
    check = _exercises("check", *_folder_args(folders))
    assert check.returncode == 1 and "Traceback" not in check.stderr
    assert "is missing" in check.stderr


def test_a_failing_flush_keeps_the_old_notebook_whole(small_workbook, monkeypatch):
    # Where no tmpfs can be mounted: the disk fills at the final flush of the new file.
    _, folders = small_workbook
    exercises.build(execute=False, **folders)
    target = folders["solutions_dir"] / "91_set.ipynb"
    before = target.read_bytes()
    source = folders["source_dir"] / "91_set.ipynb"
    changed = nbformat.read(source, as_version=4)
    changed.cells[0].source += "\n\nA changed question."
    nbformat.write(changed, source)

    def disk_full(descriptor):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", disk_full)
    with pytest.raises(OSError, match="disk full"):
        exercises.build(execute=False, **folders)
    monkeypatch.undo()
    assert target.read_bytes() == before
    assert not [path for path in folders["solutions_dir"].iterdir() if path.name.startswith(".")]


# --------------------------------------------------------------------------------------
# 3. An interrupted build is never "up to date"
# --------------------------------------------------------------------------------------


def test_an_interrupted_build_says_so_keeps_whole_notebooks_and_fails_check(tmp_path):
    folders = _workbook(tmp_path / "book", slow=(92,))
    build = subprocess.Popen([sys.executable, "-m", "course.exercises", "build", *_folder_args(folders)],
                             cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # The fast set 91 is written (both versions) before the slow set 92 runs.
        lines = []
        while sum("91_set" in line for line in lines) < 2:
            line = build.stdout.readline()
            assert line, f"build ended early: {build.stderr.read()}"
            lines.append(line)
        time.sleep(3)                                  # set 92's kernel is running its sleep
        build.send_signal(signal.SIGINT)
        stdout, stderr = build.communicate(timeout=120)
    finally:
        if build.poll() is None:
            build.kill()
    assert build.returncode == 130, stderr
    interrupted = stderr.strip().splitlines()
    assert len(interrupted) == 1 and interrupted[0].startswith("interrupted"), stderr
    assert "Traceback" not in stderr
    # Set 91 is built and executed; set 92 was never written under its name.
    written = _readable_notebooks(tmp_path / "book" / "notebooks")
    assert sorted(path.name for path in written) == ["91_set.ipynb", "91_set.ipynb"]
    for path in written:
        code = [cell for cell in nbformat.read(path, as_version=4).cells if cell.cell_type == "code"]
        assert all(cell.execution_count is not None for cell in code), path
    check = _exercises("check", *_folder_args(folders))
    assert check.returncode == 1
    assert "92_set.ipynb is missing" in check.stderr and "up to date" not in check.stdout


def test_check_fails_for_a_notebook_whose_outputs_are_missing(small_workbook):
    _, folders = small_workbook
    exercises.build(execute=False, **folders)          # written, never run: no outputs
    result = _exercises("check", *_folder_args(folders))
    assert result.returncode == 1, result.stdout + result.stderr
    assert "up to date" not in result.stdout
    assert "no outputs" in result.stderr
    assert exercises.unexecuted_notebooks(**folders)
