# Two entry points for a fresh machine with only Python and make:
#   make demo   create .venv, install headway, reproduce the paper's figures into figures/
#   make test   create .venv if needed, install the test extras, run the test suite
#   make docs   install the docs extra, build the documentation site into docs/_build/html
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.installed-docs

.PHONY: demo test docs install clean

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
	$(BIN)/python -m pytest

$(DOCS_STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -e ".[docs]"
	touch $(DOCS_STAMP)

# every tutorial and figure is run (several minutes); HEADWAY_DOCS_FAST=1 skips the slow figures
docs: $(DOCS_STAMP)
	$(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html

clean:
	rm -rf $(VENV) figures build dist src/*.egg-info
	rm -rf docs/_build docs/generated docs/auto_tutorials docs/auto_gallery docs/sg_execution_times.rst
