# auv-adrc: two commands set everything up -- `make demo` and `make test`.
# Every process started from here stays on this machine (LOCALHOST discovery) and uses Fast DDS.
SHELL := /bin/bash
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
TF2_STAMP := $(VENV)/.tf2-stamp
PACKAGES := auv_msgs_py auv_model auv_adrc_controller auv_bringup_scripts
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export RMW_IMPLEMENTATION := rmw_fastrtps_cpp
# ROS logs go inside the tree, not into ~/.ros
export ROS_LOG_DIR ?= $(CURDIR)/.venv/ros_log
PYTEST := $(BIN)/python -m pytest

.PHONY: venv tf2 test test-faults test-compose lint demo bench soak clean clean-cache help
help:
	@echo "make demo   - set up .venv (first run only) and run the demo"
	@echo "make test   - set up .venv (first run only) and run the test suite"
	@echo "make test-faults - fault, two-host and bad-input tests (serial, ~3 min)"
	@echo "make test-compose - the tests whose bringup runs the shipped vehicle, composed (~3 min)"
	@echo "make lint   - the packages' ament lint tests (flake8, pep257; copyright skips: no wheel)"
	@echo "make bench  - run every benchmark and write benchmarks/results/summary.json"
	@echo "make tf2    - generate tf2_msgs into .venv (then the plant publishes /tf); part of venv"

venv: $(STAMP) $(TF2_STAMP)

# Re-installs only when the pinned requirements or a package's metadata change.
$(STAMP): requirements.txt $(foreach p,$(PACKAGES),$(p)/setup.py $(p)/package.xml)
	@test -x $(BIN)/python || { echo "creating $(VENV) with $(PYTHON)"; $(PYTHON) -m venv $(VENV); }
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip install --quiet --no-deps $(foreach p,$(PACKAGES),-e ./$(p))
	@touch $(STAMP)

# tf2_msgs is not among the Jazzy wheels on PyPI: generate it with the rosidl generators that are
# (tools/tf2_msgs, ~3 min). Needs cmake and a C/C++ compiler; without them it says so and the
# plant runs without /tf. The stamp records the outcome either way, so a failure is not retried
# on every make (`make tf2` after `rm .venv/.tf2-stamp` retries).
tf2: $(TF2_STAMP)

$(TF2_STAMP): $(STAMP) tools/tf2_msgs/CMakeLists.txt tools/tf2_msgs/package.xml tools/tf2_msgs/requirements.txt tools/tf2_msgs/msg/TFMessage.msg
	@if ! command -v cmake >/dev/null || ! command -v c++ >/dev/null; then \
	  echo "tf2: cmake or a C++ compiler is missing: tf2_msgs not generated, no /tf" | tee $@; \
	else \
	  $(BIN)/python -m pip install --quiet -r tools/tf2_msgs/requirements.txt && \
	  rm -rf $(VENV)/build/tf2_msgs && mkdir -p $(VENV)/build/tf2_msgs && \
	  cd $(VENV)/build/tf2_msgs && \
	  PATH=$(CURDIR)/$(BIN):$$PATH AMENT_PREFIX_PATH=$(CURDIR)/$(VENV) CMAKE_PREFIX_PATH=$(CURDIR)/$(VENV) \
	    cmake $(CURDIR)/tools/tf2_msgs -DCMAKE_INSTALL_PREFIX=$(CURDIR)/$(VENV) \
	    -DPython3_EXECUTABLE=$(CURDIR)/$(BIN)/python -DBUILD_TESTING=OFF > build.log 2>&1 && \
	  PATH=$(CURDIR)/$(BIN):$$PATH $(MAKE) -j2 install >> build.log 2>&1 && \
	  cd $(CURDIR) && echo "tf2: tf2_msgs generated into $(VENV)" | tee $@ || \
	  { cd $(CURDIR); echo "tf2: generating tf2_msgs failed (see $(VENV)/build/tf2_msgs/build.log): no /tf" | tee $@; }; \
	fi

# The suite on two workers; pytest's exit code 5 (no test ran) fails the target.
test: $(STAMP) $(TF2_STAMP)
	$(PYTEST) -n 2 --ignore=tests/e2e

# Fault, two-host (network namespaces) and bad-input tests, serial: they time failsafe and
# cmd_timeout in real time. The two-host test needs root and iproute2 and skips with the reason
# otherwise.
test-faults: $(STAMP)
	$(PYTEST) tests/e2e -p no:cacheprovider -rs

# The tests whose `auv bringup` runs the shipped vehicle without choosing a mode, again with
# composed vehicles (AUV_COMPOSE=1; tests/support/modes.py): two vehicles and the live view. The
# other tests start their nodes themselves, pick the mode explicitly (test_lockstep,
# test_faults_composed, the composed bringup test) or signal one node's process (skipped composed).
test-compose: $(STAMP) $(TF2_STAMP)
	AUV_COMPOSE=1 $(PYTEST) -p no:cacheprovider -rs \
	  tests/integration/test_bringup_real.py::test_two_vehicles_each_follow_their_own_setpoint \
	  tests/integration/test_foxglove_live.py

# The four packages' ament lint tests (test/test_flake8.py, test_pep257.py, test_copyright.py),
# as `colcon test` runs them; their config is each package's setup.cfg [flake8].
lint: $(STAMP)
	$(PYTEST) $(foreach p,$(PACKAGES),$(p)/test) -q

demo: $(STAMP) $(TF2_STAMP)
	$(BIN)/python -m auv_bringup_scripts.demo

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

# 30 min of one vehicle under bringup + recorder: memory and latency drift (not part of bench).
soak: $(STAMP)
	$(BIN)/python benchmarks/load.py --vehicles 1 --duration 1800 --out benchmarks/results/soak.json

clean-cache:
	find $(PACKAGES) \( -name '*.nbi' -o -name '*.nbc' \) -print -delete

clean: clean-cache
	rm -rf $(VENV) .pytest_cache .hypothesis
