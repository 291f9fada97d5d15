# tfs — set-up, tests and the longer checks. Run `make install` once, then `make test`.
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: install test lint demo probe bench-sim clean

install: $(BIN)/tfs

# torch 2.13.0 first (a CPU build ships with the machine image; a looser pin pulls a CUDA build)
$(BIN)/tfs: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet torch==2.13.0
	$(BIN)/pip install --quiet -e ".[test]"
	@touch $@

test: install
	$(BIN)/pytest

lint: install
	$(BIN)/ruff check src tests benchmarks

# the main job end to end, as far as it exists: render the cell and run the sensor probe
demo: install
	$(BIN)/tfs doctor
	$(BIN)/tfs sim render --out out/cell.png
	$(BIN)/tfs sim probe --out out/probe

probe: install
	$(BIN)/tfs sim probe --out out/probe

# throughput of the cell beside robosuite's Lift (installs robosuite in .venv-robosuite)
bench-sim: install
	$(BIN)/python benchmarks/sim_throughput.py --repeats 5 --json out/bench-sim.json

clean:
	rm -rf out .pytest_cache .ruff_cache
