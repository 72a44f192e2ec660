import numpy as np
import pytest

from homing.vision import FeaturesConfig, HomingVision

FEATURES = FeaturesConfig(bin_size=3, sigma_min=1e-3)


def smooth_texture(rng: np.random.Generator, shape=(120, 160)) -> np.ndarray:
    coarse = rng.random((shape[0] // 8 + 1, shape[1] // 8 + 1, 3))
    img = np.repeat(np.repeat(coarse, 8, axis=0), 8, axis=1)[: shape[0], : shape[1]]
    return (img * 255).astype(np.uint8)


@pytest.fixture
def views():
    rng = np.random.default_rng(3)
    return [smooth_texture(rng) for _ in range(4)]


def test_observe_gives_774_features_and_recognises_a_stored_view(views):
    vision = HomingVision(views[:3], FEATURES, 0.01, "min_channel_view")
    assert vision.n_features == 774
    far = vision.observe(views[3])
    assert far.phi.shape == (774,) and far.jdm.shape == (3, 3) and far.jdm_bar.shape == (3,)
    assert np.all(np.isfinite(far.phi)) and not far.home
    at_view1 = vision.observe(views[1])
    assert at_view1.home and at_view1.jdm_bar[1] == 0.0
    # features of stored view j = 1 occupy indices [258, 516): the difference is 0 → φ = 1
    np.testing.assert_array_equal(at_view1.phi[258:516], 1.0)
    assert vision.sigma.count == 2


def test_update_sigma_false_leaves_the_statistics(views):
    vision = HomingVision(views[:3], FEATURES, 0.035, "min_channel_view")
    vision.observe(views[3])
    before = vision.state_dict()
    vision.observe(views[0], update_sigma=False)
    np.testing.assert_array_equal(vision.state_dict()["sigma/sum_sq"], before["sigma/sum_sq"])


def test_state_dict_round_trip_reproduces_features(views, tmp_path):
    a = HomingVision(views[:3], FEATURES, 0.035, "min_channel_view")
    for v in views:
        a.observe(v)
    np.savez(tmp_path / "vision.npz", **a.state_dict())
    b = HomingVision(views[:3], FEATURES, 0.035, "min_channel_view")
    with np.load(tmp_path / "vision.npz") as f:
        b.load_state_dict({k: f[k] for k in f.files})
    np.testing.assert_array_equal(a.observe(views[3]).phi, b.observe(views[3]).phi)
    with pytest.raises(ValueError):
        HomingVision(views[1:], FEATURES, 0.035, "min_channel_view").load_state_dict(a.state_dict())


# -- image parts (features.parts): ours, beyond the whole-image measure --------------------------


def test_strips_tell_apart_views_whose_whole_image_histograms_alias():
    """The same two colours, left|right and right|left: one whole-image histogram, two views."""
    red, blue = np.zeros((120, 80, 3), np.uint8), np.zeros((120, 80, 3), np.uint8)
    red[..., 0], blue[..., 2] = 200, 200
    home, mirrored = np.hstack([red, blue]), np.hstack([blue, red])
    whole = HomingVision([home], FEATURES, 0.01, "min_view_mean")
    parts = HomingVision([home], FEATURES.model_copy(update={"parts": 2}), 0.01, "min_view_mean")
    for v in (whole, parts):
        v.observe(home)  # σ from views of home alone: at its floor, so any difference shows
        v.observe(home)
    w, p = (v.observe(mirrored, update_sigma=False) for v in (whole, parts))
    assert np.all(w.phi == 1.0) and w.home  # aliased: the whole image cannot tell them apart
    assert p.home and np.array_equal(p.jdm, w.jdm)  # the JDM still reads the whole image...
    assert p.phi.shape == (2 * 258,) and p.phi.min() < 1e-6  # ...the strips' features differ


def test_parts_keep_the_whole_image_measures_and_multiply_the_features(views):
    whole = HomingVision(views[:3], FEATURES, 0.01, "min_channel_view")
    strips = HomingVision(
        views[:3], FEATURES.model_copy(update={"parts": 3}), 0.01, "min_channel_view"
    )
    assert strips.n_features == 3 * whole.n_features == 3 * 774
    np.testing.assert_array_equal(strips.stored, whole.stored)
    for v in views:
        a, b = whole.observe(v), strips.observe(v)
        np.testing.assert_array_equal(a.hist, b.hist)
        np.testing.assert_array_equal(a.jdm, b.jdm)
        assert a.home == b.home and b.phi.shape == (3 * 774,)
    # φ of stored view j = 1 is 1 over its whole block of P·|C|·|B| features at that view
    at_view1 = strips.observe(views[1])
    np.testing.assert_array_equal(at_view1.phi[774:1548], 1.0)


def test_the_record_names_parts_only_where_they_are_not_the_whole_image():
    assert "parts" not in FEATURES.recorded()
    assert FEATURES.model_copy(update={"parts": 3}).recorded()["parts"] == 3
