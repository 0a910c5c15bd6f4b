# costbt: `make demo` and `make test` work on a fresh Debian machine with Python 3.11.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(VENV)/bin/pip
STAMP  := $(VENV)/.installed
SUDO   := $(if $(filter 0,$(shell id -u)),,sudo)

.PHONY: demo diagrams test lint typecheck unit test-py310 bench system clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	$(PIP) install --quiet -e '.[test,bench,gui,ros2]'
	touch $(STAMP)

# System packages, installed with apt-get when missing: graphviz's `dot` renders diagrams, its fonts draw
# the paper's symbols, Debian's Chromium runs the web page's browser tests (Playwright drives it).
SYSTEM_PACKAGES := graphviz chromium fonts-dejavu-core fonts-symbola
system:
	@missing=$$(for p in $(SYSTEM_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing system packages: $$missing"; \
	  $(SUDO) apt-get update -qq && $(SUDO) DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	fi

# The paper's cooperative experiment in the simulator (trees/paper/experiment.xml, Fig. 10-13): the
# worker walks in after the robot's first pick and takes the rotor, then gear1, on the phone.
COSTBT := $(VENV)/bin/costbt
demo: $(STAMP) system
	mkdir -p out
	$(COSTBT) validate trees/paper/experiment.xml
	$(COSTBT) run trees/paper/experiment.xml --backend sim --scenario trees/paper/cooperative.scenario.yaml \
	    --trace out/cooperative.trace.jsonl
	$(COSTBT) diagram trees/paper/experiment.xml -o out/experiment.svg
	$(COSTBT) diagram trees/paper/experiment.xml -o out/experiment.tick90.svg \
	    --trace out/cooperative.trace.jsonl --at 90
	$(COSTBT) plot out/cooperative.trace.jsonl -o out/plots --tree trees/paper/experiment.xml
	@echo "out/: cooperative.trace.jsonl (the trace), experiment.svg (the tree), experiment.tick90.svg (the tree at tick 90), plots/*.png"

# The README's diagrams of the paper's trees (a test checks they are current).
diagrams: $(STAMP) system
	docs/diagrams/regen.sh

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

typecheck: $(STAMP)
	$(VENV)/bin/mypy

unit: $(STAMP) system
	$(PY) -m pytest

# ROS 2 Humble (Ubuntu 22.04) ships Python 3.10: the ros2 tests run on it too, in a second venv. The
# interpreter is pyenv's newest 3.10 (installed with `pyenv install` when missing), else a python3.10
# on PATH that runs; PYTHON310=/path/to/python3.10 overrides both.
VENV310  := .venv-py310
STAMP310 := $(VENV310)/.installed
$(STAMP310): pyproject.toml
	@py="$(PYTHON310)"; \
	if [ -z "$$py" ] && command -v pyenv >/dev/null 2>&1; then \
	  v=$$(pyenv latest 3.10 2>/dev/null) || { echo "installing Python 3.10 with pyenv"; pyenv install --skip-existing 3.10 && v=$$(pyenv latest 3.10); }; \
	  py="$$(pyenv root)/versions/$$v/bin/python3.10"; \
	fi; \
	if [ -z "$$py" ] && python3.10 -c pass >/dev/null 2>&1; then py=$$(command -v python3.10); fi; \
	if [ -z "$$py" ] || ! "$$py" -c pass; then \
	  echo "Python 3.10 not found: install pyenv (https://github.com/pyenv/pyenv) or set PYTHON310=/path/to/python3.10"; exit 1; \
	fi; \
	echo "Python 3.10 venv with $$py"; \
	"$$py" -m venv $(VENV310)
	$(VENV310)/bin/pip install --quiet --upgrade pip
	$(VENV310)/bin/pip install --quiet -e '.[test,ros2]'
	touch $(STAMP310)

test-py310: $(STAMP310)
	$(VENV310)/bin/python -m pytest tests/ros2

test: lint typecheck unit test-py310

bench: $(STAMP)
	$(PY) bench/run_bench.py
	$(PY) bench/bench_nodes.py
	$(PY) bench/bench_cost.py
	$(PY) bench/bench_syntax.py
	$(PY) bench/bench_sim.py
	$(PY) bench/bench_sweep.py
	$(PY) bench/bench_ros2.py

clean:
	rm -rf $(VENV) $(VENV310) out build *.egg-info
