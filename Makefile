# uwarm_manip developer entry points. `make demo` and `make test` create .venv when it is missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
CORE_SOURCES := $(wildcard uwarm_manip/model/core/src/*.cpp uwarm_manip/model/core/src/*.hpp uwarm_manip/model/core/include/uwarm_manip/*.hpp)

.PHONY: demo test bench bags paper clean venv

venv: $(STAMP)

$(STAMP): requirements.txt requirements-test.txt requirements-build.txt setup.py uwarm_manip/model/build_info.py $(CORE_SOURCES)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt -r requirements-test.txt -r requirements-build.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	# setup.cfg puts console scripts in lib/uwarm_manip (where `ros2 run` looks); link them into bin.
	# (A PEP 660 editable install, used once pyproject.toml exists, writes them to bin itself.)
	for s in $(VENV)/lib/uwarm_manip/*; do [ ! -e "$$s" ] || ln -sf "$$(realpath $$s)" $(VENV)/bin/; done
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/uwarm-manip demo --out out

test: $(STAMP)
	$(PY) -m pytest -q test

bench: $(STAMP)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements-bench.txt
	$(PY) bench/bench_model.py
	$(PY) bench/bench_wake.py
	$(PY) bench/bench_node.py
	$(PY) bench/bench_replay.py

bags: $(STAMP)
	$(PY) scripts/make_bags.py

paper: $(STAMP)
	$(VENV)/bin/uwarm-manip paper --out docs/figures

clean:
	rm -rf out build *.egg-info .pytest_cache
