# tfs — set-up, tests and the longer checks. Run `make install` once, then `make test`.
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: install test lint demo probe bench-sim bench-train bench-collect bench-experts bench-wm-conditions bench-table1 bench-references bench-behaviour \
        docs-figures docs-tables clean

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
	$(BIN)/tfs collect --task wiping_p --episodes 4 --out out/data/wiping_p --resume
	$(BIN)/tfs validate out/data/wiping_p
	$(BIN)/tfs view out/data/wiping_p/episodes/episode_000000.h5 --out out/wiping_p_episode0.mp4

probe: install
	$(BIN)/tfs sim probe --out out/probe

# throughput of the cell beside robosuite's Lift (installs robosuite in .venv-robosuite)
bench-sim: install
	$(BIN)/python benchmarks/performance/sim_throughput.py --repeats 5 --json out/bench-sim.json

# one training step per method and the world model: ms, GFLOP, GFLOP/s beside a reference matmul
bench-train: install
	OMP_NUM_THREADS=1 $(BIN)/python benchmarks/performance/train_throughput.py --json out/bench-train.json

# recording throughput and file sizes of tfs collect (RGB, 2 workers)
bench-collect: install
	$(BIN)/python benchmarks/performance/collect_throughput.py --episodes 20 --workers 2 --json out/bench-collect.json

# the scripted experts' success over 50 seeds per task setting (the issue's acceptance figure)
bench-experts: install
	rm -rf out/experts; for task in wiping wiping_p swiping swiping_p locking insertion adjustment adjustment_p primitives; do \
	  $(BIN)/tfs collect --task $$task --episodes 50 --keep-failures --no-rgb --out out/experts/$$task || exit 1; done

# the world-model condition study (docs/results.md): >= 300 episodes of demos and primitives, cpu preset
bench-wm-conditions: install
	rm -rf out/wm_data; for spec in "wiping 60" "wiping_p 40" "swiping 40" "locking 40" "insertion 30" "primitives 100"; do \
	  set -- $$spec; $(BIN)/tfs collect --task $$1 --episodes $$2 --out out/wm_data/$$1 || exit 1; done
	$(BIN)/tfs convert out/wm_data/* --to store --out out/wm_data/store.h5 --valid-ratio 0.15
	$(BIN)/python -m tfs_cli.evaluate.conditions out/wm_data/store.h5 --preset cpu --out out/wm_conditions

# the full Table I through tfs bench, timed (docs/performance.md): needs at least one checkpoint per method under runs/
bench-table1: install
	rm -rf out/table1; $(BIN)/python benchmarks/performance/table1_timing.py --runs runs --out out/table1 --workers 2

# the reference rows (docs/benchmark.md#reference-rows): 10 demos per setting without RGB, mean and replay fitted on
# them (a perturbation setting adds its nominal demos), the expert and the three references on the eight settings.
# --valid-ratio 0: every demo is a training demo (the references read only the training split; nothing is validated)
REF_SETTINGS = wiping swiping adjustment locking insertion wiping_p swiping_p adjustment_p
bench-references: install
	rm -rf out/refs; for t in $(REF_SETTINGS); do \
	  $(BIN)/tfs collect --task $$t --episodes 10 --no-rgb --out out/refs/data/$$t || exit 1; done
	$(BIN)/tfs convert out/refs/data/* --to store --out out/refs/store.h5 --valid-ratio 0
	for m in mean replay; do for t in $(REF_SETTINGS); do \
	  $(BIN)/tfs train policy --method $$m --task $$t --data out/refs/store.h5 --out out/refs/runs/policy/$$m/$$t \
	    || exit 1; done; done
	$(BIN)/tfs bench --methods expert,zero,mean,replay --tasks all --trials 20 --runs out/refs/runs --out out/refs/results \
	  --workers 2
	$(BIN)/tfs report out/refs/results --format markdown
	$(BIN)/tfs report out/refs/results --format markdown --metric success

# the fingerprint of fixed-seed behaviour (store, training metrics, bench records) against the
# recorded one: a restructuring must leave it identical (rewrite it with --write after a wanted change)
bench-behaviour: install
	$(BIN)/python benchmarks/checks/behaviour.py --check benchmarks/checks/behaviour.json

# regenerate every picture in docs/img
docs-figures: install
	$(BIN)/python docs/figures.py

# the tables of docs/benchmark.md, printed by `tfs report results/cpu --paper` from the committed records
docs-tables: install
	$(BIN)/python docs/tables.py

clean:
	rm -rf out .pytest_cache .ruff_cache
