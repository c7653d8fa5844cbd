"""Rewrite a bag as mcap with zstd chunk compression, optionally with custom metadata.

A separate step after `data.bags.write_bag` (whose writer has no compression option): the bundled bags
are stored compressed (about 4x smaller; every rosbag2 mcap reader decompresses mcap chunks).
`custom_data` goes into `metadata.yaml` (rosbag2's key/value strings), e.g. source and licence.
"""

from __future__ import annotations

from pathlib import Path

from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode

from uav_attitude_est.data.bags import BagError
from uav_attitude_est.data.storage import copy_sidecar_files


def compress_bag(src: str | Path, dst: str | Path, custom_data: dict[str, str] | None = None) -> Path:
    """Copy the bag `src` to a new rosbag2 directory `dst` (mcap, zstd chunks), messages unchanged.

    Its sidecar files (`data.storage`: ground_truth.yaml, LICENSE, ...) are copied too.
    """
    src, dst = Path(src), Path(dst)
    if dst.exists():
        raise BagError(f"bag {str(dst)!r}: already exists")
    with Reader(src) as reader:
        writer = Writer(dst, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        for key, value in (custom_data or {}).items():
            writer.set_custom_data(key, value)
        writer.open()
        try:
            connections = {
                c.id: writer.add_connection(c.topic, c.msgtype, msgdef=c.msgdef.data, rihs01=c.digest)
                for c in reader.connections
            }
            for connection, timestamp, data in reader.messages():
                writer.write(connections[connection.id], timestamp, data)
        finally:
            writer.close()
    copy_sidecar_files(src, dst)
    return dst
