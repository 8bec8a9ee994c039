# Quick start: `make demo` and `make test` each work on a fresh machine with Python 3.11 and make.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out/demo

.PHONY: demo test lint docs bench install clean reproduce

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/hbjax demo --out $(OUT)

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q --durations=20

lint: $(STAMP)
	$(BIN)/ruff check .

DOCS_STAMP := $(VENV)/.installed-docs

$(DOCS_STAMP): pyproject.toml | $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test,docs]"
	touch $(DOCS_STAMP)

# the documentation site, warnings as errors -> site/
docs: $(DOCS_STAMP)
	$(BIN)/python -m mkdocs build --strict --site-dir site

# the thesis's chapters 7-9 at full settings, resumable (REPRO_FLAGS=--small for the CI size) -> out/reproduction
reproduce: $(STAMP)
	$(BIN)/hbjax reproduce --out out/reproduction $(REPRO_FLAGS)

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_duffing.py

clean:
	rm -rf $(VENV) out site *.egg-info
