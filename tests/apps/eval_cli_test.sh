#!/usr/bin/env bash
# `strnav eval`: bad input exits 2 naming it; figures on known perturbations of the
# real data (KITTI 00 shifted by 1 m in x: unaligned ATE 1 m, aligned 0) and the raw
# odometry of mit-csail scored as in docs/benchmarks.md (1.68 +- 5.29 m, 5.1 deg).
set -u
strnav="$1"
# shellcheck source=cli_lib.sh
source "$(dirname "$0")/cli_lib.sh"
run 2 "subcommand" "$strnav" eval
run 2 "none.txt: cannot open" "$strnav" eval traj --ref "$tmp/none.txt" --est "$tmp/none.txt"
printf '0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 1 0 0 0 0 1\n' > "$tmp/a.tum"
printf '0 0 0 0 0 0 0 1\nx 1 0 0 0 0 0 1\n' > "$tmp/bad.tum"
run 2 "bad.tum:2" "$strnav" eval traj --ref "$tmp/a.tum" --est "$tmp/bad.tum" --json "$tmp/x.json"
run 2 "'affine' is not one of" "$strnav" eval traj --ref "$tmp/a.tum" --est "$tmp/a.tum" --align affine
run 2 "'csv' is not one of" "$strnav" eval traj --ref "$tmp/a.tum" --est "$tmp/a.tum" --format csv
# EuRoC ground truth (ns, position, quaternion w first, more columns) against the same
# poses as TUM: ATE 0; a bad timestamp names its line.
printf '#timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x\n0,0,0,0,1,0,0,0,9\n1000000000,1,0,0,1,0,0,0,9\n2000000000,2,1,0,1,0,0,0,9\n' > "$tmp/gt.csv"
run 0 "associated 3 of 3" "$strnav" eval traj --format euroc --ref "$tmp/gt.csv" --est "$tmp/a.tum" \
    --align none --json "$tmp/euroc.json"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['poses'] == 3 and d['ate']['translation_m']['rmse'] < 1e-9, d" \
    "$tmp/euroc.json" || { echo "FAIL: euroc ATE"; fail=1; }
printf '#t\n0,0,0,0,1,0,0,0\n1.5e9,1,0,0,1,0,0,0\n' > "$tmp/bad.csv"
run 2 "bad.csv:3: timestamp" "$strnav" eval traj --format euroc --ref "$tmp/bad.csv" --est "$tmp/a.tum"
run 0 "ATE translation" "$strnav" eval traj --ref "$tmp/a.tum" --est "$tmp/a.tum" --json "$tmp/a.json"
# Three poses have no pair 5 frames apart: the RPE says so and is null, not 0.
run 0 "RPE: no pair of poses 5 frames apart" "$strnav" eval traj --ref "$tmp/a.tum" --est "$tmp/a.tum" \
    --rpe-frames 5 --json "$tmp/norpe.json"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['rpe']['translation_m'] is None, d" \
    "$tmp/norpe.json" || { echo "FAIL: RPE without pairs is not null"; fail=1; }
run 2 "not available" "$strnav" eval slam2d --log "$tmp/a.tum" --relations "$tmp/a.tum" --estimator icp
run 2 "available: odometry, scan_to_scan, scan_to_map" "$strnav" eval slam2d --log "$tmp/a.tum" \
    --relations "$tmp/a.tum" --estimator icp
run 2 "a.tum: no ODOM or FLASER line" "$strnav" eval slam2d --log "$tmp/a.tum" --relations "$tmp/a.tum" \
    --estimator scan_to_map --json "$tmp/x.json" --out "$tmp/xout"
run 2 "is not a directory" "$strnav" bench estimation --data "$tmp/none" --json "$tmp/x.json"
mkdir -p "$tmp/empty"
run 2 "test1.bag: robot_localization bag not found" "$strnav" bench estimation --data "$tmp/empty" \
    --json "$tmp/x.json"
run 2 "intel.clf.bz2: CARMEN log not found" "$strnav" bench estimation --data "$tmp/empty" --no-bag \
    --json "$tmp/x.json"
