"""Checksums of the package's estimates on every bundled bag and mode (issue 7: a restructuring must not
change a single bit), with issue 8's choices switched off (`modes.seed_filter_params`: the seed's
filters as they were when the checksums were recorded; the new defaults are tested for accuracy).
`python test/regression_checksums.py --write` records them in test/data/regression_checksums.json;
test_regression.py compares against that file."""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import struct
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from uav_attitude_est.core.modes import seed_filter_params
from uav_attitude_est.core.params import ros_parameter_name

ROOT = Path(__file__).resolve().parents[1]
RECORD = ROOT / "test" / "data" / "regression_checksums.json"
MODES = ("scalar", "augmented", "batista")


def bundled_bags() -> list[Path]:
    return sorted(p for p in (ROOT / "bags").iterdir() if (p / "metadata.yaml").exists())


def _digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest()[:32]


def estimate_checksums() -> dict[str, str]:
    """sha256 of quaternion, roll, pitch, gyro_bias, tilt_covariance of `estimate()` per bag and mode."""
    from uav_attitude_est import estimate
    from uav_attitude_est.data.bags import read_imu

    out = {}
    for bag in bundled_bags():
        imu = read_imu(bag)
        frame = "frd" if bag.name.endswith("_frd") else "flu"
        for mode in MODES:
            e = estimate(imu.t, imu.gyro, imu.accel, mode=mode, imu_frame=frame, **seed_filter_params(mode))
            out[f"{bag.name}/{mode}"] = _digest(e.quaternion, e.roll, e.pitch, e.gyro_bias, e.tilt_covariance)
    return out


def _yaml(value: object) -> str:
    """A parameter value as YAML that ROS reads back with its type (1e-08 alone is a string to YAML 1.1)."""
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    if isinstance(value, float) and math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    if isinstance(value, float):
        mantissa, _, exponent = repr(value).partition("e")
        return (mantissa if "." in mantissa else mantissa + ".0") + (f"e{exponent}" if exponent else "")
    return json.dumps(value)


def _hash_message(message: object, h: Any) -> None:
    """Feed a deserialized (rosbags) message's field values to `h`, in definition order, exactly
    (float64 bytes, not text). Not the CDR bytes: rclpy leaves CDR padding bytes uninitialised, so
    equal messages can serialize to different bytes."""
    for name in message.__dataclass_fields__:
        value = getattr(message, name)
        if hasattr(value, "__dataclass_fields__"):
            _hash_message(value, h)
        elif isinstance(value, np.ndarray):
            h.update(np.ascontiguousarray(value).tobytes())
        elif isinstance(value, str):
            h.update(value.encode() + b"\0")
        elif isinstance(value, float):
            h.update(struct.pack("<d", value))
        else:
            h.update(struct.pack("<q", value))


def replay_checksums(bags: list[Path]) -> dict[str, str]:
    """sha256 of the output messages (in bag order) that `replay` writes, per bag and mode."""
    from uav_attitude_est.data.bags import TYPESTORE, iter_raw
    from uav_attitude_est.tools.cli import main

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for bag in bags:
            for mode in MODES:
                target = Path(tmp) / f"{bag.name}_{mode}"
                params = Path(tmp) / f"{mode}_{bag.name}.yaml"
                values = {**seed_filter_params(mode), **({"imu_frame": "frd"} if bag.name.endswith("_frd") else {})}
                lines = [f"    {ros_parameter_name(mode, k)}: {_yaml(v)}" for k, v in values.items()]
                params.write_text("/**:\n  ros__parameters:\n" + "\n".join(lines) + "\n")
                args = [str(bag), str(target), "--mode", mode, "--params-file", str(params)]
                if main(["replay", *args]) != 0:
                    raise RuntimeError(f"replay of {bag} failed")
                h = hashlib.sha256()
                for raw in iter_raw(target, ("/attitude_est", "/gyro_bias", "/imu/data", "/roll_pitch")):
                    h.update(raw.topic.encode())
                    h.update(raw.timestamp.to_bytes(8, "little"))
                    _hash_message(TYPESTORE.deserialize_cdr(raw.data, raw.msgtype), h)
                out[f"{bag.name}/{mode}"] = h.hexdigest()[:32]
    return out


def replay_bags() -> list[Path]:
    """The bags replayed (the small ones: each replay goes through rclpy per message)."""
    return [p for p in bundled_bags() if p.name.startswith(("sim_D", "dfjimu", "justa"))]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--write", action="store_true", help="record the checksums (only before a change)")
    args = parser.parse_args()
    record = {"estimate": estimate_checksums(), "replay": replay_checksums(replay_bags())}
    text = json.dumps(record, indent=1, sort_keys=True) + "\n"
    if args.write:
        RECORD.write_text(text)
    sys.stdout.write(text)
