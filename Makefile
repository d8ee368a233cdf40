# The two commands a newcomer needs: `make studio` and `make test` (see README).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: studio test test-fast bench lint format system-deps venv

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test,ray]'
	touch $(STAMP)

venv: $(STAMP)

system-deps:
	bash scripts/install-system-deps.sh

studio: venv
	$(VENV)/bin/roombots studio

test: lint system-deps
	$(PY) -m pytest -q

# The unit tests only: no slow solves or assemblies, no browser.
test-fast: venv
	$(PY) -m pytest -q -m "not slow and not browser"

bench: venv
	$(PY) bench/run_all.py

lint: venv
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(VENV)/bin/pyright --threads

format: venv
	$(PY) -m ruff format .
	$(PY) -m ruff check --fix .
