# HexLow: Modelica blocks -> FMI 2.0 FMUs -> co-simulation harness -> paper checks.
#   make all     set up, build and check every FMU, package the scenarios, run them all, write report/ (the main job)
#   make test    set up, build, package, run the default test tier (what CI runs; installs nothing
#                of the system's: .ci/run calls make cross-tools browser first)
#   make lint    ruff, with the rules of pyproject.toml (CI runs it)
#   make ssp     one SSP 1.0 package per scenario: fmus/<scenario>.ssp
#   make ssp3    the same packages of the FMI 3.0 FMUs (make fmus3): fmus/fmi3/<scenario>.ssp
#   make fmus3   the FMUs of exports.toml as FMI 3.0 FMUs, in fmus/fmi3/
#   make report  build the block FMUs and the systems, run every scenario, write report/ (no monolithic FMUs)
#   make scenario-checks  every scenario and variant: its [checks] and its reference (the CI recipe, JUnit XML)
#   make msl     the MSL's examples exported, simulated and compared with their references: docs/msl.md
# Everything installs itself: make setup creates .venv from requirements.txt.

# The front end (the modelica package) needs Python >= 3.12; pyenv provides it here.
PYTHON ?= $(shell for p in python3.12 python3.13 $(wildcard $(HOME)/.pyenv/versions/3.12*/bin/python3.12) python3; do \
    $$p -c 'import sys; assert sys.version_info >= (3, 12)' 2>/dev/null && { command -v $$p; break; }; done)
VENV := .venv
PY := $(VENV)/bin/python
EXPORTER ?= hexlow
PYTEST_ARGS ?=

.PHONY: all setup browser libtbb cross-tools fmus fmus3 blocks ssp ssp3 references check lint test test-slow report \
    bench clean scenario-checks tune msl

all: check ssp report

