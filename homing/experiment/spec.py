"""What one trial or one evaluation needs, as typed values: specs cross process boundaries
(they pickle) and every worker builds its experiment from one."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from homing.experiment.config import LogParams, Variant
from homing.sim.config import WorldConfig

if TYPE_CHECKING:
    from homing.experiment.build import Experiment


@dataclass(frozen=True, kw_only=True)
class RunSpec:
    """The fields a training trial and an evaluation share."""

    trial: int
    out: Path
    """Run directory; each kind of run lays out its logs below it."""
    world: WorldConfig
    """The world, its step limit already the stage's."""
    variant: Variant
    """The configuration, its features among it."""
    thresholds: tuple[float, float]
    """(ψ, ψ′) calibrated for the variant's termination rule and stored views."""
    snapshots: Path
    params: dict[str, Any]
    """What the run's results depend on: recorded in every log's metadata."""
    log: LogParams

    def experiment(self, episodes: int, seed: int, learn_sigma: bool) -> Experiment:
        """World, stored views, vision, reward and learner built from the spec."""
        # Imported here: worker processes import SAPIEN only after their environment is set.
        from homing.experiment.build import build_experiment

        return build_experiment(
            self.world,
            self.variant,
            self.thresholds,
            self.snapshots,
            episodes,
            seed,
            learn_sigma,
        )
