# wind_turbine_inspection: set-up, build, test, demo. Everything lands in .build/ (git-ignored).
#   make demo   install what is missing, build, run the simulated inspection headless, write the report
#   make test   install what is missing, build, run every test (pytest, gtest, rostest), print a summary
# Both are idempotent and quick when nothing changed.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

ROOT  := $(CURDIR)
BUILD := $(ROOT)/.build
VENV  := $(BUILD)/venv
PY    := $(VENV)/bin/python
WS    := $(BUILD)/ws
ENV   := $(WS)/devel/env.sh
export WTI_ROOT := $(ROOT)
export WTI_VENV := $(VENV)
export WTI_WS := $(WS)
export WTI_TEST_ARTIFACTS := $(BUILD)/test-artifacts
export WTI_FIXTURES := $(BUILD)/fixtures

.PHONY: help setup apt venv build test demo lint bench bench-mission bench-faults clean distclean

help:
	@echo "make demo    set up, build, run the simulated inspection, write output/latest/"
	@echo "make test    set up, build, run all tests and print one summary line"
	@echo "make lint    catkin_lint, ruff, and a -Wall -Wextra -Werror C++ build"
	@echo "make bench   run the benchmarks, JSON into .build/bench/, summary for docs/benchmarks.md"
	@echo "make bench-mission  whole missions on random scenarios (RUNS=20), success rate and figures"
	@echo "make bench-faults   every fault of docs/reliability.md in a closed-loop mission, table into that file"
	@echo "make setup   only install the Debian packages and the Python venv"
	@echo "make build   only build the catkin workspace in .build/ws"
	@echo "make clean   remove the workspace build (keeps the venv); distclean removes all of .build"

setup: apt venv

apt:
	@bash tools/install-apt tools/apt-packages.txt

venv: $(VENV)/.installed

$(VENV)/.installed: requirements.txt | apt
	@echo "setup: Python venv in $(VENV)"
	/usr/bin/python3 -m venv --system-site-packages $(VENV)
	$(VENV)/bin/pip install --quiet --disable-pip-version-check -r requirements.txt
	@touch $@

build: setup
	@bash tools/build-workspace

test: build
	@bash tools/run-tests

demo: build
	@$(ENV) rosrun wind_turbine_inspection run_demo --out $(ROOT)/output

lint: build
	@bash tools/run-lint

bench: build
	@$(ENV) $(PY) tools/run-benchmarks --out $(BUILD)/bench

RUNS ?= 20
bench-mission: build
	@$(ENV) $(PY) bench/missions.py --out $(BUILD)/bench --runs $(RUNS) --doc docs/benchmarks.md

CASES ?=
bench-faults: build
	@$(ENV) $(PY) bench/faults.py --out $(BUILD)/bench --doc docs/reliability.md $(if $(CASES),--cases $(CASES))

clean:
	rm -rf $(WS) $(BUILD)/lint-ws $(BUILD)/test-artifacts

distclean:
	rm -rf $(BUILD)