$(VENV)/.installed: requirements.txt pyproject.toml
	@test -n "$(PYTHON)" || { echo "error: Python 3.12 not found (set PYTHON=/path/to/python3.12)"; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	@# --no-compile: no bytecode for the 60 packages up front (half of the install's minute);
	@# Python writes it for the modules a run imports, at their first import
	$(PY) -m pip install --quiet --no-compile -r requirements.txt
	touch $@

setup: $(VENV)/.installed

# the cross-check references (tests/references/<Name>_ref.csv, _ref.opt, _in.csv) go next to the FMUs
REFERENCE_FILES = $(wildcard tests/references/*_ref.csv tests/references/*_ref.opt tests/references/*_in.csv)
SCENARIOS = $(basename $(notdir $(wildcard scenarios/*.toml)))

fmus: setup
	$(PY) -m fmuexport build --exports exports.toml --out fmus --exporter $(EXPORTER)
	$(if $(REFERENCE_FILES),cp $(REFERENCE_FILES) fmus/)

# the same classes as FMI 3.0 FMUs (Model Exchange and Co-Simulation of the same model code) in
# fmus/fmi3/, incremental like make fmus; no systems (issue 30, docs/exporter.md "FMI 3.0")
fmus3: setup
	$(PY) -m fmuexport build --exports exports.toml --out fmus/fmi3 --fmi-version 3

# the block FMUs and the generated systems, not the monolithic examples: what the scenarios run
blocks: setup
	$(PY) -m fmuexport build --exports exports.toml --out fmus --exporter $(EXPORTER) --systems-only

ssp: fmus
	@for s in $(SCENARIOS); do $(PY) -m pyharness package scenarios/$$s.toml --out fmus/$$s.ssp || exit 1; done

# the same packages of the FMI 3.0 FMUs (issue 30): fmus/fmi3/<scenario>.ssp
ssp3: fmus fmus3
	@for s in $(SCENARIOS); do $(PY) -m pyharness package scenarios/$$s.toml --fmus fmus/fmi3 \
	    --out fmus/fmi3/$$s.ssp || exit 1; done

# the reference results of every scenario and variant that `pyharness check --compare` compares with:
# position, attitude and z_d, decimated and gzipped (pyharness/references.py, docs/ci.md)
SCENARIO_REFERENCES = tests/references/scenarios
REFERENCE_SIGNALS = plant.x plant.y plant.z plant.phi plant.theta plant.psi planner.z_d
# overturns at 0.56 s and tumbles on the ground: chaotic, nothing a reference pins down (its check does)
REFERENCE_EXCLUDE = hover_disturbed.lambda_below_dmax

# regenerate tests/references/ from fresh runs of the FMUs (after a change to the library)
references: fmus
	$(PY) -m tests.make_references --out tests/references
	cp tests/references/*_ref.csv tests/references/*_ref.opt tests/references/*_in.csv fmus/
	rm -f $(SCENARIO_REFERENCES)/*.csv.gz
	$(PY) -m pyharness reference scenarios/*.toml --out $(SCENARIO_REFERENCES) \
	    --signals $(REFERENCE_SIGNALS) --exclude $(REFERENCE_EXCLUDE)

# the CI recipe (README): every scenario and variant with its [checks] and the comparison with its
# reference; JUnit XML in results/ci/junit.xml, a plot of each failing signal in results/ci/<run>/compare/
scenario-checks: blocks
	$(PY) -m pyharness check scenarios/*.toml --out results/ci --compare $(SCENARIO_REFERENCES) \
	    --junit results/ci/junit.xml

check: fmus
	$(PY) -m fmuexport check fmus/*.fmu

# Debian's chromium, in which tests/test_report_render.py renders the report: installed when
# missing and we are root (a fresh CI machine: .ci/run calls this); otherwise that test skips and says why
browser:
	@command -v chromium >/dev/null || { [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null \
	    && apt-get update -qq && apt-get install -y -qq chromium; } \
	    || echo "note: chromium is not installed (apt-get install chromium, as root): tests/test_report_render.py will skip"

# Intel TBB's libtbb.so.12, which ecospy's library links (tests/test_ssp_tools.py runs our packages
# in ecos): Debian's libtbb12, installed when missing and we are root (.ci/run calls this); otherwise
# the ecos tests skip and say why
libtbb:
	@ldconfig -p 2>/dev/null | grep -q 'libtbb\.so\.12 ' || { [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null \
	    && apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libtbb12 >/dev/null; } \
	    || echo "note: libtbb12 is not installed (apt-get install libtbb12, as root): the ecos tests will skip"

# Debian's cross-compilers and emulators, for binaries/win64/ (mingw-w64; tests/test_win64.py runs
# them under wine64) and binaries/aarch64-linux/ (an extension; run under qemu-aarch64): installed
# when one is missing and we are root (a fresh CI machine), in one apt-get; with them all present
# this is four `command -v`.  Otherwise make fmus builds what it can and says what it left out.
# Only on request (.ci/run calls it): make test installs nothing.
CROSS_TOOLS = x86_64-w64-mingw32-gcc:gcc-mingw-w64-x86-64 /usr/lib/wine/wine64:wine64 \
    aarch64-linux-gnu-gcc:gcc-aarch64-linux-gnu qemu-aarch64:qemu-user
cross-tools:
	@missing=$$(for t in $(CROSS_TOOLS); do command -v $${t%%:*} >/dev/null || echo $${t#*:}; done); \
	if [ -n "$$missing" ]; then \
	    if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	        echo "installing $$missing" && apt-get update -qq && \
	        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	    else echo "note: not installed: $$missing (make cross-tools as root): FMUs without those binaries, \
	tests/test_win64.py skips them"; fi; fi

# the default tier on every core (pytest-xdist; a test file's tests stay on one worker, which
# keeps its module fixtures); PYTEST_JOBS=0 runs it in this process
PYTEST_JOBS ?= auto
test: fmus ssp
	$(PY) -m pytest -m "not slow" -n $(PYTEST_JOBS) --dist loadfile --durations=25 $(PYTEST_ARGS)

lint: setup
	$(PY) -m ruff check .

test-slow: fmus fmus3 ssp
	$(PY) -m pytest -m slow $(PYTEST_ARGS)

# every scenario and variant, fresh, then the claims and figures: report/index.html;
# with a robustness campaign of Case 2 on dask on each vehicle (Table 1 as printed and the
# consistent one: SWEEP_SAMPLES samples x every controller of controllers.toml each), held-out
# samples (seed: each scenario's [tune] seed + 1), full runs (the consistent vehicle's at 2 ms add
# about a fifth):
# about 30 s for the default 20 on 2 cores; SWEEP_SAMPLES=200 for the full campaign, about 5 min
# on 2 cores, or more on a dask cluster; 0 for none)
SWEEP_SAMPLES ?= 20
report: blocks
	$(PY) -m reproduction --scenarios scenarios --results results --out report --sweep-samples $(SWEEP_SAMPLES)

# the one tuning procedure for every controller (pyharness tune, docs/campaigns.md): each
# controller of controllers.toml with its bounds there, on each vehicle (a scenario with a [tune]
# table: its budget, samples and seed), into results/tune/<scenario>/<controller>/ (resumable: the
# same command goes on where it stopped); then the shipped gains are compared with what it found
# (reproduction.shipped_gains; the tuning they came from is kept in tuned/). About 24 minutes on 2 cores.
TUNE_CONTROLLERS ?= $(shell sed -n 's/^\[controllers\.\([A-Za-z0-9_-]*\)\]$$/\1/p' controllers.toml)
TUNE_SCENARIOS ?= case2_landing case2_landing_consistent
tune: blocks
	@for s in $(TUNE_SCENARIOS); do for c in $(TUNE_CONTROLLERS); do \
	    $(PY) -m pyharness tune scenarios/$$s.toml --controller $$c --out results/tune/$$s/$$c || exit 1; \
	done; done
	@# the held-out check: a tuning that a one-knob change beats by more than 5 % is not shipped
	@for s in $(TUNE_SCENARIOS); do \
	    $(PY) -m reproduction.one_knob --scenario scenarios/$$s.toml --tuned results/tune/$$s \
	        --controllers $(TUNE_CONTROLLERS) --out results/tune/$$s/one_knob.json --require || exit 1; \
	done
	$(PY) -m reproduction.shipped_gains --tuned results/tune

# timings against OSP libcosim and the monolithic FMUs, the issue's targets: bench/results.json
# (about 10 minutes; BENCH_ARGS=--quick for a smoke run)
BENCH_ARGS ?=
bench: fmus
	$(PY) -m bench $(BENCH_ARGS)

# issue 28: every example of the Modelica Standard Library with a reference result (../shared/msl)
# exported with python -m fmuexport, simulated with fmpy (ME, the verdict, and CS), compared as
# csv-compare does: results/msl/results.json and the table of docs/msl.md (merged by example, each
# row dated); MSL_ARGS="--only 'Blocks.*'" for a part, "--only NAME -v" to debug one (docs/msl.md).
# Exit 3 when an example does not pass, 4 when one gives a wrong answer.
MSL_ARGS ?=
msl: setup
	$(PY) -m regression $(MSL_ARGS)

clean:
	rm -rf fmus/*.fmu fmus/*.ssd fmus/*.ssp fmus/*_ref.csv fmus/*_ref.opt fmus/*_in.csv fmus/.build fmus/fmi3 \
	    results report build *.egg-info
