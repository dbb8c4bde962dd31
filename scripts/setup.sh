#!/usr/bin/env bash
# Set up everything the workbook needs on a fresh Debian/Ubuntu machine with
# Python >= 3.11: the OS libraries for off-screen rendering (Mesa EGL) and a virtual
# environment in .venv with the workbook and its test tools. Safe to run again: it
# only does what is missing, and it repairs what it finds broken:
#   * a half-made .venv (Ctrl-C while it was created: no pip), a .venv whose Python is
#     too old or no longer runs, or one that belongs to another folder (the checkout
#     was moved or copied) is rebuilt, with a message saying why;
#   * an install that was interrupted is done again.
# Linux only (apt, bin/); on Windows and macOS see the README (python -m course …).
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
VENV=${VENV:-.venv}
EXTRAS=${EXTRAS:-test}

# Off-screen rendering without a display uses EGL with Mesa's software renderer.
# What each package is for, as the messages below say it.
declare -A purpose=(
  [libegl1]="libEGL, the loader VTK opens for off-screen rendering"
  [libegl-mesa0]="Mesa's EGL driver behind it"
  [libgl1-mesa-dri]="Mesa's software renderer (llvmpipe), the 'GPU' of a headless machine"
  [libgbm1]="the buffers EGL draws into without a display"
  [chromium]="the browser test only (tests/test_browser.py); without it that test is skipped"
  [bubblewrap]="the sandbox student code runs in while python -m course.grade grades it (lecturers)"
)
required_packages=(libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)
# OPTIONAL_OS_PACKAGES: installed when run as root, only reported otherwise
# (`make test` asks for chromium).
# bubblewrap: the grader's sandbox (tests/test_sandbox.py needs it; grading without it warns).
optional_packages=(bubblewrap ${OPTIONAL_OS_PACKAGES:-})

is_installed() {
  dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"
}
describe() {
  for package in "$@"; do
    echo "  $package: ${purpose[$package]:-}" >&2
  done
}

missing_required=()
missing_optional=()
if command -v dpkg-query >/dev/null 2>&1; then
  for package in "${required_packages[@]}"; do
    is_installed "$package" || missing_required+=("$package")
  done
  for package in "${optional_packages[@]}"; do
    is_installed "$package" || missing_optional+=("$package")
  done
fi
missing=("${missing_required[@]}" "${missing_optional[@]}")
if [ ${#missing[@]} -gt 0 ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "Installing OS packages: ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
elif [ ${#missing[@]} -gt 0 ]; then
  if [ ${#missing_required[@]} -gt 0 ]; then
    echo "Missing OS packages for off-screen rendering (figures need them):" >&2
    describe "${missing_required[@]}"
    echo "Install them with: sudo apt-get install ${missing_required[*]}" >&2
    echo "(or run this as root, which installs them)" >&2
    exit 1
  fi
  echo "Optional OS packages not installed (set-up goes on without them):" >&2
  describe "${missing_optional[@]}"
  echo "Install them with: sudo apt-get install ${missing_optional[*]}" >&2
fi

# Why the existing .venv cannot be used, or nothing when it can. Run by the venv's
# own Python: it must start, be >= 3.11, have pip, live in this folder, and (once
# installed) import the workbook from this checkout.
venv_problem() {
  if [ ! -e "$VENV/bin/python" ]; then
    [ -e "$VENV" ] && echo "it has no bin/python (half-made)"
    return 0
  fi
  "$VENV/bin/python" - "$VENV" "$PWD" <<'PYTHON' 2>/dev/null || echo "its Python does not start"
import importlib.util, os, sys
venv, checkout = (os.path.realpath(path) for path in sys.argv[1:3])
if sys.version_info < (3, 11):
    print(f"its Python is {sys.version.split()[0]}; the workbook needs 3.11 or newer")
elif os.path.realpath(sys.prefix) != venv:
    print(f"it belongs to {sys.prefix}")
elif importlib.util.find_spec("pip") is None:
    print("it has no pip (its creation was interrupted)")
else:
    # Scripts such as bin/jupyter name the Python of the folder they were made in.
    for script in ("jupyter", "pip"):
        path = os.path.join(venv, "bin", script)
        if os.path.exists(path):
            with open(path, "rb") as file:
                first = file.readline().decode(errors="replace").strip()
            interpreter = first[2:].split()[0] if first.startswith("#!") else ""
            if interpreter and os.path.realpath(os.path.dirname(interpreter)) != os.path.join(venv, "bin"):
                print(f"its scripts run {interpreter} (the checkout was moved or copied)")
                break
    else:
        spec = importlib.util.find_spec("course")
        if spec is not None and spec.origin is not None:
            found = os.path.dirname(os.path.dirname(os.path.realpath(spec.origin)))
            if found != checkout:
                print(f"it runs the workbook from {found} (the checkout was moved or copied)")
PYTHON
}

make_venv() {
  if ! "$PYTHON" -m venv "$VENV" 2>/dev/null; then
    # Debian's and Ubuntu's python3 ship venv's pip support separately.
    rm -rf "$VENV"
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
      echo "Installing OS package: python3-venv"
      apt-get update -qq
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv
      "$PYTHON" -m venv "$VENV"
    else
      echo "$PYTHON cannot create a virtual environment: install python3-venv" >&2
      echo "(sudo apt-get install python3-venv), then run this again" >&2
      exit 1
    fi
  fi
}

problem=$(venv_problem)
if [ -n "$problem" ]; then
  echo "The virtual environment $VENV cannot be used: $problem. Rebuilding it."
  rm -rf "$VENV"
fi
if [ ! -e "$VENV/bin/python" ]; then
  make_venv
fi
stamp="$VENV/.installed-$EXTRAS"
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  rm -f "$stamp"  # written again only after the install succeeded
  "$VENV/bin/python" -m pip install --quiet --upgrade pip
  "$VENV/bin/python" -m pip install --quiet -e ".[$EXTRAS]"
  touch "$stamp"
fi
