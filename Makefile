# The two commands of the README. Both create the virtual environment when it is missing.
VENV    ?= .venv
PYTHON  ?= python3
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.tdex-installed

.PHONY: demo test lint bench-ingest bench-knn bench-byol bench-representations clean system-deps

demo: $(STAMP)
	$(BIN)/tdex demo

test: $(STAMP) system-deps lint
	$(BIN)/python -m pytest --cov=tdex_data --cov=tdex_models --cov=tdex_viz --cov=pipelines --cov-report=term:skip-covered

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

# torchcodec (LeRobot's fast video decoder) needs FFmpeg's shared libraries from Debian; the
# viewer's rendering test needs Mesa's Vulkan drivers (headless Rerun viewer).
system-deps:
	@missing=""; \
	command -v ffmpeg >/dev/null 2>&1 || missing="$$missing ffmpeg"; \
	dpkg-query -W -f='$${Status}' mesa-vulkan-drivers 2>/dev/null | grep -q "install ok installed" || \
	  missing="$$missing mesa-vulkan-drivers"; \
	if [ -n "$$missing" ]; then \
	  echo "installing$$missing (ffmpeg: torchcodec; mesa-vulkan-drivers: the viewer rendering test)"; \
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
