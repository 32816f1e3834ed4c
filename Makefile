# lincov: the two commands a fresh machine needs are `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
TSTAMP := $(VENV)/.installed-test
VSTAMP := $(VENV)/.installed-validation

.PHONY: demo test bench validate lint clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(TSTAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test,bench,studies]'
	touch $@ $(STAMP)

$(VSTAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[validation]'
	touch $@ $(STAMP)

demo: $(STAMP)
	$(BIN)/lincov run examples/shuttle/mission.yaml -o out

test: $(TSTAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest

bench: $(TSTAMP)
	$(BIN)/python benchmarks/run.py

# cross-check against Orekit (validation/README.md); needs a JDK (java 11+), about a minute
validate: $(VSTAMP)
	mkdir -p out
	$(BIN)/python validation/orekit_crosscheck.py --markdown out/validation.md

clean:
	rm -rf $(VENV) out build *.egg-info
