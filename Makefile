# Task runner: every check CI runs is one target here; `.ci/run` creates the venv and calls `make ci`.
#
#   make install test     set up (the train, test and export extras, CPU torch) and run the full suite
#   make test-fast        the fast subset (-m "not slow"): under a minute with a warm numba cache
#   make ci               format-check, lint, types, imports, structure, test, then the docs site (fresh
#                         venv), the notebook and video extras, the wheel installed in a fresh
#                         venv, and the zoo, torch-free core, Python 3.10/3.13, Ray and RLlib jobs
#
# PYTHON is the interpreter of the venv to use (default: the `python` on PATH, e.g. an activated
# venv); `make PYTHON=.venv/bin/python test` runs with another one.

PYTHON ?= python
# the interpreter as an absolute path (the types and imports targets run in another folder)
PY := $(shell $(PYTHON) -c 'import sys; print(sys.executable)')
CONSTRAINTS := -c constraints-cpu.txt
PYTEST_ARGS ?= -q
# an installed copy of the package: mypy and import-linter cannot follow the editable install's
# mapping of the top-level folders envs/, agents/, ... into frictiongym.*
SITE := build/site
# the torch-free job: a venv with only the test extra, and the test files of the core
# (simulator, scenario, envs, core agents, evaluation without figures); the other tests of those
# files that need torch, SB3 or matplotlib skip there
CORE_VENV := .venv-core
CORE_TESTS := tests/test_analytic.py tests/test_batched.py tests/test_convergence.py tests/test_energy.py \
	tests/test_envs.py tests/test_kernel_vector.py tests/test_params.py tests/test_properties.py \
	tests/test_scenario.py tests/test_determinism.py tests/test_adversarial.py \
	tests/test_agents.py tests/test_optimum.py tests/test_core_install.py tests/test_simulate_cli.py \
	tests/test_cli_robustness.py tests/test_eval.py tests/test_numba_cache.py tests/test_process_safety.py \
	tests/test_peer_gymnasium.py
RLLIB_VENV := .venv-rllib
DOCS_VENV := .venv-docs
DIST := build/dist
OTHER_PYTHONS := 3.10 3.13
PYTHONS_TESTS := tests/test_envs.py tests/test_scenario.py tests/test_kernel_vector.py tests/test_energy.py \
	tests/test_agents.py tests/test_params.py tests/test_analytic.py

.PHONY: install format-check lint types imports structure site test test-fast test-core test-ray test-rllib test-zoo docs \
	test-extras wheel-install test-pythons ci

install:
	$(PY) -m pip install -q $(CONSTRAINTS) -e ".[train,test,export]"

format-check:
	$(PY) -m ruff format --check .

lint:
	$(PY) -m ruff check .

site:
	rm -rf $(SITE)
	mkdir -p build
	$(PY) -m pip install -q --no-deps --no-compile --no-build-isolation --target $(SITE) . >build/site.log 2>&1 \
		|| (cat build/site.log; exit 1)

types: site
	cd $(SITE) && $(PY) -m mypy --config-file $(CURDIR)/pyproject.toml --cache-dir $(CURDIR)/.mypy_cache -p frictiongym

imports: site
	cd $(SITE) && PYTHONPATH=. $(PY) -c 'import sys; from importlinter.cli import lint_imports_command; sys.exit(lint_imports_command())' \
		--config $(CURDIR)/pyproject.toml

# small pieces, types on, no import circle, no duplicate (issue 23): functions over 80 lines (numba
# kernels over 120), ignore_errors in the mypy config, import circles (function-local imports
# included), pylint's duplicate-code; see the docstring of .ci/check_structure.py
structure:
	$(PY) .ci/check_structure.py .

test:
	$(PY) -m pytest $(PYTEST_ARGS)

test-fast:
	$(PY) -m pytest $(PYTEST_ARGS) -m "not slow"

# a fresh venv without the train extra (no torch, SB3 or matplotlib)
test-core:
	rm -rf $(CORE_VENV)
	$(PY) -m venv $(CORE_VENV)
	$(CORE_VENV)/bin/python -m pip install -q $(CONSTRAINTS) -e ".[test]"
	! $(CORE_VENV)/bin/python -c 'import torch' 2>/dev/null
	$(CORE_VENV)/bin/python -m pytest $(PYTEST_ARGS) $(CORE_TESTS)

# the documentation site as README builds it: a fresh venv, `pip install -e ".[docs]"`, then
# `mkdocs build --strict` (a warning is an error) into site/; the build may write nothing else
# in the clone (bytecode caches aside)
docs:
	rm -rf $(DOCS_VENV) site
	$(PY) -m venv $(DOCS_VENV)
	$(DOCS_VENV)/bin/python -m pip install -q --upgrade pip
	$(DOCS_VENV)/bin/python -m pip install -q $(CONSTRAINTS) -e ".[docs]"
	touch $(DOCS_VENV)/stamp
	. $(DOCS_VENV)/bin/activate && python -m mkdocs build --strict
	@test -f site/index.html
	@written=$$(find . \( -path ./.git -o -path './.venv*' -o -path ./site -o -name __pycache__ \) -prune \
		-o -type f -newer $(DOCS_VENV)/stamp -print); \
		if [ -n "$$written" ]; then echo "the docs build wrote outside site/: $$written"; exit 1; fi

