import math

import numpy as np
import pytest

from homing.vision import is_home, jdm, jdm_bar, jdm_to_views


def test_eq9_hand_computed_with_an_empty_bin():
    h = np.array([0.5, 0.5, 0.0])
    k = np.array([0.25, 0.25, 0.5])
    # bins 1, 2: 0.5 ln(1/0.75) + 0.25 ln(0.5/0.75); bin 3: 0·log 0 + 0.5 ln(2·0.5/0.5)
    expected = 2 * (0.5 * math.log(1 / 0.75) + 0.25 * math.log(0.5 / 0.75)) + 0.5 * math.log(2)
    assert jdm(h, k) == pytest.approx(expected, rel=1e-12)
    assert jdm(h, k) == pytest.approx(0.4315231, abs=1e-7)


def test_jdm_symmetric_zero_for_identical_and_finite_with_empty_bins():
    rng = np.random.default_rng(0)
    h = rng.random(86)
    h[::3] = 0.0
    h /= h.sum()
    k = rng.random(86)
    k[1::4] = 0.0
    k /= k.sum()
    assert jdm(h, k) == pytest.approx(jdm(k, h), rel=1e-14)
    assert jdm(h, h) == 0.0
    both_empty = np.zeros(4)
    assert jdm(both_empty, both_empty) == 0.0
    disjoint = jdm(np.array([1.0, 0.0]), np.array([0.0, 1.0]))
    assert np.isfinite(disjoint) and disjoint == pytest.approx(2 * math.log(2))  # the maximum


def test_jdm_to_views_and_eq10_channel_mean():
    hist = np.array([[0.5, 0.5], [1.0, 0.0], [0.0, 1.0]])  # (|C|, |B|)
    stored = np.stack([hist, hist[[0, 2, 1]]])  # view 0 equal; view 1 with G and B swapped
    m = jdm_to_views(hist, stored)
    assert m.shape == (2, 3)
    np.testing.assert_array_equal(m[0], 0.0)
    # view 1: R equal (0); G [1,0] vs [0,1] → 2 ln 2; B likewise
    np.testing.assert_allclose(m[1], [0.0, 2 * math.log(2), 2 * math.log(2)])
    np.testing.assert_allclose(jdm_bar(m), [0.0, 4 * math.log(2) / 3])  # eq. 10


def test_termination_rules_differ_as_the_paper_states():
    jdm_vc = np.array([[0.01, 0.30, 0.30], [0.10, 0.10, 0.10]])  # [j, c]
    # section IV-E: min_{c,j} JDM(c, j) = 0.01 < 0.05 → home
    assert is_home(jdm_vc, 0.05) and is_home(jdm_vc, 0.05, "min_channel_view")
    # Fig. 3: min_j JDM-bar(j) = min(0.2033, 0.10) = 0.10 ≥ 0.05 → not home
    assert not is_home(jdm_vc, 0.05, "min_view_mean")
    assert is_home(jdm_vc, 0.11, "min_view_mean")
    with pytest.raises(ValueError):
        is_home(jdm_vc, 0.05, "nonsense")  # type: ignore[arg-type]
