"""The seed report's figures from a bag: PNG files (matplotlib, Agg) and one HTML page.

Figures (seed numbering):
- raw accelerometer and gyro with the statistics window (Figs. 1-6);
- roll and pitch: inclinometer (eqs. 1-2), each filter mode, and the reference (Figs. 15-19, 22-25, 32);
- gyro bias estimates over time, with the true bias of a simulated bag (Figs. 20-21, 26-27, 33);
- Bode magnitude of the complementary pairs for the configured gains: scalar (eq. 15, Fig. 13),
  augmented (eq. 18, Fig. 14);
- R/Q sweeps: the scalar filter for several ratios R/Q (Figs. 15-17, 22-23) and the augmented filter for
  several R at fixed Q (Figs. 18-19, 24-25), each with the inclinometer and the reference;
- inclination error of each mode against the reference, when the bag has one.
All estimates come from the core's batch API (`uav_attitude_est.estimate`, through `runs.run_mode`).
"""

from __future__ import annotations

import html
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from uav_attitude_est.analysis.evaluation import attitude_errors, format_table, pair_by_stamp  # noqa: E402
from uav_attitude_est.analysis.runs import params_for, run_mode  # noqa: E402
from uav_attitude_est.core import design, modes  # noqa: E402
from uav_attitude_est.core.api import Estimate  # noqa: E402
from uav_attitude_est.core.modes import make_params  # noqa: E402
from uav_attitude_est.core.rotations import inclination_error, roll_pitch_from_quaternion  # noqa: E402
from uav_attitude_est.core.series import ImuSeries  # noqa: E402
from uav_attitude_est.core.stats import ImuWindowStats  # noqa: E402
from uav_attitude_est.data.groundtruth import intervals_to_mask  # noqa: E402

# Every registered mode is drawn, in its own colour (`ModeSpec.colour`); the Bode and sweep figures
# are drawn for the modes that declare a complementary pair or a sweep.
OTHER_COLOURS = {"inclinometer": "0.6", "reference": "black"}


def colour_of(name: str) -> str:
    """Line colour of a mode, the inclinometer or the reference."""
    return OTHER_COLOURS[name] if name in OTHER_COLOURS else modes.get(name).colour


@dataclass
class ReportInput:
    """What the figures are drawn from: IMU samples, optional reference and true bias, parameters."""

    name: str
    imu: ImuSeries
    params: dict[str, Any]
    imu_frame: str = "flu"
    reference: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
    true_gyro_bias: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
    stats_window: tuple[float, float] | None = None  # absolute stamps, s
    movement_intervals: list[list[float]] | None = None
    description: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Figure:
    file: str
    caption: str


Progress = Callable[[str], None]


def _stderr_progress(message: str) -> None:
    print(f"report: {message}", file=sys.stderr, flush=True)


def _rel(t: NDArray[np.float64], t0: float) -> NDArray[np.float64]:
    return t - t0


def _save(fig: plt.Figure, out: Path, name: str) -> str:
    fig.tight_layout()
    fig.savefig(out / name, dpi=110)
    plt.close(fig)
    return name


def _window_lines(ax: plt.Axes, window: tuple[float, float] | None, t0: float) -> None:
    if window is None:
        return
    for edge in window:
        ax.axvline(edge - t0, color="black", linestyle="--", linewidth=1.0)


