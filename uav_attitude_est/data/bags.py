"""rosbags I/O: read IMU and orientation series from bags, write them, iterate raw messages.

Pure Python (rosbags), no rclpy: usable by the simulator, the importers and the evaluation.
Bags are read from rosbag2 directories (mcap or sqlite3 storage) or bare `.mcap` / `.db3` files;
they are written as rosbag2 directories, mcap storage by default.

Times: `t` arrays are seconds from the header stamps (`sec + nanosec * 1e-9`); a written
message's bag (receive) timestamp is its header stamp unless given otherwise.
Quaternions are scalar-last (x, y, z, w), as in ROS messages.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from rosbags.rosbag2 import Reader, ReaderError, StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_typestore

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.core.stamps import (
    seconds_to_nanoseconds,
    seconds_to_stamp,
    stamp_to_nanoseconds,
    stamp_to_seconds,
)
from uav_attitude_est.data.topics import IMU_FRAME_ID, IMU_TOPIC, WORLD_FRAME_ID

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)

IMU = "sensor_msgs/msg/Imu"
QUATERNION_STAMPED = "geometry_msgs/msg/QuaternionStamped"
VECTOR3_STAMPED = "geometry_msgs/msg/Vector3Stamped"
STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


class BagError(Exception):
    """A bag that cannot be read or written as asked; the message names the file and topic."""


@dataclass(frozen=True)
class RawMessage:
    """One stored message: topic, type name, bag timestamp (ns) and serialized CDR bytes."""

    topic: str
    msgtype: str
    timestamp: int
    data: bytes


def _open(path: str | Path) -> Reader:
    try:
        reader = Reader(Path(path))
        reader.open()
    except FileNotFoundError:
        raise BagError(f"bag {str(path)!r}: no such file or directory") from None
    except (ReaderError, OSError, ValueError, KeyError) as exc:
        raise BagError(f"bag {str(path)!r}: cannot be read as a rosbag2 bag (mcap or sqlite3): {exc}") from exc
    return reader


def topic_types(path: str | Path) -> dict[str, str]:
    """Topic name -> message type of every topic in the bag."""
    reader = _open(path)
    try:
        return {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()


def _check_topics(path: str | Path, reader: Reader, wanted: dict[str, str | None]) -> None:
    """Raise a BagError if a wanted topic is missing or has another type than expected (None: any)."""
    present = {c.topic: c.msgtype for c in reader.connections}
    for topic, msgtype in wanted.items():
        if topic not in present:
            listing = ", ".join(f"{t} ({m})" for t, m in sorted(present.items())) or "none"
            raise BagError(f"bag {str(path)!r}: no topic {topic!r}; the bag has: {listing}")
        if msgtype is not None and present[topic] != msgtype:
            raise BagError(f"bag {str(path)!r}: topic {topic!r} is {present[topic]}, expected {msgtype}")


def iter_raw(path: str | Path, topics: Iterable[str] | None = None) -> Iterator[RawMessage]:
    """Messages of the bag (all topics, or those named) in bag-timestamp order, as stored bytes."""
    reader = _open(path)
    try:
        wanted = None if topics is None else list(topics)
        if wanted is not None:
            _check_topics(path, reader, dict.fromkeys(wanted))
        connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
        for connection, timestamp, data in reader.messages(connections=connections):
            yield RawMessage(connection.topic, connection.msgtype, timestamp, bytes(data))
    finally:
        reader.close()


def iter_messages(path: str | Path, topic: str, msgtype: str | None = None) -> Iterator[tuple[int, Any]]:
    """(bag timestamp ns, deserialized rosbags message) of one topic, checked to be of `msgtype`."""
    reader = _open(path)
    try:
        _check_topics(path, reader, {topic: msgtype})
        connections = [c for c in reader.connections if c.topic == topic]
        for connection, timestamp, data in reader.messages(connections=connections):
            try:
                yield timestamp, TYPESTORE.deserialize_cdr(data, connection.msgtype)
            except Exception as exc:  # noqa: BLE001 - any decoding failure is a bad bag
                raise BagError(f"bag {str(path)!r}: topic {topic!r}: cannot decode a message: {exc}") from exc
    finally:
        reader.close()


def _stamp(msg: Any) -> float:
    return stamp_to_seconds(msg.header.stamp.sec, msg.header.stamp.nanosec)


def read_imu(path: str | Path, topic: str = IMU_TOPIC) -> ImuSeries:
    """All sensor_msgs/Imu samples of `topic` (gyro and accel; orientation is ignored)."""
    t, gyro, accel, frame_id = [], [], [], ""
    for _, msg in iter_messages(path, topic, IMU):
        t.append(_stamp(msg))
        w, a = msg.angular_velocity, msg.linear_acceleration
        gyro.append((w.x, w.y, w.z))
        accel.append((a.x, a.y, a.z))
        frame_id = frame_id or msg.header.frame_id
    if not t:
        raise BagError(f"bag {str(path)!r}: topic {topic!r} has no messages")
    return ImuSeries(np.array(t), np.array(gyro, dtype=float), np.array(accel, dtype=float), frame_id)


def read_quaternions(path: str | Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    """(t (N,) s, q (N, 4) xyzw) of a geometry_msgs/QuaternionStamped topic."""
    t, q = [], []
    for _, msg in iter_messages(path, topic, QUATERNION_STAMPED):
        t.append(_stamp(msg))
        q.append((msg.quaternion.x, msg.quaternion.y, msg.quaternion.z, msg.quaternion.w))
    return np.array(t), np.array(q, dtype=float).reshape(-1, 4)


def read_vectors(path: str | Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    """(t (N,) s, v (N, 3)) of a geometry_msgs/Vector3Stamped topic."""
    t, v = [], []
    for _, msg in iter_messages(path, topic, VECTOR3_STAMPED):
        t.append(_stamp(msg))
        v.append((msg.vector.x, msg.vector.y, msg.vector.z))
    return np.array(t), np.array(v, dtype=float).reshape(-1, 3)


def _header(t: float, frame_id: str) -> Any:
    sec, nanosec = seconds_to_stamp(t)
    types = TYPESTORE.types
    return types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id=frame_id
    )


def _vector3(v: Any) -> Any:
    return TYPESTORE.types["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _quaternion(q: Any) -> Any:
    return TYPESTORE.types["geometry_msgs/msg/Quaternion"](x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))


def _rows(name: str, array: Any, n: int, width: int) -> np.ndarray:
    a = np.asarray(array, dtype=float)
    if a.shape != (n, width):
        raise ValueError(f"{name}: expected shape ({n}, {width}), got {a.shape}")
    return a


class BagWriter:
    """A new rosbag2 bag (mcap by default); use as a context manager so it is always closed.

    Topics are added on first write with their type; raw bytes can be written too (`write_raw`).
    """

    def __init__(self, path: str | Path, storage: str = "mcap") -> None:
        if storage not in STORAGES:
            raise ValueError(f"storage {storage!r}: must be one of {', '.join(STORAGES)}")
        self.path = Path(path)
        try:
            self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[storage])
            self._writer.open()
        except (WriterError, OSError) as exc:
            raise BagError(f"bag {str(path)!r}: cannot be created: {exc}") from exc
        self._connections: dict[str, Any] = {}

    def _connection(self, topic: str, msgtype: str) -> Any:
        connection = self._connections.get(topic)
        if connection is None:
            if msgtype not in TYPESTORE.types:
                raise BagError(f"bag {str(self.path)!r}: topic {topic!r}: unknown message type {msgtype!r}")
            connection = self._writer.add_connection(topic, msgtype, typestore=TYPESTORE)
            self._connections[topic] = connection
        elif connection.msgtype != msgtype:
            raise BagError(
                f"bag {str(self.path)!r}: topic {topic!r} is {connection.msgtype}, cannot write {msgtype} to it"
            )
        return connection

    def add_topic(self, topic: str, msgtype: str) -> None:
        """Register a topic ahead of its first message (it then appears even if empty)."""
        self._connection(topic, msgtype)

    def write_raw(self, topic: str, msgtype: str, timestamp_ns: int, data: bytes) -> None:
        """Write one serialized (CDR) message as it is."""
        self._writer.write(self._connection(topic, msgtype), int(timestamp_ns), data)

    def write_message(self, topic: str, msgtype: str, msg: Any, timestamp_ns: int | None = None) -> None:
        """Serialize a rosbags message and write it; bag timestamp defaults to its header stamp."""
        if timestamp_ns is None:
            timestamp_ns = stamp_to_nanoseconds(msg.header.stamp.sec, msg.header.stamp.nanosec)
        self.write_raw(topic, msgtype, timestamp_ns, bytes(TYPESTORE.serialize_cdr(msg, msgtype)))

    def write_imu(
        self,
        topic: str,
        t: Any,
        gyro: Any,
        accel: Any,
        frame_id: str = IMU_FRAME_ID,
        orientation: Any | None = None,
    ) -> None:
        """sensor_msgs/Imu messages from arrays; orientation (N, 4) xyzw optional.

        Without orientation, `orientation_covariance[0] = -1` (REP-145: orientation not provided);
        angular velocity and acceleration covariances are left zero (unknown).
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        n = len(t)
        gyro, accel = _rows("gyro", gyro, n, 3), _rows("accel", accel, n, 3)
        quats = None if orientation is None else _rows("orientation", orientation, n, 4)
        imu_type = TYPESTORE.types[IMU]
        zeros = np.zeros(9)
        no_orientation = np.array([-1.0, 0, 0, 0, 0, 0, 0, 0, 0])
        for i in range(n):
            msg = imu_type(
                header=_header(t[i], frame_id),
                orientation=_quaternion(quats[i] if quats is not None else (0.0, 0.0, 0.0, 1.0)),
                orientation_covariance=zeros if quats is not None else no_orientation,
                angular_velocity=_vector3(gyro[i]),
                angular_velocity_covariance=zeros,
                linear_acceleration=_vector3(accel[i]),
                linear_acceleration_covariance=zeros,
            )
            self.write_message(topic, IMU, msg)

    def write_quaternions(self, topic: str, t: Any, q: Any, frame_id: str = WORLD_FRAME_ID) -> None:
        """geometry_msgs/QuaternionStamped messages from (N,) times and (N, 4) xyzw quaternions."""
        t = np.asarray(t, dtype=float).reshape(-1)
        q = _rows("q", q, len(t), 4)
        msg_type = TYPESTORE.types[QUATERNION_STAMPED]
        for i in range(len(t)):
            self.write_message(
                topic, QUATERNION_STAMPED, msg_type(header=_header(t[i], frame_id), quaternion=_quaternion(q[i]))
            )

    def write_vectors(self, topic: str, t: Any, v: Any, frame_id: str = "") -> None:
        """geometry_msgs/Vector3Stamped messages from (N,) times and (N, 3) vectors."""
        t = np.asarray(t, dtype=float).reshape(-1)
        v = _rows("v", v, len(t), 3)
        msg_type = TYPESTORE.types[VECTOR3_STAMPED]
        for i in range(len(t)):
            self.write_message(topic, VECTOR3_STAMPED, msg_type(header=_header(t[i], frame_id), vector=_vector3(v[i])))

    def close(self) -> None:
        """Finish the bag (writes the index and metadata.yaml); safe to call twice."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def write_bag(
    path: str | Path,
    imu: dict[str, ImuSeries] | None = None,
    quaternions: dict[str, tuple[Any, Any]] | None = None,
    vectors: dict[str, tuple[Any, Any]] | None = None,
    storage: str = "mcap",
) -> Path:
    """Write a bag in one call: `imu={topic: ImuSeries}`, `quaternions={topic: (t, q)}`, `vectors={topic: (t, v)}`.

    Messages of all topics are interleaved in stamp order in the bag, as a recorder would store them.
    """
    rows: list[tuple[int, str, str, Any, Any, int]] = []  # (stamp ns, kind, topic, t, values, index)
    for topic, series in (imu or {}).items():
        rows.extend((seconds_to_nanoseconds(s), "imu", topic, series, None, i) for i, s in enumerate(series.t))
    for kind, series_by_topic, width in (("q", quaternions, 4), ("v", vectors, 3)):
        for topic, (t, values) in (series_by_topic or {}).items():
            t = np.asarray(t, dtype=float).reshape(-1)
            values = _rows(f"{topic} values", values, len(t), width)
            rows.extend((seconds_to_nanoseconds(s), kind, topic, t, values, i) for i, s in enumerate(t))
    rows.sort(key=lambda row: row[0])  # stable: equal stamps keep topic order
    with BagWriter(path, storage) as writer:
        for topic in imu or {}:
            writer.add_topic(topic, IMU)
        for _, kind, topic, t, values, i in rows:
            one = slice(i, i + 1)
            if kind == "imu":
                writer.write_imu(topic, t.t[one], t.gyro[one], t.accel[one], t.frame_id or IMU_FRAME_ID)
            elif kind == "q":
                writer.write_quaternions(topic, t[one], values[one])
            else:
                writer.write_vectors(topic, t[one], values[one])
    return Path(path)
