# The two README commands. Both install what is missing, build in Release, then
# either run the main job (demo) or the whole test suite (test).
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
DEMO_OUT ?= out/demo

# The sanitizer and fuzzing targets (docs/testing.md) build in their own folder with
# clang 14: ASan + UBSan everywhere, libFuzzer coverage, the fuzz targets of tests/fuzz.
SANITIZE_BUILD_DIR ?= build-asan
# The ctest subset under the sanitizers: every test that runs strnav's code (the
# GoogleTest suites, the CLI scripts) except
# - the two that install and package the build (a sanitized install is not what users
#   get, and the outside consumer project is built with the default compiler);
# - the checks of sources and docs that run no strnav code (formatting, wording, data);
# - the closed loops of the Ipopt-based controller (agmpc_nlp*) and the closed-loop, QP
#   and 2D SLAM tests that take 20 s to over 5 min each under ASan (multi-seed sweeps,
#   calibration loops, random Ipopt problems, whole CARMEN logs);
# - the LIO drives (Lio.*, LioMarginal.RunCarries*: a simulated sequence each) and the
#   CLI's whole missions and logs (demo_faults, cli_user_data, cli_eval), minutes each,
#   and cli_errors_and_help (its hundred commands take 7 minutes under ASan: CI's budget).
# The same code runs in the shorter tests that stay (docs/testing.md lists them). The
# sanitizer build leaves out the ROS nodes (STRNAV_BUILD_ROS=OFF): their libraries'
# code runs in the tests that stay, and CI's 45 minutes do not hold a third build of
# them.
SANITIZE_EXCLUDE ?= ^(install_and_consume|debian_package|clang_format_check|history_wording|data_checksums|demo_faults|cli_user_data|cli_eval|cli_errors_and_help)$$|agmpc_nlp|^Tracking\.(SlipModelRemovesTheSlipBias|SteerCalibrationLearnsTheOffsetAndTheWheelbase)$$|^AgmpcNlp\.DualWarmStartGivesTheSameOptimaInFewerIterations$$|^QpAgreement\.ActiveSetAndIpoptAgreeOnRandomProblems$$|^Backends/QpBackends\.RandomProblemsHaveTheKnownOutcome/ipopt$$|^ClosedLoop\.SeedSweepIsTheMedianOfItsSingleSeedRuns$$|^TrackingFloor\.ThreadsDoNotChangeTheResult$$|^RunScanToMapSlam\.BeatsRawOdometryOn|^Lio\.|^LioMarginal\.RunCarries
# New build folders use Ninja (scripts/install-deps.sh installs it): on 2 cores it keeps
# both busy where Make's per-target steps wait. A folder configured before keeps its
# generator, and CMAKE_GENERATOR in the environment overrides.
generator_for = $(if $(or $(wildcard $(1)/CMakeCache.txt),$(CMAKE_GENERATOR)),,-G Ninja)
FUZZ_RUNS ?= 20000
FUZZ_SECONDS ?= 30
FUZZ_LONG_SECONDS ?= 600
SANITIZER_ENV = ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0

.PHONY: all deps configure build demo test bench install clean format ros-sim
.PHONY: deps-sanitize sanitize-build sanitize fuzz-smoke fuzz-long

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) $(call generator_for,$(BUILD_DIR)) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DSTRNAV_WERROR=ON

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	@mkdir -p $(dir $(DEMO_OUT))
	$(BUILD_DIR)/apps/strnav demo --out $(DEMO_OUT)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# The simulated robot over ROS in one command: roslaunch starts a rosmaster (on loopback
# unless ROS_MASTER_URI says otherwise), strnav_sim_node and strnav_node, and ends with
# the mission; its outputs go to $(ROS_OUT).
ROS_OUT ?= out/ros_demo
ros-sim: build
	@mkdir -p $(dir $(ROS_OUT))
	ROS_PACKAGE_PATH=$(abspath $(BUILD_DIR))/ros/share CMAKE_PREFIX_PATH=$(abspath $(BUILD_DIR))/ros \
	ROS_MASTER_URI=$${ROS_MASTER_URI:-http://127.0.0.1:11311} ROS_IP=$${ROS_IP:-127.0.0.1} \
	roslaunch strnav sim.launch out:=$(abspath $(ROS_OUT))

bench: build
	$(BUILD_DIR)/apps/strnav bench qp --random

deps-sanitize:
	@bash scripts/install-deps.sh sanitize

sanitize-build: deps-sanitize
	CC=clang-14 CXX=clang++-14 cmake -S . -B $(SANITIZE_BUILD_DIR) \
	  $(call generator_for,$(SANITIZE_BUILD_DIR)) -DCMAKE_BUILD_TYPE=Release \
	  -DSTRNAV_FUZZ=ON -DSTRNAV_BUILD_BENCHMARKS=OFF -DSTRNAV_BUILD_ROS=OFF
	cmake --build $(SANITIZE_BUILD_DIR) -j $(JOBS)

# The test suite (less SANITIZE_EXCLUDE) under ASan + UBSan: any error fails its test.
sanitize: sanitize-build
	$(SANITIZER_ENV) ctest --test-dir $(SANITIZE_BUILD_DIR) --output-on-failure -j $(JOBS) \
	  -E '$(SANITIZE_EXCLUDE)'

# Every fuzz target for FUZZ_RUNS inputs (20000) from its seed corpus, one at a time on
# one core, each within FUZZ_SECONDS (30): as many inputs on every machine.
fuzz-smoke: sanitize-build
	FUZZ_RUNS=$(FUZZ_RUNS) bash scripts/fuzz-run.sh $(SANITIZE_BUILD_DIR) $(FUZZ_SECONDS)

# The long run: every target (or FUZZ_TARGETS) for FUZZ_LONG_SECONDS (10 minutes).
fuzz-long: sanitize-build
	bash scripts/fuzz-run.sh $(SANITIZE_BUILD_DIR) $(FUZZ_LONG_SECONDS) $(FUZZ_TARGETS)

format:
	find common optimization vehicle planning estimation apps tests \( -name '*.h' -o -name '*.cc' \) -print0 | xargs -0 clang-format -i

clean:
	rm -rf $(BUILD_DIR)
