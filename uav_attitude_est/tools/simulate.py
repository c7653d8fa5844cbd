"""`simulate`: synthetic bags of the seed's experiments (A-E, sections 2 and 3) with ground truth."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from uav_attitude_est.data.bags import BagError
from uav_attitude_est.data.outputs import OutputError, check_output, is_bag
from uav_attitude_est.sim.bags import write_simulation
from uav_attitude_est.sim.experiments import EXPERIMENTS, experiment
from uav_attitude_est.sim.simulate import simulate


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "experiments",
        nargs="*",
        default=["A", "B", "C", "D", "E"],
        metavar="EXPERIMENT",
        help=f"experiments to simulate (default A B C D E); known: {', '.join(EXPERIMENTS)}",
    )
    parser.add_argument("--out", type=Path, default=Path("bags"), help="folder for the bags (default bags/)")
    parser.add_argument("--rate", type=float, default=100.0, help="IMU rate, Hz (default 100)")
    parser.add_argument(
        "--frame",
        choices=("flu", "frd", "both"),
        default="flu",
        help="IMU axes: flu (REP-103), frd (the seed's drone), or both (default flu)",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise generator (default 0)")
    parser.add_argument("--no-compress", action="store_true", help="write plain mcap (default: zstd chunks)")
    parser.add_argument("--force", action="store_true", help="replace bags that exist (only bags)")


def bag_name(name: str, frame: str) -> str:
    return f"sim_{name}_{frame}"


def run(args: argparse.Namespace) -> int:
    try:
        records = [experiment(name) for name in args.experiments]
    except ValueError as exc:
        print(f"simulate: {exc}", file=sys.stderr)
        return 2
    frames = ("flu", "frd") if args.frame == "both" else (args.frame,)
    args.out.mkdir(parents=True, exist_ok=True)
    for record in records:
        for frame in frames:
            path = args.out / bag_name(record.name, frame)
            try:
                check_output(path, args.force, replaceable=is_bag, what="bag")
                sim = simulate(record, rate=args.rate, frame=frame, seed=args.seed)
                write_simulation(sim, path, compress=not args.no_compress, force=args.force)
            except (BagError, OutputError) as exc:
                print(f"simulate: {exc}", file=sys.stderr)
                return 1
            print(
                f"{path}: experiment {record.name} ({record.description}), {frame}, "
                f"{len(sim.imu)} samples at {args.rate:g} Hz"
            )
    return 0
