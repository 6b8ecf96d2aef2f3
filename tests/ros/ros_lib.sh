# Shared by the ROS test scripts (sourced): a scratch folder, a rosmaster of its own on a
# free loopback port (ROS_MASTER_URI on 127.0.0.1 only, logs in the scratch folder),
# and at exit every process started here stopped and the folder removed.
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
# The port: one the kernel hands out free (a race with another program is possible but
# the master then fails at once and the test says so).
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOSTNAME=127.0.0.1
export ROS_HOME="$tmp/ros_home" ROS_LOG_DIR="$tmp/ros_log"
start_master() {
  rosmaster --core -p "$port" >"$tmp/master.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 100); do
    rosparam list >/dev/null 2>&1 && return 0
    sleep 0.1
  done
  echo "FAIL: rosmaster did not start on port $port: $(cat "$tmp/master.log")"
  exit 1
}
# start NAME command...: in the background, output in $tmp/NAME.log.
start() {
  local name="$1"; shift
  "$@" >"$tmp/$name.log" 2>&1 &
  pids+=($!)
}
# A JSON figure: json FILE KEY
json() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
