# hybridbalance: build the environment from the lock, run the pipeline, run the tests.
#
#   make            create .venv from environment.lock, install the package, run `snakemake -c2`
#   make test       same environment, then make lint (snakemake --lint, snakefmt --check, ruff check),
#                   pytest (all of tests/), the mutation score of a fixed subset (make mutation-ci),
#                   and the whole pipeline compared with tests/reference (make reproduce-check)
#   make test-fast  pytest without the `slow` and `pipeline` markers, on $(CORES) workers (pytest-xdist)
#   make mutation   mutation testing of the core modules, group by group (mutmut), with the scores
#   make mutation-ci  the fixed subset CI runs (a few minutes), failing below 90 %
#   make lock       regenerate environment.lock from pyproject.toml (needs the package registries)
#   make reference  refresh the committed reference outputs that CI compares against
#   make clean      remove the virtualenvs and caches (never results/ or paper_figures/)
#
# The dependency list lives in pyproject.toml only; environment.lock is derived from it by `make lock`.

SHELL := bash
.SHELLFLAGS := -euo pipefail -c
.DEFAULT_GOAL := all
.DELETE_ON_ERROR:

PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
# Stamp file: the venv is rebuilt only when the lock or the package metadata changes.
INSTALLED := $(VENV)/.installed
CORES ?= 2

# Tools for `make lock` live in their own venv (build/ is ignored by git), so they never enter the
# locked environment. Their versions are hash-locked in requirements/lock-tools.txt.
LOCK_VENV := build/lock-tools
LOCK_BIN := $(LOCK_VENV)/bin
# Extra pip-compile arguments, e.g. `make lock PIP_COMPILE_ARGS=--upgrade` to move every pin to the
# newest release, or `PIP_COMPILE_ARGS="--upgrade-package casadi"` for one package.
PIP_COMPILE_ARGS ?=
# --all-build-deps adds pyproject's [build-system] requires (setuptools, wheel) to the lock, so the
# package installs with --no-build-isolation under --require-hashes. --no-emit-index-url and
# --no-emit-find-links keep this machine's index settings (pip config) out of the committed file.
PIP_COMPILE := CUSTOM_COMPILE_COMMAND="make lock" $(LOCK_BIN)/pip-compile \
	--generate-hashes --extra test --all-build-deps --allow-unsafe --strip-extras \
	--no-emit-index-url --no-emit-find-links --quiet

.PHONY: all venv browser test test-fast lint lock lock-tools reference reproduce-check mutation mutation-ci mutation-group clean

all: $(INSTALLED)
	$(BIN)/snakemake -c$(CORES)

venv: $(INSTALLED)

# A fresh venv every time the lock changes, so packages dropped from the lock do not linger.
# --no-deps: the lock is complete, `pip check` below proves it. The package itself is installed
# editable without build isolation, using the setuptools/wheel pinned in the lock.
$(INSTALLED): environment.lock pyproject.toml
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --require-hashes --no-deps -r environment.lock
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python -m pip check
	touch $@

# The workflow's lints (none waived), its formatting, and the Python linter on every Python tree.
lint: $(INSTALLED)
	$(BIN)/snakemake --lint
	$(BIN)/snakefmt --check Snakefile workflow/
	$(BIN)/ruff check src/ workflow/ tests/ benchmarks/
	$(BIN)/ruff format --check src/ workflow/ tests/ benchmarks/

# pytest exits 5 when it collects no test; that is a failure here, said out loud. pytest keeps
# its assertion-rewritten test modules as bytecode (tests/__pycache__); a PYTHONDONTWRITEBYTECODE
# in the caller's environment (this machine sets it) makes it rewrite all of them in every run,
# 5 of the 10 s each xdist worker spends collecting the fast suite.
define run_pytest
	PYTHONDONTWRITEBYTECODE= $(BIN)/pytest $(1) || { rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "make: pytest collected no tests; failing" >&2; fi; \
	  exit $$rc; }
endef

test: lint browser
	$(call run_pytest,tests/)
	$(MAKE) mutation-ci
	$(MAKE) reproduce-check

# The browser test of the forensic page (tests/test_forensics_pipeline.py) needs headless
# Chromium: Debian's package, installed when absent (as root, or through sudo).
browser:
	@command -v chromium >/dev/null || command -v chromium-browser >/dev/null || \
	  { if [ "$$(id -u)" = 0 ]; then apt-get install -y --no-install-recommends chromium; \
	    else sudo apt-get install -y --no-install-recommends chromium; fi; }

