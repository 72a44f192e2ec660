"""Deep-RL baselines (Stable-Baselines3): PPO on the camera image with the stored views as
the goal (CnnPolicy), and PPO and DQN on our RBF features φ (MlpPolicy).

Each trains on the env our learner trains on (same reward, termination, step limit and
starts, ``gym_wrappers``) for a budget of env steps, saving the model at a few evenly spaced
step counts so that held-out success can be drawn against env steps. ``load_policy`` turns a
saved model into a policy with ``reset()`` / ``act(obs, info)``, greedy
(``predict(deterministic=True)``). Same spec, same seed: the same files, byte for byte.

Layout of a run directory::

    deep.json                 kind, downsample, the saved step counts
    model_<steps>.zip         SB3's save at that many env steps (``save_model``)
    vision_<steps>.npz        σ statistics then (features kinds: φ depends on them)

Saves are at 0 env steps (untrained) and ``saves`` evenly spaced counts up to the budget.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from homing.baselines.deep_config import DQNConfig, Kind, PPOConfig
from homing.experiment.spec import RunSpec
from homing.files import atomic_write

if TYPE_CHECKING:
    import gymnasium as gym

    from homing.vision import HomingVision

__all__ = ["DQNConfig", "DeepSpec", "Kind", "PPOConfig", "load_policy", "train"]
MANIFEST = "deep.json"


@dataclass(frozen=True, kw_only=True)
class DeepSpec(RunSpec):
    """One deep baseline's training run into ``out`` (pickles, like a TrialSpec)."""

    kind: Kind
    algo: PPOConfig | DQNConfig
    """PPOConfig for the ppo kinds, DQNConfig for dqn_mlp."""
    seed: int
    budget: int
    """Env steps of training."""
    saves: int
    """Models saved at budget × k / saves, k = 0..saves (untrained first, final last);
    1 <= saves <= budget, and ``algo`` the kind's config: ``DeepParams`` checks both."""
    near: tuple[float, float]
    """The termination region (calibrate's near radius, heading): no start is drawn inside."""
    downsample: int = 1
    """ppo_cnn: images shrunk by this factor per side (``gym_wrappers.GoalStack``)."""


