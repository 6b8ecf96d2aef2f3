#!/usr/bin/env bash
# The CLI's promises: --help works, bad input exits 2 with a message naming it,
# and a failed run leaves no output file behind.
set -u
strnav="$1"
source_dir="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect CODE PATTERN -- command...
  local code="$1" pattern="$2"; shift 3
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [ "$rc" -ne "$code" ]; then echo "FAIL: '$*' exited $rc, expected $code: $out"; fail=1; return; fi
  if ! grep -q -- "$pattern" <<<"$out"; then echo "FAIL: '$*' output lacks '$pattern': $out"; fail=1; return; fi
  echo "ok: $*"
}
expect 0 "Subcommands" -- "$strnav" --help
expect 0 "random" -- "$strnav" bench qp --help
expect 2 "strnav:" -- "$strnav"
expect 2 "subcommand" -- "$strnav" no_such_command
expect 2 "exclude each other" -- "$strnav" bench qp --random --agmpc --json "$tmp/x.json"
expect 2 "problems" -- "$strnav" bench qp --random --problems -3
expect 2 "problems" -- "$strnav" bench qp --random --problems abc
[ -e "$tmp/x.json" ] && { echo "FAIL: output written on a failed run"; fail=1; }
expect 0 "active_set" -- "$strnav" solvers
# A small real run writes its JSON with the B4 keys.
expect 0 "status errors" -- "$strnav" bench qp --random --problems 40 --json "$tmp/qp.json"
for key in '"problems": 40' '"status_errors": 0' '"max_kkt_residual"'; do
  grep -q "$key" "$tmp/qp.json" || { echo "FAIL: $tmp/qp.json lacks $key"; fail=1; }
done
# An output path that cannot be written: error, exit non-zero, nothing left behind.
mkdir -p "$tmp/ro"; chmod 500 "$tmp/ro"
if [ "$(id -u)" -ne 0 ]; then
  expect 1 "cannot" -- "$strnav" bench qp --random --problems 4 --json "$tmp/ro/qp.json"
fi
expect 1 "cannot" -- "$strnav" bench qp --random --problems 4 --json "/proc/strnav/qp.json"

# Planning: bad input exits 2 naming the problem; a good query writes its files.
map="$source_dir/data/maps/demo.yaml"
# Absurd numbers are refused naming the option and its range (a margin of 1e308 m used
# to drive with no margin at all, an inflation of 1e10 m planned as with none).
expect 2 "inflation-m: 1e10 is not within \[0, 100\] m" -- "$strnav" plan --map "$map" --start 16,9 --goal 44,10 --inflation-m 1e10
expect 2 "inflation-m: nan is not within" -- "$strnav" plan --map "$map" --start 16,9 --goal 44,10 --inflation-m nan
expect 2 "inflation-m: -0.1 is not within" -- "$strnav" plan --map "$map" --start 16,9 --goal 44,10 --inflation-m -0.1
expect 2 "margin: 1e308 is not within \[0, 10\] m" -- "$strnav" demo --margin 1e308 --out "$tmp/absurd"
expect 2 "speed: '0x10' is not a decimal number" -- "$strnav" plan --map "$map" --start 16,9 --goal 44,10 --speed 0x10
# Every --seed is a whole number of its type (CLI11 alone would read -1 as 2^64 - 1).
expect 2 "seed: '-1' is not a seed" -- "$strnav" demo --seed -1 --out "$tmp/seeded"
[ -e "$tmp/seeded" ] && { echo "FAIL: demo --seed -1 made its folder"; fail=1; }
expect 2 "seed: '18446744073709551616' is not a seed" -- "$strnav" bench planning --seed 18446744073709551616
expect 2 "seed: '1e3' is not a seed" -- "$strnav" map generate --kind maze --seed 1e3 --out "$tmp/m.yaml"
expect 2 "speed: 1e308 is not within" -- "$strnav" track --speed 1e308 --out "$tmp/absurd"
expect 2 "goals: Value 1000000000 not in range" -- "$strnav" bench navigation --goals 1000000000
[ -e "$tmp/absurd" ] && { echo "FAIL: output written for refused options"; fail=1; }
expect 2 "occupied" -- "$strnav" plan --map "$map" --start 5,20 --goal 55,28
expect 2 "outside the map" -- "$strnav" plan --map "$map" --start -3,20 --goal 55,28
expect 2 "expected x,y" -- "$strnav" plan --map "$map" --start 5 --goal 55,28
expect 2 "expected x,y" -- "$strnav" plan --map "$map" --start 5,nan --goal 55,28
expect 2 "not found" -- "$strnav" plan --map "$tmp/none.yaml" --start 5,20 --goal 55,28
expect 2 "baseline, improved, jps or hybrid" -- "$strnav" plan --map "$map" --start 12,20 --goal 55,28 --planner fast
# Hybrid A*: poses with a yaw in range, inside the map and with the body free; a run
# writes its CSV (with yaw and gear), JSON and PNG; a search that runs out of expansions
# is a failed run (exit 1) naming its status.
expect 2 "start '12,20': --planner hybrid needs x,y,yaw" -- "$strnav" plan --map "$map" --start 12,20 --goal 55,28,0 --planner hybrid
expect 2 "goal '55,28,7': yaw 7 rad is not within" -- "$strnav" plan --map "$map" --start 12,20,0 --goal 55,28,7 --planner hybrid
expect 2 "goal '75,28,0': outside the map" -- "$strnav" plan --map "$map" --start 12,20,0 --goal 75,28,0 --planner hybrid
expect 2 "goal '5,5,0': the body at this pose touches an obstacle" -- "$strnav" plan --map "$map" --start 12,20,0 --goal 5,5,0 --planner hybrid
expect 2 "smooth: not for --planner hybrid" -- "$strnav" plan --map "$map" --start 12,20,0 --goal 55,28,0 --planner hybrid --smooth
printf 'steer_levels: 4\n' > "$tmp/hybrid_bad.yaml"
expect 2 "steer_levels" -- "$strnav" plan --map "$map" --start 12,20,0 --goal 55,28,0 --planner hybrid --hybrid-config "$tmp/hybrid_bad.yaml"
printf 'max_expansions: 5\nanalytic_every: 0\n' > "$tmp/hybrid_short.yaml"
expect 1 "expansion_limit" -- "$strnav" plan --map "$map" --start 12,20,0 --goal 55,28,3.14 --planner hybrid --hybrid-config "$tmp/hybrid_short.yaml" --json "$tmp/hybrid_fail.json"
[ -e "$tmp/hybrid_fail.json" ] && { echo "FAIL: hybrid JSON written on a failed run"; fail=1; }
expect 0 "hybrid A\*: length .* gear change.* expansions" -- "$strnav" plan --map "$map" --start 12,20,0 --goal 55,28,0 \
  --planner hybrid --out "$tmp/hybrid.csv" --json "$tmp/hybrid.json" --png "$tmp/hybrid.png"
