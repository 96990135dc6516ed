# Targets are the commands the README names; each one works on a fresh clone.
PYTHON ?= python

.PHONY: install test test-fast lint typecheck format speed drive leaderboards

install:            ## install lkbench and its test tools (editable)
	$(PYTHON) -m pip install -e ".[test,ray]"

test:               ## the test suite (what CI runs)
	$(PYTHON) -m pytest

test-fast:          ## the tests that neither train nor start processes (about a minute)
	$(PYTHON) -m pytest -m "not slow"

lint:               ## ruff: lint and formatting check
	ruff check lkbench tests benchmarks tools
	ruff format --check lkbench tests benchmarks tools

typecheck:          ## mypy on lkbench/ (configured in pyproject.toml)
	mypy

format:             ## ruff: fix what can be fixed, format
	ruff check --fix lkbench tests benchmarks tools
	ruff format lkbench tests benchmarks tools

speed:              ## env speed against highway-env, measured in one process (benchmarks/)
	$(PYTHON) benchmarks/env_speed.py

drive:              ## one episode of the reference driver on the default scenario
	lkbench drive racetrack

leaderboards:       ## regenerate the published leaderboards from the committed records
	lkbench leaderboard --results results --out leaderboards
