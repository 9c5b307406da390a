# HexLow: Modelica blocks -> FMI 2.0 FMUs -> co-simulation harness -> paper checks.
#   make all     set up, build every FMU of exports.toml, check each one (the main job)
#   make test    set up, build, run the test suite (what CI runs)
# Everything installs itself: make setup creates .venv from requirements.txt.

# The front end (the modelica package) needs Python >= 3.12; pyenv provides it here.
PYTHON ?= $(shell for p in python3.12 python3.13 $(wildcard $(HOME)/.pyenv/versions/3.12*/bin/python3.12) python3; do \
    $$p -c 'import sys; assert sys.version_info >= (3, 12)' 2>/dev/null && { command -v $$p; break; }; done)
VENV := .venv
PY := $(VENV)/bin/python
EXPORTER ?= hexlow
PYTEST_ARGS ?=

.PHONY: all setup fmus check test test-slow clean

all: check

$(VENV)/.installed: requirements.txt pyproject.toml
	@test -n "$(PYTHON)" || { echo "error: Python 3.12 not found (set PYTHON=/path/to/python3.12)"; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $@

setup: $(VENV)/.installed

fmus: setup
	$(PY) -m fmuexport build --exports exports.toml --out fmus --exporter $(EXPORTER)

check: fmus
	$(PY) -m fmuexport check fmus/*.fmu

test: fmus
	$(PY) -m pytest -m "not slow" $(PYTEST_ARGS)

test-slow: fmus
	$(PY) -m pytest -m slow $(PYTEST_ARGS)

clean:
	rm -rf fmus/*.fmu fmus/.build