head -1 "$tmp/hybrid.csv" | grep -q '^x_m,y_m,yaw_rad,reverse$' || { echo "FAIL: hybrid path header"; fail=1; }
for key in '"status": "found"' '"gear_changes"' '"expansions"' '"max_curvature_inv_m"'; do
  grep -q "$key" "$tmp/hybrid.json" || { echo "FAIL: $tmp/hybrid.json lacks $key"; fail=1; }
done
[ -s "$tmp/hybrid.png" ] || { echo "FAIL: no hybrid.png"; fail=1; }
expect 0 "jps: .* vertices, length" -- "$strnav" plan --map "$map" --start 12,20 --goal 55,28 --planner jps
printf 'image: demo.png\nresolution: 0\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.2\n' > "$tmp/bad.yaml"
expect 2 "resolution" -- "$strnav" plan --map "$tmp/bad.yaml" --start 12,20 --goal 55,28
expect 0 "smoothing: done" -- "$strnav" plan --map "$map" --start 12,20 --goal 55,28 --smooth \
  --reference "$tmp/ref.csv" --out "$tmp/path.csv" --png "$tmp/plan.png"
head -1 "$tmp/ref.csv" | grep -q '^t,x,y,yaw,v,omega$' || { echo "FAIL: reference header"; fail=1; }
head -1 "$tmp/path.csv" | grep -q '^x_m,y_m$' || { echo "FAIL: path header"; fail=1; }
[ -s "$tmp/plan.png" ] || { echo "FAIL: no plan.png"; fail=1; }
ls "$tmp" | grep -q '\.tmp' && { echo "FAIL: temporary files left"; fail=1; }
expect 0 "wrote" -- "$strnav" map demo --out "$tmp/demo.yaml"
cmp -s "$tmp/demo.png" "$source_dir/data/maps/demo.png" || { echo "FAIL: demo map differs from the shipped one"; fail=1; }
expect 0 "maze map, seed 2, 300 x 300 cells of 0.05 m" -- "$strnav" map generate --kind maze --seed 2 \
  --out "$tmp/maze.yaml"
[ -s "$tmp/maze.pgm" ] || { echo "FAIL: no maze.pgm"; fail=1; }
expect 0 "smoothing" -- "$strnav" bench planning --map "$tmp/maze.yaml" --queries 3 --json "$tmp/maze_b1.json"
grep -q '"per_query"' "$tmp/maze_b1.json" || { echo "FAIL: no per_query in the B1 JSON"; fail=1; }
# Every query is drivable: smoothed within the curvature limit, or handed to the hybrid
# planner, which finds it.
python3 - "$tmp/maze_b1.json" <<'PY' || { echo "FAIL: a maze query is not drivable"; fail=1; }
import json, sys
for q in json.load(open(sys.argv[1]))["planners"]["improved_smoothed"]["per_query"]:
    assert q["smoothed"] or q["hybrid"]["status"] == "found", q
PY
expect 2 "forest" -- "$strnav" map generate --kind forest --out "$tmp/f.yaml"
expect 2 "resolution" -- "$strnav" map generate --kind open --resolution 0 --out "$tmp/f.yaml"
expect 2 "width" -- "$strnav" map generate --kind open --width nan --out "$tmp/f.yaml"
expect 2 "cells" -- "$strnav" map generate --kind open --resolution 0.01 --width 500 --height 500 \
  --out "$tmp/f.yaml"
