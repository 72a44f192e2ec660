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
