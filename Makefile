# The workspace's two commands, `make demo` and `make test`, and the steps they are made of.
# Each target installs what it needs first (tools/install-deps.sh, idempotent), so both work on a
# bare Debian 12 machine as root. Everything ROS runs with Debian's /usr/bin/python3 first on
# PATH: a pyenv (or any other) python3 earlier on PATH has no rospy.
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)
export PYENV_VERSION := system
# Loopback unless the user says otherwise: ROS 1 has no authentication.
export ROS_HOSTNAME ?= 127.0.0.1
export ROS_IP ?= 127.0.0.1
export PYTHONDONTWRITEBYTECODE := 1

PY      := /usr/bin/python3
WS      := $(CURDIR)
ROSENV  := set +u; source $(WS)/devel/setup.bash; set -u
PKGDIRS := src rosbag_tests
UNIT    := $(shell find $(PKGDIRS) tools -type d -path '*/test/unit' 2>/dev/null | sort)
PYSRC   := conftest.py $(shell find $(PKGDIRS) bench tools -name '*.py' -not -path '*/build/*' 2>/dev/null | sort)
OUT     := $(WS)/out
JOBS    ?= 2

.PHONY: all deps build test test-fresh test-hosts unit lint rostest mutate demo bench docs bags pictures picture clean
all: build

deps:
	@tools/install-deps.sh

# PYTHON_EXECUTABLE is cached by CMake: a build/ configured with another python is redone.
build: deps
	@if [ -f build/CMakeCache.txt ] && ! grep -q '^PYTHON_EXECUTABLE:FILEPATH=$(PY)$$' build/CMakeCache.txt; then rm -rf build devel; fi
	catkin_make --source . --build build -DPYTHON_EXECUTABLE=$(PY) -DCATKIN_ENABLE_TESTING=ON >/dev/null \
	  || catkin_make --source . --build build -DPYTHON_EXECUTABLE=$(PY)

unit: build
	$(ROSENV); mkdir -p build/test_results/unit; \
	  $(PY) -m pytest -q -p no:cacheprovider --junitxml=build/test_results/unit/pytest.xml $(UNIT)

lint: deps
	catkin_lint -W2 --strict --explain --offline $(PKGDIRS)
	$(PY) -m pyflakes $(PYSRC)

# catkin_make run_tests exits 0 even when tests fail: catkin_test_results is the gate; it counts
# a rostest whose launch died before its test node reported (an empty result) as passed:
# tools/check_test_results.py fails on that.
rostest: build
	rm -rf build/test_results/[!u]*
	$(ROSENV); catkin_make --source . --build build -DPYTHON_EXECUTABLE=$(PY) run_tests -j$(JOBS) >build/run_tests.log 2>&1 \
	  || { tail -n 40 build/run_tests.log; exit 1; }
	$(ROSENV); catkin_test_results --verbose build/test_results | tail -n 60; \
	  catkin_test_results build/test_results
	$(PY) tools/check_test_results.py build/test_results

test: lint unit rostest

# Deliberate bugs, one at a time, each against the tests that should catch it (tools/mutate.py's
# list; doc/testing.md has it with the last result): fails when one survives. A few minutes.
mutate: build
	$(ROSENV); $(PY) tools/mutate.py

# `make test` on a bare Debian 12 root (mmdebstrap + chroot; needs root): a package this machine
# has but tools/install-deps.sh does not install fails here. Tests the committed HEAD.
test-fresh:
	tools/test-fresh.sh

# The distributed mode across hosts (needs root): network namespaces as the lab computer and four,
# then eight, robots, each with its own sshd; machines.launch starts every robot's nodes over ssh;
# hosts.test checks the formation, where each node runs, a cut link, a bad link and a wrong
# ROS_IP (tools/test_hosts.py; doc/hosts.md). Results in build/test_results/hosts. A few minutes.
test-hosts: build
	$(PY) tools/test_hosts.py

demo: build
	$(ROSENV); $(PY) tools/demo.py --out $(OUT)

# The benchmarks of bench/run_all.py's plan (those in its BY_HAND are run by hand), one after the
# other: the live ones within 20 minutes (--budget), then the safety filters' 200-start tables on
# the model (about half an hour more): bench/results.md and bench/results.json (the same figures,
# with the date, core count and load); then doc/benchmarks.md and the README's figures from it.
bench: build
	$(ROSENV); $(PY) bench/run_all.py
	$(PY) tools/bench_doc.py

# doc/benchmarks.md and the README's generated figures, again from bench/results.json.
docs:
	$(PY) tools/bench_doc.py

# Re-record the series bags with the real nodes (rosbag_tests/bags), then redraw their pictures.
bags: build
	tools/record_series.sh

pictures: build
	$(ROSENV); for b in rosbag_tests/bags/series*.bag; do rosrun rosbag_tests plot_bag $$b $${b%.bag}.png; done

# rviz's view of a live square.launch (Xvfb + rviz + a screen grab): doc/rviz.png (on the way) and
# doc/rviz_reached.png (the square reached), the pictures of the README and doc/nodes.md.
picture: build
	$(ROSENV); $(PY) tools/rviz_picture.py --out $(WS)/doc

clean:
	rm -rf build devel install out