[ -e "$tmp/f.yaml" ] && { echo "FAIL: map generate wrote a file on bad input"; fail=1; }
expect 2 "choose one" -- "$strnav" bench planning --suite --map "$tmp/maze.yaml"
# Output folders: made only where their parent exists, never over a file.
expect 2 "parent folder .*/no/such does not exist" -- "$strnav" demo --out "$tmp/no/such/dir"
[ -e "$tmp/no" ] && { echo "FAIL: demo made a tree of folders"; fail=1; }
expect 2 "exists and is not a folder" -- "$strnav" demo --out "$tmp/maze.yaml"
arena="${STRNAV_DATA_DIR:-$source_dir/data}/movingai/arena.map"
if [ -f "$arena" ]; then
  expect 0 "0 failed" -- "$strnav" bench movingai --map "$arena" --scen "$arena.scen"
  expect 2 "expected 'version 1'" -- "$strnav" bench movingai --map "$arena" --scen "$map"
  # Jump Point Search against the A* on the same queries: 0 length errors for both.
  expect 0 "(jps): 130 scenarios, 0 failed, 0 length errors" -- \
    "$strnav" bench movingai --map "$arena" --planner jps --compare baseline
  expect 0 "against baseline: 0 failed, 0 length errors" -- \
    "$strnav" bench movingai --map "$arena" --planner jps --compare baseline --json "$tmp/b2.json"
  grep -q '"speedup_mean"' "$tmp/b2.json" || { echo "FAIL: no speedup_mean in the B2 JSON"; fail=1; }
  expect 2 "once per map" -- "$strnav" bench movingai --map "$arena" --map "$arena" --scen "$arena.scen"
else
  echo "skip: missing data file $arena"
fi

# Tracking: bad input exits 2 naming it, leaving no output; a good run writes its files.
expect 2 "cannot open" -- "$strnav" track --trajectory "$tmp/none.csv" --out "$tmp/trk_bad"
printf 't,x,y\n0,0,0\n' > "$tmp/bad_ref.csv"
expect 2 "bad_ref.csv:1: expected the header" -- "$strnav" track --trajectory "$tmp/bad_ref.csv" --out "$tmp/trk_bad"
printf 'plant:\n  delay: 1\n' > "$tmp/bad_profile.yaml"
expect 2 "bad_profile.yaml:2: plant.delay: unknown key" -- "$strnav" track --profile "$tmp/bad_profile.yaml" --out "$tmp/trk_bad"
printf 'q: [1, 2]\n' > "$tmp/bad_ctrl.yaml"
expect 2 "bad_ctrl.yaml:1: q: expected a list of 3 numbers" -- "$strnav" track --config "$tmp/bad_ctrl.yaml" --out "$tmp/trk_bad"
printf 'solver: nope\n' > "$tmp/bad_solver.yaml"
expect 2 "nope" -- "$strnav" track --config "$tmp/bad_solver.yaml" --out "$tmp/trk_bad"
expect 2 "controller" -- "$strnav" track --controller pid
expect 2 "catch-up" -- "$strnav" track --catch-up -0.1 --out "$tmp/trk_bad"
expect 2 "crawl" -- "$strnav" track --crawl abc --out "$tmp/trk_bad"
[ -e "$tmp/trk_bad" ] && { echo "FAIL: track wrote output on bad input"; fail=1; }
expect 0 "medians over them" -- "$strnav" bench tracking --help
expect 2 "seeds must be in \[1, 1000\], got 0" -- "$strnav" bench tracking --seeds 0 --json "$tmp/b3.json" --out "$tmp/b3_bad"
expect 2 "got 1001" -- "$strnav" bench tracking --seeds 1001 --json "$tmp/b3.json" --out "$tmp/b3_bad"
expect 2 "seeds" -- "$strnav" bench tracking --seeds abc --out "$tmp/b3_bad"
[ -e "$tmp/b3_bad" ] || [ -e "$tmp/b3.json" ] && { echo "FAIL: bench tracking wrote output on bad input"; fail=1; }
# Two noise seeds (a few seconds): the realistic rows are the medians of their seeds, the
# ideal rows run once, and the paired block's wins agree with its ratios.
expect 0 "paired over seeds 3..4" -- "$strnav" bench tracking --no-ablation --controllers mpc,agmpc --seeds 2 --seed 3 --json "$tmp/b3.json" --out "$tmp/b3"
/usr/bin/python3 - "$tmp/b3.json" <<'PY' || { echo "FAIL: bench tracking --seeds JSON"; fail=1; }
import json, sys
j = json.load(open(sys.argv[1]))
assert j["seeds"] == 2 and j["seed"] == 3
rows = {(r["profile"], r["trajectory"], r["speed_mps"], r["controller"]): r for r in j["rows"]}
for k, r in rows.items():
    ps = r["rmse_crosstrack_m_per_seed"]
    if k[0] == "ideal":
        assert r["seeds"] == 1 and ps == [r["rmse_crosstrack_m"]], k
    else:
        assert r["seeds"] == 2 and len(ps) == 2 and ps[0] != ps[1], k
        assert abs(r["rmse_crosstrack_m"] - 0.5 * (ps[0] + ps[1])) < 1e-15, k
