"""`evaluate`: roll, pitch and inclination errors of estimate topics against the reference orientation.

For an imported PX4 log (its description names `autopilot_topic`): with ground truth (a simulation), PX4's
own estimate is scored beside the modes against it; without, the modes are scored against PX4's estimate,
which the table labels as a reference, not truth.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from uav_attitude_est.analysis.evaluation import (
    DEFAULT_MAX_GAP,
    DEFAULT_TOLERANCE,
    attitude_errors,
    format_table,
    pair_estimate,
)
from uav_attitude_est.analysis.runs import RUNNABLE, add_param_argument, parse_param, run_mode
from uav_attitude_est.data.bags import QUATERNION_STAMPED, BagError, read_imu, read_quaternions, topic_types
from uav_attitude_est.data.groundtruth import DESCRIPTION_FILE, intervals_to_mask, read_description
from uav_attitude_est.data.topics import IMU_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.tools.progress import bar


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "bag", type=Path, help="bag with estimate topics and/or IMU, and (or see --reference-bag) the reference"
    )
    parser.add_argument(
        "--estimate-topics",
        nargs="+",
        metavar="TOPIC",
        help="QuaternionStamped topics to score (default: every one but the reference)",
    )
    parser.add_argument(
        "--reference-topic",
        help=f"default {REFERENCE_TOPIC}, or, in an imported PX4 log without ground truth, PX4's estimate",
    )
    parser.add_argument("--reference-bag", type=Path, help="read the reference (and its description) from this bag")
    parser.add_argument(
        "--run",
        nargs="+",
        choices=(*RUNNABLE, "all"),
        default=[],
        metavar="MODE",
        help=f"also run these filters over the bag's IMU ({', '.join(RUNNABLE)}, or all) and score them",
    )
    parser.add_argument("--imu-topic", default=IMU_TOPIC, help=f"IMU topic for --run (default {IMU_TOPIC})")
    add_param_argument(parser)
    parser.add_argument(
        "--warmup", type=float, default=0.0, metavar="S", help="skip the first S seconds of each estimate topic"
    )
    parser.add_argument(
        "--remove-offset",
        action="store_true",
        help="remove the constant tilt offset between estimate and reference (seed 2.1.6)",
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=DEFAULT_TOLERANCE,
        help=f"max stamp difference to pair samples, s (default {DEFAULT_TOLERANCE:g}; nearest stamp)",
    )
    parser.add_argument(
        "--pairing",
        choices=("auto", "nearest", "interpolate"),
        default="auto",
        help="nearest: reference and estimate samples of nearest stamp (within --tolerance); interpolate: the "
        "estimate slerped at each reference stamp; auto (default): interpolate for a reference the bag's "
        "description says is not at the IMU stamps",
    )
    parser.add_argument(
        "--max-gap",
        type=float,
        default=DEFAULT_MAX_GAP,
        help=f"interpolate: longest estimate interval slerped across, s (default {DEFAULT_MAX_GAP:g})",
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of the table")


def reference_of(description: dict, types: dict[str, str], asked: str | None) -> tuple[str, str]:
    """(reference topic, what it is): the one asked for, else the ground truth, else the autopilot's estimate."""
    autopilot = description.get("autopilot_topic")
    topic = asked or (REFERENCE_TOPIC if REFERENCE_TOPIC in types or not autopilot else autopilot)
    if topic == autopilot:
        return topic, "PX4's estimate (a reference, not truth: errors are differences from the autopilot)"
    if autopilot:
        return topic, f"ground truth ({description.get('ground_truth', 'truth')})"
    return topic, "reference"


def interpolates(description: dict, topic: str, pairing: str) -> bool:
    """Pair by interpolation? (`auto`: for a reference the description says is at its own stamps)."""
    if pairing != "auto":
        return pairing == "interpolate"
    share = description.get("orientation_topics", {}).get(topic, {}).get("at_imu_stamps")
    if share is not None:
        return share < 0.99
    return topic == REFERENCE_TOPIC and description.get("reference_stamps") == "own"


