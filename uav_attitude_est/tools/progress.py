"""Progress bars of the long commands (replay, import, evaluate, report), on stderr, only on a terminal.

tqdm rather than rich: no dependency of its own, and `disable=None` turns the bar off by itself when
stderr is not a terminal (a pipe, a log file, CI), so scripts and tests see no progress output at all.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

from tqdm import tqdm

Item = TypeVar("Item")


def progress(iterable: Iterable[Item], total: int | None = None, desc: str = "", unit: str = "it") -> Iterator[Item]:
    """`iterable`, with a bar on stderr when stderr is a terminal; the bar is removed when done."""
    return iter(
        tqdm(iterable, total=total, desc=desc, unit=unit, disable=None, file=sys.stderr, leave=False, mininterval=0.2)
    )


def bar(total: int, desc: str = "", unit: str = "it") -> tqdm:
    """A bar to advance by hand (`.update(n)`, `.set_postfix_str(...)`); use as a context manager."""
    return tqdm(total=total, desc=desc, unit=unit, disable=None, file=sys.stderr, leave=False, mininterval=0.2)
