# The workbook's two commands (see README.md): `make lab` and `make test`.
# Both set up what is missing first (scripts/setup.sh, which also repairs a broken
# .venv), so they work on a fresh machine, then run the commands that work on every
# platform, `python -m course lab` and `python -m course test` (course/__main__.py).
VENV ?= .venv

.PHONY: setup lab test benchmark exercises check-platforms

# Extra flags for JupyterLab, e.g. make lab LAB_ARGS="--port=8890"
LAB_ARGS ?=
# The folder JupyterLab opens (the browser test serves a temporary copy).
NOTEBOOK_DIR ?= notebooks

setup:
	bash scripts/setup.sh

# Students' answers go into their own copies in $(NOTEBOOK_DIR)/my_exercises/ (not in git,
# not run by the tests): made when missing, else brought up to date with the lecturer's
# corrections, answers kept, the old copy backed up (python -m course.exercises copy).
lab: setup
	$(VENV)/bin/python -m course lab --no-browser --notebook-dir=$(NOTEBOOK_DIR) $(LAB_ARGS)

# The browser test (tests/test_browser.py) drives Debian's Chromium: installed when run
# as root; otherwise optional (the test then skips outside CI, with the install command).
test:
	EXTRAS=$${EXTRAS:-test,grading} OPTIONAL_OS_PACKAGES=chromium bash scripts/setup.sh
	$(VENV)/bin/python -m course test

benchmark:
	EXTRAS=test,benchmark bash scripts/setup.sh
	$(VENV)/bin/python benchmarks/run_all.py

# Lecturers: regenerate the student and solution notebooks from exercises/source/.
# An edited generated notebook is not overwritten: FORCE=1 keeps a backup and rebuilds.
exercises: setup
	$(VENV)/bin/python -m course.exercises build $(if $(FORCE),--force,)

# Which Pythons and platforms the pins resolve to binary wheels on (needs the package
# index, so not part of make test); prints the README's "Supported platforms" table.
check-platforms: setup
	$(VENV)/bin/python scripts/check_platforms.py