assert len(j["paired"]) == 6
for p in j["paired"]:
    m = rows[(p["profile"], p["trajectory"], p["speed_mps"], "mpc")]["rmse_crosstrack_m_per_seed"]
    a = rows[(p["profile"], p["trajectory"], p["speed_mps"], "agmpc")]["rmse_crosstrack_m_per_seed"]
    rs = p["ratio_per_seed"]
    assert rs == [a[i] / m[i] for i in range(2)], p
    assert p["wins"] == sum(x < 1 for x in rs), p
    assert p["ratio_min"] == min(rs) and p["ratio_max"] == max(rs), p
    assert abs(p["ratio_median"] - 0.5 * (rs[0] + rs[1])) < 1e-15, p
PY
# bench floor: bad input leaves no JSON; a small run (a circle, 3 iterations) writes
# its keys, the floor at most the replay of the controller it started from.
expect 0 "best open-loop steering" -- "$strnav" bench floor --help
expect 2 "unknown controller 'foo'" -- "$strnav" bench floor --controllers foo --json "$tmp/floor.json"
expect 2 "max-iterations must be >= 1" -- "$strnav" bench floor --max-iterations 0 --json "$tmp/floor.json"
expect 2 "unknown trajectory\|cannot\|trajectory" -- "$strnav" bench floor --trajectory /no/such.csv --json "$tmp/floor.json"
printf 'controller: foo\n' > "$tmp/start_bad.yaml"
expect 2 "unknown controller\|controller" -- "$strnav" bench floor --start-configs "$tmp/start_bad.yaml" --json "$tmp/floor.json"
expect 2 "no/such/start.yaml" -- "$strnav" bench floor --start-configs /no/such/start.yaml --json "$tmp/floor.json"
[ -e "$tmp/floor.json" ] && { echo "FAIL: bench floor wrote output on bad input"; fail=1; }
printf 'controller: mpc\nhorizon: 10\n' > "$tmp/start_mpc.yaml"
expect 0 "floor" -- "$strnav" bench floor --trajectory circle --profile ideal --speeds 1.5 --controllers agmpc --start-configs "$tmp/start_mpc.yaml" --max-iterations 3 --json "$tmp/floor.json"
/usr/bin/python3 - "$tmp/floor.json" "$tmp/start_mpc.yaml" <<'PY' || { echo "FAIL: bench floor JSON"; fail=1; }
import json, sys
r = json.load(open(sys.argv[1]))["rows"][0]
c = r["controllers"][0]
assert r["trajectory"] == "circle" and r["speed_mps"] == 1.5 and c["controller"] == "agmpc", r
assert r["floor_rmse_crosstrack_m"] <= c["replay_rmse_crosstrack_m"] + 1e-12, r
assert abs(c["replay_rmse_crosstrack_m"] - c["noise_free_rmse_crosstrack_m"]) < 0.02 * c["noise_free_rmse_crosstrack_m"], c
assert c["noise_free_rmse_crosstrack_m"] == c["rmse_crosstrack_m"], c  # the ideal profile has no noise
assert r["windows"] and sum(w["ticks"] for w in r["windows"]) == r["ticks"], r
s = r["controllers"][1]  # the --start-configs file: its own controller, named after the file
assert s["controller"] == "mpc" and s["name"] == "mpc@" + sys.argv[2] and s["config"] == sys.argv[2], s
assert c["name"] == "agmpc" and c["config"] == "", c
assert r["floor_rmse_crosstrack_m"] <= s["replay_rmse_crosstrack_m"] + 1e-12, r
assert [w["sum_sq_by_start"][i][0] for w in r["windows"] for i in (0, 1)] == ["agmpc", s["name"]] * len(r["windows"]), r
PY
expect 0 "cross-track RMSE" -- "$strnav" track --trajectory circle --speed 1.0 --out "$tmp/trk"
for f in track.csv summary.json; do
  [ -s "$tmp/trk/$f" ] || { echo "FAIL: track did not write $f"; fail=1; }
