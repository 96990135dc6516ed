# Targets are the commands the README names; each one works on a fresh clone.
PYTHON ?= python

.PHONY: install test lint format bench drive leaderboards

install:            ## install lkbench and its test tools (editable)
	$(PYTHON) -m pip install -e ".[test,ray]"

test:               ## the test suite (what CI runs)
	$(PYTHON) -m pytest

lint:               ## ruff: lint and formatting check
	ruff check lkbench tests benchmarks
	ruff format --check lkbench tests benchmarks

format:             ## ruff: fix what can be fixed, format
	ruff check --fix lkbench tests benchmarks
	ruff format lkbench tests benchmarks

bench:              ## env speed against highway-env, measured in one process
	$(PYTHON) benchmarks/env_speed.py

drive:              ## one episode of the reference driver on the default scenario
	lkbench drive racetrack

leaderboards:       ## regenerate the published leaderboards from the committed records
	lkbench leaderboard --results results --out leaderboards
