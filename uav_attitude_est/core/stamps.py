"""Header stamps <-> seconds <-> nanoseconds: the one conversion every reader, writer, node and tool uses.

A stamp is `builtin_interfaces/Time` (`sec`, `nanosec`); a bag timestamp is integer nanoseconds; the
core and the analysis work in float seconds (`sec + nanosec * 1e-9`).
"""

from __future__ import annotations

from typing import Any

NANOSECONDS_PER_SECOND = 1_000_000_000


def stamp_to_seconds(sec: int, nanosec: int) -> float:
    """Seconds of a `builtin_interfaces/Time`."""
    return sec + nanosec * 1e-9


def seconds_to_stamp(t: float) -> tuple[int, int]:
    """(sec, nanosec) of a time in seconds, rounded to the nearest nanosecond."""
    return nanoseconds_to_stamp(int(round(t * 1e9)))


def seconds_to_nanoseconds(t: float) -> int:
    """Integer nanoseconds of a time in seconds (a bag timestamp)."""
    sec, nanosec = seconds_to_stamp(float(t))
    return stamp_to_nanoseconds(sec, nanosec)


def stamp_to_nanoseconds(sec: int, nanosec: int) -> int:
    """Integer nanoseconds of a `builtin_interfaces/Time` (a bag timestamp)."""
    return sec * NANOSECONDS_PER_SECOND + nanosec


def nanoseconds_to_stamp(ns: int) -> tuple[int, int]:
    """(sec, nanosec) of integer nanoseconds."""
    return divmod(int(ns), NANOSECONDS_PER_SECOND)


def nanoseconds_to_seconds(ns: Any) -> Any:
    """Seconds of integer nanoseconds (a number or a numpy array of them)."""
    return ns * 1e-9
