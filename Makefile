# The two commands of a fresh clone: `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.stamp-install
OUT    ?= out

CHROMIUM ?= /usr/bin/chromium

.PHONY: install kernels browser demo test bench lint clean

install: $(STAMP) kernels

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[all,test]"
	touch $(STAMP)

# numba kernels compiled ahead of time (numba.pycc, mecanum/_aot.py), so that a plan, a
# one-shot run and a CSV's formatting load no numba: the time law's, the dynamic RK4's and
# the shortest-repr formatter's. Each is rebuilt only when its source changed (the module
# records its source hash); a build that cannot compile says so and never fails make.
kernels: $(STAMP)
	$(BIN)/python -m mecanum.planning._topp_build --if-stale
	$(BIN)/python -m mecanum.simulate._kernels_build --if-stale
	$(BIN)/python -m mecanum.io._shortest_build --if-stale

# The report and explorer tests drive a real browser: Debian's Chromium, through Playwright.
browser: $(CHROMIUM)

$(CHROMIUM):
	@if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
	$$SUDO apt-get install -y --no-install-recommends chromium \
	  || ($$SUDO apt-get update && $$SUDO apt-get install -y --no-install-recommends chromium)

demo: install
	$(BIN)/mecanum demo --out $(OUT) --force

test: install browser
	$(BIN)/ruff check src tests bench
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -n auto --dist loadgroup

bench: install
	$(BIN)/python -m bench --out docs/performance.md

lint: install
	$(BIN)/ruff check src tests bench
	$(BIN)/ruff format --check src tests bench

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .ruff_cache .hypothesis
