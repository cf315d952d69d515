# astrocpg: `make demo` runs the main job, `make test` runs every test.
# Each target creates the virtual environment it needs.
VENV   := .venv
BIN    := $(VENV)/bin
OUT    ?= results

.PHONY: demo test setup oracles ros bench clean

$(BIN)/astrocpg: pyproject.toml
	"$$(bash scripts/python_for_venv.sh)" -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[test]"
	@touch $@

setup: $(BIN)/astrocpg

## The main job: the walking robot (the paper's Fig. 5 protocol), in-process, no ROS.
demo: setup
	MUJOCO_GL=egl $(BIN)/astrocpg walk --out $(OUT)/walk

## Every test, oracle comparisons and the ROS tests included.
test: setup oracles ros
	MUJOCO_GL=egl bash scripts/with_roscore.sh $(BIN)/python -m pytest

## Reference simulators, each in its own virtual environment (.venv-oracles/).
oracles:
	bash scripts/setup_oracles.sh

## ROS 1 from Debian's packages, linked into the project's virtual environment.
ros: setup
	bash scripts/setup_ros.sh $(VENV)

bench: setup oracles
	$(BIN)/python benchmarks/emulator.py

clean:
	rm -rf $(VENV) .venv-oracles build src/*.egg-info
