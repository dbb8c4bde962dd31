#!/usr/bin/env bash
# Set up everything the workbook needs on a fresh machine with Python >= 3.11:
# the OS libraries for off-screen rendering (Mesa EGL) and a virtual environment
# in .venv with the workbook and its test tools. Safe to run again: it only does
# what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
VENV=${VENV:-.venv}
EXTRAS=${EXTRAS:-test}

# Off-screen rendering without a display uses EGL (Mesa's llvmpipe): these four
# Debian/Ubuntu packages provide libEGL, the Mesa EGL vendor library, GBM and swrast.
# EXTRA_OS_PACKAGES adds more (`make test` adds chromium for the browser test).
os_packages=(libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)
missing=()
if command -v dpkg-query >/dev/null 2>&1; then
  for package in "${os_packages[@]}" ${EXTRA_OS_PACKAGES:-}; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" \
      || missing+=("$package")
  done
fi
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    echo "Installing OS packages: ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
  else
    echo "Missing OS packages for off-screen rendering: ${missing[*]}" >&2
    echo "Install them with: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi

# bubblewrap sandboxes each student's code while `python -m course.grade` grades it. Only
# lecturers grade, so it is installed where this runs as root (CI) and otherwise only named.
if command -v dpkg-query >/dev/null 2>&1 && ! command -v bwrap >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "Installing OS package: bubblewrap (the grader's sandbox)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq bubblewrap
  else
    echo "Note: grading sandboxes student code with bubblewrap: sudo apt-get install bubblewrap" >&2
  fi
fi

if [ ! -x "$VENV/bin/python" ]; then
  if ! "$PYTHON" -m venv "$VENV" 2>/dev/null; then
    # Debian's and Ubuntu's python3 ship venv's pip support separately.
    rm -rf "$VENV"
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
      echo "Installing OS package: python3-venv"
      apt-get update -qq
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv
      "$PYTHON" -m venv "$VENV"
    else
      echo "$PYTHON cannot create a virtual environment; install python3-venv" >&2
      exit 1
    fi
  fi
fi
stamp="$VENV/.installed-$EXTRAS"
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  "$VENV/bin/python" -m pip install --quiet --upgrade pip
  "$VENV/bin/python" -m pip install --quiet -e ".[$EXTRAS]"
  touch "$stamp"
fi
