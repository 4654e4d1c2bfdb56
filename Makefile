# Bench Dragon workspace. Two commands do everything on a fresh machine (Python 3.11, cmake, a C compiler):
#   make run    set up, then run the main job on its default configuration
#   make test   set up, then run the whole test suite (parallel workers, one ROS_DOMAIN_ID each)
#   make test-loaded  the same suite while a CPU-bound process keeps one core busy (before each
#               submission: no verdict may depend on the machine being idle)
#   make soak   the minutes-long runs (the 60 s load run at full length)
#   make fuzz   the path fuzz at length (300 paths of up to 10,000 points)
# Set-up is idempotent: pins are reinstalled only when requirements.txt changes, and only the packages
# whose files changed are rebuilt.

SHELL := /bin/bash
PYTHON ?= python3.11
ROOT := $(CURDIR)
VENV := $(ROOT)/.venv
VPY := $(VENV)/bin/python
REQ_STAMP := $(VENV)/.requirements.stamp
STAMP_DIR := $(ROOT)/build/.stamps
PACKAGES := dragon_msgs dragon_ros dragon_kinematics dragon_collision dragon_planner dragon_recorder \
  dragon_report dragon_bringup dragon_viewer dragon_client
PKG_STAMPS := $(PACKAGES:%=$(STAMP_DIR)/%)
RUN := $(ROOT)/scripts/ros_env.sh
ROS2_RUN := $(ROOT)/scripts/ros2_run
PYTEST_ARGS ?=
RUN_ARGS ?=

# DDS must not multicast off this machine unless the user opened discovery on purpose (an empty
# value counts as unset: rmw would read it as its default, which multicasts).
ifeq ($(strip $(ROS_AUTOMATIC_DISCOVERY_RANGE)),)
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
endif
# The wheels are their own CMake prefix; colcon and CMake find them through these.
BUILD_ENV := VIRTUAL_ENV=$(VENV) PATH=$(VENV)/bin:$$PATH AMENT_PREFIX_PATH=$(VENV) CMAKE_PREFIX_PATH=$(VENV)

.PHONY: setup browser run test test-loaded soak fuzz bench lint freeze clean distclean help
.DELETE_ON_ERROR:

ENV_CACHE := $(ROOT)/build/dragon_env.bash
LAUNCHER := $(VENV)/bin/dragon_answer

setup: $(PKG_STAMPS) $(ENV_CACHE) $(LAUNCHER)  ## .venv with the pinned requirements, then colcon build into install/ (only what changed)

$(REQ_STAMP): requirements.txt
	@$(PYTHON) -c 'import sys; assert sys.version_info[:2] == (3, 11), "Python 3.11 is required, found " + sys.version' \
	  || { echo "set PYTHON=/path/to/python3.11"; exit 1; }
	@test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	@touch $(VENV)/COLCON_IGNORE
	@echo "setup: installing the pinned dependencies into .venv"
	$(VPY) -m pip install --disable-pip-version-check --no-input -q -r requirements.txt
	@touch $@

.SECONDEXPANSION:
$(STAMP_DIR)/%: $(REQ_STAMP) colcon.meta $$(shell find src/$$* -not -path '*/__pycache__*' -not -name '*.pyc')
	@echo "setup: building $*"
	@mkdir -p $(STAMP_DIR)
	@# From scratch: colcon's install copies files, so a module deleted from the source would
	@# stay importable from install/ (and hide a missing import from every test here).
	@rm -rf install/$* build/$*
	$(BUILD_ENV) $(VPY) -m colcon --log-base log build --base-paths src --packages-select $* \
	  --event-handlers console_cohesion- status- summary+ 2>&1 | grep -v "doesn't contain any 'local_setup" ; \
	  test $${PIPESTATUS[0]} -eq 0
	@# Byte-compiled now: the environment may forbid writing bytecode (PYTHONDONTWRITEBYTECODE),
	@# and then every run would compile the package's modules again (docs/performance.md).
	@if [ -d install/$*/lib/python3.11/site-packages ]; then \
	  $(VPY) -m compileall -q install/$*/lib/python3.11/site-packages >/dev/null; fi
	@touch $@

# A package is built after the workspace packages its package.xml depends on (colcon refuses to
# build one whose dependency is not in install/ yet); order-only, so a change in a dependency does
# not rebuild its dependents.
workspace_deps = $(filter $(PACKAGES),$(shell sed -n 's:.*<[a-z_]*depend>\(dragon_[a-z_]*\)</.*:\1:p' src/$(1)/package.xml))
$(foreach p,$(PACKAGES),$(eval $(STAMP_DIR)/$(p): | $(patsubst %,$(STAMP_DIR)/%,$(call workspace_deps,$(p)))))

# Every ament_python package's setup.py calls scripts/ament_package_setup.py: a change there
# rebuilds them (not dragon_msgs, an ament_cmake package).
$(filter-out $(STAMP_DIR)/dragon_msgs,$(PKG_STAMPS)): scripts/ament_package_setup.py

