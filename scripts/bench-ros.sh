#!/usr/bin/env bash
# strnav over ROS, measured: the default demo mission in this process (`strnav demo`),
# over ROS in lockstep (strnav_sim_node waits for each answer) and over ROS in real time
# (--realtime 1: the simulator does not wait; the navigator's latencies are a robot's).
# Each run has a rosmaster of its own on a free loopback port. Prints a table and writes
# OUT/ros_bench.json: per run the mission figures and, for the ROS runs, strnav_node's
# latency from an odometry or scan message's arrival to the command that follows
# (median, p99), deadline overruns and missed ticks per minute, and the CPU seconds of
# each node per simulated minute.
#   scripts/bench-ros.sh [BUILD_APPS_DIR] [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
apps="${1:-$here/build/apps}"
out="${2:-$here/out/bench_ros}"
mkdir -p "$out"
data="${STRNAV_DATA_DIR:-$here/data}"
source "$here/tests/ros/ros_lib.sh"
set +e
"$apps/strnav" demo --out "$out/inproc" >"$out/inproc.log" 2>&1
start_master
rosparam set /use_sim_time true
run() {  # run NAME SIM_OPTIONS...
  local name="$1"; shift
  "$apps/strnav_node" _config:="$data/configs/navigator_sim.yaml" _initial_pose:="[16, 9, 0]" \
    _goals:="[[44, 10], [45, 28], [15, 30], [10, 14]]" _stats_json:="$out/$name.node.json" \
    >"$out/$name.node.log" 2>&1 &
  local node=$!
  /usr/bin/time -f "%U %S" -o "$out/$name.sim.cpu" "$apps/strnav_sim_node" --out "$out/$name" "$@" \
    >"$out/$name.sim.log" 2>&1
  kill -INT "$node"; wait "$node"
}
run lockstep
run realtime --realtime 1
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
def summary(name):
    return json.load(open(f"{out}/{name}/summary.json"))
rows, result = [], {}
for name in ("inproc", "lockstep", "realtime"):
    s = summary(name)
    r = {k: s[k] for k in ("goals_reached", "goals_total", "collisions", "rmse_crosstrack_m",
                           "localization_ate_m", "sim_time_s", "wall_s")}
    if name != "inproc":
        n = json.load(open(f"{out}/{name}.node.json"))
        u, st = (float(v) for v in open(f"{out}/{name}.sim.cpu").read().split())
        minutes = s["sim_time_s"] / 60.0
        r.update({
            "odometry_to_command_median_ms": 1e3 * n["odometry_to_command"]["median_s"],
            "odometry_to_command_p99_ms": 1e3 * n["odometry_to_command"]["p99_s"],
            "scan_to_command_median_ms": 1e3 * n["scan_to_command"]["median_s"],
            "scan_to_command_p99_ms": 1e3 * n["scan_to_command"]["p99_s"],
            "tick_wall_median_ms": 1e3 * n["tick_wall_median_s"],
            "tick_wall_p99_ms": 1e3 * n["tick_wall_p99_s"],
            "deadline_overruns_per_min": n["deadline_overruns"] / minutes,
            "missed_ticks_per_min": n["missed_ticks"] / minutes,
            "node_cpu_s_per_sim_min": n["cpu_s"] / minutes,
            "sim_cpu_s_per_sim_min": (u + st) / minutes,
            "refused_messages": n["refused"],
        })
    result[name] = r
json.dump(result, open(f"{out}/ros_bench.json", "w"), indent=2)
keys = list(result["realtime"].keys())
print("| figure | " + " | ".join(result) + " |")
print("|---|" + "---|" * len(result))
for k in keys:
    cells = []
    for name in result:
        v = result[name].get(k)
        cells.append("" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v)))
    print(f"| {k} | " + " | ".join(cells) + " |")
PY
