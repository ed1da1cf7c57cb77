# Two commands do everything on a fresh machine (Python 3.11 with venv):
#   make demo   set up, then run the main job (the simulated P1+2 task over Cyclone DDS)
#   make test   set up, then run the whole test suite
VENV    ?= .venv
PYTHON  ?= python3
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed

.PHONY: demo test test-long test-beyond test-two-hosts test-surface test-bad-network netbench test-jazzy fuzz faults test-faults bench setup clean

$(STAMP): requirements.txt requirements-test.txt setup.py
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements-test.txt
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

setup: $(STAMP)

# launch exits 1 when the run ended outside the thesis's tolerances (a finding the summary
# shows, README "The thesis's experiments"), 2 or more on a broken setup: only the latter fails.
demo: $(STAMP)
	$(VENV)/bin/prehensile-push launch --scenario config/scenarios/p12_to_minus45.yaml --backend dds --results results/demo.json --plot results/demo.png; \
	rc=$$?; [ $$rc -le 1 ] || exit $$rc; [ $$rc -eq 0 ] || echo "demo: ran, but outside the thesis's 2 mm / 1° (see results/demo.json)"

test: $(STAMP)
	$(PY) -m pytest -q

# The system split over two hosts made of network namespaces (launch --netns), once per
# discovery mode; needs root (skipped, saying why, without). Left out of `make test` (setup.cfg).
test-two-hosts: $(STAMP)
	$(PY) -m pytest -q -s -m two_hosts test/integration/test_two_hosts.py test/integration/test_exposure.py

# Beyond the thesis (issue 14): primitives G and GS, P1 on an unknown tilted table, a sequence S → P1+2, a closed-loop
# lockstep run each (minutes); left out of `make test` (setup.cfg) to keep it near 15 minutes.
test-beyond: $(STAMP)
	$(PY) -m pytest -q -s -m "beyond and not surface_sweep" test/integration/test_gravity.py test/integration/test_gravity_slide.py test/integration/test_unknown_surface.py test/integration/test_sequences.py test/integration/test_p2_towards_zero.py

# The unknown surface (issue 14) on tables tilted ±10° about either horizontal axis, a closed-loop
# lockstep run each (about a minute quiet); `make test` runs one tilted case.
test-surface: $(STAMP)
	$(PY) -m pytest -q -s -m surface_sweep test/integration/test_unknown_surface.py

# A bad network between the two hosts (loss, bandwidth caps, a 2 s partition mid-pivot; root,
# skipped, saying why, without) and delay on the in-process transport, asserted on outcomes
# (test/integration/test_bad_network.py, marker bad_network, left out of `make test`); then
# `make netbench` measures every case and writes results/netbench.json (README "Two machines").
test-bad-network: $(STAMP)
	$(PY) -m pytest -q -s -m bad_network test/integration/test_bad_network.py

netbench: $(STAMP)
	$(VENV)/bin/prehensile-push netbench --json results/netbench.json

# The fuzz tests of the CDR decoders and the bag reader, long (HYPOTHESIS_PROFILE=long in
# test/conftest.py: 20 000 examples per property, no deadline); `make test` runs them quick.
FUZZ_TESTS := test/ros/test_fuzz_cdr.py test/bags/test_fuzz_bags.py
fuzz: $(STAMP)
	HYPOTHESIS_PROFILE=long $(PY) -m pytest -q -p no:cacheprovider $(FUZZ_TESTS)

# The fault matrix: kill -9 and respawn each process mid-task over DDS, 3 trials each (estimation,
# a pivot, a slide in turn; about 1 min of wall time per trial on 2 quiet cores). Then the hostile
# rows: a peer process writes malformed, non-finite, mis-stamped, mis-framed or flooding samples
# to the nodes' topics mid-pivot (README "Hostile input from another process").
faults: $(STAMP)
	$(VENV)/bin/prehensile-push faults --trials 3 --json results/faults.json --log-dir results/faults_logs
	$(VENV)/bin/prehensile-push faults --hostile --trials 3 --json results/faults_hostile.json --log-dir results/faults_logs

# The second seeds, materials and cases of the closed-loop claims `make test` checks once
# (marker long: both seeds of each thesis experiment, PLA against wood, the perturbation, two
# arms, μ 0.15 and 0.35, more kills); about 15 minutes of lockstep, left out of `make test`.
test-long: $(STAMP)
	$(PY) -m pytest -q -m long

# The recorder's fault rows asserted (kill -9 + respawn; a full tmpfs as root): two closed-loop
# runs over DDS, left out of `make test` (setup.cfg).
test-faults: $(STAMP)
	$(PY) -m pytest -q -s -m recorder_faults test/integration/test_faults.py

# Tests on real ROS 2 Jazzy (test/jazzy/), then the whole suite again in a sourced Jazzy shell.
# ROS_SETUP: the setup script to source; skipped, saying why, where none is found.
JAZZY_WS ?= /tmp/prehensile_push_jazzy_ws
ROS_SETUP ?= $(firstword $(wildcard /opt/ros-jazzy-src/env.bash /opt/ros/jazzy/setup.bash))
ifeq ($(strip $(wildcard $(ROS_SETUP))),)
test-jazzy:
	@echo "test-jazzy: SKIPPED: no ROS 2 Jazzy found (ROS_SETUP='$(ROS_SETUP)'); build one with"
	@echo "  ../shared/tools/ros2-jazzy/build.sh, or set ROS_SETUP=/opt/ros/jazzy/setup.bash"
else
test-jazzy: $(STAMP)
	bash -c 'source $(ROS_SETUP) >/dev/null && if [ -n "$$VIRTUAL_ENV" ]; then \
	  python -m pip install -q -r requirements-ros.txt; \
	  else python3 -c "import filterpy, pybullet, rosbags, cyclonedds" || { echo "install \
	  requirements-ros.txt into the Python that runs ROS first (README)"; exit 1; }; fi'
	PREHENSILE_PUSH_JAZZY_TESTS=1 ROS_SETUP=$(ROS_SETUP) $(PY) -m pytest -q -s test/jazzy
	bash -c 'source $(ROS_SETUP) >/dev/null && $(CURDIR)/$(PY) -m pytest -q -p no:cacheprovider'
	# colcon test, as a ROS user runs it: ROS's own Python (numpy 1.26), a clean clone of HEAD
	rm -rf $(JAZZY_WS) && mkdir -p $(JAZZY_WS)/src && git clone -q . $(JAZZY_WS)/src/prehensile_push
	bash -c 'source $(ROS_SETUP) >/dev/null && cd $(JAZZY_WS) && \
	  if [ -n "$$VIRTUAL_ENV" ]; then python -m pip install -q "hypothesis>=6.100" "pytest>=7" "websockets>=12"; fi && \
	  colcon build --packages-select prehensile_push && \
	  colcon test --packages-select prehensile_push --event-handlers console_direct- && \
	  colcon test-result --verbose'
endif

bench: $(STAMP)
	$(VENV)/bin/prehensile-push bench transport

clean:
	rm -rf $(VENV) results .pytest_cache
