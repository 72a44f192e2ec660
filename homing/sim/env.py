"""A Gymnasium environment around the world: ``reset(seed=...)`` and ``step(action)``.

## Description
The Khepera arena of Altahhan et al. (2008), section V. The robot sees its camera image
and picks one of the paper's three actions (section IV-D).

## Observation Space
``Box(0, 255, (height, width, 3), uint8)``: the RGB camera image.

## Action Space
``Discrete(3)``: 0 ``Left_Forward``, 1 ``Right_Forward``, 2 ``Go_Forward``; each holds a fixed
pair of wheel speeds for one control period.

## Reward and Episode End
Given by a pluggable ``Task`` (reward and termination from the paper's JDM live outside the
simulator). The default ``NoTask`` gives reward 0 and never terminates. The step limit is not
the env's: ``make_env`` (or ``gym.make``) wraps it in Gymnasium's ``TimeLimit`` at
``world.max_episode_steps``, which truncates the episode.

## Starting State
The training start of ``params.yaml``, or ``options={"pose": (x, y, yaw)}`` (yaw in radians).

## Info
``pose`` (ground truth x, y, yaw; for evaluation only, the learner never sees it), ``step``,
``moved`` (metres travelled in this step) and whatever the task adds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from homing.params import load_section, validate
from homing.sim.config import WorldConfig
from homing.sim.world import World


@dataclass(frozen=True)
class TaskResult:
    reward: float
    terminated: bool
    info: dict[str, Any] = field(default_factory=dict)


class Task(Protocol):
    """Where reward and termination plug in: it sees only the image, like the learner."""

    def reset(self, observation: np.ndarray) -> dict[str, Any]: ...

    def evaluate(self, observation: np.ndarray) -> TaskResult: ...


class NoTask:
    """Reward 0, never terminates (until the JDM task is plugged in)."""

    def reset(self, observation: np.ndarray) -> dict[str, Any]:
        return {}

    def evaluate(self, observation: np.ndarray) -> TaskResult:
        return TaskResult(0.0, False)


def _config(config: WorldConfig | dict | None, params: str | Path) -> WorldConfig:
    if isinstance(config, WorldConfig):
        return config
    if config is not None:
        return validate(WorldConfig, config, "world")
    return load_section(WorldConfig, "world", params)


class HomingEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        config: WorldConfig | dict | None = None,
        params: str | Path = "params.yaml",
        task: Task | None = None,
        render_mode: str | None = "rgb_array",
    ):
        self.cfg = _config(config, params)
        self.world = World(self.cfg)
        self.task: Task = task or NoTask()
        self.render_mode = render_mode
        cam = self.cfg.camera
        self.observation_space = gym.spaces.Box(0, 255, (cam.height, cam.width, 3), np.uint8)
        self.action_space = gym.spaces.Discrete(len(self.cfg.actions.names))
        self._steps = 0
        self._obs: np.ndarray | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        pose = (options or {}).get("pose")
        start = self.cfg.start
        x, y, yaw = pose if pose is not None else (start.x, start.y, start.yaw)
        self.world.place(float(x), float(y), float(yaw))
        self._steps = 0
        self._obs = self.world.render()
        info = {"pose": np.array(self.world.pose()), "step": 0, **self.task.reset(self._obs)}
        return self._obs, info

    def step(self, action: int):
        if not self.action_space.contains(action):
            raise ValueError(
                f"action must be one of 0..{self.action_space.n - 1} "
                f"{list(self.cfg.actions.names)}, got {action!r}"
            )
        x0, y0, _ = self.world.pose()
        self.world.act(int(action))
        self._steps += 1
        self._obs = self.world.render()
        x, y, yaw = self.world.pose()
        result = self.task.evaluate(self._obs)
        info = {
            "pose": np.array([x, y, yaw]),
            "step": self._steps,
            "moved": math.hypot(x - x0, y - y0),
            **result.info,
        }
        return self._obs, float(result.reward), bool(result.terminated), False, info

    def place(self, x: float, y: float, yaw: float) -> np.ndarray:
        """Move the robot mid-episode (the paper's abduction, section VI); returns the new view."""
        self.world.place(x, y, yaw)
        self._obs = self.world.render()
        return self._obs

    def render(self) -> np.ndarray | None:
        return self._obs
