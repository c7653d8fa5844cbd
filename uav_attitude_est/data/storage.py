"""What in a rosbag2 directory is the bag itself, and what sits beside it (the sidecar files).

A rosbag2 directory holds `metadata.yaml` and its storage files: `.mcap` or `.db3` (sqlite3, with the
`-shm` / `-wal` files sqlite leaves while open), or these compressed whole (`.zstd`, `.lz4`). Anything
else in it is a sidecar: this package's `ground_truth.yaml`, a dataset's `LICENSE`, `ATTRIBUTION.md`.
A tool that derives a bag from another (`replay`) copies the sidecars, so the derived bag keeps its ground
truth, licence and attribution.
"""

from __future__ import annotations

from pathlib import Path

METADATA_FILE = "metadata.yaml"
STORAGE_SUFFIXES = (".mcap", ".db3", ".db3-shm", ".db3-wal", ".zstd", ".lz4")


def is_storage_file(path: Path) -> bool:
    """Whether a file of a bag directory belongs to the bag itself (metadata or storage)."""
    return path.name == METADATA_FILE or path.name.endswith(STORAGE_SUFFIXES)


def sidecar_files(bag: str | Path) -> list[Path]:
    """The files beside the bag's own in a bag directory, by name; none for a bare `.mcap` / `.db3` file."""
    bag = Path(bag)
    if not bag.is_dir():
        return []
    return sorted(p for p in bag.iterdir() if p.is_file() and not is_storage_file(p))