# What install/setup.bash and the venv's wheel bootstrapper would set, for scripts/setup.bash to
# apply without running them (scripts/write_env_cache.sh); after every build.
$(ENV_CACHE): $(PKG_STAMPS) $(REQ_STAMP) scripts/write_env_cache.sh
	@scripts/write_env_cache.sh

# `dragon_answer qN` on the venv's PATH: scripts/ros2_run dragon_report dragon_answer.
$(LAUNCHER): $(REQ_STAMP) Makefile
	@printf '#!/usr/bin/env bash\n# Written by make setup: %s\nexec %q dragon_report dragon_answer "$$@"\n' \
	  'dragon_answer in the workspace environment (scripts/ros2_run).' '$(ROS2_RUN)' > $@
	@chmod +x $@

# The browser test drives Debian's Chromium headless (selenium): installed here when missing; if
# apt-get cannot get it, the test skips and says why.
browser:  ## install headless Chromium for the browser test (apt-get; the test skips without it)
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || { \
	  echo "setup: installing chromium and chromium-driver for the browser test"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium \
	   chromium-driver) >/dev/null 2>&1 || echo "setup: could not install chromium; the browser test will skip"; }

run: setup  ## the main job: graph up, coil-in to the first contact, bag, services, report in runs/<UTC time>/ (RUN_ARGS='...')
	$(ROS2_RUN) dragon_bringup dragon_main_job $(RUN_ARGS)

# The linters run first, in one process without workers: flake8 forks a process pool, and a fork
# of an xdist worker whose earlier tests left DDS threads running can crash (seen: a segfault in
# the forked child, then the pool waited for it forever). No linter selected (exit 5) is fine.
test: setup browser  ## the whole suite: linters, then pytest -n 4 (PYTEST_ARGS='...'; what CI runs)
	@$(RUN) python -m pytest -n 0 -m 'linter' $(PYTEST_ARGS); lint=$$?; \
	  if [ $$lint -eq 5 ]; then lint=0; fi; \
	  $(RUN) python -m pytest -m 'not soak and not linter' $(PYTEST_ARGS); rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "make test: pytest collected no tests: that is a failure here"; exit 1; fi; \
	  if [ $$rc -eq 0 ]; then rc=$$lint; fi; exit $$rc

# The load is pinned to core 0 for the whole suite and always ended (trap), whatever the suite does.
test-loaded: setup  ## the suite with one core kept busy (no verdict may depend on an idle machine)
	@taskset -c 0 $(VPY) -c 'while True: pass' & load=$$!; \
	  trap 'kill $$load 2>/dev/null; wait $$load 2>/dev/null' EXIT INT TERM; \
	  echo "make test-loaded: CPU load pid $$load pinned to core 0"; \
	  $(MAKE) --no-print-directory test PYTEST_ARGS='$(PYTEST_ARGS)'

fuzz: setup  ## the path fuzz at length: 300 paths of up to 10,000 points against the node
	@DRAGON_FUZZ=1 $(RUN) python -m pytest -n 0 tests/test_reliability_fuzz.py -k every_path_is_answered $(PYTEST_ARGS)

soak: setup  ## the minutes-long runs (the load run at full length)
	@DRAGON_SOAK=1 $(RUN) python -m pytest -m 'soak or load' $(PYTEST_ARGS)

# Every benchmark, each judged by ratios to yardsticks timed in the same run (docs/performance.md);
# tests/ on PYTHONPATH for the helpers and references some of them share with the tests.
bench: setup  ## speed targets as same-run ratios (benchmarks/); non-zero exit on a miss
	@failed=""; for b in benchmarks/bench_*.py; do echo "== $$b"; \
	  PYTHONPATH=$(ROOT)/tests$${PYTHONPATH:+:$$PYTHONPATH} $(RUN) python $$b || failed="$$failed $$b"; done; \
	  if [ -n "$$failed" ]; then echo "make bench: targets missed in:$$failed"; exit 1; fi

lint: setup  ## flake8 and pep257 on every package, the tests, benchmarks and scripts
	$(RUN) python -m pytest -n 0 -m linter

freeze:  ## write requirements.txt.new from the venv, to review
	$(VPY) scripts/freeze_requirements.py > requirements.txt.new && echo "review requirements.txt.new"

clean:  ## remove build/, install/ and log/
	rm -rf build install log

distclean: clean  ## clean, and remove .venv/
	rm -rf $(VENV)

# One line per target: the "## " comment on its rule line.
help:  ## this list
	@echo "usage: make [TARGET] [RUN_ARGS='...'] [PYTEST_ARGS='...']   (no TARGET: setup)"
	@grep -E '^[a-z][a-z-]*:.*## ' $(firstword $(MAKEFILE_LIST)) | \
	  sed -E 's/^([a-z-]+):.*## (.*)$$/  \1\t\2/' | expand -t 16
