"""The project's env as Stable-Baselines3 reads it: the same reward, termination and step
limit, the starts our learner's trials draw, and one of two observations.

- ``FeaturesObs``: φ(s_t), the RBF feature vector our Sarsa(λ) learner reads (float32).
- ``PixelsGoalObs``: the camera image with the stored views stacked on it as channels,
  channel-first uint8, (3 + 3m, H/k, W/k). Stacking rather than a Dict space: one CNN sees
  the view and the goal together, so its first layer can compare them pixel by pixel, as
  the JDM compares their histograms; a Dict space would give each of the m + 1 images a CNN
  of its own (m + 1 times the convolutions). ``downsample`` k averages k × k pixel blocks
  (cv2.INTER_AREA): colour proportions, which the paper's histograms measure, survive it.
"""

from __future__ import annotations

from typing import Any

import cv2
import gymnasium as gym
import numpy as np

from homing.experiment.starts import StartSampler


class TrainingStarts(gym.Wrapper):
    """Each reset places the robot where ``StartSampler`` puts our learner's episode of the
    same index (episodes and arrivals counted here, as the learner counts them)."""

    def __init__(self, env: gym.Env, starts: StartSampler):
        super().__init__(env)
        self.starts = starts
        self.episode = -1
        self.arrivals = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self.episode += 1
        pose = self.starts.pose(self.episode, self.arrivals)
        return self.env.reset(seed=seed, options={**(options or {}), "pose": pose})

    def step(self, action):
        obs, r, terminated, truncated, info = self.env.step(int(action))
        self.arrivals += bool(terminated)
        return obs, r, terminated, truncated, info


class FeaturesObs(gym.Wrapper):
    """Observation: ``info["measures"].phi`` as float32 (the env's image stays in ``info``)."""

    def __init__(self, env: gym.Env, n_features: int):
        super().__init__(env)
        self.observation_space = gym.spaces.Box(0.0, 1.0, (n_features,), np.float32)

    @staticmethod
    def features(info: dict[str, Any]) -> np.ndarray:
        return np.asarray(info["measures"].phi, dtype=np.float32)

    def reset(self, **kwargs):
        _, info = self.env.reset(**kwargs)
        return self.features(info), info

    def step(self, action):
        _, r, terminated, truncated, info = self.env.step(action)
        return self.features(info), r, terminated, truncated, info


class GoalStack:
    """Camera image + stored views → one channel-first uint8 array (see the module doc)."""

    def __init__(self, stored_views: list[np.ndarray], downsample: int):
        self.downsample = downsample
        goal = np.concatenate([self._small(v) for v in stored_views], axis=-1)
        self.goal = np.ascontiguousarray(goal.transpose(2, 0, 1))  # (3m, h, w)

    def _small(self, image: np.ndarray) -> np.ndarray:
        k = self.downsample
        if k == 1:
            return np.asarray(image, dtype=np.uint8)
        h, w = image.shape[:2]
        return cv2.resize(image, (w // k, h // k), interpolation=cv2.INTER_AREA)

    @property
    def shape(self) -> tuple[int, int, int]:
        c, h, w = self.goal.shape
        return (c + 3, h, w)

    def __call__(self, image: np.ndarray) -> np.ndarray:
        return np.concatenate([self._small(image).transpose(2, 0, 1), self.goal], axis=0)


class PixelsGoalObs(gym.ObservationWrapper):
    """Observation: ``GoalStack`` of the camera image and the stored views."""

    def __init__(self, env: gym.Env, stack: GoalStack):
        super().__init__(env)
        self.stack = stack
        self.observation_space = gym.spaces.Box(0, 255, stack.shape, np.uint8)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return self.stack(observation)
