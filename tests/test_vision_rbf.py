import math

import numpy as np

from homing.vision import SigmaEstimator, rbf_features


def test_eq8_hand_computed():
    diff = np.array([0.0, 0.1, -0.2])
    sigma = np.array([0.1, 0.1, 0.1])
    # exp(-d² / (2σ²)): d = 0 → 1; d = 0.1 → exp(-0.01/0.02) = exp(-0.5); d = -0.2 → exp(-2)
    np.testing.assert_allclose(rbf_features(diff, sigma), [1.0, math.exp(-0.5), math.exp(-2.0)])


def test_eq19_hand_computed():
    est = SigmaEstimator((2,), sigma_min=1e-3)
    for d in ([0.1, 0.0], [-0.2, 0.0], [0.2, 0.0]):
        est.update(np.array(d))
    # feature 0: (0.01 + 0.04 + 0.04) / (3 - 1) = 0.045 → σ = sqrt(0.045) = 0.21213...
    # feature 1: all differences 0 → σ = 0 → floored at σ_min
    np.testing.assert_allclose(est.sigma, [math.sqrt(0.045), 1e-3])


def test_incremental_sigma_equals_batch_eq19():
    rng = np.random.default_rng(0)
    diffs = rng.normal(0.0, 0.02, size=(50, 3, 3, 86))
    est = SigmaEstimator((3, 3, 86), sigma_min=1e-12)
    for t, d in enumerate(diffs, start=1):
        est.update(d)
        if t >= 2:
            batch = np.sqrt(np.sum(diffs[:t] ** 2, axis=0) / (t - 1))  # eq. 19 over all seen
            np.testing.assert_allclose(est.sigma, batch, rtol=1e-12)


def test_sigma_floor_at_the_start_gives_finite_features():
    est = SigmaEstimator((4,), sigma_min=1e-3)
    assert np.all(est.sigma == 1e-3)  # |T| = 0
    est.update(np.array([0.0, 0.5, 0.0, 0.0]))
    assert np.all(est.sigma == 1e-3)  # |T| = 1: eq. 19 divides by 0
    est.update(np.zeros(4))
    phi = rbf_features(np.array([0.0, 0.5, 0.0, 0.0]), est.sigma)
    assert np.all(np.isfinite(phi)) and phi[0] == 1.0


def test_state_dict_round_trip():
    est = SigmaEstimator((3,), sigma_min=1e-3)
    for d in np.random.default_rng(2).normal(size=(5, 3)):
        est.update(d)
    other = SigmaEstimator((3,), sigma_min=1e-3)
    other.load_state_dict(est.state_dict())
    np.testing.assert_array_equal(other.sigma, est.sigma)
    assert other.count == 5
