#!/usr/bin/env bash
# Latency of topograsp-ros's ROS 2 node next to the planner's own time (docs/ros.md): starts
# `topograsp-ros ros2 --rmw cyclonedds` on a DDS domain of its own (loopback only), then runs
# the ros2_latency example (CALLS plan_grasps calls with SCENE as a PointCloud2, then
# Planner::plan CALLS times).
#   bench/ros2-latency.sh [SCENE] [CALLS] [cargo profile args, e.g. --release]
# Stops the node on exit.
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-../shared/haf/table2_mult_obj_rcs_1428580941635676.pcd}"
calls="${2:-20}"
shift $(( $# < 2 ? $# : 2 ))
cargo build -q -p topograsp-ros --bin topograsp-ros --example ros2_latency "$@"
dir=target/debug
for a in "$@"; do [ "$a" = "--release" ] && dir=target/release; done
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( 100 + $$ % 100 ))}"
log="$(mktemp)"
pid=""
cleanup() {
  [ -n "$pid" ] && kill -TERM -- "-$pid" 2>/dev/null || true
  rm -f "$log"
}
trap cleanup EXIT
setsid "$dir/topograsp-ros" ros2 --rmw cyclonedds 2> "$log" & pid=$!
echo "load average before: $(cat /proc/loadavg)"
"$dir/examples/ros2_latency" "$scene" "$calls"
echo "load average after:  $(cat /proc/loadavg)"
sleep 0.5; echo "node side (last calls):"; tail -n 3 "$log"
