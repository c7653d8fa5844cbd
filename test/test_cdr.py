"""The hand-written CDR layouts (nodes/cdr.py) against rclpy's own serialization, field by field.

Every frame_id length from 0 to 12 bytes (every padding before the doubles), a multi-byte UTF-8
frame, and special floats (NaN, inf, -0.0, subnormal) whose bits must survive.
"""

from __future__ import annotations

import math
import struct

import pytest
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu

from uav_attitude_est.nodes import cdr

pytestmark = pytest.mark.ros

FRAMES = ["x" * n for n in range(13)] + ["böx_ünit"]
SPECIAL = (math.nan, -math.inf, -0.0, 5e-324)


def _bits(values) -> list[bytes]:
    return [struct.pack("<d", v) for v in values]


def _imu(frame_id: str) -> Imu:
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = -7, 999_999_999
    msg.header.frame_id = frame_id
    values = iter(float(k) + 0.125 for k in range(1, 38))
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = [next(values) for _ in range(4)]
    msg.orientation_covariance = [next(values) for _ in range(9)]
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = [next(values) for _ in range(3)]
    msg.angular_velocity_covariance = [next(values) for _ in range(9)]
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = SPECIAL[:3]
    msg.linear_acceleration_covariance = [next(values) for _ in range(9)]
    return msg


def _no_padding_garbage(ours: bytes, msg_type: type) -> None:
    """Our bytes are what rclpy writes, except padding, which is zeros here (rclpy leaves it uninitialised)."""
    theirs = serialize_message(deserialize_message(ours, msg_type))
    assert len(theirs) == len(ours)
    differ = [k for k in range(len(ours)) if ours[k] != theirs[k]]
    assert all(ours[k] == 0 for k in differ), differ


@pytest.mark.parametrize("frame_id", FRAMES)
def test_header_and_imu_fields_are_read_as_rclpy_wrote_them(frame_id):
    msg = _imu(frame_id)
    data = serialize_message(msg)
    sec, nanosec, end = cdr.read_header(data)
    assert (sec, nanosec) == (-7, 999_999_999)
    assert data[12:end] == cdr.frame_id_field(frame_id)
    body = cdr.body_start(end)
    assert body % 8 == 4  # doubles aligned to 8 counted after the 4-byte encapsulation
    vectors = cdr.imu_vectors(data, body)
    assert vectors[:3] == (msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z)
    assert _bits(vectors[3:]) == _bits(SPECIAL[:3])
    assert cdr.is_little_endian_cdr(data)


@pytest.mark.parametrize("frame_id", FRAMES)
def test_output_messages_deserialize_to_the_fields_written(frame_id):
    stamp = struct.pack("<iI", 1_700_000_000, 123_456_789)
    header = cdr.header_bytes(stamp + cdr.frame_id_field(frame_id))

    attitude = cdr.quaternion_stamped(header, 0.1, -0.2, *SPECIAL[2:])
    msg = deserialize_message(attitude, QuaternionStamped)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1_700_000_000, 123_456_789)
    assert msg.header.frame_id == frame_id
    q = msg.quaternion
    assert _bits([q.x, q.y, q.z, q.w]) == _bits([0.1, -0.2, *SPECIAL[2:]])
    _no_padding_garbage(attitude, QuaternionStamped)

    vector = cdr.vector3_stamped(header, *SPECIAL[:3])
    msg = deserialize_message(vector, Vector3Stamped)
    assert msg.header.frame_id == frame_id and msg.header.stamp.nanosec == 123_456_789
    assert _bits([msg.vector.x, msg.vector.y, msg.vector.z]) == _bits(SPECIAL[:3])
    _no_padding_garbage(vector, Vector3Stamped)


@pytest.mark.parametrize("frame_id", FRAMES)
def test_imu_with_orientation_keeps_every_other_field(frame_id):
    source = _imu(frame_id)
    data = serialize_message(source)
    _, _, end = cdr.read_header(data)
    orientation = tuple(-float(k) for k in range(13))
    out = cdr.imu_with_orientation(data, cdr.body_start(end), cdr.header_bytes(data[4:end]), orientation)
    msg = deserialize_message(out, Imu)
    assert msg.header == source.header
    o = msg.orientation
    assert (o.x, o.y, o.z, o.w, *msg.orientation_covariance) == orientation
    assert msg.angular_velocity == source.angular_velocity
    assert list(msg.angular_velocity_covariance) == list(source.angular_velocity_covariance)
    a = msg.linear_acceleration
    assert _bits([a.x, a.y, a.z]) == _bits(SPECIAL[:3])
    assert list(msg.linear_acceleration_covariance) == list(source.linear_acceleration_covariance)
    _no_padding_garbage(out, Imu)


def test_big_endian_is_not_taken_for_the_layout_read_here():
    assert not cdr.is_little_endian_cdr(b"\x00\x00\x00\x00" + bytes(40))
