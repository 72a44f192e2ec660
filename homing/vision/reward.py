"""The reward function (eq. 11–12) and the severe punishment of section IV-L."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np
from pydantic import Field

from homing.params import Strict

Cap = Annotated[float, Field(gt=0)] | None


class RewardConfig(Strict):
    """Section ``reward`` of params.yaml. Defaults are the paper's form (eq. 11–12: weights 1,
    no caps); the values the paper leaves open (the punishment, the JDM floor) must be given."""

    shaping: bool = True
    """False: cost-only reward (the differential, position and punishment parts are all 0)."""
    step_cost: float = -1.0
    """Cost of each step that does not reach home (section IV-F)."""
    home_cost: float = 0.0
    """Cost of the step that reaches home; 0 reads 'each step ... without reaching the home
    location' literally (the paper does not say otherwise)."""
    delta_weight: float = 1.0
    """Weight on ΔJDM-bar (eq. 11), or on Φ with ``potential``."""
    delta_cap: Cap = None
    """|weighted ΔJDM-bar| is clipped to this; None: no cap (eq. 12 as written)."""
    position_weight: float = 1.0
    """Weight on the position signal 1/JDM."""
    position_cap: Cap = None
    """Cap on the weighted position signal (a raw 1/JDM of ~20 per step rewards loitering);
    None: no cap."""
    jdm_floor: Annotated[float, Field(gt=0)]
    """1/JDM uses max(JDM, jdm_floor), so it stays finite at a perfect match (not in the paper)."""
    punishment: float
    """Severe punishment added when the reward goes from positive to negative in two successive
    steps (section IV-L; the paper gives no value)."""
    potential: bool = False
    """Not in the paper. True (with ``shaping``): the differential part is potential-based
    shaping (Ng et al. 1999), F = potential_gamma · Φ(s_{t+1}) − Φ(s_t) with
    Φ(s) = −delta_weight · min(min_j JDM-bar(s), potential_clip) and Φ(home) = 0, on every step
    (no ψ' gate; a clip at ψ' makes Φ flat beyond it instead). With potential_gamma = the
    learner's γ it leaves the optimal policy unchanged. The position and punishment parts are
    unchanged (set position_weight = 0 and punishment = 0 for pure potential shaping)."""
    potential_gamma: Annotated[float, Field(ge=0, le=1)] = 1.0
    """γ in F = γ Φ(s') − Φ(s); use the learner's γ for policy invariance."""
    potential_clip: Cap = None
    """Φ uses min(JDM-bar, potential_clip): beyond the clip the potential is flat; None: no clip."""
    potential_log: bool = False
    """Φ(s) = −delta_weight · ln(max(min(min_j JDM-bar, potential_clip), jdm_floor) / jdm_floor)
    instead of the linear form: steep near home, where JDM-bar changes by little per step; it is
    0 at JDM-bar ≤ jdm_floor, so with jdm_floor ≈ ψ the potential is continuous into Φ(home) = 0."""
    stall_cost: float = 0.0
    """Not in the paper. Added to the step cost when the view did not change (every
    |JDM-bar_t(j) − JDM-bar_{t−1}(j)| below ``stall_tolerance``): the move was blocked, the robot
    pressed against a wall. Seen from the images alone; 0 = the paper (no such cost)."""
    stall_tolerance: Annotated[float, Field(gt=0)] = 1e-3
    """Largest change of JDM-bar between two views that still counts as 'the view did not
    change' (measured: blocked moves change it by < 1e-4 at the median, real moves by > 1.6e-3)."""
    psi_prime_scale: Annotated[float, Field(gt=0)] = 1.0
    """ψ′ used = this × the calibrated ψ′."""


@dataclass(frozen=True)
class RewardParts:
    """One step's reward, part by part (the logs record each); ``total`` is their sum."""

    cost: float
    delta_jdm: float
    position: float
    punishment: float
    total: float


class HomingReward:
    """Stateful reward: keeps the previous step's JDM-bar and reward; ``reset`` each episode."""

    def __init__(self, config: RewardConfig, psi_prime: float):
        self.config = config
        self.psi_prime = psi_prime
        """ψ′: the shaping parts count only when min_j JDM-bar of both steps is below it."""
        # None (no cap, no clip) as +inf, so the hot path clips unconditionally.
        self._delta_cap = math.inf if config.delta_cap is None else config.delta_cap
        self._position_cap = math.inf if config.position_cap is None else config.position_cap
        self._potential_clip = math.inf if config.potential_clip is None else config.potential_clip
        self._prev_jdm_bar: np.ndarray | None = None
        self._prev_total: float | None = None

    def reset(self, jdm_bar0: np.ndarray) -> None:
        """Start an episode from the initial view's JDM-bar (m,)."""
        self._prev_jdm_bar = np.asarray(jdm_bar0, dtype=np.float64).copy()
        self._prev_total = None

    def step(self, jdm_bar_t: np.ndarray, terminated: bool) -> RewardParts:
        """Reward r_{t+1} for the move that led to the view with JDM-bar ``jdm_bar_t`` (m,).

        Eq. 12: r = cost + ΔJDM-bar_t + 1/JDM_t, where eq. 11 ΔJDM-bar_t =
        max_j(JDM-bar_{t−1}(j) − JDM-bar_t(j)) and JDM_t = min_j JDM-bar_t(j); the last two only
        when min_j JDM-bar is below ψ' at both t−1 and t. Then section IV-L: if the previous
        reward was positive and this one is negative, add the severe punishment.
        """
        if self._prev_jdm_bar is None:
            raise RuntimeError("call reset(jdm_bar0) at the start of each episode")
        c = self.config
        cur = np.asarray(jdm_bar_t, dtype=np.float64)
        cost = c.home_cost if terminated else c.step_cost
        if c.stall_cost and not terminated:
            if np.max(np.abs(cur - self._prev_jdm_bar)) < c.stall_tolerance:
                cost += c.stall_cost
        delta = position = punishment = 0.0
        gated = self._prev_jdm_bar.min() < self.psi_prime and cur.min() < self.psi_prime
        if c.shaping and c.potential:
            phi_prev = self._potential(self._prev_jdm_bar)
            phi_cur = 0.0 if terminated else self._potential(cur)
            delta = float(
                np.clip(c.potential_gamma * phi_cur - phi_prev, -self._delta_cap, self._delta_cap)
            )
        if c.shaping and gated:
            if not c.potential:
                delta = float(np.max(self._prev_jdm_bar - cur))  # eq. 11
                delta = float(np.clip(c.delta_weight * delta, -self._delta_cap, self._delta_cap))
            position = min(
                c.position_weight / max(float(cur.min()), c.jdm_floor), self._position_cap
            )
        total = cost + delta + position
        if c.shaping and self._prev_total is not None and self._prev_total > 0 and total < 0:
            punishment = c.punishment  # section IV-L
            total += punishment
        self._prev_jdm_bar = cur.copy()
        self._prev_total = total
        return RewardParts(cost, delta, position, punishment, total)

    def _potential(self, jdm_bar: np.ndarray) -> float:
        """Φ(s) = −delta_weight · min(min_j JDM-bar(s), potential_clip), or its log."""
        c = self.config
        j = min(float(jdm_bar.min()), self._potential_clip)
        if c.potential_log:
            return -c.delta_weight * math.log(max(j, c.jdm_floor) / c.jdm_floor)
        return -c.delta_weight * j
