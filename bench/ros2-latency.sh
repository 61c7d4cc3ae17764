#!/usr/bin/env bash
# Latency of topograsp-ros's ROS 2 node next to the planner's own time (docs/ros.md): starts
# `topograsp-ros ros2 --rmw cyclonedds` on a DDS domain of its own (loopback only) and sends
# SCENE CALLS times as a plan_grasps request from the Cyclone DDS peer (tests/ros2/dds_peer.py
# in the test virtualenv python/.venv), then runs Planner::plan CALLS times on the same points
# (the ros2_latency example, which also writes the points the peer sends).
#   bench/ros2-latency.sh [SCENE] [CALLS] [cargo profile args, e.g. --release]
# Needs python/.venv with cyclonedds (scripts/install-test-deps.sh). Stops the node on exit.
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-../shared/haf/table2_mult_obj_rcs_1428580941635676.pcd}"
calls="${2:-20}"
shift $(( $# < 2 ? $# : 2 ))
cargo build -q -p topograsp-ros --bin topograsp-ros --example ros2_latency "$@"
dir=target/debug
for a in "$@"; do [ "$a" = "--release" ] && dir=target/release; done
py=python/.venv/bin/python
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( 100 + $$ % 100 ))}"
tmp="$(mktemp -d)"
pid=""
cleanup() {
  [ -n "$pid" ] && kill -TERM -- "-$pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
setsid "$dir/topograsp-ros" ros2 --rmw cyclonedds 2> "$tmp/node.log" & pid=$!
echo "load average before: $(cat /proc/loadavg)"
"$dir/examples/ros2_latency" "$scene" "$calls" "$tmp/scene.pcd"
"$py" crates/topograsp-ros/tests/ros2/dds_peer.py service "$tmp/scene.pcd" --calls "$calls" \
  --timeout 300 > "$tmp/peer.json"
"$py" - "$tmp/peer.json" <<'PY'
import json, sys
calls = json.load(open(sys.argv[1]))["calls"]
def stats(v):
    v = sorted(x * 1e3 for x in v)
    return f"min {v[0]:.1f} / median {v[len(v) // 2]:.1f} / max {v[-1]:.1f} ms"
print(f"  ROS 2 request -> response (peer side):   {stats([c['seconds'] for c in calls])}")
print(f"    of which the peer's write (Python CDR): {stats([c['write_seconds'] for c in calls])}")
print(f"    after the write (DDS, node, reply):    {stats([c['seconds'] - c['write_seconds'] for c in calls])}")
print(f"  the node's planner time (in responses):  {stats([c['planner_time_s'] for c in calls])}")
PY
echo "load average after:  $(cat /proc/loadavg)"
echo "node side (last calls):"; tail -n 3 "$tmp/node.log"
