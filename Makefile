# Bootstrap and the two main commands.  `make demo` runs the full grasp demo (records a bag),
# `make test` runs lint + the whole test suite.  Both create .venv on first use.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
# DDS never leaves this machine; every process gets its own domain id (see soft_gripper_ros/sim/domain.py).
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export RMW_IMPLEMENTATION := rmw_fastrtps_cpp

.PHONY: venv demo test lint calibrate bench reference-bags clean

$(STAMP): requirements-ros.txt requirements.txt requirements-dev.txt setup.py setup.cfg package.xml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check --upgrade pip
	$(PY) -m pip install -q --disable-pip-version-check -r requirements-ros.txt -r requirements.txt -r requirements-dev.txt
	$(PY) -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/soft-gripper demo $(DEMO_ARGS)

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(PY) -m pytest -n 2 --dist loadscope $(PYTEST_ARGS)

calibrate: $(STAMP)
	$(VENV)/bin/soft-gripper calibrate

bench: $(STAMP)
	$(PY) bench/bench_plant.py
	$(PY) bench/bench_lockstep.py
	$(PY) bench/bench_bag.py
	$(PY) bench/contact_sensitivity.py --jobs 2

# Re-record bags/<sequence>/ (after a model or calibration change; the replay tests use them).
reference-bags: $(STAMP)
	for s in response_time_test sphere_grasp_load_test; do \
	  rm -rf out/ref_$$s bags/$$s && \
	  $(VENV)/bin/soft-gripper demo --sequence $$s --out out/ref_$$s && \
	  mkdir -p bags && cp -r out/ref_$$s/bag bags/$$s && cp out/ref_$$s/summary.json bags/$$s/ && cp out/ref_$$s/demo.png bags/$$s/plot.png; \
	done
	for s in stiffen_and_hold; do \
	  rm -rf out/ref_varstiff_$$s bags/varstiff/$$s && \
	  $(VENV)/bin/soft-gripper demo --gripper varstiff --sequence $$s --out out/ref_varstiff_$$s && \
	  mkdir -p bags/varstiff && cp -r out/ref_varstiff_$$s/bag bags/varstiff/$$s && \
	  cp out/ref_varstiff_$$s/summary.json out/ref_varstiff_$$s/params.yaml bags/varstiff/$$s/; \
	done
	$(PY) scripts/record_cavity_bag.py
	rm -rf out/ref_dea bags/dea/cube_grasp && \
	  $(VENV)/bin/soft-gripper demo --gripper dea --one-process --sequence cube_grasp --seed 5 --out out/ref_dea && \
	  mkdir -p bags/dea && cp -r out/ref_dea/bag bags/dea/cube_grasp && \
	  cp out/ref_dea/summary.json out/ref_dea/params.yaml bags/dea/cube_grasp/

clean:
	rm -rf $(VENV) build install log *.egg-info
