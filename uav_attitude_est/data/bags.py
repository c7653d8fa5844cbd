"""rosbags I/O: read IMU and orientation series from bags, write them, iterate raw messages.

Pure Python (rosbags), no rclpy: usable by the simulator, the importers and the evaluation.
Bags are read from rosbag2 directories (mcap or sqlite3 storage) or bare `.mcap` / `.db3` files; what is
complete of a bag whose writer was killed (no metadata.yaml, an mcap without its footer) is read with an
`IncompleteBagWarning` saying how much. They are written as rosbag2 directories as `ros2 bag record` writes
them (mcap with zstd chunks, QoS profiles per topic), under a temporary name until complete.

Times: `t` arrays are seconds from the header stamps (`sec + nanosec * 1e-9`); a written
message's bag (receive) timestamp is its header stamp unless given otherwise.
Quaternions are scalar-last (x, y, z, w), as in ROS messages.
"""

from __future__ import annotations

import dataclasses
import functools
import shutil
import struct
import warnings
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel as McapChannel
from mcap.records import Message as McapMessage
from mcap.records import Schema as McapSchema
from mcap.stream_reader import StreamReader
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import Reader, ReaderError, StoragePlugin, Writer, WriterError
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import Stores, get_typestore

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.core.stamps import (
    seconds_to_nanoseconds,
    seconds_to_stamp,
    stamp_to_nanoseconds,
    stamp_to_seconds,
)
from uav_attitude_est.data.outputs import OutputError, StagedOutput, is_bag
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


class IncompleteBagWarning(UserWarning):
    """A bag read only in part (a recorder killed before closing it): the message says how much."""


@dataclass(frozen=True)
class Topic:
    """One topic of a bag: name, message type, the QoS profiles its publishers offered, message count."""

    name: str
    msgtype: str
    qos: tuple[Qos, ...]
    count: int


def topic_listing(topics: dict[str, Topic]) -> str:
    """'name (type), ...' sorted by name: what error messages say a bag has."""
    return ", ".join(f"{name} ({topics[name].msgtype})" for name in sorted(topics)) or "none"


def _storage_file(path: Path) -> Path:
    """The storage file of a bag directory without metadata.yaml (a writer that never closed)."""
    files = sorted([*path.glob("*.mcap"), *path.glob("*.db3")])
    if len(files) != 1:
        found = ", ".join(f.name for f in files) or "none"
        raise BagError(f"bag {str(path)!r}: no metadata.yaml, and not one .mcap or .db3 file in it (found: {found})")
    warnings.warn(
        f"bag {str(path)!r} has no metadata.yaml (its writer did not close it): reading {files[0].name} alone",
        IncompleteBagWarning,
        stacklevel=4,
    )
    return files[0]


class _Source:
    """Topics and raw messages of a bag, from rosbags, or from the complete records of a truncated mcap."""

    def __init__(self, path: str | Path) -> None:
        self.path = str(path)
        given = Path(path)
        if not given.exists():
            raise BagError(f"bag {self.path!r}: no such file or directory")
        if given.is_dir() and not (given / "metadata.yaml").exists():
            given = _storage_file(given)
        self._reader: Reader | None = None
        self._recovered: _TruncatedMcap | None = None
        try:
            self._reader = Reader(given)
            self._reader.open()
        except (ReaderError, OSError, ValueError, KeyError) as exc:
            storage = _mcap_of(given)
            if storage is None or "end magic" not in str(exc):
                problem = f"cannot be read as a rosbag2 bag (mcap or sqlite3): {exc}"
                raise BagError(f"bag {str(given)!r}: {problem}") from None
            self._reader = None
            self._recovered = _TruncatedMcap(storage)
        if self._reader is not None:
            self.topics = {
                c.topic: Topic(c.topic, c.msgtype, tuple(c.ext.offered_qos_profiles), c.msgcount)
                for c in self._reader.connections
            }
        else:
            self.topics = self._recovered.topics

    def check(self, wanted: dict[str, str | None]) -> None:
        """Raise a BagError if a wanted topic is missing or has another type than expected (None: any)."""
        present = {name: t.msgtype for name, t in self.topics.items()}
        listing = topic_listing(self.topics)
        for topic, msgtype in wanted.items():
            if topic not in present:
                raise BagError(f"bag {self.path!r}: no topic {topic!r}; the bag has: {listing}")
            if msgtype is not None and present[topic] != msgtype:
                raise BagError(
                    f"bag {self.path!r}: topic {topic!r} is {present[topic]}, expected {msgtype}; "
                    f"the bag has: {listing}"
                )

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[RawMessage]:
        wanted = None if topics is None else set(topics)
        if self._recovered is not None:
            yield from self._recovered.messages(wanted)
            return
        connections = [c for c in self._reader.connections if wanted is None or c.topic in wanted]
        count = 0
        try:
            for connection, timestamp, data in self._reader.messages(connections=connections):
                yield RawMessage(connection.topic, connection.msgtype, timestamp, bytes(data))
                count += 1
        except (ReaderError, ValueError, OSError) as exc:
            raise BagError(f"bag {self.path!r}: corrupt after {count} message(s): {exc}") from None

    def close(self) -> None:
        if self._reader is not None:
            self._reader.close()


