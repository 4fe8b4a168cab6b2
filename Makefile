# The two set-up commands of the README: `make run` and `make test`.
# Each creates .venv when missing, installs what is missing and is fast when nothing is.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.drumtutor-installed

.PHONY: run test bench slow-test setup system-deps lint clean fuzz motion-gate

run: setup
	$(VENV)/bin/drumtutor

# The suite runs on every core (at most 4): a 2-core machine takes ~7 min instead of ~12.
TEST_JOBS ?= auto
# `test` runs every test not marked slow (pyproject's addopts), `slow-test` exactly those
# marked slow (addopts replaced, so its -m is the only one): .ci/run runs both, so every
# test runs once in CI. -rs lists each skip with its reason.
test: setup
	$(PY) -m pytest -q -rs -n $(TEST_JOBS) --maxprocesses 4 --durations=25

slow-test: setup
	$(PY) -m pytest -q -rs -n $(TEST_JOBS) --maxprocesses 4 --durations=10 -m slow -o addopts="-p no:cacheprovider"

bench: setup
	@$(PY) -c "import ikpy" 2>/dev/null || $(PY) -m pip install -q -e '.[bench]'
	$(PY) bench/run_all.py

lint: setup
	$(VENV)/bin/ruff check drumtutor tests bench scripts buildtools setup.py

setup: system-deps $(STAMP)
	@# the kernels compiled ahead of time again after one of their sources changed (drumtutor/core/compiled/aot.py)
	@$(PY) scripts/precompile.py --if-stale

system-deps:
	@sh scripts/ensure-system-deps.sh

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	@# numba's kernels compiled once now, not at the app's first start (scripts/precompile.py)
	@$(PY) scripts/precompile.py || echo "note: numba's kernels will compile at the first start instead"
	@touch $(STAMP)

clean:
	rm -rf $(VENV) build *.egg-info

# Coverage-guided fuzzing of every reader (atheris), at low priority: the machine is shared.
# FUZZ_RUNS inputs per reader, at most FUZZ_SECONDS each; counts printed per reader.
FUZZ_RUNS    ?= 100000
FUZZ_SECONDS ?= 3600
fuzz: setup
	@$(PY) -c "import atheris" 2>/dev/null || $(PY) -m pip install -q -e '.[fuzz]' || true
	nice -n 19 $(PY) scripts/fuzz.py --runs $(FUZZ_RUNS) --seconds $(FUZZ_SECONDS)

# The generative motion gate (issue 20; drumtutor/gate/run.py): N seeded (kit, groove) pairs
# from SEED plus every GMD performance (on the default kit and GATE_GMD_KITS generated kits,
# trimmed to GATE_GMD_BARS bars), GATE_JOBS processes at low priority; prints the share of
# clean hand strokes by rule and writes the worst cases to GATE_OUT (default: a temp folder).
SEED          ?= 1
N             ?= 500
GATE_JOBS     ?= 2
GATE_GMD_KITS ?= 3
GATE_GMD_BARS ?= 4
GATE_OUT      ?=
motion-gate: setup
	nice -n 10 $(PY) -m drumtutor.gate --seed $(SEED) --n $(N) --jobs $(GATE_JOBS) --gmd \
		--gmd-kits $(GATE_GMD_KITS) --gmd-bars $(GATE_GMD_BARS) $(if $(GATE_OUT),--out $(GATE_OUT)) \
		$(if $(GATE_JSON),--json $(GATE_JSON))