run 2 "'icp' is not available" "$strnav" bench estimation --data "$tmp/empty" --estimators icp
# eval lio: bad bag, missing topics, bad config -> exit 2, nothing written; then a 3 s
# recording of lio_outdoor (1 s still, 2 s driving) runs and writes its three outputs.
src="$(cd "$(dirname "$0")/../.." && pwd)"
run 2 "none.bag" "$strnav" eval lio --bag "$tmp/none.bag" --out "$tmp/xout"
"$strnav" sim --scenario "$src/data/scenarios/box_room.yaml" --duration 0.5 --out "$tmp/room" \
    --record "$tmp/room.bag" > /dev/null
run 2 "/imu/data" "$strnav" eval lio --bag "$tmp/room.bag" --out "$tmp/xout"
"$strnav" sim --scenario "$src/data/scenarios/lio_outdoor.yaml" --duration 3 --out "$tmp/lio_sim" \
    --record "$tmp/lio.bag" > /dev/null
printf 'scan_voxel_m: -1\n' > "$tmp/lio_bad.yaml"
run 2 "scan_voxel_m" "$strnav" eval lio --bag "$tmp/lio.bag" --config "$tmp/lio_bad.yaml" --out "$tmp/xout"
printf 'voxel: 1\n' > "$tmp/lio_bad.yaml"
run 2 "voxel: unknown key" "$strnav" eval lio --bag "$tmp/lio.bag" --config "$tmp/lio_bad.yaml" \
    --out "$tmp/xout"
run 2 "none.tum" "$strnav" eval lio --bag "$tmp/lio.bag" --gt "$tmp/none.tum" --out "$tmp/xout"
run 0 "ATE RMSE" "$strnav" eval lio --bag "$tmp/lio.bag" --out "$tmp/lio_out"
for f in trajectory.tum summary.json map.pcd; do
  [ -s "$tmp/lio_out/$f" ] || { echo "FAIL: eval lio did not write $f"; fail=1; }
done
grep -q '"drift_percent"' "$tmp/lio_out/summary.json" || { echo "FAIL: summary.json"; fail=1; }
grep -q '"remapped_scans": *[0-9]' "$tmp/lio_out/summary.json" || { echo "FAIL: remapped_scans"; fail=1; }
printf 'degeneracy_threshold: -1\n' > "$tmp/lio_bad.yaml"
run 2 "degeneracy_threshold" "$strnav" eval lio --bag "$tmp/lio.bag" --config "$tmp/lio_bad.yaml" --out "$tmp/xout"
# An absurd threshold: every direction below it, every scan kept at the IMU's prediction.
printf 'degeneracy_threshold: 1e12\n' > "$tmp/lio_all.yaml"
run 0 "^  [1-9][0-9]* scans with a pose direction the LiDAR does not observe" "$strnav" eval lio \
    --bag "$tmp/lio.bag" --config "$tmp/lio_all.yaml"
run 0 "lidar only" "$strnav" eval lio --bag "$tmp/lio.bag" --lidar-only --gt "$tmp/lio_sim/ground_truth.tum"
# The wheel factor (the scenario records /odom); a non-positive sigma is a usage error.
run 0 "ATE RMSE" "$strnav" eval lio --bag "$tmp/lio.bag" --wheel-sigma 0.05
run 2 "wheel-sigma" "$strnav" eval lio --bag "$tmp/lio.bag" --wheel-sigma -1
[ -e "$tmp/x.json" ] && { echo "FAIL: output written on bad input"; fail=1; }
[ -e "$tmp/xout" ] && { echo "FAIL: output folder written on bad input"; fail=1; }

kitti="$data/kitti_poses/00.txt"
if [ -f "$kitti" ]; then
  awk 'BEGIN { CONVFMT = OFMT = "%.12g" } { $4 = $4 + 1.0; print }' "$kitti" > "$tmp/00_shifted.txt"
  head -n 100 "$kitti" > "$tmp/00_short.txt"
  run 2 "pair by index" "$strnav" eval traj --format kitti --ref "$kitti" --est "$tmp/00_short.txt"
  run 0 "KITTI segment errors (" "$strnav" eval traj --format kitti --ref "$kitti" \
      --est "$tmp/00_shifted.txt" --align none --json "$tmp/none.json"
  run 0 "wrote" "$strnav" eval traj --format kitti --ref "$kitti" --est "$tmp/00_shifted.txt" \
      --align se3 --json "$tmp/se3.json"
  python3 - "$tmp/none.json" "$tmp/se3.json" <<'PY' || fail=1
