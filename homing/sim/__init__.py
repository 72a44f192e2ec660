"""The simulator: the Khepera arena in SAPIEN, behind a Gymnasium environment.

Importing it registers ``homing/KheperaArena-v0`` with Gymnasium, its time limit at
registration (``TimeLimit``), as Gymnasium's own environments have theirs.
"""

from __future__ import annotations

import gymnasium as gym

from homing.actions import ACTIONS
from homing.sim.config import WorldConfig
from homing.sim.env import HomingEnv, NoTask, Task, TaskResult

ENV_ID = "homing/KheperaArena-v0"

if ENV_ID not in gym.registry:
    # 1000 steps when made without a world; make_env sets the world's own limit.
    gym.register(id=ENV_ID, entry_point="homing.sim.env:HomingEnv", max_episode_steps=1000)


def make_env(world: WorldConfig, task: Task | None = None) -> gym.Env:
    """The registered env on ``world``, truncated after ``world.max_episode_steps`` steps.

    ``env.unwrapped`` is the ``HomingEnv`` (for ``place``, the abduction of section VI)."""
    return gym.make(ENV_ID, config=world, task=task, max_episode_steps=world.max_episode_steps)


__all__ = [
    "ACTIONS",
    "ENV_ID",
    "HomingEnv",
    "NoTask",
    "Task",
    "TaskResult",
    "WorldConfig",
    "make_env",
]
