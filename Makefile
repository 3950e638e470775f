# hybrid_sa: one-command setup, simulation, tests and benchmarks on Debian 12/13.
# Every target is idempotent; `make setup` on a ready machine only checks and returns.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
ROOT := $(CURDIR)
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python3
WS := $(ROOT)/.ws

APT_PACKAGES := ros-core ros-environment rosbash catkin ros-message-generation ros-message-runtime \
  python3-rostest librostest-dev python3-rosbag python3-tf2-ros python3-tf2-msgs python3-message-filters \
  $(foreach m,std geometry sensor nav visualization,python3-$(m)-msgs lib$(m)-msgs-dev ros-$(m)-msgs) \
  python3-std-srvs libstd-srvs-dev ros-std-srvs \
  python3-numpy python3-scipy python3-matplotlib python3-yaml python3-apriltag \
  python3-venv python3-pip cmake g++ rviz xvfb libgl1-mesa-dri python3-pil python3-pandas

# The environment every ROS command here runs in: the built workspace, the venv's python first,
# src/ after devel on PYTHONPATH (docs/setup.md).
# A ROS_MASTER_URI the user set is kept; otherwise each command gets its own master on a free
# loopback port (catkin's profile would point it at 11311 and join any roscore already there).
USER_MASTER_URI := $(ROS_MASTER_URI)
export USER_MASTER_URI
ROS_ENV := set +u; source $(WS)/devel/setup.bash; \
  export PATH=$(VENV)/bin:$$PATH ROS_HOSTNAME=$${ROS_HOSTNAME:-$${ROS_IP:-localhost}} PYTHONPATH=$$PYTHONPATH:$(ROOT)/src; \
  export ROS_MASTER_URI=$${USER_MASTER_URI:-http://localhost:$$($(PY) -c 'import socket; s = socket.socket(); \
    s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')}; echo "ROS master: $$ROS_MASTER_URI"

.PHONY: lint format setup apt venv sweep-setup build link params sim test unit rostest install-check bench experiments engine-check publish docs docs-check drift-check sweep-test screenshot reliability reliability-args fresh-check clean
setup: apt venv build

apt:
	@bash $(ROOT)/tools/apt_install.sh $(WS)/apt.log $(APT_PACKAGES)

venv: $(VENV)/.installed
$(VENV)/.installed: requirements.txt
	@start=$$SECONDS; echo "venv: installing requirements.txt into $(VENV)"; \
	  [ -x $(PY) ] || /usr/bin/python3 -m venv --system-site-packages $(VENV); \
	  $(PY) -m pip install -q --disable-pip-version-check -r requirements.txt; \
	  touch $@; echo "venv: ready in $$((SECONDS - start)) s"

# Ray for `run_experiments sweep` (requirements-sweep.txt): not part of `make setup`, so `make sim` does not wait for it.
# SALib and Optuna (requirements-gsa.txt) with --no-deps: their declared numpy/pandas would replace Debian's.
sweep-setup: setup $(VENV)/.installed-sweep
$(VENV)/.installed-sweep: requirements-sweep.txt requirements-gsa.txt $(VENV)/.installed
	@start=$$SECONDS; echo "sweep-setup: installing requirements-sweep.txt and requirements-gsa.txt into $(VENV)"; \
	  $(PY) -m pip install -q --disable-pip-version-check -r requirements-sweep.txt; \
	  $(PY) -m pip install -q --disable-pip-version-check --no-deps -r requirements-gsa.txt; \
	  $(PY) -c 'import numpy, SALib, optuna; assert numpy.__file__.startswith("/usr/lib/python3/"), numpy.__file__' \
	    || { echo "sweep-setup: numpy is not Debian's any more" >&2; exit 1; }; \
	  touch $@; echo "sweep-setup: ready in $$((SECONDS - start)) s"

# .ws/src/hybrid_sa holds one symlink per top-level entry of the repo (not one link to the repo root:
# that would put .ws inside its own package, and rosrun's `find -L` would loop and find every
# executable several times).
build: link $(WS)/.built
link:
	@[ ! -L $(WS)/src/hybrid_sa ] || rm $(WS)/src/hybrid_sa
	@mkdir -p $(WS)/src/hybrid_sa
	@for f in $(ROOT)/*; do ln -sfn "$$f" $(WS)/src/hybrid_sa/; done
	@find $(WS)/src/hybrid_sa -maxdepth 1 -xtype l -delete
$(WS)/.built: $(VENV)/.installed CMakeLists.txt package.xml setup.py $(wildcard msg/*.msg srv/*.srv scripts/* test/rostest/*/*.test)
	@start=$$SECONDS; echo "build: catkin_make in $(WS) (log: $(WS)/build.log)"; \
	  cd $(WS) && flock $(WS)/.lock catkin_make -DPYTHON_EXECUTABLE=$(PY) -DPython_EXECUTABLE=$(PY) \
	    -DCATKIN_ENABLE_TESTING=ON > $(WS)/build.log 2>&1 || { tail -40 $(WS)/build.log; exit 1; }; \
	  touch $@; echo "build: done in $$((SECONDS - start)) s"

# One default headless trial; its outcome and bag are printed, its data and bag land in results/.
# Non-zero when the trial could not run (scripts/run_sim: roslaunch alone exits 0 whatever happened).
sim: setup
	@$(ROS_ENV); rosrun hybrid_sa run_sim record:=true results:=$(ROOT)/results $(ARGS)