def _raw_figure(inp: ReportInput, out: Path, kind: str) -> Figure:
    t0 = inp.imu.t[0]
    data = inp.imu.accel if kind == "accel" else inp.imu.gyro
    unit = "m/s$^2$" if kind == "accel" else "rad/s"
    fig, axes = plt.subplots(3, 1, figsize=(9, 6.5), sharex=True)
    for i, (ax, axis) in enumerate(zip(axes, "xyz", strict=True)):
        ax.plot(_rel(inp.imu.t, t0), data[:, i], linewidth=0.5, color=("tab:red", "tab:green", "tab:blue")[i])
        _window_lines(ax, inp.stats_window, t0)
        ax.set_ylabel(f"{axis} [{unit}]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    title = "Accelerometer" if kind == "accel" else "Rate gyro"
    axes[0].set_title(f"{title} data, {inp.name} ({inp.imu_frame.upper()} axes)")
    name = _save(fig, out, f"raw_{kind}.png")
    window = "between the dashed lines (the statistics window)" if inp.stats_window else "(no statistics window)"
    return Figure(
        name, f"Raw {title.lower()} data of {inp.name}; mean and covariance computed {window} (seed Figs. 1-6)."
    )


def _reference_angles(inp: ReportInput) -> tuple[NDArray, NDArray, NDArray] | None:
    if inp.reference is None:
        return None
    t, q = inp.reference
    roll, pitch = roll_pitch_from_quaternion(q, inp.imu_frame)
    return t, roll, pitch


def _plot_angles(
    ax: plt.Axes, inp: ReportInput, incl: Estimate, series: list[tuple[str, Estimate, Any]], angle: str
) -> bool:
    """One angle over time: the inclinometer (grey), the given estimates, the reference (dashed) if any.
    Y limits from the estimates and the reference. Returns whether a reference was drawn."""
    t0 = inp.imu.t[0]
    ax.plot(
        _rel(incl.t, t0),
        _degrees(getattr(incl, angle)),
        color=colour_of("inclinometer"),
        linewidth=0.5,
        label="inclinometer (eqs. 1-2)",
    )
    for label, r, colour in series:
        ax.plot(_rel(r.t, t0), _degrees(getattr(r, angle)), color=colour, linewidth=1.0, label=label)
    limits = [_degrees(getattr(r, angle)) for _, r, _ in series]
    ref = _reference_angles(inp)
    if ref is not None:
        ref_deg = _degrees(ref[1] if angle == "roll" else ref[2])
        ax.plot(_rel(ref[0], t0), ref_deg, color="black", linewidth=1.0, linestyle="--", label="reference")
        limits.append(ref_deg)
    _limit_to(ax, limits)
    ax.set_ylabel(f"{angle} [deg]")
    ax.grid(alpha=0.3)
    return ref is not None


def _angle_figure(inp: ReportInput, runs: dict[str, Estimate], out: Path, angle: str) -> Figure:
    fig, ax = plt.subplots(figsize=(9, 4.5))
    series = [(mode, runs[mode], colour_of(mode)) for mode in modes.names()]
    has_ref = _plot_angles(ax, inp, runs["inclinometer"], series, angle)
    ax.set_xlabel("time [s]")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{angle.capitalize()}: inclinometer, filters and reference, {inp.name}")
    name = _save(fig, out, f"{angle}.png")
    sign = " (FRD: pitch positive nose up)" if inp.imu_frame == "frd" and angle == "pitch" else ""
    return Figure(
        name,
        f"{angle.capitalize()}{sign} from the inclinometer, the {', '.join(modes.names())} "
        "filters" + (" and the reference" if has_ref else "") + " (seed Figs. 15-19, 22-25, 32).",
    )


def _degrees(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    """Degrees, with NaN where the angle wraps through +-180 deg, so that a plot draws no vertical line."""
    deg = np.degrees(np.asarray(angle, dtype=float))
    jumps = np.flatnonzero(np.abs(np.diff(deg)) > 180.0) + 1
    deg[jumps] = np.nan
    return deg


def _limit_to(ax: plt.Axes, series: list[NDArray]) -> None:
    """Y limits from the filters and the reference, so that a noisy inclinometer does not flatten them."""
    values = np.concatenate([s[np.isfinite(s)] for s in series]) if series else np.zeros(1)
    if len(values) == 0:
        return
    low, high = np.percentile(values, [0.1, 99.9])
    pad = max(0.15 * (high - low), 0.5)
    ax.set_ylim(low - pad, high + pad)


def _bias_figure(inp: ReportInput, runs: dict[str, Estimate], out: Path) -> Figure:
    t0 = inp.imu.t[0]
    fig, axes = plt.subplots(3, 1, figsize=(9, 6.5), sharex=True)
    for i, (ax, axis) in enumerate(zip(axes, "xyz", strict=True)):
        for mode in _bias_modes():
            if axis in modes.get(mode).bias_axes:  # elsewhere its output is the constant parameter
                b = runs[mode].gyro_bias[:, i]
                ax.plot(_rel(runs[mode].t, t0), np.degrees(b), color=colour_of(mode), label=mode)
        if inp.true_gyro_bias is not None:
            ax.plot(
                _rel(inp.true_gyro_bias[0], t0),
                np.degrees(inp.true_gyro_bias[1][:, i]),
                color="black",
                linestyle="--",
                label="true bias",
            )
        ax.set_ylabel(f"b_{axis} [deg/s]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(f"Rate gyro bias estimates, {inp.name}")
    axes[-1].set_xlabel("time [s]")
    name = _save(fig, out, "gyro_bias.png")
    return Figure(
        name,
        "Gyro bias estimated by the "
        + " and the ".join(f"{mode} filter (axes {', '.join(modes.get(mode).bias_axes)})" for mode in _bias_modes())
        + (", with the true bias" if inp.true_gyro_bias is not None else "")
        + " (seed Figs. 20-21, 26-27, 33).",
    )


def _bias_modes() -> list[str]:
    return [mode for mode in modes.names() if modes.get(mode).bias_axes]


def _bode_figure(inp: ReportInput, out: Path, mode: str) -> Figure:
    pair = modes.get(mode).complementary_pair
    params = make_params(mode, **params_for(mode, inp.params))
    w = np.logspace(-3, 3, 400)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    gains = []
    for axis, style in ((0, "-"), (1, ":")):
        label, tfs = pair.transfer_functions(params, axis)
        gains.append(label)
        axis_name = ("roll", "pitch")[axis]
        ax.semilogx(
            w,
            design.bode_magnitude(tfs["low_pass"], w),
            "tab:blue",
            linestyle=style,
            label=f"G_LP, inclinometer ({axis_name}: {label})",
        )
        ax.semilogx(
            w, design.bode_magnitude(tfs["high_pass"], w), "tab:red", linestyle=style, label=f"G_HP, gyro ({axis_name})"
        )
        total = np.abs(design.frequency_response(tfs["low_pass"], w) + design.frequency_response(tfs["high_pass"], w))
        ax.semilogx(
            w, 20 * np.log10(total), "black", linestyle=style, linewidth=0.8, label=f"G_LP + G_HP ({axis_name})"
        )
    ax.set_ylim(-60, 10)
    ax.set_xlabel("angular frequency [rad/s]")
    ax.set_ylabel("magnitude [dB]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="lower left", fontsize=7)
    eq = pair.equation
    ax.set_title(f"Bode magnitude of the {mode} filter's complementary pair, eq. {eq}")
    name = _save(fig, out, f"bode_{mode}.png")
    return Figure(
        name,
        f"Bode magnitude of transfer functions {eq} ({mode} KF) for the configured gains, "
        f"roll {gains[0]}, pitch {gains[1]} (seed Fig. {pair.seed_figure}); the sum is 0 dB.",
    )


def _sweep_figure(inp: ReportInput, runs: dict[str, Estimate], out: Path, mode: str, progress: Progress) -> Figure:
    sweep = modes.get(mode).sweep
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    cmap = plt.get_cmap("viridis")
    variants = sweep.variants(make_params(mode, **params_for(mode, inp.params)))
    results = []
    for k, (label, change) in enumerate(variants):
        progress(f"  {mode} sweep {k + 1}/{len(variants)}: {label.replace('$^2$', '^2')}")
        params = {**inp.params, **{f"{mode}.{key}": value for key, value in change.items()}}
        results.append((label, run_mode(inp.imu, mode, params)))
    series = [(label, r, cmap(k / max(len(results) - 1, 1))) for k, (label, r) in enumerate(results)]
    for ax, angle in zip(axes, ("roll", "pitch"), strict=True):
        has_ref = _plot_angles(ax, inp, runs["inclinometer"], series, angle)
    axes[0].legend(loc="best", fontsize=7, ncol=2)
    what = sweep.what
    axes[0].set_title(f"{mode.capitalize()} filter for several {what}, {inp.name}")
    axes[-1].set_xlabel("time [s]")
    name = _save(fig, out, f"sweep_{mode}.png")
    figs = sweep.seed_figures
    return Figure(
        name,
        f"{mode.capitalize()} filter for several {what} (larger R: more trust in the gyro model, "
        f"smoother and slower), with the inclinometer"
        + (" and the reference" if has_ref else "")
        + f" (seed Figs. {figs}).",
    )


def _error_figure(inp: ReportInput, runs: dict[str, Estimate], out: Path) -> Figure:
    t_ref, q_ref = inp.reference
    t0 = inp.imu.t[0]
    mask = intervals_to_mask(t_ref, inp.movement_intervals)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    filter_errors = []
    for mode in ("inclinometer", *modes.names()):
        pairs = pair_by_stamp(runs[mode].t, runs[mode].quaternion, t_ref, q_ref, score_mask=mask)
        err = np.degrees(inclination_error(pairs.q_est, pairs.q_ref))
        if mode != "inclinometer" and len(err):
            filter_errors.append(err)
        ax.plot(
            _rel(pairs.t, t0),
            err,
            color=colour_of(mode),
            linewidth=0.8 if mode != "inclinometer" else 0.5,
            label=f"{mode} (RMSE {np.sqrt(np.mean(err**2)):.2f} deg)",
        )
    # y range from the filters: the inclinometer's errors under acceleration would flatten them
    top = max((float(np.percentile(e, 99.9)) for e in filter_errors), default=1.0)
    ax.set_ylim(0, 1.5 * top + 0.1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("inclination error [deg]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"Inclination error against the reference, {inp.name}")
    name = _save(fig, out, "inclination_error.png")
    return Figure(
        name,
        "Inclination error (BROAD's definition, heading removed) of the inclinometer and of each "
        "filter against the reference, where the reference exists"
        + (" and inside the movement intervals" if inp.movement_intervals else "")
        + ".",
    )


def figure_count(inp: ReportInput) -> int:
    """How many figures `make_report` draws for this input."""
    return 5 + len(_bode_modes()) + len(_sweep_modes()) + (1 if inp.reference is not None else 0)


def _bode_modes() -> list[str]:
    return [mode for mode in modes.names() if modes.get(mode).complementary_pair is not None]


def _sweep_modes() -> list[str]:
    return [mode for mode in modes.names() if modes.get(mode).sweep is not None]


def window_statistics(inp: ReportInput) -> ImuWindowStats | None:
    """The characterizer's statistics (core ImuWindowStats) over the statistics window."""
    if inp.stats_window is None:
        return None
    stats = ImuWindowStats(
        *inp.stats_window,
        imu_frame=inp.imu_frame,
        accel_bias=np.asarray(inp.params.get("accel_bias", (0.0, 0.0, 0.0)), dtype=float),
    )
    for k in np.flatnonzero((inp.imu.t >= inp.stats_window[0]) & (inp.imu.t <= inp.stats_window[1])):
        stats.add(inp.imu.t[k], inp.imu.gyro[k], inp.imu.accel[k])
    return stats


def make_report(inp: ReportInput, out: Path, progress: Progress = _stderr_progress) -> list[Figure]:
    """Draw every figure into `out` and write `out/index.html`; returns the figures in page order."""
    out.mkdir(parents=True, exist_ok=True)
    total = figure_count(inp)
    runs: dict[str, Estimate] = {}
    for mode in ("inclinometer", *modes.names()):
        progress(f"estimating: {mode} over {len(inp.imu.t)} samples")
        runs[mode] = run_mode(inp.imu, mode, inp.params)
    steps: list[Callable[[], Figure]] = [
        lambda: _raw_figure(inp, out, "accel"),
        lambda: _raw_figure(inp, out, "gyro"),
        lambda: _angle_figure(inp, runs, out, "roll"),
        lambda: _angle_figure(inp, runs, out, "pitch"),
        lambda: _bias_figure(inp, runs, out),
        *[lambda m=mode: _bode_figure(inp, out, m) for mode in _bode_modes()],
        *[lambda m=mode: _sweep_figure(inp, runs, out, m, progress) for mode in _sweep_modes()],
    ]
    if inp.reference is not None:
        steps.append(lambda: _error_figure(inp, runs, out))
    figures = []
    for k, step in enumerate(steps):
        figure = step()
        progress(f"[{k + 1}/{total}] {figure.file}")
        figures.append(figure)
    (out / "index.html").write_text(_page(inp, runs, figures))
    return figures


def _page(inp: ReportInput, runs: dict[str, Estimate], figures: list[Figure]) -> str:
    esc = html.escape
    parts = [
        "<!DOCTYPE html>",
        f"<html lang='en'><head><meta charset='utf-8'><title>{esc(inp.name)}: attitude estimation report</title>",
        "<style>body{font-family:sans-serif;max-width:1000px;margin:auto}img{max-width:100%}"
        "figure{margin:1.5em 0}pre{background:#f4f4f4;padding:.5em;overflow-x:auto}</style></head><body>",
        f"<h1>{esc(inp.name)}</h1>",
        f"<p>{len(inp.imu.t)} IMU samples over {inp.imu.t[-1] - inp.imu.t[0]:.2f} s, "
        f"IMU frame {esc(inp.imu_frame.upper())}.</p>",
    ]
    if inp.description.get("source"):
        parts.append(
            f"<p>Source: {esc(str(inp.description['source']))}. "
            f"Licence: {esc(str(inp.description.get('licence', 'unknown')))}.</p>"
        )
    stats = window_statistics(inp)
    if stats is not None:
        t0 = inp.imu.t[0]
        parts.append(
            f"<h2>Sensor statistics, {inp.stats_window[0] - t0:.2f} s to {inp.stats_window[1] - t0:.2f} s "
            f"({stats.accel.count} samples)</h2><pre>"
        )
        parts.append(
            esc(
                f"accel mean [m/s^2]: {np.array2string(stats.accel.mean, precision=4)}\n"
                f"accel covariance [m^2/s^4]:\n{np.array2string(stats.accel.covariance, precision=6)}\n"
                f"gyro mean [rad/s]: {np.array2string(stats.gyro.mean, precision=6)}\n"
                f"gyro covariance [rad^2/s^2]:\n{np.array2string(stats.gyro.covariance, precision=8)}"
                f"\ninclinometer roll, pitch variance [rad^2] (seed 1.4, after the accelerometer bias): "
                f"{np.array2string(np.diag(stats.roll_pitch.covariance), precision=6)}"
            )
        )
        parts.append("</pre>")
    if inp.reference is not None:
        t_ref, q_ref = inp.reference
        mask = intervals_to_mask(t_ref, inp.movement_intervals)
        rows = [
            attitude_errors(
                mode, pair_by_stamp(runs[mode].t, runs[mode].quaternion, t_ref, q_ref, score_mask=mask), inp.imu_frame
            )
            for mode in ("inclinometer", *modes.names())
        ]
        parts.append(f"<h2>Errors against the reference</h2><pre>{esc(format_table(rows))}</pre>")
    parts.append(f"<h2>Parameters</h2><pre>{esc(str(inp.params))}</pre>")
    for k, figure in enumerate(figures, 1):
        parts.append(
            f"<figure><img src='{esc(figure.file)}' alt='{esc(figure.caption)}'>"
            f"<figcaption>Figure {k}: {esc(figure.caption)}</figcaption></figure>"
        )
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"
