#!/usr/bin/env bash
# robot_localization's test1.bag played with `rosbag play --clock` (20x; the node's
# ~ekf_lag_s of 2 s of bag time is 0.1 s of wall time) into strnav_node
# in estimation-only mode: the final pose within 0.25 m of the peer's reference
# (-40.0454, -76.9988, -2.6974), and within 0.02 m of what `strnav eval ekf` gives offline.
#   ros_ekf_bag_test.sh BUILD_APPS_DIR DATA_DIR
set -u
apps="$1"; data="$2"
bag="$data/odom_imu/robot_localization/test1.bag"
[ -f "$bag" ] || { echo "SKIPPED: no $bag"; exit 0; }
source "$(dirname "$0")/ros_lib.sh"
start_master
rosparam set /use_sim_time true
"$apps/strnav_node" _mode:=estimate _ekf_config:="$data/configs/ekf_robot_localization_bag1.yaml" \
  _ekf_lag_s:=2.0 _trajectory_tum:="$tmp/ekf.tum" >"$tmp/node.log" 2>&1 &
node=$!
pids+=($node)
for _ in $(seq 100); do
  rostopic list 2>/dev/null | grep -q /strnav_node/odometry && break
  sleep 0.1
done
rosbag play --clock -q -r 20 "$bag" >"$tmp/play.log" 2>&1 || { echo "FAIL: rosbag play"; cat "$tmp/play.log"; exit 1; }
sleep 1
kill -INT "$node"
wait "$node"
rc=$?
tail -3 "$tmp/node.log"
[ "$rc" -eq 0 ] || { echo "FAIL: strnav_node exit $rc"; exit 1; }
"$apps/strnav" eval ekf --bag "$bag" --config "$data/configs/ekf_robot_localization_bag1.yaml" \
  --json "$tmp/offline.json" >/dev/null || { echo "FAIL: strnav eval ekf"; exit 1; }
/usr/bin/python3 - "$tmp/ekf.tum" "$tmp/offline.json" <<'PY'
import json, math, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip() and not l.startswith('#')]
x, y, z = (float(v) for v in rows[-1][1:4])
offline = json.load(open(sys.argv[2]))["final_position"]
d = math.dist((x, y, z), (-40.0454, -76.9988, -2.6974))
e = math.dist((x, y, z), offline)
print(f"{len(rows)} poses; final ({x:.4f}, {y:.4f}, {z:.4f}): {d:.4f} m from the reference, "
      f"{e:.4f} m from strnav eval ekf's {offline}")
ok = d < 0.25 and e < 0.02
print("ok" if ok else "FAIL: more than 0.25 m from the reference or 0.02 m from the offline run")
sys.exit(0 if ok else 1)
PY
