# The workbook's two commands (see README.md): `make lab` and `make test`.
# Both set up what is missing first (scripts/setup.sh, which also repairs a broken
# .venv), so they work on a fresh machine.
VENV ?= .venv
ALLOW_ROOT := $(if $(filter 0,$(shell id -u)),--allow-root,)

.PHONY: setup lab test benchmark exercises

# Extra flags for JupyterLab, e.g. make lab LAB_ARGS="--port=8890"
LAB_ARGS ?=
# The folder JupyterLab opens (the browser test serves a temporary copy).
NOTEBOOK_DIR ?= notebooks

setup:
	bash scripts/setup.sh

# Students' answers go into their own copies in $(NOTEBOOK_DIR)/my_exercises/, made once
# and never overwritten (not in git, not run by the tests).
lab: setup
	$(VENV)/bin/python -m course.exercises copy --to $(NOTEBOOK_DIR)/my_exercises
	$(VENV)/bin/jupyter lab --ip=127.0.0.1 --no-browser $(ALLOW_ROOT) --notebook-dir=$(NOTEBOOK_DIR) $(LAB_ARGS)

# The browser test (tests/test_browser.py) drives Debian's Chromium: installed when run
# as root; otherwise optional (the test then skips outside CI, with the install command).
test:
	OPTIONAL_OS_PACKAGES=chromium bash scripts/setup.sh
	$(VENV)/bin/python -m pytest

benchmark:
	EXTRAS=test,benchmark bash scripts/setup.sh
	$(VENV)/bin/python benchmarks/run_all.py

# Lecturers: regenerate the student and solution notebooks from exercises/source/.
# An edited generated notebook is not overwritten: FORCE=1 keeps a backup and rebuilds.
exercises: setup
	$(VENV)/bin/python -m course.exercises build $(if $(FORCE),--force,)
