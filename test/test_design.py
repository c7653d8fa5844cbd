"""The seed's gains and transfer functions (sections 2.1.2-2.1.5)."""

import numpy as np
import pytest

from uav_attitude_est.core import design

pytestmark = pytest.mark.core


def test_scalar_gains_of_the_report():
    # Section 2.1.3: Q = 0.01, R = 0.1 gives 0.316; Q = 0.1, R = 0.01 gives 3.16.
    assert design.scalar_gain(0.01, 0.1) == pytest.approx(0.316, abs=5e-4)
    assert design.scalar_gain(0.1, 0.01) == pytest.approx(3.16, abs=5e-3)
    assert design.scalar_gain(0.01, 0.1) == pytest.approx(np.sqrt(0.1), rel=1e-9)


def test_augmented_gain_of_the_report():
    # Section 2.1.4 / Fig. 14: Q = I, R = 1 gives L = [sqrt(3), -1].
    np.testing.assert_allclose(design.augmented_gain(1.0, 1.0, 1.0), [np.sqrt(3.0), -1.0], rtol=1e-9)


def test_augmented_pair_is_the_corrected_eq_18():
    # DESIGN.md: (1.732 s + 1) / (s^2 + 1.732 s + 1) for the report's gain.
    pair = design.augmented_transfer_functions(design.augmented_gain(1.0, 1.0, 1.0))
    np.testing.assert_allclose(pair["low_pass"].num, [np.sqrt(3.0), 1.0], rtol=1e-9)
    np.testing.assert_allclose(pair["low_pass"].den, [1.0, np.sqrt(3.0), 1.0], rtol=1e-9)


@pytest.mark.parametrize(
    "pair",
    [
        design.scalar_transfer_functions(0.316),
        design.augmented_transfer_functions([1.7, -1.0]),
        design.augmented_transfer_functions(design.augmented_gain(4.4e-5, 1e-12, 0.4418e-4)),
    ],
)
def test_complementary_pairs_sum_to_one(pair):
    w = np.logspace(-3, 3, 601)
    total = design.frequency_response(pair["low_pass"], w) + design.frequency_response(pair["high_pass"], w)
    np.testing.assert_allclose(total, 1.0, atol=1e-9, rtol=0)


def test_scalar_crossover_is_the_gain():
    # |L/(jw+L)| = |jw/(jw+L)| at w = L.
    pair = design.scalar_transfer_functions(0.316)
    assert design.crossover_frequency(pair["low_pass"], pair["high_pass"]) == pytest.approx(0.316, rel=1e-9)
    assert design.bode_magnitude(pair["low_pass"], [0.316])[0] == pytest.approx(-3.0103, abs=1e-3)


def test_gyro_path_is_low_pass_with_gain_one_over_l():
    # Eq. (10): 1/(s + L) has DC gain 1/L.
    tf = design.scalar_transfer_functions(3.16)["gyro_rate"]
    assert abs(design.frequency_response(tf, [1e-6])[0]) == pytest.approx(1 / 3.16, rel=1e-6)
