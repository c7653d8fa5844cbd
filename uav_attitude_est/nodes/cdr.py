"""The CDR bytes of the messages kf_estimator reads and writes, without building message objects.

rclpy spends about 40 us deserializing one sensor_msgs/Imu and 15 us serializing each output
message; these layouts do the same in about a microsecond, so the node and `replay` can take and
publish serialized messages (`create_subscription(..., raw=True)`, `publisher.publish(bytes)`).

Layout (OMG CDR version 1 as ROS 2 writes it, little endian): a 4-byte encapsulation header
`00 01 00 00`, then the fields in declaration order, each aligned to its own size counted from
the end of the encapsulation header. A `std_msgs/Header` is `int32 sec, uint32 nanosec, uint32
length, the frame_id bytes with their NUL` (length counts the NUL); the doubles after it start at
the next multiple of 8. Unlike rclpy, which leaves padding bytes uninitialised, padding is written
as zeros here, so equal messages are equal bytes. test/test_cdr.py checks every layout against
rclpy's own serialization, field by field.
"""

from __future__ import annotations

import struct

CDR_LE = b"\x00\x01\x00\x00"  # encapsulation: plain CDR, little endian, no options
_HEAD = struct.Struct("<iII")  # header stamp sec, nanosec; frame_id length (with its NUL)
_VECTOR3 = struct.Struct("<3d")
_QUATERNION = struct.Struct("<4d")
_ORIENTATION = struct.Struct("<13d")  # Imu orientation (x, y, z, w) and its 3x3 covariance
_IMU_VECTORS = struct.Struct("<3d72x3d")  # angular_velocity, (its covariance), linear_acceleration
ZEROS = bytes(8)

# Offsets of sensor_msgs/Imu fields from the start of its doubles (after the header).
IMU_ANGULAR_VELOCITY = 13 * 8
IMU_LINEAR_ACCELERATION = 25 * 8
IMU_BODY_SIZE = 37 * 8


def is_little_endian_cdr(data: bytes) -> bool:
    """Whether the bytes are plain little-endian CDR, the layout read here (others: deserialize them)."""
    return data[:2] == CDR_LE[:2]


def _padding(end: int) -> int:
    """Bytes of padding after a header ending at `end` (counted after the encapsulation) before a double."""
    return -end % 8


def read_header(data: bytes) -> tuple[int, int, int]:
    """(stamp sec, stamp nanosec, end) of the header a serialized message starts with; `end` is the
    offset in `data` after the frame_id's NUL: `data[4:end]` is the header, stamp then frame_id."""
    sec, nanosec, length = _HEAD.unpack_from(data, 4)
    return sec, nanosec, 16 + length


def frame_id(data: bytes) -> str:
    """The header's frame_id of a serialized message."""
    _, _, end = read_header(data)
    return data[16 : end - 1].decode()


def body_start(header_end: int) -> int:
    """Offset in `data` of the first double after a header ending at `header_end`."""
    return header_end + _padding(header_end - 4)


def header_bytes(header: bytes) -> bytes:
    """Encapsulation and header (8 stamp bytes, frame_id length, bytes, NUL), zero padded to a double."""
    return CDR_LE + header + ZEROS[: _padding(len(header))]


def frame_id_field(frame_id: str) -> bytes:
    """The serialized string: uint32 length (with the NUL), UTF-8 bytes, NUL (a header after its stamp)."""
    encoded = frame_id.encode() + b"\x00"
    return struct.pack("<I", len(encoded)) + encoded


def quaternion_stamped(header: bytes, x: float, y: float, z: float, w: float) -> bytes:
    """geometry_msgs/QuaternionStamped from `header_bytes(...)`."""
    return header + _QUATERNION.pack(x, y, z, w)


def vector3_stamped(header: bytes, x: float, y: float, z: float) -> bytes:
    """geometry_msgs/Vector3Stamped from `header_bytes(...)`."""
    return header + _VECTOR3.pack(x, y, z)


def imu_vectors(data: bytes, body: int) -> tuple[float, float, float, float, float, float]:
    """Angular velocity (x, y, z) then linear acceleration (x, y, z) of a serialized sensor_msgs/Imu."""
    return _IMU_VECTORS.unpack_from(data, body + IMU_ANGULAR_VELOCITY)


def imu_with_orientation(data: bytes, body: int, header: bytes, orientation: tuple[float, ...]) -> bytes:
    """The serialized Imu `data` with `header` and its orientation and covariance (13 doubles) replaced."""
    return header + _ORIENTATION.pack(*orientation) + data[body + IMU_ANGULAR_VELOCITY : body + IMU_BODY_SIZE]
