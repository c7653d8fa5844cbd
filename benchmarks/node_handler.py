"""Per-message cost of kf_estimator's handling, the ways of building its outputs side by side (issue 9, goal 2).

    python benchmarks/node_handler.py [--messages 20000] [--mode batista]

In one process, no ROS traffic: the same serialized Imu messages (1 kHz stamps), each taken from
bytes to the four serialized outputs, as a node with a raw subscription and serialized publishing
would, by
- `objects`: rclpy deserializes the Imu, four output messages are built from message objects,
  rclpy serializes them (what kf_estimator did before; rclpy's publish serializes in C the same way);
- `reused objects`: the same, but the four output messages are made once and their fields set;
- `KfHandler.handle_cdr`: the hand-written CDR layouts (nodes/cdr.py), what the node runs (`replay` runs
  `handle_cdr_many`: the same in batch).
Every way runs the same filter step (`AttitudeFilter.update`), also timed alone. Best of 3 passes.
"""

from __future__ import annotations

import argparse
import itertools
import shlex
import sys
import time

from geometry_msgs.msg import Quaternion, QuaternionStamped, Vector3, Vector3Stamped
from node_peers import imu_template
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu

from uav_attitude_est.core.api import make_filter
from uav_attitude_est.core.stamps import stamp_to_seconds
from uav_attitude_est.nodes.kf_handler import KfHandler, kf_config


def messages(n: int) -> list[bytes]:
    msg = imu_template()
    out = []
    for k in range(n):
        msg.header.stamp.sec, msg.header.stamp.nanosec = 1000 + k // 1000, (k % 1000) * 1_000_000
        out.append(serialize_message(msg))
    return out


def with_objects(mode: str, reuse: bool):
    f = make_filter(mode)
    kept = (QuaternionStamped(), Vector3Stamped(), Imu(), Vector3Stamped())

    def handle(data: bytes) -> list[bytes]:
        msg = deserialize_message(data, Imu)
        w, a = msg.angular_velocity, msg.linear_acceleration
        f.update(stamp_to_seconds(msg.header.stamp.sec, msg.header.stamp.nanosec), (w.x, w.y, w.z), (a.x, a.y, a.z))
        q, b, p = f.quaternion, f.gyro_bias, f.tilt_covariance
        covariance = [float(p[0, 0]), float(p[0, 1]), 0.0, float(p[1, 0]), float(p[1, 1]), 0.0, 0.0, 0.0, 1e6]
        if reuse:
            attitude, bias, imu, roll_pitch = kept
            attitude.header.stamp = msg.header.stamp
            attitude.header.frame_id = "attitude_est"
            o = attitude.quaternion
            o.x, o.y, o.z, o.w = (float(v) for v in q)
            bias.header = msg.header
            bias.vector.x, bias.vector.y, bias.vector.z = (float(v) for v in b)
            roll_pitch.header = msg.header
            roll_pitch.vector.x, roll_pitch.vector.y = f.roll, f.pitch
            msg.orientation = o
            msg.orientation_covariance = covariance
            imu = msg
        else:
            quaternion = Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))
            attitude = QuaternionStamped(quaternion=quaternion)
            attitude.header.stamp = msg.header.stamp
            attitude.header.frame_id = "attitude_est"
            bias = Vector3Stamped(header=msg.header, vector=Vector3(x=float(b[0]), y=float(b[1]), z=float(b[2])))
            roll_pitch = Vector3Stamped(header=msg.header, vector=Vector3(x=f.roll, y=f.pitch, z=0.0))
            imu = Imu(
                header=msg.header,
                orientation=quaternion,
                orientation_covariance=covariance,
                angular_velocity=msg.angular_velocity,
                angular_velocity_covariance=msg.angular_velocity_covariance,
                linear_acceleration=msg.linear_acceleration,
                linear_acceleration_covariance=msg.linear_acceleration_covariance,
            )
        return [serialize_message(m) for m in (attitude, bias, imu, roll_pitch)]

    return handle


def filter_only(mode: str):
    f = make_filter(mode)
    stamps = itertools.count(1000.0, 1e-3)

    def handle(data: bytes) -> None:
        f.update(next(stamps), (0.001, -0.002, 0.0005), (0.05, -0.03, 9.81))

    return handle


def best_us(make, data: list[bytes]) -> float:
    """Best of 3 passes over the messages, each with a new handler (the stamps start again)."""
    best = float("inf")
    for _ in range(3):
        handle = make()
        start = time.perf_counter()
        for d in data:
            handle(d)
        best = min(best, time.perf_counter() - start)
    return 1e6 * best / len(data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--messages", type=int, default=20000)
    parser.add_argument("--mode", default="batista")
    args = parser.parse_args()
    print("command: python " + shlex.join(sys.argv))
    data = messages(args.messages)
    ways = {
        "objects (rclpy deserialize, build, serialize)": lambda: with_objects(args.mode, reuse=False),
        "reused objects": lambda: with_objects(args.mode, reuse=True),
        "KfHandler.handle_cdr (CDR layouts)": lambda: KfHandler(kf_config({"mode": args.mode})).handle_cdr,
        "filter step alone (AttitudeFilter.update)": lambda: filter_only(args.mode),
    }
    print(f"{'way (' + args.mode + ')':48s}{'us/message':>12s}")
    for name, make in ways.items():
        print(f"{name:48s}{best_us(make, data):12.2f}")


if __name__ == "__main__":
    main()
