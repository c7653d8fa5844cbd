"""Header stamps <-> seconds: the one conversion every reader, writer and node uses."""

from __future__ import annotations


def stamp_to_seconds(sec: int, nanosec: int) -> float:
    """Seconds of a `builtin_interfaces/Time`."""
    return sec + nanosec * 1e-9


def seconds_to_stamp(t: float) -> tuple[int, int]:
    """(sec, nanosec) of a time in seconds, rounded to the nearest nanosecond."""
    ns = int(round(t * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def seconds_to_nanoseconds(t: float) -> int:
    """Integer nanoseconds of a time in seconds (a bag timestamp)."""
    sec, nanosec = seconds_to_stamp(float(t))
    return sec * 1_000_000_000 + nanosec
