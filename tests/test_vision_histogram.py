import numpy as np
import pytest

from homing.vision import HistogramBinner, histograms, n_bins, n_features


def test_bin_count_and_feature_dimension_match_section_v_a():
    assert n_bins(3) == 86  # round(256/3) + 1
    assert n_features(3, 3) == 774  # eq. 18, section V-A
    assert n_bins(1) == 257 and n_bins(256) == 2


@pytest.mark.parametrize("b", [1, 2, 3, 5, 7, 10, 16, 100])
def test_every_value_falls_in_a_bin(b):
    assert 255 // b < n_bins(b)


def test_hand_computed_histogram_uses_value_floordiv_b_and_fractions():
    # a 1 x 4 image; b = 3 → bins 0..85
    img = np.array([[[0, 255, 3], [2, 255, 4], [3, 0, 5], [255, 1, 6]]], dtype=np.uint8)
    h = histograms(img, 3)
    assert h.shape == (3, 86)
    # red: 0, 2 → bin 0; 3 → bin 1; 255 → bin 85
    assert h[0, 0] == 0.5 and h[0, 1] == 0.25 and h[0, 85] == 0.25
    # green: 255, 255 → bin 85; 0, 1 → bin 0
    assert h[1, 85] == 0.5 and h[1, 0] == 0.5
    # blue: 3, 4, 5 → bin 1; 6 → bin 2
    assert h[2, 1] == 0.75 and h[2, 2] == 0.25
    np.testing.assert_array_equal(h.sum(axis=1), [1.0, 1.0, 1.0])


def test_matches_a_per_channel_reference():
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (12, 16, 3), dtype=np.uint8)
    binner = HistogramBinner(5, img.shape)
    h = binner(img)
    for c in range(3):
        ref = np.bincount(img[..., c].ravel() // 5, minlength=n_bins(5)) / img[..., c].size
        np.testing.assert_allclose(h[c], ref, rtol=0, atol=1e-15)


def test_rejects_wrong_shape_or_dtype():
    binner = HistogramBinner(3, (4, 4, 3))
    with pytest.raises(ValueError):
        binner(np.zeros((4, 5, 3), np.uint8))
    with pytest.raises(ValueError):
        binner(np.zeros((4, 4, 3), np.float32))


def test_part_histograms_sum_to_the_whole_images_bit_for_bit():
    from homing.vision.histogram import HistogramBinner, PartHistograms

    rng = np.random.default_rng(11)
    image = rng.integers(0, 256, (120, 160, 3), dtype=np.uint8)
    strips, whole = PartHistograms(3, image.shape, 3)(image)
    np.testing.assert_array_equal(whole, HistogramBinner(3, image.shape)(image))
    for p, (a, b) in enumerate([(0, 53), (53, 107), (107, 160)]):  # widths within a pixel
        part = np.ascontiguousarray(image[:, a:b])
        np.testing.assert_array_equal(strips[p], HistogramBinner(3, part.shape)(part))
    with pytest.raises(ValueError, match="parts must be in"):
        PartHistograms(3, image.shape, 161)


def test_part_histograms_of_one_pixel_wide_strips():
    # one column per strip: each strip's histogram is its column's, and the strips sum to the whole
    from homing.vision.histogram import HistogramBinner, PartHistograms

    image = np.random.default_rng(12).integers(0, 256, (120, 160, 3), dtype=np.uint8)
    strips, whole = PartHistograms(3, image.shape, 160)(image)
    column = HistogramBinner(3, (120, 1, 3))
    for p in (0, 1, 80, 159):
        np.testing.assert_array_equal(strips[p], column(np.ascontiguousarray(image[:, p : p + 1])))
    np.testing.assert_allclose(strips.sum(axis=2), 1.0, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(whole, HistogramBinner(3, image.shape)(image))