def save_steps(budget: int, saves: int) -> list[int]:
    """The env-step counts a run saves its model at: 0 (untrained, where a sample-efficiency
    curve begins), then ``saves`` evenly spaced, the budget last."""
    return [budget * k // saves for k in range(saves + 1)]


def model_path(out: Path, steps: int) -> Path:
    return Path(out) / f"model_{steps:08d}.zip"


def vision_path(out: Path, steps: int) -> Path:
    return Path(out) / f"vision_{steps:08d}.npz"


def stored_images(spec: RunSpec) -> list[np.ndarray]:
    """The stored views' images the spec's variant compares with."""
    from homing.experiment.build import used_views
    from homing.sim import snapshots as snaps

    images, _ = snaps.load(spec.snapshots)
    return used_views(spec.variant, images)


def make_training_env(spec: DeepSpec) -> tuple[gym.Env, HomingVision]:
    """The env SB3 trains on, and the vision whose σ the features depend on."""
    from homing.baselines.gym_wrappers import (
        FeaturesObs,
        GoalStack,
        PixelsGoalObs,
        TrainingStarts,
    )
    from homing.experiment.starts import StartSampler

    # learn_sigma: σ (eq. 19) grows with every view, as in our learner's trials.
    x = spec.experiment(1, spec.seed, learn_sigma=True)
    starts = StartSampler(spec.variant.starts, x.world, x.views, spec.near, spec.seed)
    env: gym.Env = TrainingStarts(x.env, starts)
    if spec.kind == "ppo_cnn":
        env = PixelsGoalObs(env, GoalStack(stored_images(spec), spec.downsample))
    else:
        env = FeaturesObs(env, x.vision.n_features)
    return env, x.vision


VOLATILE = ("start_time", "ep_info_buffer", "ep_success_buffer")
"""What SB3 saves that no seed decides (wall-clock times, and episode records holding them)
and that acting does not read."""


def save_model(model, path: Path) -> None:
    """``model.save`` keeping only what the seed decides, so the same spec and seed give the
    same file on any machine: no wall-clock times, no generator state drawn from entropy, none
    of the reprs (memory addresses) SB3 writes beside each pickled object, no
    ``system_info.txt`` (the machine), and every member dated 1980-01-01 as the tensors'
    members already are."""
    import copy
    import zipfile

    # The observation space as built: gymnasium seeds a space's generator from entropy when
    # something first reads it (acting never samples it) and caches its repr; both were saved.
    live = model.observation_space
    space = copy.deepcopy(live)
    space._np_random = None
    for cached in ("low_repr", "high_repr"):
        if hasattr(space, cached):
            setattr(space, cached, None)
    model.observation_space = space
    try:
        model.save(path, exclude=list(VOLATILE))
    finally:
        model.observation_space = live
    with zipfile.ZipFile(path) as z:
        members = {n: z.read(n) for n in z.namelist() if n != "system_info.txt"}
    data = json.loads(members["data"])
    for key, value in data.items():
        if isinstance(value, dict) and ":serialized:" in value:  # the rest is repr
            data[key] = {k: value[k] for k in (":type:", ":serialized:") if k in value}
    members["data"] = json.dumps(data, indent=4).encode()
    with atomic_write(path, "wb") as f, zipfile.ZipFile(f, "w") as z:
        for name, content in members.items():
            z.writestr(zipfile.ZipInfo(name), content)


def seed_everything(seed: int) -> None:
    """One CPU thread and every generator seeded: a run's bytes follow from its seed."""
    import torch
    from stable_baselines3.common.utils import set_random_seed

    torch.set_num_threads(1)
    set_random_seed(seed)


def _model(spec: DeepSpec, env: gym.Env):
    from stable_baselines3 import DQN, PPO

    common: dict[str, Any] = dict(seed=spec.seed, device="cpu", verbose=0)
    if spec.kind == "dqn_mlp":
        return DQN("MlpPolicy", env, **spec.algo.model_dump(), **common)
    policy = "CnnPolicy" if spec.kind == "ppo_cnn" else "MlpPolicy"
    return PPO(policy, env, **spec.algo.model_dump(), **common)


def train(spec: DeepSpec) -> list[Path]:
    """Train ``spec.kind`` for ``spec.budget`` env steps into ``spec.out``; returns the saved
    models' paths, in step order (the last is the final model)."""
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import Logger

    seed_everything(spec.seed)
    out = Path(spec.out)
    out.mkdir(parents=True, exist_ok=True)
    env, vision = make_training_env(spec)
    model = _model(spec, env)
    # SB3's default logger makes a folder under the temporary directory on every learn, even
    # when it writes nothing; one without outputs makes none (no logger state is saved)
    model.set_logger(Logger(folder=None, output_formats=[]))
    due = save_steps(spec.budget, spec.saves)

    class SaveAt(BaseCallback):
        """Saves the model and σ the moment the env-step count reaches each of ``due``."""

        def _save_due(self) -> None:
            while due and self.num_timesteps >= due[0]:
                steps = due.pop(0)
                save_model(self.model, model_path(out, steps))
                np.savez(vision_path(out, steps), **vision.state_dict())

        def _on_training_start(self) -> None:
            self._save_due()  # step 0: the untrained model

        def _on_step(self) -> bool:
            self._save_due()
            return True

    model.learn(total_timesteps=spec.budget, callback=SaveAt(), progress_bar=False)
    env.close()
    steps = save_steps(spec.budget, spec.saves)
    manifest = {"kind": spec.kind, "downsample": spec.downsample, "steps": steps}
    (out / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n")
    return [model_path(out, s) for s in steps]


class DeepPolicy:
    """A trained SB3 model as a policy for ``run_episode``: greedy, no state between steps.

    Features kinds compute φ from the image with their own copy of the vision, its σ as
    saved with the model (the env's vision may hold another σ); ``ppo_cnn`` stacks the
    image with the stored views as in training."""

    def __init__(self, model, kind: Kind, encode):
        self.model, self.kind, self._encode = model, kind, encode
        model.policy.set_training_mode(False)

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray, info: dict) -> int:
        # The greedy action ``model.predict(deterministic=True)`` returns (same bits), without
        # predict's per-call checks and conversions: 0.1-0.4 ms less a step, 25-50 % of it
        # (docs/notebook.md, 2026-12-23: the deep baselines' greedy action).
        import torch

        with torch.no_grad():
            batch = torch.as_tensor(self._encode(obs, info)[None])
            return int(self.model.policy._predict(batch, deterministic=True))


def saved_steps(out: Path) -> list[int]:
    """The env-step counts ``out``'s run saved models at."""
    return list(json.loads((Path(out) / MANIFEST).read_text())["steps"])


def load_policy(
    out: Path,
    steps: int,
    vision: HomingVision,
    stored_views: list[np.ndarray],
    share: bool = False,
) -> DeepPolicy:
    """The policy saved in run directory ``out`` at ``steps`` env steps.

    ``vision`` and ``stored_views``: the evaluation experiment's (``Experiment.vision``,
    ``stored_images(spec)``). ``vision`` is copied, never changed, unless ``share``: then the
    saved σ is loaded into it and a features policy reads φ from ``info["measures"]``, which
    the env computed with it (one φ per step, not two; the JDM termination does not read σ)."""
    import copy

    from stable_baselines3 import DQN, PPO

    from homing.baselines.gym_wrappers import GoalStack

    seed_everything(0)  # predict draws nothing when deterministic; one thread as in training
    manifest = json.loads((Path(out) / MANIFEST).read_text())
    kind: Kind = manifest["kind"]
    cls = DQN if kind == "dqn_mlp" else PPO
    model = cls.load(model_path(out, steps), device="cpu")
    if kind == "ppo_cnn":
        stack = GoalStack(stored_views, manifest["downsample"])
        return DeepPolicy(model, kind, lambda obs, info: stack(obs))
    own = vision if share else copy.deepcopy(vision)
    with np.load(vision_path(out, steps)) as data:
        own.load_state_dict({k: data[k] for k in data.files})

    def features(image: np.ndarray, info: dict) -> np.ndarray:
        if share:
            return np.asarray(info["measures"].phi, dtype=np.float32)
        return own.observe(image, update_sigma=False).phi.astype(np.float32)

    return DeepPolicy(model, kind, features)
