# Quick start: `make demo` and `make test` each work on a fresh machine with Python 3.11 and make.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out/demo

.PHONY: demo test test-fast lint docs docs-check bench install clean reproduce reproduce-small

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

# the lane to run while working: everything but the tests marked slow (long studies, notebooks, README blocks,
# CLI subprocesses); a few minutes on 2 cores, and it still imports and exercises every module
test-fast: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q -m "not slow" --durations=10

lint: $(STAMP)
	$(BIN)/ruff check .

DOCS_STAMP := $(VENV)/.installed-docs

$(DOCS_STAMP): pyproject.toml | $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test,docs]"
	touch $(DOCS_STAMP)

# the documentation site, warnings as errors -> site/ (its JavaScript vendored from the npm registry into .cache/vendor
# first, once: the site reads nothing from the network)
docs: $(DOCS_STAMP)
	$(BIN)/python docs/vendor_js.py
	$(BIN)/python -m mkdocs build --strict --site-dir site

# the built site/ in a real browser with the network blocked (docs/check_site.py): every page must render its
# mathematics, images, internal links and tables (a canary site with planted faults first, so that the check cannot
# pass blind; five pages must exist: home, a concept, the API landing page, a notebook, the report); screenshots ->
# site/_check/. The browser is Debian's chromium, driven over its DevTools pipe by the standard library: no
# chromedriver, no selenium/playwright (and no browser download of theirs), so the only thing installed is the
# chromium package, here when it is missing.
CHROMIUM ?= chromium
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
docs-check: $(DOCS_STAMP)
	@command -v $(CHROMIUM) >/dev/null || { $(SUDO) apt-get update -q && \
		$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium; }
	$(BIN)/python docs/check_site.py site --chromium $(CHROMIUM)

# the thesis's chapters 7-9 at full settings, resumable (REPRO_FLAGS=--small for the CI size) -> out/reproduction
# (--compare: every row of the committed report must be there, and a full run's numbers must equal its to 1e-6)
reproduce: $(STAMP)
	$(BIN)/hbjax reproduce --out out/reproduction --compare docs/reproduction $(REPRO_FLAGS)

# every study at the CI size (a few minutes), its independent checks and every row of the committed report
reproduce-small: $(STAMP)
	$(BIN)/hbjax reproduce --small --out out/reproduction-small --compare docs/reproduction

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_duffing.py

clean:
	rm -rf $(VENV) out site *.egg-info