def label(description: dict, topic: str) -> str:
    """Row name: PX4's own estimate is named as such."""
    return f"PX4 estimate ({topic})" if topic == description.get("autopilot_topic") else topic


def run(args: argparse.Namespace) -> int:
    ref_bag = args.reference_bag or args.bag
    try:
        description = read_description(ref_bag)
        if not description:
            print(
                f"evaluate: {ref_bag} has no {DESCRIPTION_FILE}: IMU frame taken as FLU, every reference sample "
                "scored (give --reference-bag the original bag for its frame and movement mask)",
                file=sys.stderr,
            )
        imu_frame = description.get("imu_frame", "flu")
        reference_topic, reference_kind = reference_of(description, topic_types(ref_bag), args.reference_topic)
        types = topic_types(args.bag)
        topics = args.estimate_topics
        if topics is None:
            topics = [t for t, m in sorted(types.items()) if m == QUATERNION_STAMPED and t != reference_topic]
        modes = (RUNNABLE if "all" in args.run else args.run) if args.run else []
        with bar(1 + len(topics) + len(modes), "evaluate", "step") as steps:
            steps.set_postfix_str(f"reading {reference_topic}", refresh=False)
            t_ref, q_ref = read_quaternions(ref_bag, reference_topic)
            steps.update(1)
            mask = intervals_to_mask(t_ref, description.get("movement_intervals"))
            estimates = {}
            for topic in topics:
                steps.set_postfix_str(f"reading {topic}", refresh=False)
                estimates[label(description, topic)] = read_quaternions(args.bag, topic)
                steps.update(1)
            if modes:
                params = dict(parse_param(p) for p in args.param)
                params.setdefault("imu_frame", imu_frame)
                imu = read_imu(args.bag, args.imu_topic)
                for mode in modes:
                    steps.set_postfix_str(f"running {mode}", refresh=False)
                    result = run_mode(imu, mode, params)
                    estimates[f"run:{mode}"] = (result.t, result.quaternion)
                    steps.update(1)
    except (BagError, ValueError) as exc:
        print(f"evaluate: {exc}", file=sys.stderr)
        return 1
    if not estimates:
        print(
            f"evaluate: {args.bag}: no estimate topics (QuaternionStamped other than {reference_topic}); "
            "use --run MODE to run the filters over its IMU",
            file=sys.stderr,
        )
        return 1
    rows = []
    interpolate = interpolates(description, reference_topic, args.pairing)
    for name, (t_est, q_est) in estimates.items():
        pairs = pair_estimate(t_est, q_est, t_ref, q_ref, interpolate, mask, args.tolerance, args.max_gap)
        if len(pairs.t) == 0:
            how = f"interpolated within {args.max_gap:g} s" if interpolate else f"within {args.tolerance:g} s"
            print(f"evaluate: {name}: no sample {how} of a scored reference stamp", file=sys.stderr)
            return 1
        t_start = float(t_est[0])  # the warm-up runs from the topic's first estimate, scored or not
        rows.append(attitude_errors(name, pairs, imu_frame, args.warmup, args.remove_offset, t_start))
    if args.json:
        print(
            json.dumps(
                {
                    "bag": str(args.bag),
                    "reference_topic": reference_topic,
                    "reference": reference_kind,
                    "pairing": "interpolate" if interpolate else "nearest",
                    "imu_frame": imu_frame,
                    "warmup_s": args.warmup,
                    "offset_removed": args.remove_offset,
                    "results": [r.as_dict() for r in rows],
                },
                indent=2,
            )
        )
    else:
        print(
            f"{args.bag}: against {reference_topic}: {reference_kind}; imu_frame {imu_frame}, warm-up {args.warmup:g}"
            f" s; estimates {'interpolated at the reference stamps' if interpolate else 'paired by stamp'}"
            + (", constant tilt offset removed" if args.remove_offset else "")
        )
        print(format_table(rows))
    return 0