def _mcap_of(path: Path) -> Path | None:
    """The mcap file of a bag (the file itself, or the one a bag directory lists), if it is mcap storage."""
    if path.suffix == ".mcap":
        return path
    if path.is_dir():
        files = list(path.glob("*.mcap"))
        return files[0] if len(files) == 1 else None
    return None


class _TruncatedMcap:
    """The complete records of an mcap file without its footer (a writer killed part-way), read in file
    order by the `mcap` library's stream reader, which stops where the file was cut."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.topics: dict[str, Topic] = {}
        counts: dict[str, int] = {}
        self.complete_bytes = 0
        first, last = 2**63, -1
        for channel, message in self._records():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            first, last = min(first, message.log_time), max(last, message.log_time)
        self.topics = {name: dataclasses.replace(t, count=counts.get(name, 0)) for name, t in self.topics.items()}
        span = f", bag time {first * 1e-9:.3f} .. {last * 1e-9:.3f} s" if last >= 0 else ""
        warnings.warn(
            f"bag {str(path)!r} is truncated (no mcap footer: its writer was stopped before closing it): "
            f"read the {sum(counts.values())} complete message(s){span}, the first {self.complete_bytes} of "
            f"{path.stat().st_size} bytes; the rest is lost",
            IncompleteBagWarning,
            stacklevel=5,
        )

    def _records(self) -> Iterator[tuple[Any, Any]]:
        """(channel, message) of every complete message, in file order; `topics` is filled on the way."""
        schemas: dict[int, str] = {}
        channels: dict[int, Any] = {}
        with self.path.open("rb") as stream:
            try:
                for record in StreamReader(stream, validate_crcs=True).records:
                    if isinstance(record, McapSchema):
                        schemas[record.id] = record.name
                    elif isinstance(record, McapChannel):
                        channels[record.id] = record
                        qos = parse_qos(record.metadata.get("offered_qos_profiles", ""))
                        self.topics.setdefault(
                            record.topic, Topic(record.topic, schemas.get(record.schema_id, ""), tuple(qos), 0)
                        )
                    elif isinstance(record, McapMessage) and record.channel_id in channels:
                        yield channels[record.channel_id], record
                    self.complete_bytes = stream.tell()
            except (McapError, ValueError, struct.error) as exc:
                # Cut short: the reader ran into the end of the file (EndOfFile, or a short field); else corrupt.
                if not (isinstance(exc, EndOfFile) or stream.tell() >= self.path.stat().st_size):
                    where = f"bag {str(self.path)!r}: corrupt after {self.complete_bytes} bytes"
                    raise BagError(f"{where}: {exc}") from None

    def messages(self, wanted: set[str] | None) -> Iterator[RawMessage]:
        for channel, message in self._records():
            if wanted is None or channel.topic in wanted:
                msgtype = self.topics[channel.topic].msgtype
                yield RawMessage(channel.topic, msgtype, message.log_time, message.data)


@contextmanager
def _open(path: str | Path) -> Iterator[_Source]:
    source = _Source(path)
    try:
        yield source
    finally:
        source.close()


def topics(path: str | Path) -> dict[str, Topic]:
    """Every topic of the bag: type, offered QoS profiles, message count."""
    with _open(path) as source:
        return dict(source.topics)


def topic_types(path: str | Path) -> dict[str, str]:
    """Topic name -> message type of every topic in the bag."""
    return {name: t.msgtype for name, t in topics(path).items()}


def iter_raw(path: str | Path, topics: Iterable[str] | None = None) -> Iterator[RawMessage]:
    """Messages of the bag (all topics, or those named) in bag-timestamp order, as stored bytes."""
    with _open(path) as source:
        wanted = None if topics is None else list(topics)
        if wanted is not None:
            source.check(dict.fromkeys(wanted))
        yield from source.messages(wanted)


def iter_messages(path: str | Path, topic: str, msgtype: str | None = None) -> Iterator[tuple[int, Any]]:
    """(bag timestamp ns, deserialized rosbags message) of one topic, checked to be of `msgtype`."""
    with _open(path) as source:
        source.check({topic: msgtype})
        for raw in source.messages([topic]):
            try:
                yield raw.timestamp, TYPESTORE.deserialize_cdr(raw.data, raw.msgtype)
            except Exception as exc:  # noqa: BLE001 - any decoding failure is a bad bag
                raise BagError(f"bag {str(path)!r}: topic {topic!r}: cannot decode a message: {exc}") from exc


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


def _qos(history: int, depth: int, reliability: int, durability: int = 2) -> Qos:
    """A QoS profile as rosbag2 stores it (durations 0: the rmw default, no deadline or lifespan)."""
    zero = QosTime(0, 0)
    return Qos(
        QosHistory(history), depth, QosReliability(reliability), QosDurability(durability), zero, zero,
        QosLiveliness.SYSTEM_DEFAULT, zero, False,
    )  # fmt: skip


# rclpy's qos_profile_sensor_data, what IMU drivers offer (best effort, keep last 5, volatile).
SENSOR_QOS = _qos(QosHistory.KEEP_LAST, 5, QosReliability.BEST_EFFORT)
# rclpy's default publisher profile (reliable, keep last 10, volatile), stored for topics such as the nodes'
# outputs (which keep 1000 samples: history depth is not part of QoS matching, reliability is).
RELIABLE_QOS = _qos(QosHistory.KEEP_LAST, 10, QosReliability.RELIABLE)


class BagWriter:
    """A new rosbag2 bag (mcap by default); use as a context manager so it is always closed.

    Written as `ros2 bag record` would: mcap with zstd chunk compression (unless `compress` is False),
    metadata.yaml version 9 (rosbag2 Jazzy's), each topic with the QoS profiles its publishers offered
    (so `ros2 bag play` offers them again). The bag is built under a temporary name beside `path` and
    renamed when closed (data.outputs): a killed writer leaves nothing at `path`. `path` must be new, or
    a bag replaced with `force`; never one of `inputs`. Files beside the storage (`add_file`) are part of it.
    Topics are added on first write with their type, or ahead with `add_topic`; raw bytes can be written too.
    """

    def __init__(
        self,
        path: str | Path,
        storage: str = "mcap",
        *,
        force: bool = False,
        inputs: Iterable[str | Path] = (),
        compress: bool = True,
        custom_data: dict[str, str] | None = None,
        keep_stale: bool = False,
    ) -> None:
        if storage not in STORAGES:
            raise ValueError(f"storage {storage!r}: must be one of {', '.join(STORAGES)}")
        self.path = Path(path)
        try:
            self._output = StagedOutput(self.path, force, inputs, is_bag, "bag", keep_stale)
        except OutputError as exc:
            raise BagError(str(exc)) from None
        except OSError as exc:  # a folder that cannot be written to, ...
            raise BagError(f"bag {str(path)!r}: cannot be created: {exc}") from None
        self._writer: Writer | None = None
        try:
            self._writer = Writer(self._output.target, version=9, storage_plugin=STORAGES[storage])
            if compress and storage == "mcap":  # chunk compression: every mcap reader decompresses it
                self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
            for key, value in (custom_data or {}).items():
                self._writer.set_custom_data(key, str(value))
            self._writer.open()
        except (WriterError, OSError) as exc:
            self._output.discard()
            raise BagError(f"bag {str(path)!r}: cannot be created: {exc}") from exc
        self._connections: dict[str, Any] = {}

    @property
    def folder(self) -> Path:
        """Where the bag's files are while it is written (its temporary name)."""
        return self._output.target

    def add_file(self, name: str, content: str | bytes | Path) -> None:
        """A file beside the bag's storage (ground_truth.yaml, LICENSE, ...): text, bytes, or a file to copy."""
        target = self.folder / name
        if isinstance(content, Path):
            shutil.copy2(content, target)
        elif isinstance(content, bytes):
            target.write_bytes(content)
        else:
            target.write_text(content)

    def _connection(self, topic: str, msgtype: str, qos: Iterable[Qos] | None = None) -> Any:
        connection = self._connections.get(topic)
        if connection is None:
            if msgtype not in TYPESTORE.types:
                raise BagError(f"bag {str(self.path)!r}: topic {topic!r}: unknown message type {msgtype!r}")
            if qos is None:
                qos = [SENSOR_QOS if msgtype == IMU else RELIABLE_QOS]
            connection = self._writer.add_connection(
                topic, msgtype, typestore=TYPESTORE, offered_qos_profiles=list(qos)
            )
            self._connections[topic] = connection
        elif connection.msgtype != msgtype:
            raise BagError(
                f"bag {str(self.path)!r}: topic {topic!r} is {connection.msgtype}, cannot write {msgtype} to it"
            )
        return connection

    def add_topic(self, topic: str, msgtype: str, qos: Iterable[Qos] | None = None) -> None:
        """Register a topic ahead of its first message (it then appears even if empty), with the QoS
        profiles its publishers offered (default: sensor-data QoS for Imu, reliable depth 10 otherwise)."""
        self._connection(topic, msgtype, qos)

    def write_raw(self, topic: str, msgtype: str, timestamp_ns: int, data: bytes) -> None:
        """Write one serialized (CDR) message as it is."""
        self._writer.write(self._connection(topic, msgtype), int(timestamp_ns), data)

    def raw_writer(self, topic: str, msgtype: str) -> Callable[[int, bytes], None]:
        """`write_raw` to one topic with its connection looked up once: f(timestamp_ns, data), the
        timestamp an int (replay writes five messages per IMU sample; the lookup was a tenth of that)."""
        return functools.partial(self._writer.write, self._connection(topic, msgtype))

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
        """Finish the bag (index, metadata.yaml) and move it to its name; safe to call twice."""
        if self._writer is not None:
            writer, self._writer = self._writer, None
            try:
                writer.close()
                self._output.commit()
            except (WriterError, OSError, OutputError) as exc:
                self._output.discard()
                raise BagError(f"bag {str(self.path)!r}: cannot be finished: {exc}") from exc

    def abort(self) -> None:
        """Drop the bag being written: nothing is left, at its name or its temporary one."""
        if self._writer is not None:
            writer, self._writer = self._writer, None
            writer.abort()
            self._output.discard()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def write_bag(
    path: str | Path,
    imu: dict[str, ImuSeries] | None = None,
    quaternions: dict[str, tuple[Any, Any]] | None = None,
    vectors: dict[str, tuple[Any, Any]] | None = None,
    storage: str = "mcap",
    *,
    files: dict[str, str | bytes | Path] | None = None,
    force: bool = False,
    compress: bool = True,
    custom_data: dict[str, str] | None = None,
) -> Path:
    """Write a bag in one call: `imu={topic: ImuSeries}`, `quaternions={topic: (t, q)}`, `vectors={topic: (t, v)}`,
    and `files` beside its storage (name -> text, bytes or a file to copy); the rest as for `BagWriter`.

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
    with BagWriter(path, storage, force=force, compress=compress, custom_data=custom_data) as writer:
        for name, content in (files or {}).items():
            writer.add_file(name, content)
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
