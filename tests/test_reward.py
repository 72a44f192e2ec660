import numpy as np
import pytest

from homing.vision import HomingReward, RewardConfig


def reward(psi_prime: float = 0.08, **fields) -> HomingReward:
    """Eq. 11-12's form; the open values as 1/JDM's floor 1e-3 and the punishment -5."""
    return HomingReward(
        RewardConfig(**{"jdm_floor": 1e-3, "punishment": -5.0, **fields}), psi_prime
    )


def test_eq11_eq12_hand_computed_inside_psi_prime():
    r = reward(psi_prime=0.5)
    r.reset(np.array([0.40, 0.30, 0.45]))
    p = r.step(np.array([0.20, 0.35, 0.40]), terminated=False)
    # eq. 11: max_j(prev - cur) = max(0.20, -0.05, 0.05) = 0.20
    # position: 1 / min_j JDM-bar_t = 1 / 0.20 = 5
    assert p.cost == -1.0
    assert p.delta_jdm == pytest.approx(0.20)
    assert p.position == pytest.approx(5.0)
    assert p.punishment == 0.0
    assert p.total == pytest.approx(-1.0 + 0.20 + 5.0)  # eq. 12


def test_shaping_needs_both_steps_under_psi_prime():
    r = reward(psi_prime=0.25)
    r.reset(np.array([0.30, 0.40]))  # previous step above ψ'
    p = r.step(np.array([0.20, 0.40]), terminated=False)
    assert (p.delta_jdm, p.position, p.total) == (0.0, 0.0, -1.0)
    p = r.step(np.array([0.10, 0.40]), terminated=False)  # now both under ψ'
    assert p.delta_jdm == pytest.approx(0.10) and p.position == pytest.approx(10.0)


def test_severe_punishment_from_positive_to_negative():
    r = reward(psi_prime=1.0, punishment=-7.0)
    r.reset(np.array([0.5]))
    up = r.step(np.array([0.4]), terminated=False)  # -1 + 0.1 + 2.5 = 1.6 > 0
    assert up.total == pytest.approx(1.6) and up.punishment == 0.0
    down = r.step(np.array([0.9]), terminated=False)  # -1 - 0.5 + 1.111 = -0.389 < 0
    assert down.punishment == -7.0
    assert down.total == pytest.approx(-1.0 - 0.5 + 1 / 0.9 - 7.0)
    again = r.step(np.array([0.95]), terminated=False)  # negative after negative: no punishment
    assert again.punishment == 0.0


def test_cost_only_switch_and_home_cost():
    r = reward(psi_prime=1.0, shaping=False)
    r.reset(np.array([0.5]))
    assert r.step(np.array([0.1]), terminated=False).total == -1.0
    assert r.step(np.array([0.0]), terminated=True).total == 0.0  # home_cost default


def test_weights_caps_and_floor_keep_the_position_signal_finite():
    cfg = dict(
        psi_prime=0.08,
        delta_weight=1 / 0.08,
        position_weight=0.04,
        position_cap=0.9,
        jdm_floor=1e-3,
    )
    r = reward(**cfg)
    r.reset(np.array([0.05]))
    p = r.step(np.array([0.0]), terminated=True)  # perfect match: raw 1/JDM would be inf
    assert p.delta_jdm == pytest.approx(0.05 / 0.08)
    assert p.position == 0.9  # 0.04 / 1e-3 = 40, capped
    r.reset(np.array([0.05]))
    uncapped = reward(psi_prime=0.08)
    uncapped.reset(np.array([0.05]))
    assert uncapped.step(np.array([0.0]), terminated=True).position == pytest.approx(1e3)


def test_reset_is_required():
    with pytest.raises(RuntimeError):
        reward().step(np.array([0.1]), terminated=False)


def test_potential_based_shaping_hand_computed():
    # Φ(s) = −10 · min(min_j JDM-bar, 0.2); F = 0.9 Φ(s') − Φ(s); no ψ' gate; Φ(home) = 0.
    cfg = dict(
        psi_prime=0.08,
        potential=True,
        potential_gamma=0.9,
        potential_clip=0.2,
        delta_weight=10.0,
        position_weight=0.0,
        punishment=0.0,
    )
    r = reward(**cfg)
    r.reset(np.array([0.30, 0.25]))  # Φ = −10 · 0.2 (clipped) = −2
    p = r.step(np.array([0.15, 0.18]), terminated=False)  # Φ' = −1.5
    assert p.delta_jdm == pytest.approx(0.9 * -1.5 + 2.0)  # 0.65, though both are above ψ'
    assert p.position == 0.0 and p.total == pytest.approx(-1.0 + 0.65)
    p = r.step(np.array([0.16, 0.20]), terminated=False)  # Φ' = −1.6
    assert p.delta_jdm == pytest.approx(0.9 * -1.6 + 1.5)  # 0.06
    p = r.step(np.array([0.01, 0.05]), terminated=True)  # terminal: Φ(home) = 0
    assert p.delta_jdm == pytest.approx(1.6) and p.total == pytest.approx(0.0 + 1.6)
    # the default (potential=False) keeps eq. 11 with the ψ' gate
    q = reward(psi_prime=0.08)
    q.reset(np.array([0.30, 0.25]))
    assert q.step(np.array([0.15, 0.18]), terminated=False).delta_jdm == 0.0


def test_log_potential_hand_computed():
    # Φ(s) = −2 · ln(max(min(J, 0.5), 1e-3) / 1e-3); potential_gamma = 1: F = Φ(s') − Φ(s)
    cfg = dict(
        potential=True,
        potential_log=True,
        potential_clip=0.5,
        delta_weight=2.0,
        position_weight=0.0,
        punishment=0.0,
    )
    r = reward(**cfg)
    r.reset(np.array([0.9, 0.8]))  # clipped to 0.5
    p = r.step(np.array([0.1, 0.2]), terminated=False)
    assert p.delta_jdm == pytest.approx(-2 * np.log(0.1) + 2 * np.log(0.5))  # 2 ln 5
    p = r.step(np.array([1e-5, 0.2]), terminated=False)  # floored at 1e-3
    assert p.delta_jdm == pytest.approx(-2 * np.log(1e-3) + 2 * np.log(0.1))  # 2 ln 100
    p = r.step(np.array([0.002, 0.2]), terminated=False)  # Φ = −2 ln 2
    assert p.delta_jdm == pytest.approx(-2 * np.log(2.0))
    p = r.step(np.array([0.002, 0.2]), terminated=True)  # Φ(home) = 0
    assert p.delta_jdm == pytest.approx(2 * np.log(2.0)) and p.total == pytest.approx(2 * np.log(2))


def test_stall_cost_only_when_the_view_did_not_change():
    cfg = dict(shaping=False, stall_cost=-1.0, stall_tolerance=1e-3)
    r = reward(**cfg)
    r.reset(np.array([0.30, 0.40, 0.50]))
    assert r.step(np.array([0.30, 0.40, 0.5004]), False).cost == -2.0  # blocked: same view
    assert r.step(np.array([0.30, 0.41, 0.5004]), False).cost == -1.0  # moved
    assert r.step(np.array([0.30, 0.41, 0.5004]), True).cost == 0.0  # home: no stall cost
    plain = reward(shaping=False)
    plain.reset(np.array([0.3, 0.4, 0.5]))
    assert plain.step(np.array([0.3, 0.4, 0.5]), False).cost == -1.0  # the paper: no such cost
