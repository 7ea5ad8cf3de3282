# uwarm_manip developer entry points. `make demo` and `make test` create .venv when it is missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
CORE_SOURCES := $(wildcard uwarm_manip/model/core/src/*.cpp uwarm_manip/model/core/src/*.hpp uwarm_manip/model/core/include/uwarm_manip/*.hpp)
BUILD_INFO := $(PY) uwarm_manip/model/build_info.py
CODEC_INFO := $(PY) uwarm_manip/ros/codec/build_info.py
SANITIZE_ARMS ?= 300

.PHONY: demo test bench bags paper clean venv sanitize browser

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
	$(PY) -m pytest -q test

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
