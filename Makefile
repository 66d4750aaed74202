# Both targets bootstrap .venv on a fresh machine (Python 3.10+, pip, a C compiler).
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
OUT    ?= out

.PHONY: reproduce test check derive codegen bench notebooks clean

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -c constraints.txt -e '.[test]'
	touch $@

reproduce: $(VENV)/.installed
	$(BYTECODE)
	$(VENV)/bin/emseat reproduce --out $(OUT)

# The package's bytecode, written even where PYTHONDONTWRITEBYTECODE is set, so that the
# command-line processes the tests and the study start do not compile it again each time;
# the tests run with bytecode writing on (pytest keeps the test modules' own).
BYTECODE = $(PY) -m compileall -q emseat_sym
KEEP_BYTECODE = PYTHONDONTWRITEBYTECODE=

# The whole suite, one pytest-xdist worker per usable core (TEST_WORKERS=0: in this
# process). A test file runs in one worker, so its module fixtures are built once.
TEST_WORKERS ?= auto

test: $(VENV)/.installed
	$(BYTECODE)
	$(KEEP_BYTECODE) $(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadfile

# The fast tier: tests/unit (one file per source module, no compiled loops) and the
# docstring examples, on the same workers.
check: $(VENV)/.installed
	$(BYTECODE)
	$(KEEP_BYTECODE) $(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadfile tests/unit emseat_sym

derive: $(VENV)/.installed
	$(VENV)/bin/emseat derive

codegen: $(VENV)/.installed
	$(VENV)/bin/emseat codegen --out generated

bench: $(VENV)/.installed
	$(VENV)/bin/emseat bench

# Executed copies (.ipynb) and HTML pages of the notebooks, from their percent scripts.
notebooks: $(VENV)/.installed
	$(PY) notebooks/render.py --out $(OUT)/notebooks

clean:
	rm -rf $(OUT) build *.egg-info
