# The two README commands. Both install what is missing, build in Release, then
# either run the main job (demo) or the whole test suite (test).
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
DEMO_OUT ?= out/demo

.PHONY: all deps configure build demo test bench install clean format ros-sim

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DSTRNAV_WERROR=ON

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	$(BUILD_DIR)/apps/strnav demo --out $(DEMO_OUT)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# The simulated robot over ROS in one command: roslaunch starts a rosmaster (on loopback
# unless ROS_MASTER_URI says otherwise), strnav_sim_node and strnav_node, and ends with
# the mission; its outputs go to $(ROS_OUT).
ROS_OUT ?= out/ros_demo
ros-sim: build
	ROS_PACKAGE_PATH=$(abspath $(BUILD_DIR))/ros/share CMAKE_PREFIX_PATH=$(abspath $(BUILD_DIR))/ros \
	ROS_MASTER_URI=$${ROS_MASTER_URI:-http://127.0.0.1:11311} ROS_IP=$${ROS_IP:-127.0.0.1} \
	roslaunch strnav sim.launch out:=$(abspath $(ROS_OUT))

bench: build
	$(BUILD_DIR)/apps/strnav bench qp --random

format:
	find common optimization vehicle planning estimation apps tests \( -name '*.h' -o -name '*.cc' \) -print0 | xargs -0 clang-format -i

clean:
	rm -rf $(BUILD_DIR)
