# tailmorph — two entry points, both self-contained on a fresh machine.
#   make demo   create .venv, install, run the main job on the shipped data
#   make test   create .venv, install with test extras, run the test suite
#   make package-data  copy notebooks/ and data/specimens/ into the package (make demo/test do it first)
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test]'
	touch $(STAMP)

.PHONY: install package-data demo test bench
install: $(STAMP)

# Copy notebooks/*.ipynb and data/specimens/*.xlsx into the package (tailmorph/notebooks, tailmorph/data/specimens):
# the installed package reads only those copies. Commit the copies with their sources.
package-data: $(STAMP)
	$(BIN)/python tools/sync_package_data.py

demo: package-data
	$(BIN)/tailmorph demo --out reports

# TEST_WORKERS processes share the test files (pytest-xdist; a file's tests stay in one process,
# so its module fixtures are built once; files in collection order, the slow ones first: tests/conftest.py).
# TEST_WORKERS=0 runs them in this process.
TEST_WORKERS ?= 2
test: package-data
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile --no-loadscope-reorder tests || { rc=$$?; if [ $$rc -eq 5 ]; then echo "no tests collected: failing"; fi; exit $$rc; }

# The solve-time table of today's defaults (benchmarks/README.md, "Today's tables"): 10 targets,
# uniform and variable n = 1-6, about 65-70 min on 2 shared cores. The other scripts: benchmarks/README.md.
bench: $(STAMP)
	$(BIN)/python benchmarks/solve_times.py
