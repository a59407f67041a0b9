# Two commands set everything up: `make demo` and `make test`.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
# RLlib pins gymnasium 1.2.2, so it gets its own venv (make test-rllib); torch is always pinned
# to the local CPU build and installed before anything that depends on it.
TORCH        ?= torch==2.13.0
RLLIB_VENV   ?= .venv-rllib
RLLIB_PY     := $(RLLIB_VENV)/bin/python
RLLIB_STAMP  := $(RLLIB_VENV)/.installed

.PHONY: demo test lint bench clean test-rllib

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q "$(TORCH)"
	$(PY) -m pip install -q -e ".[dev,rl,viz,nl]"
	$(VENV)/bin/hltl warmup  # compile the numba kernels into the cache: the first plan is quick
	touch $(STAMP)

$(RLLIB_STAMP): pyproject.toml
	test -x $(RLLIB_PY) || $(PYTHON) -m venv $(RLLIB_VENV)
	$(RLLIB_PY) -m pip install -q --upgrade pip
	$(RLLIB_PY) -m pip install -q "$(TORCH)"
	$(RLLIB_PY) -m pip install -q -e ".[rllib,viz,rl]" "pytest>=8"
	touch $(RLLIB_STAMP)

demo: $(STAMP)  ## run the offline demo on the shipped specs and map
	$(VENV)/bin/hltl demo

LINTED := hltl_env tests scripts tests_rllib

lint: $(STAMP)  ## ruff, mypy and the layer contracts (lint-imports)
	$(VENV)/bin/ruff check $(LINTED)
	$(VENV)/bin/mypy
	$(VENV)/bin/lint-imports

test: $(STAMP)  ## run the whole test suite
	$(PY) -m pytest
	$(MAKE) test-rllib

test-rllib: $(RLLIB_STAMP)  ## RLlib smoke test, in its own venv (gymnasium 1.2.2)
	$(RLLIB_PY) -m pytest tests_rllib -p no:cacheprovider

bench: $(STAMP)
	for s in scripts/bench_*.py; do $(PY) $$s || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .mypy_cache .import_linter_cache .hypothesis
	rm -rf $(RLLIB_VENV)