unit: setup
	@$(ROS_ENV); cd $(ROOT) && python3 -m pytest test/unit -q -p no:cacheprovider -n auto

rostest: setup sweep-setup
	@$(ROS_ENV); bash test/run_rostests.sh

# catkin_make install into a temporary workspace and one trial from that install space alone.
install-check: setup
	@bash $(ROOT)/test/install_check.sh

# ruff's lint and format checks (ruff.toml) and the layer contract (.importlinter); make test runs them first.
lint: venv
	@cd $(ROOT) && $(VENV)/bin/ruff check . && $(VENV)/bin/ruff format --check . && \
	  PYTHONPATH=$(ROOT)/src $(VENV)/bin/lint-imports --config .importlinter --no-cache | tail -1

# Rewrites the tree as ruff formats it, then applies the fixable lint rules (imports sorted).
format: venv
	@cd $(ROOT) && $(VENV)/bin/ruff format . && $(VENV)/bin/ruff check --fix .

# Unit tests, every rostest, then the install check; pytest's summary line is printed last. Non-zero
# if anything failed.
test: setup sweep-setup
	@$(ROS_ENV); cd $(ROOT) && bash test/run_all.sh

bench: setup
	@$(ROS_ENV); cd $(ROOT) && python3 test/bench/run.py

# The fault matrix (issue 13): the fault rostests and those asserting the message faults, then
# docs/results/reliability/cases.json and docs/reliability.md from what they measured. Non-zero if any test fails or any case was unsafe.
reliability: setup
	rm -f $(WS)/faults.jsonl
	$(ROS_ENV); cd $(ROOT) && HYBRID_SA_FAULTS_OUT=$(WS)/faults.jsonl bash test/run_rostests.sh \
	  faults_lockstep.test faults_freerun.test faults_live.test bad_config.test user_worlds.test ca_blend.test sc.test ur_control.test ur_control_freerun.test myo.test \
	  && python3 tools/reliability.py $(WS)/faults.jsonl docs/results/reliability/cases.json

# Only the launch-argument and command-line cases again (seconds); the fault rostests' rows as last measured.
reliability-args: setup sweep-setup
	$(ROS_ENV); cd $(ROOT) && python3 tools/reliability.py --keep-faults docs/results/reliability/cases.json

experiments: setup sweep-setup
	@$(ROS_ENV); rosrun hybrid_sa run_experiments $(ARGS)

# The engines' equality (docs/experiments.md "Two engines"): the sample suite config/experiments/engine_sample.yaml on the
# graph and in-process, rows and per-tick series compared; non-zero on any difference. CI runs it.
engine-check: setup
	@$(ROS_ENV); cd $(ROOT) && python3 -m hybrid_sa.campaigns.engine_check $(ARGS)

# The nodes' config/<node>.yaml from their schemas (hybrid_sa.protocol.param_schema: each key's default, unit and
# meaning are declared there once); test/unit/test_param_schema.py fails when a shipped file differs.
params: venv
	@cd $(ROOT) && PYTHONPATH=$(ROOT)/src $(PY) -m hybrid_sa.protocol.config_yaml

# Published results (docs/results/, docs/experiments.md "Published results"): `make publish NAME=thesis` copies
# results/thesis/ there (FROM=another results root); `make docs` regenerates every generated block of
# README.md and docs/*.md from docs/results/; `make docs-check` (make test) fails on a stale block or a
# result-shaped number outside one; `make drift-check` (CI) reruns config/experiments/drift.yaml's sample
# and compares it with the published rows.
FROM ?= $(ROOT)/results
publish: setup
	@$(ROS_ENV); cd $(ROOT) && python3 -m hybrid_sa.campaigns.publish collect $(FROM)/$(NAME)

docs: setup
	@$(ROS_ENV); cd $(ROOT) && python3 -m hybrid_sa.campaigns.publish docs

docs-check: setup
	@$(ROS_ENV); cd $(ROOT) && python3 -m hybrid_sa.campaigns.publish docs --check

drift-check: setup
	@$(ROS_ENV); cd $(ROOT) && python3 -m hybrid_sa.campaigns.publish drift $(ARGS)

# Sweeps on Ray end to end (test/rostest/campaigns/sweep_ray.test, about 1 min; part of `make test` too): local
# pool and a two-node loopback cluster give the same rows, a rerun resumes, Ctrl-C leaves nothing running.
sweep-test: sweep-setup
	@$(ROS_ENV); cd $(ROOT) && bash test/run_rostests.sh sweep_ray.test

# rviz under Xvfb replays the shipped bag and writes docs/rviz.png.
screenshot: setup
	@$(ROS_ENV); cd $(ROOT) && rosrun hybrid_sa screenshot_rviz docs/rviz.png

# The two commands on brand-new minimal Debian roots (root and mmdebstrap needed; see docs/setup.md).
# PUBLISH=1: the run writes docs/results/fresh_check/summary.json, passed or not (docs/setup.md's table; make docs).
fresh-check:
	HYBRID_SA_FRESH_PUBLISH=$(PUBLISH) bash $(ROOT)/tools/fresh_check.sh $(RELEASES)

clean:
	rm -rf $(WS) $(VENV)
