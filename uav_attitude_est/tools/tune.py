"""`tune BAG... --out FILE`: fit a mode's noise parameters to bags with a reference orientation.

The fit is `analysis.tuning.fit` (DIRECT then Nelder-Mead in log space, the mean RMS inclination
error as `evaluate --run MODE` scores it); this module reads the bags, reports the error before (package
defaults, and the start if one was given) and after on the fitted bags and on the held-out ones
(`--holdout`), and writes a kf_estimator params file: the mode, every filter parameter (the fitted
ones tuned, the others at their start values) and the bags' IMU frame.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import textwrap
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from uav_attitude_est.analysis import tuning
from uav_attitude_est.analysis.evaluation import text_table
from uav_attitude_est.analysis.runs import add_param_argument, params_for, parse_param
from uav_attitude_est.core import modes
from uav_attitude_est.core.params import ros_parameter_name
from uav_attitude_est.data.bags import BagError, read_imu, read_quaternions, topic_listing, topics
from uav_attitude_est.data.groundtruth import intervals_to_mask, read_description
from uav_attitude_est.data.outputs import OutputError, check_output, write_text_file
from uav_attitude_est.data.params_files import load_params_file, params_yaml
from uav_attitude_est.data.topics import IMU_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.nodes.specs import check_all, filter_params, filter_specs
from uav_attitude_est.tools.evaluate import interpolates
from uav_attitude_est.tools.progress import bar

NODE_NAME = "kf_estimator"


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bags", nargs="+", type=Path, metavar="BAG", help="bags to fit, each with a reference")
    parser.add_argument("--out", required=True, type=Path, help="params file to write (refused if it exists)")
    parser.add_argument("--mode", choices=modes.names(), help="filter (default: the params file's, else batista)")
    parser.add_argument(
        "--holdout", nargs="+", type=Path, default=[], metavar="BAG", help="bags to report on, not used in the fit"
    )
    parser.add_argument(
        "--params",
        metavar="A,B",
        help="parameters to fit, comma-separated (default: the mode's process and measurement noise intensities)",
    )
    parser.add_argument("--params-file", type=Path, help="start from this kf_estimator params file")
    add_param_argument(parser)
    parser.add_argument(
        "--max-evaluations",
        type=int,
        default=tuning.DEFAULT_EVALUATIONS,
        metavar="N",
        help=f"bound on the runs over all fitted bags (default {tuning.DEFAULT_EVALUATIONS})",
    )
    parser.add_argument(
        "--decades",
        type=float,
        default=tuning.DEFAULT_DECADES,
        help=f"how far a parameter may move from its start, powers of ten (default {tuning.DEFAULT_DECADES:g})",
    )
    parser.add_argument("--warmup", type=float, default=0.0, metavar="S", help="skip the first S s of each estimate")
    parser.add_argument(
        "--reference-topic", default=REFERENCE_TOPIC, help=f"reference orientation (default {REFERENCE_TOPIC})"
    )
    parser.add_argument("--imu-topic", default=IMU_TOPIC, help=f"IMU topic (default {IMU_TOPIC})")
    parser.add_argument("--force", action="store_true", help="replace the output file if it exists")
    parser.add_argument("--json", action="store_true", help="print JSON instead of the tables")


def load_recording(bag: Path, reference_topic: str, imu_topic: str) -> tuning.ScoredRecording:
    """A bag's IMU and reference as `evaluate` pairs and masks them; BagError if it has no reference."""
    present = topics(bag)
    description = read_description(bag)
    if reference_topic not in present:
        hint = ""
        if description.get("autopilot_topic") in present:
            hint = (
                f" (its {description['autopilot_topic']} is the autopilot's estimate, not truth: "
                "--reference-topic to fit to it anyway)"
            )
        raise BagError(
            f"bag {str(bag)!r}: no reference orientation {reference_topic!r} to fit to{hint}; "
            f"the bag has: {topic_listing(present)}"
        )
    t_ref, q_ref = read_quaternions(bag, reference_topic)
    return tuning.ScoredRecording(
        name=str(bag),
        imu=read_imu(bag, imu_topic),
        t_ref=t_ref,
        q_ref=q_ref,
        score_mask=intervals_to_mask(t_ref, description.get("movement_intervals")),
        interpolate=interpolates(description, reference_topic, "auto"),
        imu_frame=description.get("imu_frame", "flu"),
    )


