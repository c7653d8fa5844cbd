"""Filter design: Kalman gains from the continuous algebraic Riccati equation, transfer functions.

Seed eqs. (4)-(5), with the misprint of (4) corrected: `L = Sigma C^T R^-1`, where Sigma solves
`A Sigma + Sigma A^T + Q - Sigma C^T R^-1 C Sigma = 0`. Transfer functions of the observers:
scalar (9), (10), (15); augmented (17)-(18), whose denominator is `s^2 + L1 s - L2` for
`A - L C = [[-L1, -1], [-L2, 0]]` (the seed prints `+ L2`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import linalg, optimize, signal

AUGMENTED_A = np.array([[0.0, -1.0], [0.0, 0.0]])  # eq. (12): d/dt [angle, bias]
AUGMENTED_C = np.array([[1.0, 0.0]])  # eq. (13)


def kalman_gain(a: ArrayLike, c: ArrayLike, q: ArrayLike, r: ArrayLike) -> NDArray[np.float64]:
    """Stationary Kalman-Bucy gain `L = Sigma C^T R^-1` (eqs. 4-5) for dx = A x + w, y = C x + n."""
    a, c = np.atleast_2d(a).astype(float), np.atleast_2d(c).astype(float)
    q, r = np.atleast_2d(q).astype(float), np.atleast_2d(r).astype(float)
    # The filter Riccati equation is the control one for the dual pair (A^T, C^T).
    sigma = linalg.solve_continuous_are(a.T, c.T, q, r)
    return sigma @ c.T @ np.linalg.inv(r)


def scalar_gain(q: float, r: float) -> float:
    """Gain of the per-axis filter (eqs. 6-8): `sqrt(Q / R)`; 0.316 for Q = 0.01, R = 0.1."""
    return float(kalman_gain(0.0, 1.0, q, r)[0, 0])


def augmented_gain(q_angle: float, q_bias: float, r: float) -> NDArray[np.float64]:
    """Gain [L1, L2] of the angle + bias filter (eqs. 11-13); [sqrt(3), -1] for Q = I, R = 1."""
    return kalman_gain(AUGMENTED_A, AUGMENTED_C, np.diag([q_angle, q_bias]), r)[:, 0]


def scalar_transfer_functions(gain: float) -> dict[str, signal.TransferFunction]:
    """Eqs. (9), (10), (15): inclinometer-to-angle `L/(s+L)`, gyro-rate-to-angle `1/(s+L)`,
    and the complementary pair on angle inputs, `G_LP = L/(s+L)`, `G_HP = s/(s+L)`."""
    return {
        "inclinometer": signal.TransferFunction([gain], [1.0, gain]),
        "gyro_rate": signal.TransferFunction([1.0], [1.0, gain]),
        "low_pass": signal.TransferFunction([gain], [1.0, gain]),
        "high_pass": signal.TransferFunction([1.0, 0.0], [1.0, gain]),
    }


def augmented_transfer_functions(gain: ArrayLike) -> dict[str, signal.TransferFunction]:
    """Eq. (18) from eq. (17): `G_LP = (L1 s - L2)/(s^2 + L1 s - L2)`, `G_HP = s^2/(s^2 + L1 s - L2)`;
    and the gyro-rate-to-angle `s/(s^2 + L1 s - L2)`."""
    l1, l2 = np.asarray(gain, dtype=float)
    denominator = [1.0, l1, -l2]
    return {
        "inclinometer": signal.TransferFunction([l1, -l2], denominator),
        "gyro_rate": signal.TransferFunction([1.0, 0.0], denominator),
        "low_pass": signal.TransferFunction([l1, -l2], denominator),
        "high_pass": signal.TransferFunction([1.0, 0.0, 0.0], denominator),
    }


def frequency_response(system: signal.TransferFunction, w: ArrayLike) -> NDArray[np.complex128]:
    """Complex response at angular frequencies w (rad/s)."""
    return signal.freqresp(system, w=np.asarray(w, dtype=float))[1]


def bode_magnitude(system: signal.TransferFunction, w: ArrayLike) -> NDArray[np.float64]:
    """Bode magnitude (dB) at w (rad/s), as in the seed's Figs. 13-14."""
    return 20.0 * np.log10(np.abs(frequency_response(system, w)))


def crossover_frequency(low_pass: signal.TransferFunction, high_pass: signal.TransferFunction) -> float:
    """Angular frequency (rad/s) where the complementary pair weighs both sensors equally."""

    def difference(log_w: float) -> float:
        w = np.array([10.0**log_w])
        return float(np.abs(frequency_response(low_pass, w))[0] - np.abs(frequency_response(high_pass, w))[0])

    return float(10.0 ** optimize.brentq(difference, -6.0, 6.0, xtol=1e-12))