# Mutation testing ([tool.mutmut] in pyproject.toml lists every core module; a bare `mutmut run` runs
# them all against the whole fast suite, hours on 2 cores). The targets run groups of modules, each
# against its own test files (tests/mutation/score.py: GROUPS), in a copy of the tree whose
# [tool.mutmut] is narrowed to the group; each fails below 90 % of its non-equivalent mutants killed.
# Afterwards: cd build/mutation/GROUP && mutmut results / mutmut show NAME.
MUTATION_GROUPS := ci model controllers plants config ingest claims
mutation: $(INSTALLED)
	status=0; for g in $(MUTATION_GROUPS); do $(MAKE) --no-print-directory mutation-group GROUP=$$g || status=1; done; exit $$status

# The fixed subset CI runs: metrics and the reference checker (about 3 min).
mutation-ci: $(INSTALLED)
	$(MAKE) --no-print-directory mutation-group GROUP=ci

mutation-group: $(INSTALLED)
	rm -rf build/mutation/$(GROUP) && mkdir -p build/mutation/$(GROUP)
	cp -r src tests config workflow benchmarks Snakefile README.md build/mutation/$(GROUP)/
	# the tests find the external logs at <checkout>/../shared; the mutated checkout is build/mutants
	mkdir -p build/mutation/$(GROUP)/build
	if [ -d ../shared ]; then ln -s $(abspath ../shared) build/mutation/$(GROUP)/build/shared; fi
	$(BIN)/python tests/mutation/score.py config $(GROUP) pyproject.toml > build/mutation/$(GROUP)/pyproject.toml
	cd build/mutation/$(GROUP) && $(CURDIR)/$(BIN)/mutmut run --max-children $(CORES)
	cd build/mutation/$(GROUP) && $(CURDIR)/$(BIN)/python tests/mutation/score.py score --min 90 \
	  --mutmut $(CURDIR)/$(BIN)/mutmut

# xdist here only: the pipeline tests of `make test` share session fixtures (one cold run of the
# pipeline) that every worker would build again.
test-fast: $(INSTALLED)
	$(call run_pytest,-n $(CORES) -m "not slow and not pipeline" tests/)

lock: $(LOCK_BIN)/pip-compile
	$(PIP_COMPILE) $(PIP_COMPILE_ARGS) --output-file environment.lock pyproject.toml

# Regenerate the tool pins themselves (rarely needed).
lock-tools: $(LOCK_BIN)/pip-compile
	cd requirements && CUSTOM_COMPILE_COMMAND="make lock-tools" ../$(LOCK_BIN)/pip-compile \
	  --generate-hashes --allow-unsafe --strip-extras --no-emit-index-url --no-emit-find-links \
	  --quiet $(PIP_COMPILE_ARGS) --output-file lock-tools.txt lock-tools.in

$(LOCK_BIN)/pip-compile: requirements/lock-tools.txt
	rm -rf $(LOCK_VENV)
	$(PYTHON) -m venv $(LOCK_VENV)
	$(LOCK_BIN)/python -m pip install --quiet --require-hashes --no-deps -r requirements/lock-tools.txt
	touch $@

# The deliberate update of the committed reference outputs (tests/reference/): run the whole
# pipeline, then copy its tables, audit and claims there. Review `git diff tests/reference` before
# committing. Never run by a test.
reference: all
	$(BIN)/python -m hybridbalance.reference update

# The whole pipeline on the committed config, then every table and the claim verdicts compared with
# the committed references (per-column tolerances, timing excluded: hybridbalance.reference). It runs
# in a copy of the working tree (build/reproduce-check: this checkout's code, tests/reference, and
# config/config.yaml as committed), so an edit of the config, or results/ of another configuration,
# never makes `make test` fail: the references belong to the committed configuration.
REPRO := build/reproduce-check
reproduce-check: $(INSTALLED)
	rm -rf $(REPRO) && mkdir -p $(REPRO)
	git ls-files -co --exclude-standard -z | grep -zvE '^(results|paper_figures|build)/' \
	  | xargs -0 cp --parents -t $(REPRO)
	git show HEAD:config/config.yaml > $(REPRO)/config/config.yaml 2>/dev/null \
	  || cp config/config.yaml $(REPRO)/config/config.yaml
	cd $(REPRO) && PYTHONPATH=$(CURDIR)/$(REPRO)/src $(CURDIR)/$(BIN)/snakemake -c$(CORES)
	cd $(REPRO) && PYTHONPATH=$(CURDIR)/$(REPRO)/src $(CURDIR)/$(BIN)/python -m hybridbalance.reference compare

clean:
	rm -rf $(VENV) $(LOCK_VENV) .pytest_cache
	find . -path ./.git -prune -o -type d -name __pycache__ -prune -exec rm -rf {} +
	rm -rf src/*.egg-info
