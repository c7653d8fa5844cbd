"""What the nodes report on /diagnostics, without rclpy: the figures and how they are judged.

The conventions of ROS's diagnostic_updater: every node publishes one status, named
"<node>: <what>", with a hardware_id (the IMU: the input's frame_id), a level (OK, WARN, ERROR) and a
message that says why, and its figures as key/value strings; a diagnostic_msgs/DiagnosticArray on
/diagnostics once a second (runtime.DiagnosticsPublisher). The levels here:

- ERROR: the input stopped (nothing for more than INPUT_TIMEOUT after samples came), or the
  filter's covariance is not finite;
- WARN: no input yet, the filter still compiling, samples refused or flagged (published with the
  correction skipped, or re-initialised after a gap: core/status.py) or the filter restarted during
  the last period, or a stamp period jitter (std) above JITTER_WARN of the period;
- OK otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

OK, WARN, ERROR = 0, 1, 2  # diagnostic_msgs/DiagnosticStatus levels
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR"}
INPUT_TIMEOUT = 1.0  # s without a sample after samples came: the input stopped
JITTER_WARN = 0.25  # std of the stamp period over its mean above which the timing is reported


@dataclass(frozen=True)
class Status:
    """One diagnostic_msgs/DiagnosticStatus: level, name, message, hardware_id, key/values."""

    level: int
    name: str
    message: str
    hardware_id: str
    values: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class InputFigures:
    """The input over one diagnostics period (`InputMonitor.take`)."""

    received: int  # samples in all
    rate: float  # Hz, arrivals during the period
    stamp_period: float  # s, mean stamp step during the period (NaN with fewer than 2 stamps)
    stamp_jitter: float  # s, std of the stamp step during the period
    since_last: float  # s since the last arrival (inf before the first)


class InputMonitor:
    """Counts the input samples of a period: arrival rate, stamp period and its jitter, time since the last.

    `add` runs for every sample (a few additions: it is on the node's hot path); `take` once a
    period computes the figures and starts the next period. Times: arrivals on a monotonic
    clock, stamps from the headers (s).
    """

    def __init__(self, now: float) -> None:
        self.received = 0
        self.last_arrival: float | None = None
        self._period_start = now
        self._count = 0
        self._last_stamp: float | None = None
        self._steps = 0
        self._step_sum = 0.0
        self._step_sq = 0.0

    def add(self, arrival: float, stamp: float | None = None) -> None:
        """One sample arrived at `arrival`, with header stamp `stamp` (None: none usable)."""
        self.arrived(arrival)
        if stamp is not None:
            self.stamped(stamp)

    def arrived(self, arrival: float) -> None:
        """One sample arrived at `arrival` (its stamp may follow with `stamped`)."""
        self._count += 1
        self.last_arrival = arrival

    def stamped(self, stamp: float) -> None:
        """The header stamp of a sample; a step is counted when it is after the previous stamp."""
        last = self._last_stamp
        if last is not None and stamp > last:
            step = stamp - last
            self._steps += 1
            self._step_sum += step
            self._step_sq += step * step
        self._last_stamp = stamp

    @property
    def last_stamp(self) -> float | None:
        """The latest stamp taken (s), None before the first."""
        return self._last_stamp

    def take(self, now: float) -> InputFigures:
        """The figures of the period since the last `take`; a new period starts."""
        elapsed = now - self._period_start
        self.received += self._count
        rate = self._count / elapsed if elapsed > 0 else math.nan
        if self._steps > 0:
            mean = self._step_sum / self._steps
            jitter = math.sqrt(max(self._step_sq / self._steps - mean * mean, 0.0))
        else:
            mean = jitter = math.nan
        since = now - self.last_arrival if self.last_arrival is not None else math.inf
        self._period_start, self._count, self._steps, self._step_sum, self._step_sq = now, 0, 0, 0.0, 0.0
        return InputFigures(self.received, rate, mean, jitter, since)


def _input_values(figures: InputFigures) -> dict[str, str]:
    return {
        "samples received": str(figures.received),
        "input rate (Hz)": f"{figures.rate:.1f}",
        "stamp period (ms)": f"{figures.stamp_period * 1e3:.3f}",
        "stamp period jitter, std (ms)": f"{figures.stamp_jitter * 1e3:.3f}",
        "time since last input (s)": f"{figures.since_last:.2f}",
    }


def _input_problems(figures: InputFigures, topic: str) -> list[tuple[int, str]]:
    """Levels and reasons from the input alone."""
    if figures.received == 0:
        return [(WARN, f"no input yet on {topic}")]
    problems = []
    if figures.since_last > INPUT_TIMEOUT:
        problems.append((ERROR, f"no input for {figures.since_last:.1f} s"))
    if figures.stamp_jitter > JITTER_WARN * figures.stamp_period:
        problems.append(
            (
                WARN,
                f"stamp period jitter {figures.stamp_jitter * 1e3:.2f} ms is "
                f"{figures.stamp_jitter / figures.stamp_period:.0%} of the period {figures.stamp_period * 1e3:.2f} ms",
            )
        )
    return problems


def _status(name: str, hardware_id: str, problems: list[tuple[int, str]], fine: str, values: dict) -> Status:
    """Level: the worst problem; message: every problem, or `fine` when there is none."""
    if not problems:
        return Status(OK, name, fine, hardware_id, values)
    return Status(max(level for level, _ in problems), name, "; ".join(r for _, r in problems), hardware_id, values)


@dataclass(frozen=True)
class FilterFigures:
    """kf_estimator's filter at the end of a period (counters cumulative since start)."""

    mode: str
    ready: bool  # compiled and running
    queued: int  # samples waiting for the filter to be ready
    dropped_at_start: int
    refused: Mapping[str, int]  # samples refused, by cause
    flagged: Mapping[str, int]  # samples published with the correction skipped or re-initialised, by cause
    restarts: int
    gyro_bias: Sequence[float] | None  # rad/s, IMU axes, as published (None: no sample taken yet)
    gyro_bias_std: Sequence[float] | None  # rad/s, read on `bias_axes` only
    bias_axes: str  # the axes the mode estimates (ModeSpec.bias_axes); the others are the parameter
    covariance_trace: float | None  # trace of P, mixed units (None: no sample taken yet)
    backlog: int = 0  # samples queued when the filter became ready
    backlog_rate: float = 0.0  # Hz the backlog is being published at (0: not publishing one)


FIXED = "fixed (parameter)"  # a gyro bias std on an axis the mode does not estimate


def _triple(v: Sequence[float] | None, scale: float = 1.0, axes: str = "xyz") -> str:
    """`[x, y, z]` scaled; an axis not in `axes` is the `gyro_bias` parameter, shown as such; "-"
    before the filter has taken a sample."""
    if v is None:
        return "-"
    return "[" + ", ".join(f"{x * scale:.3g}" if a in axes else FIXED for a, x in zip("xyz", v, strict=True)) + "]"


class KfEstimatorDiagnostics:
    """kf_estimator's status: its input and its filter; remembers the counters of the last period."""

    def __init__(self, node_name: str, topic: str) -> None:
        self.name = f"{node_name}: attitude filter"
        self.topic = topic
        self._refused: dict[str, int] = {}
        self._flagged: dict[str, int] = {}
        self._restarts = 0

    def status(self, hardware_id: str, inputs: InputFigures, kf: FilterFigures) -> Status:
        problems = _input_problems(inputs, self.topic)
        if not kf.ready:
            problems.append((WARN, f"filter compiling ({kf.queued} samples queued)"))
        elif kf.backlog_rate > 0.0:
            rate = f"{kf.backlog_rate:.0f} Hz" if math.isfinite(kf.backlog_rate) else "at once"
            problems.append((WARN, f"publishing the start-up backlog ({kf.queued} samples left, {rate})"))
        for what, now, before in (("refused", kf.refused, self._refused), ("flagged", kf.flagged, self._flagged)):
            new = {c: n - before.get(c, 0) for c, n in now.items() if n > before.get(c, 0)}
            if new:
                causes = ", ".join(f"{n} {c}" for c, n in new.items())
                problems.append((WARN, f"{sum(new.values())} samples {what} in the last period ({causes})"))
        if kf.restarts > self._restarts:
            problems.append((WARN, f"filter restarted {kf.restarts - self._restarts} time(s) (stamps went back)"))
        if kf.covariance_trace is not None and not math.isfinite(kf.covariance_trace):
            problems.append((ERROR, "filter covariance is not finite"))
        self._refused, self._flagged, self._restarts = dict(kf.refused), dict(kf.flagged), kf.restarts
        values = {
            "mode": kf.mode,
            **_input_values(inputs),
            **{f"samples refused: {cause}": str(n) for cause, n in kf.refused.items()},
            "samples refused": str(sum(kf.refused.values())),
            **{f"samples flagged: {cause}": str(n) for cause, n in kf.flagged.items()},
            "filter restarts": str(kf.restarts),
            "samples queued at start-up": str(kf.queued),
            "samples dropped at start-up": str(kf.dropped_at_start),
            "start-up backlog (samples)": str(kf.backlog),
            "gyro bias (deg/s)": _triple(kf.gyro_bias, 180.0 / math.pi),
            "gyro bias std (deg/s)": _triple(kf.gyro_bias_std, 180.0 / math.pi, kf.bias_axes),
            "covariance trace": "-" if kf.covariance_trace is None else f"{kf.covariance_trace:.4g}",
        }
        return _status(self.name, hardware_id, problems, f"running, {inputs.rate:.0f} Hz", values)


def inclinometer_status(
    node_name: str, topic: str, hardware_id: str, inputs: InputFigures, refused_before: int, refused: int
) -> Status:
    """The inclinometer's status: its input, and samples refused (non-finite) since `refused_before`."""
    problems = _input_problems(inputs, topic)
    if refused > refused_before:
        problems.append((WARN, f"{refused - refused_before} samples refused in the last period (not finite)"))
    values = {**_input_values(inputs), "samples refused: not finite": str(refused)}
    return _status(f"{node_name}: inclinometer", hardware_id, problems, f"running, {inputs.rate:.0f} Hz", values)


@dataclass(frozen=True)
class WindowFigures:
    """The characterizer's window: its bounds (absolute stamps, s), the samples in it, the last stamp."""

    start: float | None  # None before the first message (the window is placed then)
    end: float | None
    count: int
    last_stamp: float | None


def characterizer_status(
    node_name: str, topic: str, hardware_id: str, inputs: InputFigures, w: WindowFigures
) -> Status:
    """The characterizer's status: window progress; the input stopping before the window ends is an ERROR."""
    values = _input_values(inputs)
    values["samples in window"] = str(w.count)
    name = f"{node_name}: window statistics"
    if w.start is None or w.end is None or w.last_stamp is None:
        values["window progress"] = "0%"
        return _status(name, hardware_id, _input_problems(inputs, topic), "waiting for the first message", values)
    values["window (s)"] = f"{w.start:.3f} .. {w.end:.3f}"
    if math.isinf(w.end):
        progress, state = math.nan, "window without end"
    else:
        progress = min(max((w.last_stamp - w.start) / (w.end - w.start), 0.0), 1.0) if w.end > w.start else 1.0
        state = "window complete" if w.last_stamp >= w.end else f"{progress:.0%} of the window"
    if w.last_stamp < w.start:
        state = f"waiting for the window start ({w.start - w.last_stamp:.1f} s)"
    values["window progress"] = "-" if math.isnan(progress) else f"{progress:.0%}"
    # the input may stop once the window is complete: nothing is missing then
    complete = progress == 1.0
    problems = [p for p in _input_problems(inputs, topic) if not (complete and p[0] == ERROR)]
    return _status(name, hardware_id, problems, f"{state}: {w.count} samples", values)
