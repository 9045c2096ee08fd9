# The README's two commands: `make demo` (the main job) and `make test` (every test).
# Both do the whole set-up first when needed (scripts/setup.sh; seconds when nothing changed).
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
.DEFAULT_GOAL := help
PYTEST_ARGS ?=

.PHONY: help setup test demo lint

help:
	@echo "make demo   run the closed loop in the simulated cabinet, headless"
	@echo "make test   set up if needed, then run every test (each package's and tests/)"
	@echo "make setup  only the set-up (venv, pinned dependencies, colcon build, env.sh)"
	@echo "make lint   ruff over the whole tree"

setup:
	@scripts/setup.sh

test: setup
	@source env.sh && python -m pytest -q $(PYTEST_ARGS)

lint: setup
	@source env.sh && ruff check .

# The Fig. 8 cabinet, headless: prints what happened, writes out/demo/episode.png, .gif and the
# bag. DEMO_ARGS="--gui" shows PyBullet's window where a display exists.
demo: setup
	@source env.sh && paip demo $(DEMO_ARGS)
