# The workbook's two commands (see README.md): `make lab` and `make test`.
# Both set up what is missing first (scripts/setup.sh), so they work on a fresh machine.
VENV ?= .venv
ALLOW_ROOT := $(if $(filter 0,$(shell id -u)),--allow-root,)

.PHONY: setup lab test benchmark exercises

# Extra flags for JupyterLab, e.g. make lab LAB_ARGS="--port=8890"
LAB_ARGS ?=

setup:
	bash scripts/setup.sh

lab: setup
	$(VENV)/bin/jupyter lab --ip=127.0.0.1 --no-browser $(ALLOW_ROOT) --notebook-dir=notebooks $(LAB_ARGS)

# The browser test (tests/test_browser.py) drives Debian's Chromium.
test:
	EXTRAS=test,grading EXTRA_OS_PACKAGES="chromium chromium-driver" bash scripts/setup.sh
	$(VENV)/bin/python -m pytest

benchmark:
	EXTRAS=test,benchmark bash scripts/setup.sh
	$(VENV)/bin/python benchmarks/run_all.py

# Lecturers: regenerate the student and solution notebooks from exercises/source/.
exercises: setup
	$(VENV)/bin/python -m course.exercises build
