"""The simulator: the Khepera arena in SAPIEN, behind a Gymnasium environment.

Importing it registers ``homing/KheperaArena-v0`` with Gymnasium.
"""

import gymnasium as gym

from homing.sim.config import ACTIONS, WorldConfig
from homing.sim.env import HomingEnv, NoTask, Task, TaskResult

ENV_ID = "homing/KheperaArena-v0"

if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="homing.sim.env:HomingEnv")

__all__ = ["ACTIONS", "ENV_ID", "HomingEnv", "NoTask", "Task", "TaskResult", "WorldConfig"]
