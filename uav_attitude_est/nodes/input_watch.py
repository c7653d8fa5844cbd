"""When and what a node logs about an input that is silent, without rclpy (runtime.InputWatch runs it).

/diagnostics says "no input yet" or "no input for 3.2 s", but a user who runs a node and sees nothing
looks at its log first (imu_tools' Madgwick filter logs "Still waiting for data on topic ..." for the
same reason). So every node logs, on its input topic:

- no sample SILENT_AFTER s after its start: a warning saying why nothing may come (no publisher on
  the topic, publishers of another type, publishers whose reliability the subscription cannot take),
  again every REPEAT_EVERY s while nothing comes;
- no sample for SILENT_AFTER s after samples came: the same warning, once, with the count so far;
- the first sample after either warning: an info line, with how long the input was silent.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

SILENT_AFTER = 5.0  # s without a sample before it is logged
REPEAT_EVERY = 15.0  # s between two warnings while no first sample comes
IMU_TYPE = "sensor_msgs/msg/Imu"


@dataclass(frozen=True)
class Publisher:
    """A publisher on the input topic, as the ROS graph shows it."""

    type_name: str  # e.g. "sensor_msgs/msg/Imu"
    reliable: bool  # offers reliable delivery (best effort otherwise)


def why_silent(publishers: Sequence[Publisher], subscribed_reliable: bool, had_samples: bool = False) -> str:
    """What the graph says about a silent input: which publishers there are, and why they may not reach
    it (`had_samples`: samples came before, then stopped)."""
    if not publishers:
        if had_samples:
            return "no publisher on it any more"
        return "no publisher on it (remap the input to your IMU's topic: --ros-args -r imu/data_raw:=/your/imu)"
    others = sorted({p.type_name for p in publishers if p.type_name != IMU_TYPE})
    if others:
        return f"publisher(s) of {', '.join(others)} on it, not {IMU_TYPE}"
    if subscribed_reliable and not any(p.reliable for p in publishers):
        return (
            f"its {len(publishers)} publisher(s) offer best effort only and this node subscribes reliable: "
            "nothing can arrive (parameter reliability: best_effort takes both)"
        )
    return f"{len(publishers)} publisher(s) of {IMU_TYPE} on it, nothing received from them"


class SilenceLog:
    """Decides, once a second or so, whether to log about the input (`check`); times on a monotonic clock."""

    def __init__(self, start: float) -> None:
        self._start = start
        self._warned_at: float | None = None  # the last "waiting" warning
        self._silent_since: float | None = None  # warned: silent since then (the start, or the last sample)

    def check(self, now: float, last_arrival: float | None) -> tuple[str, float] | None:
        """What to log now, and the seconds it is about: ("waiting", since the start) while no sample
        came (warn), ("stopped", since the last sample) once samples stop (warn), ("first" or "resumed",
        the silence it ended) at the first sample after either (info); None: nothing."""
        if last_arrival is None:
            since, wait = (self._start, SILENT_AFTER) if self._warned_at is None else (self._warned_at, REPEAT_EVERY)
            if now - since < wait:
                return None
            self._warned_at, self._silent_since = now, self._start
            return ("waiting", now - self._start)
        if self._silent_since is not None and last_arrival > self._silent_since:
            kind = "first" if self._silent_since == self._start else "resumed"
            silence, self._silent_since = last_arrival - self._silent_since, None
            return (kind, silence)
        if self._silent_since is None and now - last_arrival >= SILENT_AFTER:
            self._silent_since = last_arrival
            return ("stopped", now - last_arrival)
        return None