done
grep -q '"rmse_crosstrack_m"' "$tmp/trk/summary.json" || { echo "FAIL: summary lacks rmse"; fail=1; }
grep -q '"catch_up_mps": null' "$tmp/trk/summary.json" || { echo "FAIL: limits not off by default"; fail=1; }
# The missions' command layer in the closed loop.
expect 0 "completed" -- "$strnav" track --trajectory circle --speed 1.0 --catch-up 0.15 --crawl 0.1 --out "$tmp/trk_lim"
grep -q '"catch_up_mps": 0.15' "$tmp/trk_lim/summary.json" || { echo "FAIL: summary lacks catch_up_mps"; fail=1; }
# The realistic profile takes its tuned controller file by default (the ideal
# profile's built-in weights diverged on the realistic lemniscate).
expect 0 "; completed" -- "$strnav" track --profile realistic --trajectory lemniscate --out "$tmp/trk_real"
# Simulator: bad scenarios exit 2 naming the key and line, leaving no output; a short
# run writes the TUM file, the CSV, the summary and the bag (no temporary left).
room="$source_dir/data/scenarios/box_room.yaml"
expect 2 "not found" -- "$strnav" sim --scenario "$tmp/none.yaml" --out "$tmp/sim_bad"
printf 'duration_s: 1\nstart: {x_m: 0, y_m: 0}\nsensors:\n  imu: {rate_hz: -1}\n' > "$tmp/neg.yaml"
expect 2 "neg.yaml:4: sensors.imu.rate_hz: must be > 0" -- "$strnav" sim --scenario "$tmp/neg.yaml" --out "$tmp/sim_bad" --record "$tmp/sim_bad.bag"
printf 'duration_s: 1\nstart: {x_m: 0, y_m: 0}\nspeed: 3\n' > "$tmp/unknown.yaml"
expect 2 "unknown.yaml:3: speed: unknown key" -- "$strnav" sim --scenario "$tmp/unknown.yaml" --out "$tmp/sim_bad"
printf 'duration_s: 1\nstart: {x_m: 5, y_m: -0.1}\n' > "$tmp/inside.yaml"
cat "$room" | sed -n '/^world:/,/^sensors:/p' | sed '$d' >> "$tmp/inside.yaml"
expect 2 "inside an obstacle" -- "$strnav" sim --scenario "$tmp/inside.yaml" --out "$tmp/sim_bad"
expect 2 "duration" -- "$strnav" sim --scenario "$room" --duration -1 --out "$tmp/sim_bad"
[ -e "$tmp/sim_bad" ] || [ -e "$tmp/sim_bad.bag" ] && { echo "FAIL: sim output written on a failed run"; fail=1; }
expect 0 "realtime factor" -- "$strnav" sim --scenario "$room" --duration 0.5 --out "$tmp/sim" --record "$tmp/sim/room.bag"
[ "$(grep -vc '^#' "$tmp/sim/ground_truth.tum")" -eq 50 ] || { echo "FAIL: ground_truth.tum should have 50 poses"; fail=1; }
head -1 "$tmp/sim/states.csv" | grep -q '^t_s,x_m,y_m,yaw_rad,' || { echo "FAIL: states.csv header"; fail=1; }
grep -q '"realtime_factor"' "$tmp/sim/summary.json" || { echo "FAIL: summary.json"; fail=1; }
[ -s "$tmp/sim/room.bag" ] || { echo "FAIL: no bag"; fail=1; }
ls "$tmp/sim" | grep -q '\.tmp' && { echo "FAIL: temporary files left by sim"; fail=1; }
if command -v rosbag > /dev/null; then
  rosbag info "$tmp/sim/room.bag" | grep -q '/points .* 5 msgs' || { echo "FAIL: rosbag info"; fail=1; }
fi

# A tracked drive in the simulator: the controller replaces the scripted commands.
expect 0 "tracked circle at 0.80 m/s with agmpc" -- "$strnav" sim --scenario "$room" --duration 2 \
  --controller agmpc --trajectory circle --speed 0.8 --out "$tmp/sim_tracked"
grep -q '"tracking"' "$tmp/sim_tracked/summary.json" || { echo "FAIL: sim summary lacks tracking"; fail=1; }
expect 2 "cannot open" -- "$strnav" sim --scenario "$room" --trajectory "$tmp/none.csv" --out "$tmp/sim_bad2"
[ -e "$tmp/sim_bad2" ] && { echo "FAIL: sim wrote output on bad input"; fail=1; }

# The demo mission: bad input exits 2; the default mission reaches every goal without
# a collision and writes its files.
expect 2 "inside an (inflated) obstacle" -- "$strnav" demo --start 0.1,0.1 --out "$tmp/demo_bad"
expect 2 "expected x,y" -- "$strnav" demo --goals 3 --out "$tmp/demo_bad"
[ -e "$tmp/demo_bad" ] && { echo "FAIL: demo wrote output on bad input"; fail=1; }
expect 0 "4/4 goals reached" -- "$strnav" demo --out "$tmp/demo"
# Every goal inside an obstacle: nothing driven, nothing measured (null, not NaN or 1e9).
expect 1 "nothing to measure" -- "$strnav" demo --goals 0.5,0.5 --out "$tmp/demo_none"
grep -q '"min_clearance_m": null' "$tmp/demo_none/summary.json" &&
  grep -q '"rmse_crosstrack_m": null' "$tmp/demo_none/summary.json" ||
  { echo "FAIL: an undriven demo's summary.json lacks null figures"; fail=1; }
for f in summary.json timeseries.csv truth.tum estimate.tum demo.png; do
  [ -s "$tmp/demo/$f" ] || { echo "FAIL: demo did not write $f"; fail=1; }
done
if command -v python3 >/dev/null; then
python3 - "$tmp/demo/summary.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
assert j["goals_reached"] == j["goals_total"] == 4, j["goals_reached"]
assert j["collisions"] == 0, j["collisions"]
assert j["collision_ticks"] == {"map": 0, "moving_obstacles": 0}, j["collision_ticks"]
assert j["detours"] >= 1, "no pedestrian was avoided"
assert j["rmse_crosstrack_m"] < 0.5, j["rmse_crosstrack_m"]
for k in ("localization_ate_m", "solve_us", "realtime_factor"):
    assert k in j, k
print("ok: demo summary", j["goals_reached"], j["rmse_crosstrack_m"])
PY
else
  echo "skip: no python3 to read the demo summary"
