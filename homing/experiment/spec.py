"""What one trial or one evaluation needs, as plain data: specs cross process boundaries."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from homing.experiment.build import Experiment


@dataclass(frozen=True, kw_only=True)
class RunSpec:
    """The fields a training trial and an evaluation share."""

    trial: int
    out: str
    """Run directory; each kind of run lays out its logs below it."""
    world: dict
    variant: dict
    features: dict
    thresholds: dict
    snapshots: str
    params: dict
    """Recorded in every log's metadata."""
    log: dict
    """jpeg_quality and phi_dtype of the episode logs."""

    def experiment(
        self, episodes: int, seed: int, max_episode_steps: int | None, learn_sigma: bool
    ) -> Experiment:
        """World, stored views, vision, reward and learner built from the spec."""
        # Imported here: worker processes import SAPIEN only after their environment is set.
        from homing.experiment.build import build_experiment

        return build_experiment(
            self.world,
            self.variant,
            self.features,
            self.thresholds,
            self.snapshots,
            episodes,
            seed,
            max_episode_steps,
            learn_sigma,
        )
