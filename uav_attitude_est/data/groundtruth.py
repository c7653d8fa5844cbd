"""Bags with ground truth: the description file kept inside the bag directory (topic names: `data.topics`).

A bag made by `simulate` or `import` is a rosbag2 directory holding, beside `metadata.yaml` and the
mcap file, `ground_truth.yaml`: where the data came from, its licence and attribution, the IMU frame,
and for simulations the experiment record (biases, noise, statistics window); for recordings with a
movement mask (BROAD) the intervals of stamps that count for scoring. Tools that only know rosbag2
ignore the file; `evaluate` and `report` read it when it is there.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

DESCRIPTION_FILE = "ground_truth.yaml"


def description_yaml(description: dict[str, Any]) -> str:
    """The text of `ground_truth.yaml` (for `BagWriter.add_file` / `write_bag(files=...)`)."""
    return yaml.safe_dump(description, sort_keys=False, allow_unicode=True)


def write_description(bag: str | Path, description: dict[str, Any]) -> Path:
    """Write `ground_truth.yaml` into an existing bag directory."""
    path = Path(bag) / DESCRIPTION_FILE
    path.write_text(description_yaml(description))
    return path


def read_description(bag: str | Path) -> dict[str, Any]:
    """The bag's `ground_truth.yaml`, or {} if it has none (a bag recorded elsewhere)."""
    path = Path(bag)
    path = (path if path.is_dir() else path.parent) / DESCRIPTION_FILE
    if not path.exists():
        return {}
    return yaml.safe_load(path.read_text()) or {}


def mask_to_intervals(t: NDArray[np.float64], mask: NDArray[np.bool_]) -> list[list[float]]:
    """Runs of True in `mask` as [first stamp, last stamp] pairs (s), inclusive."""
    mask = np.asarray(mask, dtype=bool)
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [[float(t[a]), float(t[b])] for a, b in zip(starts, stops, strict=True)]


def intervals_to_mask(t: NDArray[np.float64], intervals: list[list[float]] | None) -> NDArray[np.bool_]:
    """Which stamps fall in any of the inclusive intervals; all True when there are none (no mask)."""
    t = np.asarray(t, dtype=float)
    if not intervals:
        return np.ones(len(t), dtype=bool)
    mask = np.zeros(len(t), dtype=bool)
    for start, stop in intervals:
        mask |= (t >= start - 1e-9) & (t <= stop + 1e-9)
    return mask