fi
# Random missions: a tiny run prints the table and writes the JSON keys.
"$strnav" bench navigation --missions 2 --goals 1 --json "$tmp/nav.json" > "$tmp/nav.txt" 2>&1
for key in '"missions"' '"success_rate"' '"collisions"' '"mean_time_to_goal_s"' \
    '"rmse_crosstrack_m"' '"localization_ate_m"' '"realtime_factor"' '"maps"'; do
  grep -q "$key" "$tmp/nav.json" || { echo "FAIL: bench navigation JSON lacks $key"; fail=1; }
done
expect 2 "missions" -- "$strnav" bench navigation --missions 0
expect 2 "only" -- "$strnav" bench navigation --only -1
expect 2 "not a directory" -- "$strnav" bench all --data "$tmp/no_such_dir" --out "$tmp/all"
[ -e "$tmp/all" ] && { echo "FAIL: bench all made its folder on bad input"; fail=1; }
expect 0 "B1-B5" -- "$strnav" bench all --help
expect 2 "localization" -- "$strnav" demo --localization gps
# Tuning: bad input exits 2 naming it (the search-space file by line and key); a tiny
# random search writes its files; an interrupted one resumes to the same result; jobs
# emitted for a scheduler and collected give the same result as a local grid.
# (CLI11 appends repeated list options, so each call gives --params and --seed once.)
tune_base=("$strnav" tune --controller agmpc --profile realistic --train circle --speeds 1.0)
tune=("${tune_base[@]}" --validate-speeds 1.4 --seed 3)
expect 2 "unknown parameter group 'Kp'" -- "${tune[@]}" --params Kp --out "$tmp/tune_bad"
printf 'r: {lower: [0.1], upper: [1, 2]}\n' > "$tmp/bad_space.yaml"
expect 2 "bad_space.yaml:1: r.lower: needs 2 numbers, got 1" -- "${tune[@]}" --space "$tmp/bad_space.yaml" --out "$tmp/tune_bad"
printf 'r: {lower: [0.1, 0.1], upper: [1, 2]}\nq: {lower: [1, 1, 1], upper: [2, 2, 2], scale: exp}\n' > "$tmp/bad_space.yaml"
expect 2 "bad_space.yaml:2: q.scale: 'exp' is not one of log|linear" -- "${tune[@]}" --space "$tmp/bad_space.yaml" --out "$tmp/tune_bad"
expect 2 "search: method: 'annealing' is not" -- "${tune[@]}" --method annealing --out "$tmp/tune_bad"
expect 2 "needs gradients" -- "${tune[@]}" --method nlopt:slsqp --out "$tmp/tune_bad"
expect 2 "budget" -- "${tune[@]}" --budget 0 --out "$tmp/tune_bad"
expect 2 "fewer than 2 points per axis" -- "${tune[@]}" --method grid --budget 3 --out "$tmp/tune_bad"
expect 2 "exclude each other" -- "${tune[@]}" --emit-jobs "$tmp/jobs.jsonl" --collect "$tmp" --out "$tmp/tune_bad"
expect 2 "only grid and random" -- "${tune[@]}" --method nlopt:bobyqa --emit-jobs "$tmp/jobs.jsonl" --out "$tmp/tune_bad"
expect 2 "no held-out run" -- "${tune_base[@]}" --validate circle --validate-speeds 1.0 --out "$tmp/tune_bad"
expect 2 "cannot open" -- "${tune[@]}" --train "$tmp/none.csv" --out "$tmp/tune_bad"
[ -e "$tmp/tune_bad" ] || [ -e "$tmp/jobs.jsonl" ] && { echo "FAIL: tune wrote output on bad input"; fail=1; }
expect 0 "held-out cross-track RMSE" -- "${tune[@]}" --params R --method random --budget 5 --threads 2 --out "$tmp/tune"
for f in best.yaml report.json evaluations.jsonl evaluations.csv settings.json; do
  [ -s "$tmp/tune/$f" ] || { echo "FAIL: tune did not write $f"; fail=1; }
