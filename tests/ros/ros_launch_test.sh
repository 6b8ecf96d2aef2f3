#!/usr/bin/env bash
# roslaunch strnav sim.launch from the build tree's package layout (build/ros), on a
# port of its own: the one-goal mission runs to its end and writes the demo's outputs.
#   ros_launch_test.sh BUILD_DIR
set -u
build="$1"
source "$(dirname "$0")/ros_lib.sh"
export ROS_PACKAGE_PATH="$build/ros/share" CMAKE_PREFIX_PATH="$build/ros"
timeout 300 roslaunch -p "$port" strnav sim.launch out:="$tmp/out" goals:="[[44, 10]]" \
  sim_args:="--goals 44,10 --obstacles-per-leg 0" >"$tmp/launch.log" 2>&1
rc=$?
grep -E "^summary" "$tmp/launch.log"
[ "$rc" -eq 0 ] || { echo "FAIL: roslaunch exit $rc"; tail -20 "$tmp/launch.log"; exit 1; }
grep -q '"goals_reached": 1' "$tmp/out/summary.json" || { echo "FAIL: the goal was not reached"; exit 1; }
echo "ok: sim.launch ran the mission"