def start_values(args: argparse.Namespace) -> tuple[str, dict[str, Any], dict[str, Any]]:
    """(mode, start parameters by field name, the params file's values by ROS name) from the options."""
    from_file = load_params_file(args.params_file, NODE_NAME) if args.params_file else {}
    mode = args.mode or from_file.get("mode", "batista")
    start = params_for(mode, from_file) | params_for(mode, dict(parse_param(p) for p in args.param))
    return mode, start, from_file


def _ros_value(value: Any, integer: bool = False) -> Any:
    """A value as the node's parameters take it: lists of floats, floats for numbers (not 1 for 1.0),
    except an `integer` parameter's (one whose default is an int, e.g. accel_lowpass_order)."""
    if isinstance(value, tuple):
        return [float(v) for v in value]
    if isinstance(value, int) and not isinstance(value, bool) and not integer:
        return float(value)
    return value


def params_file_values(mode: str, tuned: dict[str, Any], from_file: dict[str, Any]) -> dict[str, Any]:
    """The values to write: the start file's, the mode, and every field of the mode's tuned record,
    checked with the node's own parameter checks (so that the node accepts the file)."""
    record = modes.make_params(mode, **tuned)
    values = dict(from_file) | {"mode": mode}
    for f in dataclasses.fields(record):
        integer = isinstance(f.default, int) and not isinstance(f.default, bool)
        values[ros_parameter_name(mode, f.name)] = _ros_value(getattr(record, f.name), integer)
    filter_params(check_all(filter_specs(), values))  # raises ValueError naming the parameter, as the node
    return values


def _shown(value: Any) -> str:
    return "[" + ", ".join(f"{v:.4g}" for v in value) + "]" if isinstance(value, list) else f"{value:.4g}"


def score_rows(
    mode: str, columns: dict[str, dict[str, Any]], roles: dict[str, list[tuning.ScoredRecording]], warmup: float
) -> list[dict[str, Any]]:
    """One row per bag: its name, role (fit, holdout) and its errors with each column's parameters."""
    return [
        {"bag": r.name, "role": role} | {name: tuning.score(r, mode, p, warmup) for name, p in columns.items()}
        for role, recordings in roles.items()
        for r in recordings
    ]


def mean_rows(rows: list[dict[str, Any]], columns: Iterable[str]) -> dict[str, dict[str, float]]:
    """role -> column -> the mean RMS inclination error (deg) of that role's bags."""
    means = {}
    for role in dict.fromkeys(row["role"] for row in rows):
        chosen = [row for row in rows if row["role"] == role]
        means[role] = {name: sum(row[name].inclination_rmse for row in chosen) / len(chosen) for name in columns}
    return means


