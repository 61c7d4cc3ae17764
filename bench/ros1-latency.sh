#!/usr/bin/env bash
# Latency of topograsp-ros's ROS 1 node next to the planner's own time (docs/ros.md):
# starts a roscore on a free loopback port and `topograsp-ros ros1`, then runs the
# ros1_latency example (GOALS goals with SCENE as a PointCloud2, then Planner::plan GOALS times).
#   bench/ros1-latency.sh [SCENE] [GOALS] [cargo profile args, e.g. --release]
# Needs Debian's ros-core (scripts/apt-packages.txt). Stops everything it started on exit.
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-../shared/haf/table2_mult_obj_rcs_1428580941635676.pcd}"
goals="${2:-20}"
shift $(( $# < 2 ? $# : 2 ))
cargo build -q -p topograsp-ros --bin topograsp-ros --example ros1_latency "$@"
dir=target/debug
for a in "$@"; do [ "$a" = "--release" ] && dir=target/release; done
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1
ROS_HOME="$(mktemp -d)"
export ROS_HOME
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM -- "-$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 -- "-$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$p" 2>/dev/null || true
  done
  rm -rf "$ROS_HOME"
}
trap cleanup EXIT
setsid roscore -p "$port" >/dev/null 2>&1 & pids+=($!)
for _ in $(seq 100); do (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && break; sleep 0.1; done
# The node logs one line a goal.
setsid "$dir/topograsp-ros" ros1 2> "$ROS_HOME/node.log" & pids+=($!)
echo "load average before: $(cat /proc/loadavg)"
"$dir/examples/ros1_latency" "$scene" "$goals"
echo "load average after:  $(cat /proc/loadavg)"
sleep 0.5; echo "node side (last goals):"; tail -n 3 "$ROS_HOME/node.log"
