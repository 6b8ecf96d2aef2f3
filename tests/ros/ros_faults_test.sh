#!/usr/bin/env bash
# Faults over the wire during a two-goal mission on /clock: the sensors' mounts missing
# from TF for the first 3 s, the odometry publisher stalled for 2 s, the LiDAR silent
# for 2 s, an odometry and a scan message with NaN, an odometry and an IMU message 1 s
# late. strnav_node stops safely and says why, refuses the bad messages (counted),
# drives on when its inputs are back, and reaches both goals with no collision; it is
# still running at the end (no crash).
#   ros_faults_test.sh BUILD_APPS_DIR DATA_DIR
set -u
apps="$1"; data="$2"
source "$(dirname "$0")/ros_lib.sh"
fail=0
start_master
rosparam set /use_sim_time true
"$apps/strnav_node" _config:="$data/configs/navigator_sim.yaml" _initial_pose:="[16, 9, 0]" \
  _goals:="[[44, 10], [45, 28]]" >"$tmp/node.log" 2>&1 &
node=$!
pids+=($node)
"$apps/strnav_sim_node" --out "$tmp/ros" --goals 44,10 45,28 --obstacles-per-leg 0 \
  --wire-fault tf_late@3 --wire-fault odometry_stall@10:2 --fault lidar_dropout@20:2 \
  --wire-fault nan_message@30 --wire-fault late_message@35 >"$tmp/sim.log" 2>&1
rc=$?
tail -3 "$tmp/sim.log"
[ "$rc" -eq 0 ] || { echo "FAIL: strnav_sim_node exit $rc (goals not reached, a collision, or an error)"; tail -20 "$tmp/sim.log"; fail=1; }
expect() {  # expect PATTERN WHAT: the node's log has it
  if grep -q -- "$1" "$tmp/node.log"; then echo "ok: $2"; else echo "FAIL: no '$1' ($2)"; fail=1; fi
}
expect "stopping: the laser's or the IMU's mount is not in TF" "held while the mounts are missing"
expect "stopping: odometry is stale" "stopped when the odometry stalled"
expect "stopping: the scan is stale" "stopped when the LiDAR went silent"
expect "driving on (odometry is stale no more)" "drove on when the odometry was back"
expect "driving on (the scan is stale no more)" "drove on when the scan was back"
expect "odometry message refused: a non-finite pose or twist" "refused the NaN odometry"
expect "scan message refused: a non-finite angle" "refused the NaN scan"
expect "odometry message refused: stamped -1.0" "refused the late odometry"
expect "imu message refused: stamped -1.0" "refused the late IMU message"
kill -0 "$node" 2>/dev/null && echo "ok: strnav_node still running" || { echo "FAIL: strnav_node is gone"; fail=1; }
grep -E "FAULT" "$tmp/sim.log" | head -8
exit $fail
