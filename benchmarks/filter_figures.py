"""The figures quoted in test/test_filters.py and the issue notes, measured: seed simulations, rate independence.

Run by hand: `python benchmarks/filter_figures.py`. Prints
- the seed's Batista simulation (section 3) at 200 Hz, seeds 0-5: filter and inclinometer RMS
  inclination error after 5 s, and the 20-30 s mean bias error per component;
- the augmented filter on the seed's linear simulations (sections 2.1.1, 2.1.4; sine, square);
- rate independence: the same noise-free motion with a gyro bias at 100, 200 and 1000 Hz, RMS
  difference from 100 Hz after 5 s: `gyro_interval: trapezoid` with a gyro sampled at the stamps,
  and, for scale, timed half a sample late; `ending` with a gyro that outputs the interval's mean.
The seed's simulations run the seed's filter (issue 8's choices off, `modes.seed_filter_params`).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core.inclinometer import roll_pitch_from_accel
from uav_attitude_est.core.modes import seed_filter_params
from uav_attitude_est.core.params import SEED_FILTER_COMMON
from uav_attitude_est.core.params import STANDARD_GRAVITY as GRAVITY
from uav_attitude_est.core.rotations import inclination_error, tilt_quaternion
from uav_attitude_est.sim.rotating_body import rotating_body

SEED_BATISTA = dict(
    gravity_process_noise=0.05,
    bias_process_noise=0.01,
    accel_noise=0.01,
    initial_gravity_variance=10.0,
    initial_bias_variance=10.0,
)


def rms_deg(x: np.ndarray) -> float:
    return float(np.degrees(np.sqrt(np.mean(np.square(x)))))


def batista_simulation() -> None:
    bias = np.radians([2.0, -3.0, 1.0])
    print("Batista simulation (seed section 3), 200 Hz: error after 5 s (deg), 20-30 s mean bias error (deg/s)")
    for seed in range(6):
        rng = np.random.default_rng(seed)
        rec = rotating_body(200, 40.0, bias, amplitude=0.5)
        accel = rec.accel + rng.normal(0.0, np.sqrt(0.01), rec.accel.shape)
        gyro = rec.gyro + rng.normal(0.0, np.sqrt(0.01 * np.pi / 180), rec.gyro.shape)
        est = estimate(rec.t, gyro, accel, mode="batista", **{**seed_filter_params("batista"), **SEED_BATISTA})
        late = rec.t >= 5.0
        window = (rec.t >= 20.0) & (rec.t <= 30.0)
        raw = tilt_quaternion(*roll_pitch_from_accel(accel))
        bias_error = np.degrees(est.gyro_bias[window].mean(axis=0) - bias)
        wander = np.degrees(est.gyro_bias[window].std(axis=0))
        print(
            f"  seed {seed}: filter {rms_deg(inclination_error(est.quaternion[late], rec.reference[late])):.3f}, "
            f"inclinometer {rms_deg(inclination_error(raw[late], rec.reference[late])):.3f}, "
            f"bias error {np.round(bias_error, 3)}, wander (std) {np.round(wander, 3)}"
        )


def augmented_linear_simulations() -> None:
    # The two inputs give the same errors: the observer's error obeys e' = (A - L C) e + noise,
    # whatever the input, and both runs draw the same noise.
    print("augmented filter, seed's linear simulations (variance 0.2, Q = I, R = 1), after 20 s")
    rate, bias = 100, 0.3
    t = np.arange(0.0, 40.0, 1 / rate)
    for shape in ("sine", "square"):
        rate_input = 0.5 * np.sin(t) if shape == "sine" else 0.5 * np.sign(np.sin(2 * np.pi * t / 8))
        roll = 0.3 + np.concatenate([[0.0], np.cumsum(0.5 * (rate_input[1:] + rate_input[:-1]) / rate)])
        rng = np.random.default_rng(5)
        measured = roll + rng.normal(0.0, np.sqrt(0.2), len(t))
        accel = GRAVITY * np.stack([np.zeros_like(t), np.sin(measured), np.cos(measured)], axis=-1)
        gyro = np.stack([rate_input + bias + rng.normal(0.0, np.sqrt(0.2), len(t)), 0 * t, 0 * t], axis=-1)
        est = estimate(
            t, gyro, accel, mode="augmented", angle_process_noise=(1, 1), bias_process_noise=(1, 1),
            measurement_noise=(1, 1), initial_angle_variance=1.0, initial_bias_variance=1.0,
            **SEED_FILTER_COMMON,
        )  # fmt: skip
        late = t >= 20.0
        angle_error = np.angle(np.exp(1j * (est.roll - roll)))[late]
        print(
            f"  {shape}: angle RMS {np.sqrt(np.mean(angle_error**2)):.3f} rad "
            f"(measurement {np.sqrt(np.mean((measured - roll)[late] ** 2)):.3f}), "
            f"bias mean error {abs(est.gyro_bias[late, 0].mean() - bias):.4f} rad/s, "
            f"bias RMS error {np.sqrt(np.mean((est.gyro_bias[late, 0] - bias) ** 2)):.3f} rad/s"
        )


def rate_independence() -> None:
    print("rate independence (noise-free, gyro bias, up to 1.3 rad/s): RMS difference from 100 Hz after 5 s (deg)")
    gyro_bias = (0.02, -0.03, 0.01)
    for mode in MODES:
        row = f"  {mode:10s}"
        for gyro_interval, sensor in (("trapezoid", "at the stamps"), ("trapezoid", "half late"), ("ending", "mean")):
            by_rate = {}
            for rate in (100, 200, 1000):
                rec = rotating_body(rate, 20.0, gyro_bias, speed=3.0)
                gyro = rec.gyro
                if sensor == "half late":  # each sample is the rate half a period earlier
                    gyro = rotating_body(rate, 20.0, gyro_bias, speed=3.0, time_offset=-0.5 / rate).gyro
                if sensor == "mean":  # the mean rate over the interval ending at each stamp (MEMS IMUs)
                    q = Rotation.from_quat(rec.reference)
                    mean = (q[:-1].inv() * q[1:]).as_rotvec() * rate + np.asarray(gyro_bias)
                    gyro = np.vstack([rec.gyro[:1], mean])
                est = estimate(rec.t, gyro, rec.accel, mode=mode, gyro_interval=gyro_interval)
                by_rate[rate] = est.quaternion[:: rate // 100]
            after = np.arange(len(by_rate[100])) >= 500
            diffs = [rms_deg(inclination_error(by_rate[r][after], by_rate[100][after])) for r in (200, 1000)]
            row += f"  {gyro_interval}, gyro {sensor}: 200 Hz {diffs[0]:.4f}, 1000 Hz {diffs[1]:.4f}"
        print(row)


if __name__ == "__main__":
    batista_simulation()
    augmented_linear_simulations()
    rate_independence()
