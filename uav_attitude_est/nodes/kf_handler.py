"""kf_estimator's message handling, without a node: an Imu message in, its output messages out.

Both the live node (`kf_estimator`) and the offline replay (`uav_attitude_est replay`) call
`KfHandler.handle_cdr` with the same serialized messages, so they publish the same numbers, bit
for bit. The filter itself is the core's (`uav_attitude_est.core.api`); this module only converts
messages and parameters.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu

from uav_attitude_est.core.api import AttitudeFilter, make_filter, warm_up
from uav_attitude_est.core.params import CommonParams, Rule
from uav_attitude_est.core.stamps import stamp_to_seconds
from uav_attitude_est.core.status import BY_CODE, SampleStatus
from uav_attitude_est.data import topics
from uav_attitude_est.nodes import cdr
from uav_attitude_est.nodes.specs import (
    ParamSpec,
    check_all,
    filter_params,
    filter_specs,
    frame_id_spec,
    mode_spec,
    reliability_specs,
)

# Output topic (relative name) -> message type, in the order they are published.
OUTPUT_TOPICS: dict[str, type] = {
    topics.ATTITUDE: QuaternionStamped,
    topics.GYRO_BIAS: Vector3Stamped,
    topics.IMU_OUTPUT: Imu,
    topics.ROLL_PITCH: Vector3Stamped,
}

ESTIMATE_NOT_FINITE = "the estimate was not finite (filter restarted)"
# samples `handle_cdr_many` runs again in batch after a restart, doubled while none follows
RERUN_WINDOW = 64
WARNING_PERIOD = 5.0  # s between two warnings of one cause of refused or flagged samples
# statuses of samples published, but counted and warned about (core/status.py)
FLAGGED = frozenset({SampleStatus.REINITIALISED, SampleStatus.GYRO_SATURATED, SampleStatus.ACCEL_IMPLAUSIBLE})

DEFAULT_YAW_VARIANCE = 1.0e6  # rad^2: yaw is not observed (no magnetometer); "unknown" to consumers

NODE_SPECS: list[ParamSpec] = [
    mode_spec("batista"),
    frame_id_spec(topics.ATTITUDE),
    ParamSpec(
        "yaw_variance",
        DEFAULT_YAW_VARIANCE,
        "orientation_covariance[8] (about z) of imu/data: yaw is not observed, its published value is 0",
        Rule("rad^2", minimum=0.0, exclusive_minimum=True, finite=False),
    ),
    ParamSpec(
        "time_jump_reset",
        1.0,
        "a stamp this much earlier than the last one (a bag played again, a simulation restarted) restarts "
        "the filter from that sample; smaller steps back are refused and counted (unless over max_gap, "
        "which re-initialises the attitude)",
        Rule("s", minimum=0.0, exclusive_minimum=True, finite=False),
    ),
    ParamSpec(
        "backlog_speedup",
        2.0,
        "the start-up backlog (the samples queued while the filter compiles) is published at this many "
        "times the rate it arrived at, the samples arriving meanwhile queued behind it: a reader that takes "
        "this many times the input rate gets every estimate, and the backlog clears in 1 / (this - 1) times "
        "as long as it gathered (live estimates stay that late until then). inf: at once",
        Rule(minimum=1.0, exclusive_minimum=True, finite=False),
        read_only=True,
    ),
    *reliability_specs(),
]

SPECS: list[ParamSpec] = NODE_SPECS + filter_specs()


@dataclass(frozen=True)
class KfConfig:
    """Everything kf_estimator is configured with, checked."""

    mode: str
    params: dict[str, CommonParams]  # the record of every mode; `params[mode]` runs
    frame_id: str
    yaw_variance: float
    time_jump_reset: float
    backlog_speedup: float  # the start-up backlog's pace, times its arrival rate (kf_estimator only)
    reliability: str
    qos_depth: int


def kf_config(values: Mapping[str, Any]) -> KfConfig:
    """Checked configuration from ROS parameter values (defaults for those missing); ValueError otherwise."""
    checked = check_all(SPECS, values)
    return KfConfig(
        mode=checked["mode"],
        params=filter_params(checked),
        frame_id=checked["frame_id"],
        yaw_variance=checked["yaw_variance"],
        time_jump_reset=checked["time_jump_reset"],
        backlog_speedup=checked["backlog_speedup"],
        reliability=checked["reliability"],
        qos_depth=checked["qos_depth"],
    )


def _parsed(data: bytes) -> tuple[bytes, int, int, int, int]:
    """A serialized Imu as little-endian CDR (another encoding is rewritten by rclpy), its stamp
    (sec, nanosec), the end of its header and the start of its body."""
    if not cdr.is_little_endian_cdr(data):
        data = serialize_message(deserialize_message(data, Imu))
    sec, nanosec, end = cdr.read_header(data)
    return data, sec, nanosec, end, cdr.body_start(end)


def imu_sample(data: bytes) -> tuple[float, tuple[float, float, float], tuple[float, float, float]]:
    """Stamp (s), gyro and accelerometer vectors of a serialized Imu, as the handler reads them."""
    data, sec, nanosec, _, body = _parsed(data)
    gx, gy, gz, ax, ay, az = cdr.imu_vectors(data, body)
    return stamp_to_seconds(sec, nanosec), (gx, gy, gz), (ax, ay, az)


@dataclass(frozen=True)
class KfOutputs:
    """The messages published for one input sample, by topic (relative names, OUTPUT_TOPICS)."""

    attitude_est: QuaternionStamped
    gyro_bias: Vector3Stamped
    imu_data: Imu
    roll_pitch: Vector3Stamped


def _bytes(values: np.ndarray) -> np.ndarray:
    """Rows of doubles as rows of their little-endian bytes (what struct's "<d" packs)."""
    return np.ascontiguousarray(values, "<f8").view(np.uint8)


def _split(rows: np.ndarray) -> list[bytes]:
    """Each row of a (m, size) uint8 array as bytes."""
    data, size = rows.tobytes(), rows.shape[1]
    return [data[i : i + size] for i in range(0, len(data), size)]


class KfHandler:
    """Feeds Imu messages to the core filter and builds the output messages.

    The hot path is `handle_cdr`: serialized Imu in, serialized outputs out (nodes/cdr.py), what
    the node and `replay` run; `handle` is the same on message objects.
    """

    def __init__(self, config: KfConfig) -> None:
        self.filter: AttitudeFilter = make_filter(config.mode, config.params[config.mode])
        self.refused = 0  # samples not published: refused by the filter, or giving a non-finite estimate
        # cause (SampleStatus.cause, or ESTIMATE_NOT_FINITE) -> samples; read by /diagnostics
        self.refused_by_cause: Counter[str] = Counter()
        # published samples the filter flagged (correction skipped, re-initialised), by cause
        self.flagged_by_cause: Counter[str] = Counter()
        self.last_error = ""
        self.noted = 0  # samples refused or flagged: a change means warnings may be due
        self._last_by_cause: dict[str, str] = {}
        self._warned_at: dict[str, float] = {}  # cause -> time of its last warning (`warnings`)
        self._unwarned: set[str] = set()  # causes with samples since their last warning
        self.restarts = 0  # filter restarts on a stamp jumping back by more than time_jump_reset
        self.last_restart = ""
        self._set_config(config)

    def _set_config(self, config: KfConfig) -> None:
        self.config = config
        self._attitude_frame_id = cdr.frame_id_field(config.frame_id)

    def reconfigure(self, config: KfConfig) -> bool:
        """Apply a new configuration; True when the mode changed (a new filter, state restarted)."""
        mode_changed = config.mode != self.config.mode
        if mode_changed:
            warm_up(config.mode)
            self.filter = make_filter(config.mode, config.params[config.mode])
        elif config.params[config.mode] != self.config.params[self.config.mode]:
            self.filter.set_params(config.params[config.mode])
        self._set_config(config)
        return mode_changed

    def handle(self, msg: Imu) -> KfOutputs | None:
        """Outputs for one Imu message; None if the sample was refused (counted) or the filter is not ready."""
        outputs = self.handle_cdr(serialize_message(msg))
        if outputs is None:
            return None
        return KfOutputs(*(deserialize_message(d, t) for d, t in zip(outputs, OUTPUT_TOPICS.values(), strict=True)))

    def handle_cdr(self, data: bytes) -> tuple[bytes, bytes, bytes, bytes] | None:
        """`handle` on a serialized Imu: the serialized outputs in the order of OUTPUT_TOPICS, or None.

        attitude_est: the input's stamp, frame `frame_id`; gyro_bias, roll_pitch (z = 0) and imu/data
        (the input with orientation and its covariance filled): the input's header.
        """
        data, sec, nanosec, end, body = _parsed(data)
        gx, gy, gz, ax, ay, az = cdr.imu_vectors(data, body)
        if not self._update(stamp_to_seconds(sec, nanosec), (gx, gy, gz), (ax, ay, az)):
            return None
        f = self.filter
        x, y, z, w = f.quaternion.tolist()
        (p00, p01), (p10, p11) = f.tilt_covariance.tolist()
        if not all(map(math.isfinite, (x, y, z, w, p00, p01, p10, p11))):
            # finite but absurd input (a gyro of 1e300 rad/s) can overflow the state: never publish
            # it, start again from the next sample
            self.filter.reset()
            self._refuse(ESTIMATE_NOT_FINITE, self._not_finite(stamp_to_seconds(sec, nanosec)))
            return None
        return self._serialized(
            data, end, body, (x, y, z, w), (p00, p01, p10, p11), f.gyro_bias.tolist(), f.roll, f.pitch
        )

    def handle_cdr_many(self, messages: Sequence[bytes]) -> list[tuple[bytes, bytes, bytes, bytes] | None]:
        """`handle_cdr` on each message in turn, with the filter run over them in batch (`update_batch`,
        the same compiled step as `update`, core/api.py): the same outputs bit for bit, and the same
        counts, restarts and warnings' details. What `replay` runs (a Python call per sample cost about
        ten times the step).

        `handle_cdr` decides per sample what the batch cannot see ahead: a stamp back by more than
        `time_jump_reset` restarts the filter before the sample, a non-finite estimate restarts it after.
        Both are found in the batch's rows (the rows before them are what `handle_cdr` would give); the
        filter is restarted there and the batch run again from that sample, on a short stretch first
        (RERUN_WINDOW, doubled while nothing happens), so many restarts do not rerun a long stream each.
        """
        parsed = [_parsed(data) for data in messages]
        n = len(parsed)
        t = np.array([stamp_to_seconds(sec, nanosec) for _, sec, nanosec, _, _ in parsed], dtype=float).reshape(n)
        vectors = np.array([cdr.imu_vectors(data, body) for data, _, _, _, body in parsed], dtype=float).reshape(n, 6)
        gyro, accel = vectors[:, :3], vectors[:, 3:]
        # the estimate of each sample with outputs (publish): quaternion, tilt covariance, bias, roll, pitch
        publish, estimates = np.zeros(n, bool), np.empty((n, 13))
        start, window = 0, n
        while start < n:
            stop = min(n, start + window)
            last = self.filter.last_stamp
            est = self.filter.update_batch(t[start:stop], gyro[start:stop], accel[start:stop])
            taken = est.status >= 0
            # the stamp of the last sample taken before each row: what `_update` compares with
            before = np.maximum.accumulate(np.where(taken, np.arange(stop - start), -1))
            before = np.concatenate(([-1], before[:-1]))
            previous = np.where(before >= 0, est.t[before], np.nan if last is None else last)
            jumps = np.flatnonzero(previous - est.t > self.config.time_jump_reset)
            rows = (
                est.quaternion,
                est.tilt_covariance.reshape(-1, 4),
                est.gyro_bias,
                est.roll[:, None],
                est.pitch[:, None],
            )
            absurd = np.flatnonzero(taken & ~np.isfinite(np.concatenate(rows[:2], axis=1)).all(axis=1))
            jump = int(jumps[0]) if len(jumps) else stop - start
            bad = int(absurd[0]) if len(absurd) and absurd[0] < jump else None
            good = jump if bad is None else bad  # rows as handle_cdr would give them
            for k in np.flatnonzero(est.status[:good] != SampleStatus.UPDATED):
                self.count(BY_CODE[int(est.status[k])], float(est.t[k]))
            publish[start : start + good] = taken[:good]
            estimates[start : start + good] = np.concatenate(rows, axis=1)[:good]
            if good == stop - start:
                start, window = stop, 2 * window
                continue
            self.filter.reset()
            if bad is None:  # a stamp back by more than time_jump_reset: restart before the sample
                self._restarted(float(previous[good]), float(est.t[good]))
                start += good
            else:  # the estimate after the sample is not finite: refuse it, restart from the next
                status = BY_CODE[int(est.status[good])]
                if status is not SampleStatus.UPDATED:
                    self.count(status, float(est.t[good]))
                self._refuse(ESTIMATE_NOT_FINITE, self._not_finite(float(est.t[good])))
                start += good + 1
            window = RERUN_WINDOW
        rows = np.flatnonzero(publish)
        results: list[tuple[bytes, bytes, bytes, bytes] | None] = [None] * n
        for k, outputs in zip(
            rows.tolist(), self._serialized_many([parsed[k] for k in rows], estimates[rows]), strict=True
        ):
            results[k] = outputs
        return results

    def _serialized_many(self, parsed: list[tuple], estimates: np.ndarray) -> list[tuple[bytes, bytes, bytes, bytes]]:
        """`_serialized` of many messages (`_parsed`) and their estimates (rows of quaternion, tilt
        covariance flattened, gyro bias, roll, pitch): the same bytes, laid out as arrays when the
        messages share a layout (one frame_id: the stream of one IMU), else one by one."""
        layouts = {(len(data), end) for data, _, _, end, _ in parsed}
        if len(layouts) != 1:
            return [
                self._serialized(data, end, body, e[:4], e[4:8], e[8:11], e[11], e[12])
                for (data, _, _, end, body), e in zip(parsed, estimates.tolist(), strict=True)
            ]
        ((size, end),) = layouts
        m, body = len(parsed), cdr.body_start(end)
        data = np.frombuffer(b"".join(p[0] for p in parsed), np.uint8).reshape(m, size)
        header = np.zeros((m, body), np.uint8)  # cdr.header_bytes: the input's header, zero padded
        header[:, :4] = np.frombuffer(cdr.CDR_LE, np.uint8)
        header[:, 4:end] = data[:, 4:end]
        attitude_header = np.frombuffer(cdr.header_bytes(bytes(8) + self._attitude_frame_id), np.uint8)
        attitude_header = np.repeat(attitude_header[None], m, axis=0)
        attitude_header[:, 4:12] = data[:, 4:12]  # the input's stamp
        orientation = np.zeros((m, 13), "<f8")  # cdr.imu_with_orientation's 13 doubles, as _serialized fills them
        orientation[:, [0, 1, 2, 3, 4, 5, 7, 8]] = estimates[:, :8]
        orientation[:, 12] = self.config.yaw_variance
        roll_pitch = np.zeros((m, 3), "<f8")
        roll_pitch[:, :2] = estimates[:, 11:13]
        messages = (
            np.concatenate((attitude_header, _bytes(estimates[:, :4])), axis=1),
            np.concatenate((header, _bytes(estimates[:, 8:11])), axis=1),
            np.concatenate(
                (header, _bytes(orientation), data[:, body + cdr.IMU_ANGULAR_VELOCITY : body + cdr.IMU_BODY_SIZE]),
                axis=1,
            ),
            np.concatenate((header, _bytes(roll_pitch)), axis=1),
        )
        return list(zip(*(_split(a) for a in messages), strict=True))

    def outputs_cdr(
        self,
        data: bytes,
        quaternion: Sequence[float],
        tilt_covariance: Sequence[float],
        gyro_bias: Sequence[float],
        roll: float,
        pitch: float,
    ) -> tuple[bytes, bytes, bytes, bytes]:
        """The serialized outputs for the serialized Imu `data` with a given estimate instead of the
        filter's (`replay --smooth`): quaternion x, y, z, w, tilt covariance (2, 2) flattened, gyro
        bias (3,), roll and pitch, as the filter gives them."""
        data, _, _, end, body = _parsed(data)
        return self._serialized(data, end, body, tuple(quaternion), tuple(tilt_covariance), gyro_bias, roll, pitch)

    def _serialized(self, data, end, body, q, tilt, bias, roll, pitch) -> tuple[bytes, bytes, bytes, bytes]:
        x, y, z, w = q
        p00, p01, p10, p11 = tilt
        orientation = (x, y, z, w, p00, p01, 0.0, p10, p11, 0.0, 0.0, 0.0, self.config.yaw_variance)
        header = cdr.header_bytes(data[4:end])
        return (
            cdr.quaternion_stamped(cdr.header_bytes(data[4:12] + self._attitude_frame_id), x, y, z, w),
            cdr.vector3_stamped(header, *bias),
            cdr.imu_with_orientation(data, body, header, orientation),
            cdr.vector3_stamped(header, roll, pitch, 0.0),
        )

    def _update(self, t: float, gyro: tuple[float, float, float], accel: tuple[float, float, float]) -> bool:
        """One filter step; True when there is an estimate to publish (refused samples counted by
        cause; flagged ones published and counted)."""
        last = self.filter.last_stamp
        if last is not None and last - t > self.config.time_jump_reset:
            self.filter.reset()
            self._restarted(last, t)
        status = self.filter.update(t, gyro, accel)
        if status is SampleStatus.UPDATED:  # the hot path
            return True
        self.count(status, t)
        return not status.refused

    def _restarted(self, last: float, t: float) -> None:
        self.restarts += 1
        self.last_restart = f"stamp went back {last - t:.3f} s ({last:.3f} s -> {t:.3f} s): filter restarted"

    @staticmethod
    def _not_finite(t: float) -> str:
        return f"IMU sample at t = {t!r} s: {ESTIMATE_NOT_FINITE}"

    def count(self, status: SampleStatus, t: float) -> None:
        """Count the sample at `t` (s) by its status, if refused or flagged (FLAGGED)."""
        if status.refused:
            # all-zero stamps: a publisher that does not fill header.stamp (`ros2 topic pub` without
            # `stamp: now`, a driver): only the first sample is taken
            unset = " (header.stamp is 0: does the publisher fill it in?)" if t == 0.0 else ""
            self._refuse(status.cause, f"IMU sample at t = {t!r} s: {status.cause}{unset}")
        elif status in FLAGGED:
            self.flagged_by_cause[status.cause] += 1
            self._noted(status.cause, f"IMU sample at t = {t!r} s")

    def _refuse(self, cause: str, error: str) -> None:
        self.refused += 1
        self.refused_by_cause[cause] += 1
        self.last_error = error
        self._noted(cause, error)

    def _noted(self, cause: str, detail: str) -> None:
        self.noted += 1
        self._last_by_cause[cause] = detail
        self._unwarned.add(cause)

    def warnings(self, now: float) -> list[str]:
        """A warning per cause of samples refused or flagged since its last warning, at most one per
        cause every WARNING_PERIOD (`now`: a monotonic clock, s); a burst of one fault does not hide another."""
        due = []
        for cause in sorted(self._unwarned):
            if now - self._warned_at.get(cause, -math.inf) >= WARNING_PERIOD:
                self._warned_at[cause] = now
                self._unwarned.discard(cause)
                if cause in self.refused_by_cause:
                    what = f"{self.refused_by_cause[cause]} IMU sample(s) refused so far"
                else:
                    what = f"{self.flagged_by_cause[cause]} IMU sample(s) published so far with"
                due.append(f"{what}: {cause}; last: {self._last_by_cause[cause]}")
        return due