done
[ "$(wc -l < "$tmp/tune/evaluations.jsonl")" -eq 5 ] || { echo "FAIL: 5 evaluation records expected"; fail=1; }
expect 0 "cross-track RMSE" -- "$strnav" track --trajectory circle --profile realistic --config "$tmp/tune/best.yaml" --out "$tmp/tune_track"
expect 2 "exists: pass --resume" -- "${tune[@]}" --params R --method random --budget 5 --out "$tmp/tune"
expect 2 "settings.json: key 'seed' was 3, now 4" -- "${tune_base[@]}" --validate-speeds 1.4 --params R --seed 4 --method random --budget 5 --resume --out "$tmp/tune"
# The paper's mpc baseline has no longitudinal weight: tuning it does not search q0.
expect 0 "q0 is not searched" -- "$strnav" tune --controller mpc --profile realistic --train circle --speeds 1.0 --validate-speeds 1.4 --params Q --method random --budget 2 --threads 2 --out "$tmp/tune_mpc"
grep -q '"q0"' "$tmp/tune_mpc/evaluations.jsonl" && { echo "FAIL: mpc tuning searched q0"; fail=1; }
# A 2 x 2 grid lies on the bounds: the report says where the optimum touches them.
expect 0 "on the bounds of the search space in r0" -- "${tune[@]}" --params R --method grid --budget 4 --threads 2 --out "$tmp/tune_bounds"
grep -q '"r0": "lower"' "$tmp/tune_bounds/report.json" || { echo "FAIL: report.json lacks at_bounds"; fail=1; }
# Interrupted after two records and half of a third: --resume (on one thread) ends
# with the same best config as the uninterrupted run on two.
mkdir -p "$tmp/tune_cut"; cp "$tmp/tune/settings.json" "$tmp/tune_cut/"
{ head -2 "$tmp/tune/evaluations.jsonl"; sed -n 3p "$tmp/tune/evaluations.jsonl" | head -c 40; } > "$tmp/tune_cut/evaluations.jsonl"
expect 0 "dropping a truncated last record" -- "${tune[@]}" --params R --method random --budget 5 --threads 1 --resume --out "$tmp/tune_cut"
cmp -s "$tmp/tune/best.yaml" "$tmp/tune_cut/best.yaml" || { echo "FAIL: resumed tuning differs"; fail=1; }
[ "$(wc -l < "$tmp/tune_cut/evaluations.jsonl")" -eq 5 ] || { echo "FAIL: resume should add 3 records"; fail=1; }
# A journal record with an absurd objective is refused, not made the best point.
mkdir -p "$tmp/tune_bad_journal"; cp "$tmp/tune/settings.json" "$tmp/tune_bad_journal/"
{ head -1 "$tmp/tune/evaluations.jsonl" | sed 's/"objective":[^,]*/"objective":-1e308/'; } > "$tmp/tune_bad_journal/evaluations.jsonl"
expect 2 "evaluations.jsonl:1: objective -1e+308 is not within" -- "${tune[@]}" --params R --method random --budget 5 --threads 1 --resume --out "$tmp/tune_bad_journal"
[ -e "$tmp/tune_bad_journal/best.yaml" ] && { echo "FAIL: best.yaml from a bad journal"; fail=1; }
# Beyond one machine: one command per grid point (5 values of dt_s), run here one by one, collected.
expect 0 "wrote 5 jobs" -- "${tune[@]}" --method grid --budget 5 --params dt --emit-jobs "$tmp/jobs.jsonl" --out "$tmp/tune_jobs"
python3 -c 'import json,sys; [print(json.loads(l)["command"]) for l in open(sys.argv[1])]' "$tmp/jobs.jsonl" > "$tmp/jobs.sh"
bash -e "$tmp/jobs.sh" > /dev/null || { echo "FAIL: a job failed"; fail=1; }
expect 0 "collected 5 of 5 evaluations" -- "${tune[@]}" --method grid --budget 5 --params dt --collect "$tmp/tune_jobs/jobs" --out "$tmp/tune_jobs"
# Job results that are not: a truncated file, an objective of 1e300, another search's index.
mkdir -p "$tmp/bad_jobs"
first=$(ls "$tmp/tune_jobs/jobs/"*.json | head -1)
head -c 40 "$first" > "$tmp/bad_jobs/cut.json"
expect 2 "cut.json: not JSON" -- "${tune[@]}" --method grid --budget 5 --params dt --collect "$tmp/bad_jobs" --out "$tmp/tune_bad_jobs"
python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); j["objective"]=1e300; json.dump(j, open(sys.argv[2], "w"))' "$first" "$tmp/bad_jobs/cut.json"
expect 2 "objective 1e+300 is not within" -- "${tune[@]}" --method grid --budget 5 --params dt --collect "$tmp/bad_jobs" --out "$tmp/tune_bad_jobs"
python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); j["index"]=7; json.dump(j, open(sys.argv[2], "w"))' "$first" "$tmp/bad_jobs/cut.json"
expect 2 "key 'index' = 7 is not a point of this search" -- "${tune[@]}" --method grid --budget 5 --params dt --collect "$tmp/bad_jobs" --out "$tmp/tune_bad_jobs"
[ -e "$tmp/tune_bad_jobs/best.yaml" ] && { echo "FAIL: best.yaml from bad job results"; fail=1; }
expect 0 "held-out" -- "${tune[@]}" --method grid --budget 5 --params dt --out "$tmp/tune_grid"
cmp -s "$tmp/tune_grid/best.yaml" "$tmp/tune_jobs/best.yaml" || { echo "FAIL: collected jobs differ from the local grid"; fail=1; }
python3 - "$tmp/tune/report.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
for k in ("default", "tuned"):
    for m in ("train_rmse_m", "validation_rmse_m", "steer_rate_rms_rad_s"):
        assert j[k][m] > 0, (k, m)
assert j["evaluations"] == 5 and j["method"] == "random" and j["seed"] == 3, j
assert set(j["tuned_parameters"]) == {"r0", "r1"}, j["tuned_parameters"]
assert j["wall_s"] > 0
print("ok: tune report keys")
PY

# 3D: a cloud map -> occupancy grid that `plan` reads; bad inputs exit 2.
{
  printf '# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n'
  printf 'WIDTH 6\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\nDATA ascii\n'
  printf '0 0 0\n10 10 0\n5 5 1\n5.2 5 1\n5 5 3\n2 8 0.05\n'
} > "$tmp/c.pcd"
expect 0 "1 occupied" -- "$strnav" map from-cloud --cloud "$tmp/c.pcd" --z-min 0.2 --z-max 1.5 \
    --resolution 0.5 --out "$tmp/c.yaml"
