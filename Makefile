# tailmorph — two entry points, both self-contained on a fresh machine.
#   make demo   create .venv, install, run the main job on the shipped data
#   make test   create .venv, install with test extras, run the test suite
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test]'
	touch $(STAMP)

.PHONY: install demo test bench
install: $(STAMP)

demo: $(STAMP)
	$(BIN)/tailmorph demo --out reports

test: $(STAMP)
	$(BIN)/python -m pytest -q tests || { rc=$$?; if [ $$rc -eq 5 ]; then echo "no tests collected: failing"; fi; exit $$rc; }

bench: $(STAMP)
	$(BIN)/python benchmarks/solve_times.py
