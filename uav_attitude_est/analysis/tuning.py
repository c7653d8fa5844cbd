"""Fitting a mode's noise parameters to recordings with a reference orientation (the seed's closing wish:
"a MOCAP system could be used to get very accurate attitude measurements and then the filter could be
tuned according to those").

Objective: the mean, over the recordings, of each one's RMS inclination error (deg), scored exactly as
`evaluate --run MODE` scores it (`runs.run_mode`, then `evaluation.pair_estimate` and
`evaluation.attitude_errors`). A candidate whose estimate scores fewer samples than the start's (it
went non-finite somewhere) is refused (infinite objective), so that no parameter set wins by leaving
its worst samples out.

Search: over the base-10 logarithm of each fitted parameter's factor relative to its start value
(noise intensities span decades, and only their ratios and scales matter, not their differences);
a list parameter (scalar's `[roll, pitch]` pairs) is scaled as a whole, keeping its axes' ratio. Each
parameter stays within `decades` of its start and inside its `Rule`'s range (core/params.py). First
a global stage, DIRECT (Jones, Perttunen & Stuckman 1993, `scipy.optimize.direct`: deterministic,
bounded; it starts at the centre of the box, which is the start unless a Rule's range cuts the box),
since a bad start can lie in another basin (trusting the accelerometer through a manoeuvre); then a
local stage, bounded Nelder-Mead (Nelder & Mead 1965) from the best point found. The number of
runs of the objective is bounded (a point is run once). Fitted values are rounded to 4 significant
digits before they are scored, so the errors reported are those of the values written.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import direct, minimize

from uav_attitude_est.analysis.evaluation import AttitudeErrors, attitude_errors, pair_estimate
from uav_attitude_est.analysis.runs import run_mode
from uav_attitude_est.core import modes
from uav_attitude_est.core.params import COMMON_FIELDS, rule_of
from uav_attitude_est.core.series import ImuSeries

DEFAULT_EVALUATIONS = 80
DEFAULT_DECADES = 3.0  # how far (powers of ten) a parameter may move from its start
SIGNIFICANT_DIGITS = 4
GLOBAL_SHARE = 0.6  # of the evaluations, for the global stage
LOCAL_STEP = 0.25  # decades: the local stage's first simplex


@dataclass(frozen=True)
class ScoredRecording:
    """One recording as `evaluate` scores it: the IMU series, the reference orientation (xyzw, IMU to
    z-up world), which reference samples count (`score_mask`, e.g. BROAD's movement intervals), whether
    the estimate is slerped at the reference stamps (`interpolate`) and the IMU frame."""

    name: str
    imu: ImuSeries
    t_ref: NDArray[np.float64]
    q_ref: NDArray[np.float64]
    score_mask: NDArray[np.bool_]
    interpolate: bool = False
    imu_frame: str = "flu"


def score(recording: ScoredRecording, mode: str, params: Mapping[str, Any], warmup: float = 0.0) -> AttitudeErrors:
    """The errors of `mode` with `params` (the bag's imu_frame unless `params` sets one) on `recording`."""
    est = run_mode(recording.imu, mode, {"imu_frame": recording.imu_frame, **params})
    pairs = pair_estimate(
        est.t, est.quaternion, recording.t_ref, recording.q_ref, recording.interpolate, recording.score_mask
    )
    t_start = float(est.t[0]) if len(est.t) else 0.0  # as evaluate: the warm-up runs from the first estimate
    return attitude_errors(recording.name, pairs, recording.imu_frame, warmup, False, t_start)


def fittable(mode: str) -> tuple[str, ...]:
    """The mode's own numeric parameters that can be searched in log space: those whose Rule requires
    >= 0 or > 0 (a parameter where 0 means "off" is searched from a start above 0)."""
    rules = {f.name: rule_of(f) for f in dataclasses.fields(modes.params_class(mode)) if f.name not in COMMON_FIELDS}
    return tuple(name for name, r in rules.items() if r.choices is None and r.minimum is not None and r.minimum >= 0)


def default_fitted(mode: str) -> tuple[str, ...]:
    """What `tune` fits unless told: the mode's noise intensities, process and measurement (`*_noise`),
    that are always on (> 0). Not by default: the initial variances (`initial_*`), which only shape
    the first seconds, the noises whose 0 switches a choice off (scale_factor_noise, rest_bias_noise)
    and the settings of its other choices (time constants, scales), which `--params` can name."""
    rules = {f.name: rule_of(f) for f in dataclasses.fields(modes.params_class(mode))}
    return tuple(name for name in fittable(mode) if name.endswith("_noise") and rules[name].exclusive_minimum)


def check_fitted(mode: str, names: Sequence[str]) -> tuple[str, ...]:
    """`names` if each is a fittable parameter of `mode` (bare or `mode.`-prefixed); ValueError otherwise."""
    allowed = fittable(mode)
    out = []
    for name in names:
        bare = name.removeprefix(f"{mode}.")
        if bare not in allowed:
            raise ValueError(f"parameter {name!r} cannot be fitted in mode {mode!r}; fittable: {', '.join(allowed)}")
        if bare not in out:
            out.append(bare)
    if not out:
        raise ValueError("no parameter to fit")
    return tuple(out)


def _scaled(value: Any, factor: float) -> Any:
    """`value` (a number or a tuple) times `factor`, to SIGNIFICANT_DIGITS; the start value itself as it is."""
    if factor == 1.0:
        return value
    if isinstance(value, tuple):
        return tuple(_round(v * factor) for v in value)
    return _round(value * factor)


def _round(value: float) -> float:
    return float(f"{value:.{SIGNIFICANT_DIGITS}g}")


def log_bounds(mode: str, name: str, start: Any, decades: float) -> tuple[float, float]:
    """Bounds of log10(factor) for parameter `name` starting at `start`: +-`decades`, inside its Rule's range."""
    rule = rule_of(next(f for f in dataclasses.fields(modes.params_class(mode)) if f.name == name))
    values = np.atleast_1d(np.asarray(start, dtype=float))
    low, high = -decades, decades
    if rule.minimum is not None and rule.minimum > 0:
        low = max(low, math.log10(rule.minimum / values.min()))
    if rule.maximum is not None:
        high = min(high, math.log10(rule.maximum / values.max()))
    return low, high


@dataclass(frozen=True)
class TuningResult:
    """What a fit found: `start` the parameters given (field names; the package defaults for the
    others), `tuned` the same with the fitted ones' values; `start_error` and `tuned_error` the
    objective (deg) on the fitted recordings."""

    mode: str
    fitted: tuple[str, ...]
    start: dict[str, Any]
    tuned: dict[str, Any]
    start_error: float
    tuned_error: float
    evaluations: int
    converged: bool  # the local search met its tolerances (else it stopped at the evaluation limit)
    at_bound: tuple[str, ...] = ()  # fitted parameters that ended at the edge of their search range


class _EvaluationLimit(Exception):
    """The bound on objective evaluations is reached: the search stops with the best point so far."""


def fit(
    recordings: Sequence[ScoredRecording],
    mode: str,
    start: Mapping[str, Any] | None = None,
    fitted: Sequence[str] | None = None,
    max_evaluations: int = DEFAULT_EVALUATIONS,
    decades: float = DEFAULT_DECADES,
    warmup: float = 0.0,
    on_evaluation: Callable[[int, float, float], None] | None = None,
) -> TuningResult:
    """Fit `fitted` (default: `default_fitted(mode)`) of `mode` to `recordings`, from `start` (parameter
    values by field name; the package defaults for the others). `on_evaluation(count, error, best)` is
    called after each evaluation of the objective (for a progress bar). See the module docstring."""
    if not recordings:
        raise ValueError("no recording to fit")
    if max_evaluations < 1:
        raise ValueError(f"max_evaluations = {max_evaluations}: must be >= 1")
    if not decades > 0:
        raise ValueError(f"decades = {decades}: must be > 0")
    start = dict(start or {})
    fitted = check_fitted(mode, fitted if fitted is not None else default_fitted(mode))
    record = modes.make_params(mode, **start)  # checks `start`, and gives the others' defaults
    origin = {name: getattr(record, name) for name in fitted}
    for name, value in origin.items():
        if np.min(value) <= 0.0:
            raise ValueError(f"parameter {name!r} starts at {value}: the search in log space needs a start > 0")
    bounds = [log_bounds(mode, name, origin[name], decades) for name in fitted]

    def params_at(x: NDArray[np.float64]) -> dict[str, Any]:
        return {**start, **{name: _scaled(origin[name], 10.0**xi) for name, xi in zip(fitted, x, strict=True)}}

    seen: dict[tuple, float] = {}  # rounded parameter values -> objective (a point is run once)
    start_samples: list[int] = []
    best: list[Any] = [math.inf, None]  # error, x

    def objective(x: NDArray[np.float64]) -> float:
        params = params_at(x)
        key = tuple(params[name] for name in fitted)
        if key in seen:
            return seen[key]
        if len(seen) >= max_evaluations:
            raise _EvaluationLimit
        rows = [score(r, mode, params, warmup) for r in recordings]
        if not start_samples:  # the first point is the start
            start_samples.extend(row.samples for row in rows)
        finite = all(row.samples == n for row, n in zip(rows, start_samples, strict=True))
        error = float(np.mean([row.inclination_rmse for row in rows])) if finite else math.inf
        seen[key] = error
        if error < best[0]:
            best[:] = [error, np.array(x, dtype=float)]
        if on_evaluation is not None:
            on_evaluation(len(seen), error, best[0])
        return error

    x0 = np.zeros(len(fitted))
    start_error = objective(x0)
    if not math.isfinite(start_error):
        raise ValueError(f"the start parameters give no finite error on the recordings: {start}")
    converged = False
    try:
        # global: DIRECT over the whole box, most of the budget
        direct(objective, bounds, maxfun=max(1, int(GLOBAL_SHARE * max_evaluations)), locally_biased=True)
        # local: Nelder-Mead from the best point found, a quarter decade around it
        x1 = best[1]
        simplex = [x1, *(x1 + np.diag(LOCAL_STEP * np.where(x1 < 0, 1.0, -1.0)))]  # each step towards the start
        result = minimize(
            objective,
            x1,
            method="Nelder-Mead",
            bounds=bounds,
            options={"initial_simplex": np.array(simplex), "xatol": 0.01, "fatol": 1e-4, "maxfev": max_evaluations},
        )
        converged = bool(result.success)
    except _EvaluationLimit:
        pass
    return TuningResult(
        mode=mode,
        fitted=fitted,
        start=start,
        tuned=params_at(best[1]),
        start_error=start_error,
        tuned_error=best[0],
        evaluations=len(seen),
        converged=converged,
        at_bound=tuple(
            name for name, x, (low, high) in zip(fitted, best[1], bounds, strict=True) if min(x - low, high - x) < 0.01
        ),
    )
