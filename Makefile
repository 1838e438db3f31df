# Two entry points for a fresh machine with only Python and make:
#   make demo   create .venv, install headway, reproduce the paper's figures into figures/
#   make test   create .venv if needed, install the test extras, run the test suite in parallel:
#               the fast selection (every module; tests marked slow left out), or every test with
#               HEADWAY_TESTS=all (what .ci/run does) or `make test-all`
#   make docs   install the docs extra, build the documentation site into docs/_build/html
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.installed-docs

# pytest-xdist workers: one per core, at most four (the suite's Dask tests start clusters of their own)
PYTEST_PARALLEL := -n auto --maxprocesses=4
SELECTION := $(if $(filter all,$(HEADWAY_TESTS)),,-m "not slow")

.PHONY: demo test test-all docs install clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip >/dev/null

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -e ".[test]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/headway reproduce all --out figures --force

test: $(STAMP)
	$(BIN)/python -m pytest $(PYTEST_PARALLEL) $(SELECTION)

test-all: $(STAMP)
	$(BIN)/python -m pytest $(PYTEST_PARALLEL)

$(DOCS_STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -e ".[docs]"
	touch $(DOCS_STAMP)

# every tutorial and figure is run (several minutes); HEADWAY_DOCS_FAST=1 skips the slow figures
docs: $(DOCS_STAMP)
	$(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html

clean:
	rm -rf $(VENV) figures build dist src/*.egg-info
	rm -rf docs/_build docs/generated docs/auto_tutorials docs/auto_gallery docs/sg_execution_times.rst