import json, sys
none, se3 = (json.load(open(p)) for p in sys.argv[1:3])
assert abs(none["ate"]["translation_m"]["mean"] - 1.0) < 1e-6, none["ate"]
assert se3["ate"]["translation_m"]["max"] < 1e-5, se3["ate"]
assert none["kitti"]["translation_percent"] < 1e-5, none["kitti"]
assert len(none["kitti"]["per_length"]) == 8 and none["poses"] == 4541
print("ok: shifted KITTI 00 figures")
PY
else
  echo "skip: missing data file $kitti"
fi

log="$data/slam2d/mit-csail.clf.bz2"
if [ -f "$log" ]; then
  run 0 "relations" "$strnav" eval slam2d --log "$log" --relations "${log%.clf.bz2}.relations" \
      --estimator odometry --json "$tmp/mit.json" --out "$tmp/mit"
  [ -s "$tmp/mit/trajectory.tum" ] || { echo "FAIL: no trajectory.tum"; fail=1; }
  python3 - "$tmp/mit.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
assert abs(j["translation_m"]["mean"] - 1.68) < 0.006 and abs(j["translation_m"]["std"] - 5.29) < 0.006, j
assert abs(j["rotation_deg"]["mean"] - 5.1) < 0.06 and j["relations"] == 1172, j
print("ok: mit-csail odometry", j["translation_m"], j["rotation_deg"])
PY
  run 0 "increments matched" "$strnav" eval slam2d --log "$log" \
      --relations "${log%.clf.bz2}.relations" --estimator scan_to_scan --json "$tmp/mit_scan.json"
  python3 - "$tmp/mit_scan.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
# Measured 1.157 m; raw odometry 1.681 m.
assert j["estimator"] == "scan_to_scan" and j["translation_m"]["mean"] < 1.5, j
assert j["scans_per_s"] > 0 and j["matched"] > 1900 and j["relations"] == 1172, j
print("ok: mit-csail scan_to_scan", j["translation_m"], j["rotation_deg"])
PY
  run 0 "scans mapped" "$strnav" eval slam2d --log "$log" \
      --relations "${log%.clf.bz2}.relations" --estimator scan_to_map --json "$tmp/mit_s2m.json" \
      --out "$tmp/mit_s2m"
  for f in trajectory.tum map.yaml map.pgm map.png; do
    [ -s "$tmp/mit_s2m/$f" ] || { echo "FAIL: no $f"; fail=1; }
  done
  python3 - "$tmp/mit_s2m.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
# Measured 0.030 m / 0.34 deg; raw odometry 1.681 m / 5.07 deg.
assert j["estimator"] == "scan_to_map" and j["translation_m"]["mean"] < 0.05 and j["rotation_deg"]["mean"] < 0.6, j
assert j["accepted"] > 1500 and j["relations"] == 1172, j
print("ok: mit-csail scan_to_map", j["translation_m"], j["rotation_deg"])
PY
  run 0 "mit-csail  odometry" "$strnav" bench estimation --data "$data" --no-bag --no-icp3d \
      --no-lio --logs mit-csail --estimators odometry --json "$tmp/b5.json"
  python3 - "$tmp/b5.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
r = j["slam2d"]["mit-csail"]["odometry"]
assert abs(r["translation_m"]["mean"] - 1.68) < 0.006 and r["relations"] == 1172, r
assert set(r) == {"translation_m", "rotation_deg", "relations", "scans_per_s"}, r
assert "robot_localization_bag1" not in j and "icp3d" not in j and "lio" not in j, j
print("ok: bench estimation record", r)
PY
else
  echo "skip: missing data file $log"
fi
ls "$tmp" | grep -q '\.tmp' && { echo "FAIL: temporary files left"; fail=1; }
exit $fail