# models made by rl-baselines3-zoo: the zoo extra, then the loading tests on a real zoo run folder
test-zoo:
	$(PY) -m pip install -q $(CONSTRAINTS) -e ".[zoo]"
	$(PY) -m pytest $(PYTEST_ARGS) tests/test_model_sources.py

# sweeps on Ray: the ray extra into the same venv, then the tiny sweeps (2 trials of 2048 frames
# on embedded Ray, and a 2-sample Optuna search under ASHA)
test-ray:
	$(PY) -m pip install -q $(CONSTRAINTS) -e ".[ray]"
	$(PY) -m pytest $(PYTEST_ARGS) -m ray tests/test_sweep.py

# RLlib in a venv of its own: ray[rllib] 2.61 pins gymnasium==1.2.2 (the main venv has 1.4);
# torch is pinned to the CPU build of constraints-cpu.txt (an unpinned torch pulls CUDA)
test-rllib:
	rm -rf $(RLLIB_VENV)
	$(PY) -m venv $(RLLIB_VENV)
	$(RLLIB_VENV)/bin/python -m pip install -q --upgrade pip
	$(RLLIB_VENV)/bin/python -m pip install -q $(CONSTRAINTS) -e ".[rllib,test]" "gymnasium==1.2.2"
	$(RLLIB_VENV)/bin/python -m pytest $(PYTEST_ARGS) tests/test_rllib.py tests/test_envs.py tests/test_scenario.py

# the extras the docs and examples use, in the main venv: the notebook extra (the tutorial
# notebook executed on a tiny budget) and the video extra (RecordVideo), then their tests (the
# example scripts already ran in `make test`)
test-extras:
	$(PY) -m pip install -q $(CONSTRAINTS) -e ".[notebook,video]"
	$(PY) -m pytest $(PYTEST_ARGS) tests/test_examples.py -k "notebook or video"

# the package as users get it: the sdist, the wheel built from it, the wheel installed with its
# dependencies (the train extra) into a fresh venv outside the clone, and there the smallest
# end-to-end compare (a tiny budget, one baseline), run from a folder without the sources (the
# build backend is this venv's setuptools, as in tests/test_packaging.py)
wheel-install:
	rm -rf $(DIST)
	mkdir -p build
	$(PY) -m build --no-isolation --skip-dependency-check --outdir $(DIST) . >build/dist.log 2>&1 || (cat build/dist.log; exit 1)
	@ls $(DIST)/frictiongym-*.tar.gz $(DIST)/frictiongym-*-py3-none-any.whl
	tmp=$$(mktemp -d) && trap 'rm -rf "$$tmp"' EXIT && \
		$(PY) -m venv $$tmp/venv && \
		$$tmp/venv/bin/python -m pip install -q --upgrade pip && \
		$$tmp/venv/bin/python -m pip install -q $(CONSTRAINTS) "$$(ls $(CURDIR)/$(DIST)/frictiongym-*.whl)[train]" && \
		cd $$tmp && env -u FRICTIONGYM_CACHE_DIR XDG_CACHE_HOME=$$tmp/xdg venv/bin/frictiongym compare --quick \
			--agents best-constant --timesteps 1024 --n-envs 4 --out $$tmp/runs --name smoke && \
		test -s $$tmp/runs/smoke/report.md && ls $$tmp/runs/smoke/eval/figures/time_*.png >/dev/null && \
		ls $$tmp/xdg/frictiongym/tuning/*.json >/dev/null

# the core tests (without the train extra) on the oldest and newest Python the package declares,
# where those interpreters are installed (on PATH, or as pyenv versions that are not selected)
test-pythons:
	@for v in $(OTHER_PYTHONS); do \
		py=""; for c in python$$v $${PYENV_ROOT:-$$HOME/.pyenv}/versions/$$v*/bin/python$$v; do \
			if $$c -c pass >/dev/null 2>&1; then py=$$c; break; fi; done; \
		if [ -z "$$py" ]; then echo "Python $$v not installed: skipped"; continue; fi; \
		echo "core tests on $$($$py --version)"; \
		rm -rf .venv-py$$v && $$py -m venv .venv-py$$v && \
		.venv-py$$v/bin/python -m pip install -q --upgrade pip && \
		.venv-py$$v/bin/python -m pip install -q $(CONSTRAINTS) -e ".[test]" && \
		.venv-py$$v/bin/python -m pytest $(PYTEST_ARGS) -m "not slow" $(PYTHONS_TESTS) || exit 1; \
	done

ci: format-check lint types imports structure test docs test-extras wheel-install test-zoo test-core test-pythons test-ray test-rllib
