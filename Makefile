# The two entry points of the README: `make repro` (the main job) and `make test`.
# The interpreter the venv is made from, unless PYTHON is given: the system's CPython 3.11
# where it can make a venv with sqlite3 (DVC needs it), else the first python3.11 or python3
# on PATH, probed only when a recipe needs it. A distribution's build is optimised (PGO, LTO)
# where a default pyenv build is not, and scikit-learn's work per tree and DVC's per stage are
# pure Python (docs/SPEED.md).
ifeq ($(origin PYTHON),undefined)
PYTHON = $(or $(shell /usr/bin/python3.11 -c 'import ensurepip, sqlite3' 2>/dev/null && echo /usr/bin/python3.11),$(shell command -v python3.11 || command -v python3))
endif
VENV := .venv
BIN := $(VENV)/bin
STAMP := .make
# uv resolves and installs from PyPI as pip does, in less time (docs/SPEED.md).
# --compile-bytecode, as pip does by default: where PYTHONDONTWRITEBYTECODE is set (CI
# machines, containers) Python would otherwise compile numpy, scipy, sklearn and the rest
# again in every stage process.
UV_VERSION := 0.13.14

.PHONY: setup dev repro tiny paper test lint clean

# The package and its pinned dependencies: all that the pipeline runs.
$(STAMP)/installed: pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check uv==$(UV_VERSION)
	$(BIN)/uv pip install --quiet --compile-bytecode --python $(BIN)/python -e .
	@mkdir -p $(STAMP) && touch $@

setup: $(STAMP)/installed

# The dev tools (pytest, ruff, pandas) are an extra that `make repro` does not install: where
# pandas is installed, pyarrow and scikit-learn import it in every stage process (docs/SPEED.md).
$(STAMP)/dev: $(STAMP)/installed
	$(BIN)/uv pip install --quiet --compile-bytecode --python $(BIN)/python -e '.[dev]'
	@touch $@

dev: $(STAMP)/dev

# Ray (MEANSEND_EXECUTOR=ray, docs/CLUSTER.md) is an extra: the tests need it, `make repro` does not.
$(STAMP)/ray: $(STAMP)/dev
	$(BIN)/uv pip install --quiet --compile-bytecode --python $(BIN)/python -e '.[dev,ray]'
	@touch $@

# The whole pipeline on the default profile (params.yaml is composed from conf/ and committed).
repro: setup
	$(BIN)/meansend params --check
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/dvc repro

# The whole pipeline on the tiny profile, as an experiment. Like any `dvc exp run`, it leaves the
# experiment in the workspace (params.yaml, the locks, data/, reports/): README, Experiments.
tiny: setup
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/dvc exp run -S profile=tiny

# The paper's scale (conf/profile/paper.yaml), as an experiment: reports/paper/ (RUN.md there).
paper: setup
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/dvc exp run -S profile=paper

test: $(STAMP)/ray
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/python -m pytest -q

lint: $(STAMP)/dev
	$(BIN)/ruff check .

clean:
	rm -rf $(STAMP)
