# The two commands of the README: `make demo` and `make test`. Each creates .venv when missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint pytest quick clean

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

pytest: $(STAMP)
	$(BIN)/pytest

# The whole suite: lint, type checks, then every test (slow ones included).
test: lint pytest

# Everything but the tests marked slow.
quick: $(STAMP)
	$(BIN)/pytest -m 'not slow' -q

clean:
	rm -rf $(VENV) .mypy_cache .pytest_cache .ruff_cache
