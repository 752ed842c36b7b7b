# The two commands of the README. Both create the virtual environment when it is missing.
VENV    ?= .venv
PYTHON  ?= python3
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.tdex-installed

.PHONY: demo test lint bench-ingest bench-knn bench-byol bench-representations bench-sim clean system-deps

demo: $(STAMP)
	$(BIN)/tdex demo

test: $(STAMP) system-deps lint
	$(BIN)/python -m pytest --cov=tdex_data --cov=tdex_models --cov=tdex_viz --cov=tdex_sim --cov=pipelines --cov-report=term:skip-covered

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

bench-ingest: $(STAMP)
	$(BIN)/python benchmarks/ingest.py

bench-knn: $(STAMP)
	$(BIN)/python benchmarks/knn.py

bench-byol: $(STAMP)
	$(BIN)/python benchmarks/byol.py

bench-representations: $(STAMP)
	$(BIN)/python benchmarks/representations.py

bench-sim: $(STAMP)
	$(BIN)/tdex bench sim --out=outputs/bench_sim --overwrite

# torchcodec (LeRobot's fast video decoder) needs FFmpeg's shared libraries from Debian; the
# viewer's rendering test needs Mesa's Vulkan drivers (headless Rerun viewer); the simulator
# renders offscreen through Mesa's EGL (MUJOCO_GL=egl).
system-deps:
	@missing=""; \
	command -v ffmpeg >/dev/null 2>&1 || missing="$$missing ffmpeg"; \
	for package in mesa-vulkan-drivers libegl-mesa0 libgl1-mesa-dri; do \
	  dpkg-query -W -f='$${Status}' $$package 2>/dev/null | grep -q "install ok installed" || \
	    missing="$$missing $$package"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing$$missing (ffmpeg: torchcodec; mesa: viewer rendering test and simulator cameras)"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	fi

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 12) else "tdex needs Python 3.12 (see .python-version); found " + sys.version.split()[0])'
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

clean:
	rm -rf outputs .pytest_cache .mypy_cache .ruff_cache .coverage
