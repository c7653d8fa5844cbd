"""How a mode's defaults are chosen from a grid (issue 8): the errors of each setting, the rule, and
the leave-one-out checks, shared by benchmarks/batista_grid.py and benchmarks/modes_grid.py.

Each setting of a grid (a product of parameter values, the others at the mode's defaults) is scored
by its mean RMS inclination error per dataset (as benchmarks/accuracy.py) and its ratio to causal
VQF's in the same run. The rule: among the eligible settings (a mode's own condition, e.g. batista's
hover goal), the one whose worst ratio to VQF over the datasets is the lowest (the goal: below VQF
on every dataset). Worst ratios within TIE (0.001) of the lowest are a tie, broken by the mean ratio
over the datasets: a worst ratio lower by under 0.1 % is no reason to be worse elsewhere (session 7's
modes_grid run: augmented's rest_time 1.5 s won on BROAD's ratio, 0.9981 against 0.9986, with dfjimu
at 0.983 against 0.928 x VQF). The same rule applied to all datasets but one, reported on it (leave one dataset
out), and to BROAD without one trial (leave one trial type out) estimates how the choice carries
over to recordings it was not made on. `--proxies cut` (batista_grid.py, modes_grid.py; session 9): the
recordings started a third of the way in (benchmarks/proxies.py's `cut`: a node started in flight) are
datasets of the rule too ("broad cut", ...), beside the recordings as recorded: a default must serve a
filter started in motion as well as one started at rest.
"""

from __future__ import annotations

import itertools
import json
import shlex
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from accuracy import inclination_rmse_deg, peer_filters

from uav_attitude_est import estimate
from uav_attitude_est.data.importers import Recording

# errors[dataset][recording name] = RMS inclination error (deg)
Errors = dict[str, dict[str, float]]
Row = dict  # {"params": {...}, "errors": Errors, and a mode's own scores, e.g. "hover"}


def vqf_errors(data: dict[str, list[Recording]]) -> Errors:
    """Causal VQF 6D's error on every recording (the reference of the ratios)."""
    run_vqf = peer_filters()["VQF"]
    return {d: {r.name: inclination_rmse_deg(run_vqf(r), r) for r in recs} for d, recs in data.items()}


def dataset_errors(mode: str, params: dict, data: dict[str, list[Recording]]) -> Errors:
    """`mode` with `params` (the others at their defaults) on every recording."""
    return {
        d: {
            r.name: inclination_rmse_deg(estimate(r.imu.t, r.imu.gyro, r.imu.accel, mode=mode, **params).quaternion, r)
            for r in recs
        }
        for d, recs in data.items()
    }


def _mean(errors: dict[str, float]) -> float:
    return float(np.mean(list(errors.values())))


def run_grid(
    mode: str,
    grid: dict[str, tuple],
    data: dict[str, list[Recording]],
    vqf: Errors,
    scores: Callable[[dict], dict[str, float]] | None = None,
) -> list[Row]:
    """Every setting of `grid` (the product of its values): a row each, printed as it is scored;
    `scores(params)` adds a mode's own figures to the row (printed after the ratios)."""
    rows = []
    for values in itertools.product(*grid.values()):
        params = dict(zip(grid, values, strict=True))
        row = {"params": params, "errors": dataset_errors(mode, params, data), **(scores(params) if scores else {})}
        rows.append(row)
        means = {d: _mean(e) for d, e in row["errors"].items()}
        shown = " ".join(f"{means[d]:7.4f} ({means[d] / _mean(vqf[d]):.3f})" for d in row["errors"])
        own = "".join(f"  {key} {value:.2f}" for key, value in row.items() if key not in ("params", "errors"))
        print(f"{json.dumps(params):110s} {shown}{own}", flush=True)
    return rows


# worst ratios within this of the lowest are a tie, broken by the mean ratio (module docstring)
TIE = 0.001


def ratios(row: Row, vqf: Errors, datasets: list[str], trials: list[str] | None = None) -> list[float]:
    """The ratio to VQF of the mean error on each of `datasets` (BROAD on `trials` only, if given)."""
    out = []
    for d in datasets:
        names = trials if d == "broad" and trials is not None else list(row["errors"][d])
        out.append(float(np.mean([row["errors"][d][n] for n in names]) / np.mean([vqf[d][n] for n in names])))
    return out


def worst_ratio(row: Row, vqf: Errors, datasets: list[str], trials: list[str] | None = None) -> float:
    """The largest ratio to VQF of the mean error over `datasets` (BROAD on `trials` only, if given)."""
    return max(ratios(row, vqf, datasets, trials))


def choose(
    rows: list[Row],
    vqf: Errors,
    datasets: list[str],
    trials: list[str] | None = None,
    eligible: Callable[[Row], bool] = lambda row: True,
) -> Row:
    """The setting the rule picks on `datasets` (BROAD on `trials` only, if given): the lowest worst
    ratio to VQF, a tie within TIE broken by the lowest mean ratio."""
    candidates = [r for r in rows if eligible(r)]
    lowest = min(worst_ratio(r, vqf, datasets, trials) for r in candidates)
    tied = [r for r in candidates if worst_ratio(r, vqf, datasets, trials) <= lowest + TIE]
    return min(tied, key=lambda r: float(np.mean(ratios(r, vqf, datasets, trials))))


def print_choices(
    rows: list[Row],
    vqf: Errors,
    eligible: Callable[[Row], bool] = lambda row: True,
    describe: Callable[[Row], str] = lambda row: json.dumps(row["params"]),
) -> None:
    """The setting chosen on every dataset, with each dataset left out, and with each BROAD trial left
    out (reported on the left-out trial); `describe(row)` says which setting it is."""
    names = list(vqf)

    def line(label: str, row: Row) -> str:
        means = {d: _mean(e) for d, e in row["errors"].items()}
        shown = ", ".join(f"{d} {means[d]:.4f} ({means[d] / _mean(vqf[d]):.3f} x VQF)" for d in names)
        return f"{label}: {describe(row)}: {shown}"

    print(line("chosen on every dataset", choose(rows, vqf, names, eligible=eligible)))
    for held in names:
        print(line(f"{held} left out", choose(rows, vqf, [d for d in names if d != held], eligible=eligible)))
    trials = list(vqf["broad"])
    print("BROAD, one trial left out (chosen on the other trials and every other dataset):")
    for trial in trials:
        row = choose(rows, vqf, names, [t for t in trials if t != trial], eligible=eligible)
        print(
            f"  {trial}: {row['errors']['broad'][trial]:.3f} (VQF {vqf['broad'][trial]:.3f})",
            f"with {json.dumps(row['params'])}",
        )


def parse_grid(items: list[str]) -> dict[str, tuple]:
    """`--grid NAME=V1,V2,...` arguments (repeatable) as a grid: {NAME: (V1, V2, ...)}, the values JSON."""
    return {name: tuple(json.loads(f"[{values}]")) for name, values in (item.split("=", 1) for item in items)}


def finish(record: dict, json_path: Path | None) -> None:
    """Print the command that produced the output; write `record` and it to `json_path` if given."""
    command = "python " + " ".join(shlex.quote(a) for a in sys.argv)
    print(f"command: {command}")
    if json_path:
        json_path.write_text(json.dumps({"command": command, **record}, indent=1) + "\n")
