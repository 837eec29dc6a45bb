# fotools: two commands do all set-up on a fresh machine: `make book` and `make test`.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
HTML   := _build/html

.PHONY: help venv book test check lab bench serve pdf clean

help:
	@echo "make book   build the HTML book into $(HTML), executing every chapter"
	@echo "make test   run the unit tests, doctests, book build and browser tests"
	@echo "make check  the quick tier: unit, doctest, property and JS tests and the JS lint (no book, no browser)"
	@echo "make lab    open JupyterLab on the generated chapter notebooks (SRC=1: the .md sources)"
	@echo "make bench  build the book, then write the benchmark report _build/bench.md"
	@echo "make serve  serve the built book on 127.0.0.1 (builds it if needed)"
	@echo "make pdf    print every chapter to _build/pdf/fotools-book.pdf (LECTURER=1: solutions shown)"

venv: $(STAMP)

$(STAMP): requirements.txt constraints.txt pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "error: $(PYTHON) not found; set PYTHON=/path/to/python3.11"; exit 1; }
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip uninstall --quiet -y fotools 2>/dev/null || true  # the old distribution name
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

book: $(STAMP)
	$(BIN)/python tools/build_book.py

# the pinned npm packages (package-lock.json): the site's loaders, axe-core, ESLint;
# without npm the tests that need them skip and say why
NODE_STAMP := node_modules/.package-lock.json

$(NODE_STAMP): package.json package-lock.json
	npm ci --ignore-scripts --no-audit --no-fund || echo "npm ci failed (or npm is missing): the JS lint and the vendored loaders are not tested"

# two processes (pytest-xdist, whole modules): the fresh runs' chain (book, student zip,
# venv, chapters) starts at once in one, the unit tests run in the other meanwhile; the
# book is built once for both (tests/conftest.py, once_per_run). TEST_JOBS=1: one process.
TEST_JOBS ?= 2
# each target's temporary files in a folder of its own, emptied when it next starts:
# pytest's numbered folders in /tmp would be pruned at the end of a later run, which then
# spends some 20 s deleting make test's venvs (copy_of_build in tests/conftest.py skips it)
PYTEST_TMP := _build/pytest

test: $(STAMP) $(NODE_STAMP)
	@mkdir -p $(PYTEST_TMP)
	$(BIN)/python -m pytest --basetemp=$(PYTEST_TMP)/test $(if $(filter 1,$(TEST_JOBS)),,-n $(TEST_JOBS) --dist loadfile --no-loadscope-reorder)

# the quick tier: everything but the book build, the notebook runs and the browser,
# spread over the cores (pytest-xdist), whole modules to a process so that a module's
# fixture is made once, handed out in conftest's order (the longest first)
check: $(STAMP) $(NODE_STAMP)
	@mkdir -p $(PYTEST_TMP)
	$(BIN)/python -m pytest --basetemp=$(PYTEST_TMP)/check -n auto --dist loadfile --no-loadscope-reorder -m "not book and not browser and not jupyterlab"

# The generated notebooks (what a reader downloads: values filled in, no raw MyST) are
# copied to _build/lab, and copied again only when the book is rebuilt (cp -u), so edits
# made there survive until then. SRC=1 opens the MyST sources in book/ instead (jupytext:
# right-click, Open With, Jupytext Notebook).
LAB := _build/lab

lab: $(STAMP)
ifdef SRC
	$(BIN)/jupyter lab --notebook-dir=book
else
	test -f $(HTML)/book/index.ipynb || $(MAKE) book
	mkdir -p $(LAB)
	cp -u $(HTML)/book/*.ipynb $(LAB)/
	$(BIN)/jupyter lab --notebook-dir=$(LAB)
endif

bench: book
	$(BIN)/python bench/run.py --out _build/bench.md

serve: $(STAMP)
	$(BIN)/python tools/serve.py

pdf: $(STAMP)
	test -f $(HTML)/index.html || $(MAKE) book
	$(BIN)/python tools/pdf.py $(if $(LECTURER),--lecturer,)

clean:
	rm -rf _build .jupyter_cache

.PHONY: student
student: $(STAMP)
	test -f $(HTML)/book/index.ipynb || $(MAKE) book
	$(BIN)/python tools/student.py