def run(args: argparse.Namespace) -> int:
    try:
        out = check_output(args.out, args.force, [*args.bags, *args.holdout], what="params file")
        both = sorted({str(b.resolve()) for b in args.bags} & {str(b.resolve()) for b in args.holdout})
        if both:
            raise ValueError(f"bag(s) both fitted and held out: {', '.join(both)}")
        mode, start, from_file = start_values(args)
        fitted = tuning.check_fitted(mode, args.params.split(",") if args.params else tuning.default_fitted(mode))
        roles = {
            "fit": [load_recording(b, args.reference_topic, args.imu_topic) for b in args.bags],
            "holdout": [load_recording(b, args.reference_topic, args.imu_topic) for b in args.holdout],
        }
        frames = {r.imu_frame for r in roles["fit"]}
        if "imu_frame" not in start and len(frames) > 1:
            raise ValueError(f"the fitted bags have different IMU frames ({', '.join(sorted(frames))}): fit one IMU")
        frame = start.get("imu_frame", frames.pop())
        with bar(args.max_evaluations, "tune", "eval") as progress:

            def advance(count: int, error: float, best: float) -> None:
                progress.set_postfix_str(f"best {best:.4f} deg", refresh=False)
                progress.update(1)

            result = tuning.fit(
                roles["fit"], mode, start, fitted, args.max_evaluations, args.decades, args.warmup, advance
            )
        values = params_file_values(mode, {**result.tuned, "imu_frame": frame}, from_file)
        columns = {"defaults": {}, **({"start": start} if start else {}), "tuned": result.tuned}
        rows = score_rows(mode, columns, roles, args.warmup)
        means = mean_rows(rows, columns)
        summary = (
            f"{result.evaluations} evaluations (limit {args.max_evaluations}; "
            f"{'converged' if result.converged else 'stopped at the limit'}), mean RMS inclination error on the "
            f"fitted bags {result.start_error:.3f} -> {result.tuned_error:.3f} deg"
        )
        header = [
            f"kf_estimator, mode {mode}: `ros2 run uav_attitude_est kf_estimator --ros-args --params-file THIS`",
            *textwrap.wrap(
                f"Written by `python -m uav_attitude_est tune`, fitting {', '.join(fitted)} to "
                f"{', '.join(map(str, args.bags))}: {summary}.",
                100,
            ),
            *(
                f"Mean RMS inclination error (deg), {role} bags: "
                + ", ".join(f"{name} {value:.3f}" for name, value in mean.items())
                for role, mean in means.items()
            ),
        ]
        text = "".join(f"# {line}\n" for line in header) + params_yaml(NODE_NAME, values)
        write_text_file(out, text, force=args.force)
    except (BagError, OutputError, ValueError) as exc:
        print(f"tune: {exc}", file=sys.stderr)
        return 1
    start_record, tuned_record = modes.make_params(mode, **start), modes.make_params(mode, **result.tuned)
    report = {
        "mode": mode,
        "fitted": list(fitted),
        "evaluations": result.evaluations,
        "converged": result.converged,
        "at_bound": list(result.at_bound),
        "start": {name: _ros_value(getattr(start_record, name)) for name in fitted},
        "tuned": {name: _ros_value(getattr(tuned_record, name)) for name in fitted},
        "bags": [
            {"bag": row["bag"], "role": row["role"], "samples": row["tuned"].samples}
            | {name: row[name].inclination_rmse for name in columns}
            for row in rows
        ],
        "mean": means,
        "out": str(out),
    }
    print(json.dumps(report, indent=2) if args.json else report_text(report, summary, args.decades))
    return 0


def report_text(report: dict[str, Any], summary: str, decades: float) -> str:
    """The tables `tune` prints: the fitted parameters, then the error per bag and the means."""
    mode, fitted = report["mode"], report["fitted"]
    roles = [row["role"] for row in report["bags"]]
    held = f" ({roles.count('holdout')} held out)" if "holdout" in roles else ""
    lines = [f"tune: mode {mode}; fitting {', '.join(fitted)} on {roles.count('fit')} bag(s){held}", f"tune: {summary}"]
    parameters = [[ros_parameter_name(mode, n), _shown(report["start"][n]), _shown(report["tuned"][n])] for n in fitted]
    lines.append(text_table(["parameter", "start", "tuned"], parameters))
    if report["at_bound"]:
        lines.append(
            f"tune: {', '.join(report['at_bound'])} ended at the edge of the search range ({decades:g} decades "
            "from the start, or the allowed range): a wider --decades may find more"
        )
    columns = [c for c in ("defaults", "start", "tuned") if c in report["bags"][0]]
    body = [[r["bag"], r["role"], str(r["samples"])] + [f"{r[c]:.3f}" for c in columns] for r in report["bags"]]
    label = {"fit": "mean of the fitted bags", "holdout": "mean of the held-out bags"}
    body += [[label[role], "", ""] + [f"{mean[c]:.3f}" for c in columns] for role, mean in report["mean"].items()]
    lines.append(text_table(["bag", "role", "samples", *columns], body))
    lines.append(f"(RMS inclination error, deg, scored as `evaluate --run {mode}` scores it)")
    lines.append(f"tune: wrote {report['out']}")
    return "\n".join(lines)
