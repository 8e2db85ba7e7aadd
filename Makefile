# The two commands of the README: `make demo` and `make test`. Each creates .venv when missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint pytest quick clean browser

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/multihier demo

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks scripts
	$(BIN)/ruff format --check src tests benchmarks scripts
	$(BIN)/mypy

# The browser test drives Debian's chromium (never a browser downloaded by a test tool).
# Installed here when missing and the machine allows it; otherwise that one test is skipped
# and says how to install it.
CHROMIUM ?= /usr/bin/chromium
browser:
	@test -x $(CHROMIUM) || scripts/install-chromium.sh

pytest: $(STAMP) browser
	$(BIN)/pytest

# The whole suite: lint, type checks, then every test (slow ones included).
test: lint pytest

# Everything but the tests marked slow.
quick: $(STAMP)
	$(BIN)/pytest -m 'not slow' -q

clean:
	rm -rf $(VENV) .mypy_cache .pytest_cache .ruff_cache
