#!/usr/bin/env bash
# Installs strnav into a scratch prefix, moves the prefix elsewhere, and runs the
# installed strnav from a folder outside the source tree (its data from
# PREFIX/share/strnav, its libraries through $ORIGIN/../lib); then builds a tiny outside
# project against the moved prefix with find_package(strnav).
set -euo pipefail
build_dir="$1"; consumer="$2"; scratch="$3"; source_dir="$4"
rm -rf "$scratch"; mkdir -p "$scratch"
cmake --install "$build_dir" --prefix "$scratch/prefix" > "$scratch/install.log"
test -f "$scratch/prefix/include/strnav/optimization/active_set_qp.h"
test -f "$scratch/prefix/share/strnav/configs/vehicle.yaml"
test -f "$scratch/prefix/share/strnav/odom_imu/robot_localization/test1.bag"
ls "$scratch"/prefix/lib*/cmake/strnav/strnavConfig.cmake
# No build or source path is compiled into what is installed.
if grep -rlaF -e "$source_dir" -e "$build_dir" "$scratch/prefix/bin" "$scratch"/prefix/lib*/*.so*; then
  echo "FAIL: the files above hold the source or build path"; exit 1
fi
mv "$scratch/prefix" "$scratch/moved"
prefix="$scratch/moved"
mkdir -p "$scratch/work"
cd "$scratch/work"
unset STRNAV_DATA_DIR
strnav="$prefix/bin/strnav"
"$strnav" plan --map "$prefix/share/strnav/maps/demo.yaml" --start 1,1 --goal 8,6 --json plan.json
grep -q '"length_m"' plan.json
"$strnav" eval ekf --bag "$prefix/share/strnav/odom_imu/robot_localization/test1.bag" \
  --config "$prefix/share/strnav/configs/ekf_robot_localization_bag1.yaml" --json ekf.json
grep -q '"final_position"' ekf.json
"$strnav" demo --out demo > demo.log
tail -3 demo.log
test -s demo/summary.json
grep -q '"goals_reached": 4' demo/summary.json
# The ROS package: roslaunch finds the nodes and the launch files in the moved prefix,
# and the installed strnav_sim_node finds its data.
if [ -x "$prefix/bin/strnav_node" ]; then
  found=$(ROS_PACKAGE_PATH="$prefix/share" CMAKE_PREFIX_PATH="$prefix" /usr/bin/python3 -c \
    "from roslib.packages import find_node, find_resource; print(find_node('strnav', 'strnav_node'), find_resource('strnav', 'sim.launch'))")
  echo "$found"
  grep -q "lib/strnav/strnav_node" <<<"$found"
  grep -q "launch/sim.launch" <<<"$found"
  "$prefix/lib/strnav/strnav_sim_node" --print-navigator-config | grep -q "controller: agmpc"
fi
cmake -S "$consumer" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$scratch/configure.log"
cmake --build "$scratch/build" -j 2 > "$scratch/build.log"
out=$("$scratch/build/consumer")
echo "$out"
grep -q "solved z = (1, -1)" <<<"$out"
nav=$("$scratch/build/navigate")
echo "$nav" | tail -3
grep -q "navigator finished" <<<"$nav"
