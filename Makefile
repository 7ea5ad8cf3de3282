# uwarm_manip developer entry points. `make demo` and `make test` create .venv when it is missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
CORE_SOURCES := $(wildcard uwarm_manip/model/core/src/*.cpp uwarm_manip/model/core/src/*.hpp uwarm_manip/model/core/include/uwarm_manip/*.hpp)
BUILD_INFO := $(PY) uwarm_manip/model/build_info.py
CODEC_INFO := $(PY) uwarm_manip/ros/codec/build_info.py
SANITIZE_ARMS ?= 300

.PHONY: demo test bench bags paper clean venv sanitize browser workspace-build workspace-smoke workspace-test test-py312

venv: $(STAMP)

$(STAMP): requirements.txt requirements-test.txt requirements-build.txt setup.py uwarm_manip/model/build_info.py $(CORE_SOURCES)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt -r requirements-test.txt -r requirements-build.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	# The editable install (PEP 660, pyproject.toml) writes the console scripts into .venv/bin;
	# setup.cfg's lib/uwarm_manip (where `ros2 run` looks) applies to colcon builds only.
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/uwarm-manip demo --out out

test: $(STAMP) browser
	# UWARM_NO_SKIPS=1: every test dependency is installed here, so a skip is a failure (conftest.py)
	UWARM_NO_SKIPS=1 $(PY) -m pytest -q test
	$(MAKE) workspace-smoke

# The package in a ROS 2 workspace: colcon (requirements-workspace.txt, into .venv: colcon tests
# with its own Python) builds a copy of the tracked files in build/workspace, and `colcon test`
# runs tests against what it built (test/conftest.py). CI runs a subset (workspace-smoke, about
# 2 minutes beside the full suite above); workspace-test runs the whole suite there.
WORKSPACE := build/workspace
COLCON := env -u PYTHONPATH $(abspath $(VENV))/bin/colcon
SMOKE_TESTS := test/test_package_xml.py test/test_setup_py.py test/test_cli_evaluate.py \
    test/test_node_subprocess.py test/test_model_compiled.py
workspace-build: $(STAMP)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements-workspace.txt
	rm -rf $(WORKSPACE) && mkdir -p $(WORKSPACE)/src/uwarm_manip
	git ls-files -z | tar --null -T - -cf - | tar -xf - -C $(WORKSPACE)/src/uwarm_manip
	cd $(WORKSPACE) && $(COLCON) build

workspace-smoke: workspace-build
	cd $(WORKSPACE) && $(COLCON) test --pytest-args $(SMOKE_TESTS) && $(COLCON) test-result --verbose

workspace-test: workspace-build browser
	cd $(WORKSPACE) && $(COLCON) test && $(COLCON) test-result --verbose

# The package on Python 3.12 (ROS 2 Jazzy's on Ubuntu 24.04): the same pins from PyPI (every one
# has a cp312 wheel) into build/venv312, the package installed into it (non-editable), and the
# tests run against that install (PYTHONPATH: test/conftest.py). PY312_TESTS= for all of them.
PYTHON312 ?= python3.12
VENV312 := build/venv312
PY312_TESTS ?= $(SMOKE_TESTS) test/test_node.py test/test_bag_replay.py
test-py312:
	test -x $(VENV312)/bin/python || $(PYTHON312) -m venv $(VENV312)
	$(VENV312)/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt -r requirements-test.txt -r requirements-build.txt
	$(VENV312)/bin/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation --force-reinstall .
	PYTHONPATH=$$($(VENV312)/bin/python -c 'import sysconfig; print(sysconfig.get_path("purelib"))') \
	    $(VENV312)/bin/python -m pytest -q $(or $(PY312_TESTS),test)

# Debian's Chromium for the headless-browser check of `review`'s report.html (test_review.py).
CHROMIUM := /usr/bin/chromium
browser:
	test -x $(CHROMIUM) || (apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y chromium)

# The core's C++ sources and the stress driver (random arms, singular poses, batches over 1 and 2
# threads) under AddressSanitizer and UBSan; any report stops the run with a non-zero status.
sanitize: $(STAMP)
	mkdir -p build/sanitize
	$(CXX) $$($(BUILD_INFO) --cflags) $$($(BUILD_INFO) --sanitize) \
	    uwarm_manip/model/core/examples/stress.cpp $$($(BUILD_INFO) --sources) \
	    -pthread -o build/sanitize/stress
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 build/sanitize/stress $(SANITIZE_ARMS)
	# the compiled JointState decoder (ros/codec) on a fuzz corpus and its mutations
	$(PY) uwarm_manip/ros/codec/fuzz/make_corpus.py build/sanitize/corpus
	$(CXX) $$($(CODEC_INFO) --cflags) $$($(BUILD_INFO) --sanitize) \
	    uwarm_manip/ros/codec/fuzz/fuzz_joint_states.cpp uwarm_manip/ros/codec/joint_states.cpp \
	    $$($(CODEC_INFO) --libs) -o build/sanitize/fuzz_joint_states
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 build/sanitize/fuzz_joint_states build/sanitize/corpus/*.cdr

bench: $(STAMP)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements-bench.txt
	$(PY) bench/bench_model.py
	$(PY) bench/bench_capability.py
	$(PY) bench/bench_wake.py
	$(PY) bench/bench_node.py
	$(PY) bench/bench_replay.py
	$(PY) bench/bench_review.py

bags: $(STAMP)
	$(PY) scripts/make_bags.py

paper: $(STAMP)
	$(VENV)/bin/uwarm-manip paper --out docs/figures
	$(VENV)/bin/uwarm-manip demo --real --out out/real
	cp out/real/alpha5_hinsdale2023_traj003-1.png out/real/alpha5_hinsdale2023_traj003-1_vehicle.png docs/figures/

clean:
	rm -rf out build *.egg-info .pytest_cache
