#!/usr/bin/env bash
# The default demo mission over ROS: a rosmaster of its own, strnav_sim_node and
# strnav_node on /clock. Every goal reached with no collision, and the cross-track RMSE
# and ATE within 25 % of the in-process `strnav demo`'s. The mission is chaotic with its
# pedestrians (a cruise speed up to 4e-4 m/s off moves its cross-track RMSE between 0.029 and
# 0.042 m), and over ROS its inputs differ from the in-process ones by the messages'
# float32 fields and nanosecond stamps: so "the in-process figure" is the range of nine
# in-process runs, the default and speeds 1e-4 to 4e-4 m/s either side, and the ROS
# figure must lie within 25 % of that range.
#   ros_mission_test.sh BUILD_APPS_DIR DATA_DIR
set -u
apps="$1"; data="$2"
source "$(dirname "$0")/ros_lib.sh"
fail=0
for speed in 1.0 0.9999 1.0001 0.9998 1.0002 0.9997 1.0003 0.9996 1.0004; do
  "$apps/strnav" demo --speed $speed --out "$tmp/inproc_$speed" >"$tmp/inproc.log" 2>&1 \
    || { echo "FAIL: strnav demo --speed $speed"; cat "$tmp/inproc.log"; exit 1; }
done
ln -s "$tmp/inproc_1.0" "$tmp/inproc"
start_master
rosparam set /use_sim_time true
start node "$apps/strnav_node" _config:="$data/configs/navigator_sim.yaml" \
  _initial_pose:="[16, 9, 0]" _goals:="[[44, 10], [45, 28], [15, 30], [10, 14]]" ${NODE_EXTRA:-}
# The run recorded as a robot's would be: the true pose and the navigator's pose.
start record rosbag record -q -O "$tmp/run.bag" /ground_truth /strnav_node/pose /cmd_vel
for _ in $(seq 100); do
  rostopic info /strnav_node/pose 2>/dev/null | grep -q record && break
  sleep 0.1
done
"$apps/strnav_sim_node" --out "$tmp/ros" >"$tmp/sim.log" 2>&1
rc=$?
kill -INT "${pids[-1]}"; wait "${pids[-1]}" 2>/dev/null
tail -4 "$tmp/sim.log"
[ "$rc" -eq 0 ] || { echo "FAIL: strnav_sim_node exit $rc"; cat "$tmp/sim.log"; tail -30 "$tmp/node.log"; exit 1; }
if grep -q "another navigator config" "$tmp/sim.log"; then
  echo "FAIL: data/configs/navigator_sim.yaml is not the demo's navigator config"; fail=1
fi
for key in goals_reached collisions; do
  a=$(json "$tmp/ros/summary.json" $key); b=$(json "$tmp/inproc/summary.json" $key)
  echo "$key: ROS $a, in-process $b"
done
[ "$(json "$tmp/ros/summary.json" goals_reached)" = 4 ] || { echo "FAIL: not every goal reached over ROS"; fail=1; }
[ "$(json "$tmp/ros/summary.json" collisions)" = 0 ] || { echo "FAIL: a collision over ROS"; fail=1; }
for key in rmse_crosstrack_m localization_ate_m; do
  /usr/bin/python3 - "$tmp" "$key" <<'PY' || fail=1
import glob, json, sys
tmp, key = sys.argv[1], sys.argv[2]
ros = json.load(open(f"{tmp}/ros/summary.json"))[key]
inproc = sorted(json.load(open(f))[key] for f in glob.glob(f"{tmp}/inproc_*/summary.json"))
lo, hi = 0.75 * inproc[0], 1.25 * inproc[-1]
ok = lo <= ros <= hi
print(f"{'ok' if ok else 'FAIL'}: {key} ROS {ros:.4f}, in-process {inproc[0]:.4f} to "
      f"{inproc[-1]:.4f} over {len(inproc)} runs (within 25 %: {lo:.4f} to {hi:.4f})")
sys.exit(0 if ok else 1)
PY
done
grep -q "strnav_node: \[arrived\] goal 4" "$tmp/node.log" || { echo "FAIL: strnav_node did not log the 4th arrival"; fail=1; }
# The recorded bag read back by strnav eval traj: its ATE (no alignment) is the run's.
if [ -f "$tmp/run.bag" ]; then
  "$apps/strnav" eval traj --format bag --ref "$tmp/run.bag:/ground_truth" \
    --est "$tmp/run.bag:/strnav_node/pose" --align none --json "$tmp/traj.json" >"$tmp/traj.log" 2>&1 \
    || { echo "FAIL: eval traj on the recorded bag"; cat "$tmp/traj.log"; fail=1; }
  ate=$(/usr/bin/python3 -c "import json; print(json.load(open('$tmp/traj.json'))['ate']['translation_m']['rmse'])" 2>/dev/null)
  run=$(json "$tmp/ros/summary.json" localization_ate_m)
  if /usr/bin/python3 -c "import sys; a,b=float(sys.argv[1]),float(sys.argv[2]); sys.exit(0 if abs(a-b) <= 0.25*b else 1)" "$ate" "$run"; then
    echo "ok: eval traj on the recorded bag: ATE $ate m (the run's $run m)"
  else
    echo "FAIL: eval traj on the recorded bag: ATE '$ate' m, the run's $run m"; fail=1
  fi
else
  echo "FAIL: rosbag record wrote no bag"; fail=1
fi
exit $fail
