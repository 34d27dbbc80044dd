# gr1split: `make demo` checks a bundled spec, `make test` runs the suite.
# Both create .venv/ (with gr1split installed in it) when it is missing.
# `make bench` adds the benchmark-only extra (omega, matplotlib, psutil) and
# runs scripts/bench.py in quick mode (results go to scripts/results/), then
# scripts/bench_counter.py (counter-strategies on unrealizable gridworlds).

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

BENCH_STAMP := $(VENV)/.bench-installed
TULIP_STAMP := $(VENV)/.tulip-installed
TEST_EXTRAS := .[test,tulip]
BENCH_CONSTRAINTS := scripts/bench-constraints.txt
# pip install for the extras whose sdists (omega's, TuLiP's) build only with
# setuptools<81: the venv gets setuptools<81 (held there by the constraints
# file) and pip builds in the venv itself, with no isolated build environment
# to set up per sdist (a fresh install of the TuLiP extra: 56 s -> 40 s).
CONSTRAINED_PIP = PIP_CONSTRAINT=$(BENCH_CONSTRAINTS) $(BIN)/pip install --quiet setuptools && \
	PIP_CONSTRAINT=$(BENCH_CONSTRAINTS) $(BIN)/pip install --quiet --no-build-isolation $(1)
BENCH_ARGS ?= --mode quick

.PHONY: install demo test bench clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/gr1split check -v specs/grid_14x14_n6.yaml

# The suite runs in TEST_JOBS processes (pytest-xdist), then the tests that
# start a Dask cluster (mark `serial`) in one process, with the machine to
# themselves; both parts always run, and either failing fails the target.
TEST_JOBS ?= 2
test: $(TULIP_STAMP)
	status=0; \
	$(BIN)/python -m pytest -n $(TEST_JOBS) --dist worksteal -m "not serial" || status=$$?; \
	$(BIN)/python -m pytest -m serial || status=$$?; \
	exit $$status

$(TULIP_STAMP): $(STAMP) pyproject.toml $(BENCH_CONSTRAINTS)
	$(call CONSTRAINED_PIP,-e '$(TEST_EXTRAS)')
	$(BIN)/python -W ignore -c "import tulip.synth"
	touch $@

# `make bench` (quick mode) or `make bench BENCH_ARGS='--mode full'`.
$(BENCH_STAMP): $(STAMP) pyproject.toml $(BENCH_CONSTRAINTS)
	$(call CONSTRAINED_PIP,-e '.[bench]')
	$(BIN)/python -c "import omega.games.gr1, dd.cudd, matplotlib, psutil"
	touch $@

bench: $(BENCH_STAMP)
	$(BIN)/python scripts/bench.py $(BENCH_ARGS)
	$(BIN)/python scripts/bench_counter.py --repeat 3

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .hypothesis
