#!/usr/bin/env bash
# The main job on bundled data: a bag played into the running kf_estimator node, its outputs
# recorded, the estimation error against the bag's ground truth printed.
#
#   bash scripts/demo.sh [BAG] [MODE] [RATE]
#   (default: bags/broad_01_undisturbed_slow_rotation_A batista 2: a real recording with motion-capture
#   reference, 199 s played at 2x; faster rates can outrun the node on a 2-core machine, which the
#   sample count check at the end reports)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
BAG=${1:-bags/broad_01_undisturbed_slow_rotation_A}
MODE=${2:-batista}
RATE=${3:-2}
WORK=$(mktemp -d -t uav_attitude_est_demo.XXXXXX)
OUT="$WORK/recorded"
NODE_PID=""
RECORD_PID=""
cleanup() {
    for pid in $RECORD_PID $NODE_PID; do
        kill -INT "$pid" 2>/dev/null || true
    done
    wait 2>/dev/null || true
}
trap cleanup EXIT

wait_for() {  # wait_for FILE TEXT [SECONDS]: until TEXT appears in FILE (60 s unless given)
    for _ in $(seq $((${3:-60} * 10))); do
        grep -q "$2" "$1" 2>/dev/null && return 0
        sleep 0.1
    done
    echo "timed out waiting for '$2' in $1:" >&2
    cat "$1" >&2
    return 1
}

echo "== kf_estimator (mode $MODE) on /imu/data_raw, domain $ROS_DOMAIN_ID"
kf_estimator --ros-args -p mode:="$MODE" -p reliability:=reliable -p qos_depth:=1000 >"$WORK/node.log" 2>&1 &
NODE_PID=$!
# the filter compiled (the first run after the set-up: seconds, a minute on a loaded machine) or loaded
# from numba's cache, so that the bag is played into a running filter, not into its start-up queue
wait_for "$WORK/node.log" "filter ready" 300

python -m uav_attitude_est record "$OUT" /attitude_est /gyro_bias /imu/data /roll_pitch /ground_truth/orientation \
    >"$WORK/record.log" 2>&1 &
RECORD_PID=$!
wait_for "$WORK/record.log" "recording /attitude_est"

echo "== playing $BAG at ${RATE}x"
python -m uav_attitude_est play "$BAG" --rate "$RATE" --topics /imu/data_raw /ground_truth/orientation \
    --wait-for /imu/data_raw --wait-for /ground_truth/orientation
sleep 0.5
kill -INT "$RECORD_PID"
wait "$RECORD_PID"
RECORD_PID=""
tail -n 1 "$WORK/record.log"
kill -INT "$NODE_PID"
wait "$NODE_PID"
NODE_PID=""

echo "== estimation error of the live node's /attitude_est against /ground_truth/orientation"
python -m uav_attitude_est evaluate "$OUT" --reference-bag "$BAG" --estimate-topics /attitude_est
echo "(recorded bag: $OUT)"

# No silent data loss: every IMU sample played must have come back as an estimate.
python - "$BAG" "$OUT" <<'PY'
import sys
from uav_attitude_est.data.bags import read_imu, read_quaternions
played = len(read_imu(sys.argv[1], "/imu/data_raw").t)
estimated = len(read_quaternions(sys.argv[2], "/attitude_est")[0])
if estimated != played:
    sys.exit(f"== {played - estimated} of {played} IMU samples got no estimate: the node fell behind (try a lower RATE)")
print(f"== every one of the {played} IMU samples played got an estimate")
PY
