#!/usr/bin/env bash
# The main job on bundled data: a bag played into the running kf_estimator node, its outputs
# recorded, the estimation error against the bag's ground truth printed.
#
#   bash scripts/demo.sh [BAG] [MODE] [RATE]     (default: bags/sim_D_flu batista 4)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
BAG=${1:-bags/sim_D_flu}
MODE=${2:-batista}
RATE=${3:-4}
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

wait_for() {  # wait_for FILE TEXT: until TEXT appears in FILE (60 s at most)
    for _ in $(seq 600); do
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
wait_for "$WORK/node.log" "ready"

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
