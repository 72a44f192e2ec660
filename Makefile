# Two commands set up a fresh machine and do the work:
#   make run    install what is missing, then reproduce the pipeline (dvc repro)
#   make test   install what is missing, then run the tests
# Both are idempotent: a second run installs nothing.

VENV  ?= .venv
PY    := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export PATH := $(abspath $(VENV))/bin:$(PATH)
export DVC_NO_ANALYTICS := 1

.PHONY: setup system run test bench lint

setup: system $(STAMP)

# System part: Mesa's lavapipe >= 24.3 for SAPIEN's CPU rendering (needs root; see the script).
system:
	@bash scripts/install-system.sh

# Python part: a venv with the project and its pinned dependencies. The opencv-python shim
# goes in first so that sapien's requirement on the GUI OpenCV is met without installing it.
$(STAMP): pyproject.toml scripts/opencv-python-shim/pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check ./scripts/opencv-python-shim
	$(PY) -m pip install -q --disable-pip-version-check -e '.[dev]'
	$(PY) -m pip check
	$(PY) -m homing.sim.doctor
	touch $(STAMP)

run: setup
	dvc repro

test: setup
	$(PY) -m pytest -q

bench: setup
	$(PY) benchmarks/bench_env.py
	$(PY) benchmarks/bench_learner.py
	$(PY) benchmarks/bench_learner.py --views 7
	$(PY) benchmarks/bench_records.py --source sim
	$(PY) benchmarks/bench_executor.py
	$(PY) benchmarks/bench_study.py

lint: setup
	$(VENV)/bin/ruff check homing pipeline tests benchmarks
	$(VENV)/bin/ruff format --check homing pipeline tests benchmarks