expect 0 "length" -- "$strnav" plan --map "$tmp/c.yaml" --start 1,1 --goal 9,9
expect 2 "z_min_m" -- "$strnav" map from-cloud --cloud "$tmp/c.pcd" --z-min 2 --z-max 1 \
    --out "$tmp/d.yaml"
expect 2 "c.xyz" -- "$strnav" map from-cloud --cloud "$tmp/c.xyz" --out "$tmp/d.yaml"
[ -e "$tmp/d.yaml" ] && { echo "FAIL: map written on a failed run"; fail=1; }
expect 2 "missing data file" -- "$strnav" bench icp3d --data "$tmp/none" --json "$tmp/i.json"
[ -e "$tmp/i.json" ] && { echo "FAIL: icp3d JSON written on a failed run"; fail=1; }
expect 0 "PCL's ICP and GICP" -- "$strnav" bench icp3d --help
expect 2 "coarse-points" -- "$strnav" bench icp3d --coarse-points -1 --json "$tmp/i.json"
expect 2 "basin-deg" -- "$strnav" bench icp3d --basin 3 --basin-deg 200 --json "$tmp/i.json"
expect 2 "basin" -- "$strnav" bench icp3d --basin -2 --json "$tmp/i.json"
expect 2 "max-iterations" -- "$strnav" bench icp3d --max-iterations 0 --json "$tmp/i.json"
expect 2 "coarse-max-iterations" -- "$strnav" bench icp3d --coarse-max-iterations 0 --json "$tmp/i.json"
# Past the option parser: rejected inside the run, before any output.
expect 2 "basin-m" -- "$strnav" bench icp3d --basin 2 --basin-m nan --data "$tmp" --json "$tmp/i.json"
[ -e "$tmp/i.json" ] && { echo "FAIL: icp3d JSON written on a failed run"; fail=1; }

# Files that are not regular files: a FIFO (its open would block for ever) and a link to
# /dev/zero (read for ever), given to every kind of reader: "not a regular file", exit 2,
# at once (timeout turns a hang into exit 124).
mkfifo "$tmp/fifo"
ln -s /dev/zero "$tmp/zero"
for bad in "$tmp/fifo" "$tmp/zero"; do
  for kind in yaml map scen tum csv jsonl pgm; do ln -sf "$bad" "$tmp/not_a_file.$kind"; done
  n="$tmp/not_a_file"
  expect 2 "not a regular file" -- timeout 20 "$strnav" sim --scenario "$n.yaml" --out "$tmp/nf"
  expect 2 "not a regular file" -- timeout 20 "$strnav" plan --map "$n.yaml" --start 1,1 --goal 2,2
  expect 2 "not a regular file" -- timeout 20 "$strnav" plan --map "$n.map" --start 1,1 --goal 2,2
  printf 'image: not_a_file.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n' \
    > "$tmp/image.yaml"
  expect 2 "not_a_file.pgm': not a regular file" -- timeout 20 "$strnav" plan --map "$tmp/image.yaml" \
    --start 1,1 --goal 2,2
  expect 2 "not a regular file" -- timeout 20 "$strnav" bench movingai --map "$source_dir/data/movingai/arena.map" \
    --scen "$n.scen" --json "$tmp/nf.json"
  expect 2 "not a regular file" -- timeout 20 "$strnav" eval traj --ref "$n.tum" --est "$n.tum"
  expect 2 "not a regular file" -- timeout 20 "$strnav" track --trajectory "$n.csv"
  expect 2 "not a regular file" -- timeout 20 "$strnav" track --profile "$n.yaml"
  expect 2 "not a regular file" -- timeout 20 "$strnav" tune --space "$n.yaml" --budget 1 --out "$tmp/nf"
done
[ -e "$tmp/nf" ] || [ -e "$tmp/nf.json" ] && { echo "FAIL: output written for a non-regular input"; fail=1; }

# A run stopped by a signal (Ctrl-C, kill, a closed terminal) while it records a bag dies of
# that signal and leaves no file behind: no bag, no temporary, nothing in its folder.
for sig in INT TERM HUP; do
  "$strnav" demo --out "$tmp/killed_$sig" --record "$tmp/killed_$sig.bag" > /dev/null 2>&1 &
  pid=$!
  # Wait for the bag's temporary (the recording under way), at most 20 s.
  for _ in $(seq 100); do
    compgen -G "$tmp/killed_$sig.bag.tmp.*" > /dev/null && break
    sleep 0.2
  done
  compgen -G "$tmp/killed_$sig.bag.tmp.*" > /dev/null || { echo "FAIL: no recording under way"; fail=1; }
  sleep 0.5
  kill -"$sig" "$pid"
  wait "$pid" 2> /dev/null
  rc=$?
  [ "$rc" -gt 128 ] || { echo "FAIL: demo after SIG$sig exited $rc (it had finished?)"; fail=1; }
  left=$(find "$tmp" -name "killed_$sig*" -type f)
  [ -z "$left" ] || { echo "FAIL: SIG$sig left $left"; fail=1; }
  echo "ok: demo killed by SIG$sig (exit $rc) left no file"
done

exit $fail
