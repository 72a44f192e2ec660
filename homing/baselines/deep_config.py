"""The deep baselines' settings as typed params (no Stable-Baselines3 import: params.yaml's
model reads them before any stage imports torch)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from homing.params import Strict

Kind = Literal["ppo_cnn", "ppo_mlp", "dqn_mlp"]
"""ppo_cnn: PPO, CnnPolicy, pixels + goal; ppo_mlp / dqn_mlp: PPO / DQN, MlpPolicy, φ."""
Positive = Annotated[float, Field(gt=0)]
Fraction = Annotated[float, Field(ge=0, le=1)]


class PPOConfig(Strict):
    """PPO's settings; every default is Stable-Baselines3 2.9's own."""

    n_steps: Annotated[int, Field(ge=2)] = 2048
    batch_size: Annotated[int, Field(ge=2)] = 64
    n_epochs: Annotated[int, Field(ge=1)] = 10
    learning_rate: Positive = 3e-4
    gamma: Fraction = 0.99
    gae_lambda: Fraction = 0.95
    clip_range: Positive = 0.2
    ent_coef: Annotated[float, Field(ge=0)] = 0.0
    vf_coef: Positive = 0.5
    max_grad_norm: Positive = 0.5


class DQNConfig(Strict):
    """DQN's settings; every default is Stable-Baselines3 2.9's own."""

    learning_rate: Positive = 1e-4
    buffer_size: Annotated[int, Field(ge=1)] = 1_000_000
    learning_starts: Annotated[int, Field(ge=0)] = 100
    batch_size: Annotated[int, Field(ge=1)] = 32
    gamma: Fraction = 0.99
    train_freq: Annotated[int, Field(ge=1)] = 4
    gradient_steps: Annotated[int, Field(ge=1)] = 1
    target_update_interval: Annotated[int, Field(ge=1)] = 10_000
    exploration_fraction: Fraction = 0.1
    exploration_initial_eps: Fraction = 1.0
    exploration_final_eps: Fraction = 0.05
