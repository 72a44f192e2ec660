"""The ablation's short trials keep the train stage's schedules in absolute episodes."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from homing.experiment.config import Variant, as_dict, named_variant, same_schedules
from homing.learner.schedules import boyan_alpha, epsilon_at

PARAMS = yaml.safe_load((Path(__file__).parents[1] / "params.yaml").read_text())


@pytest.mark.parametrize("episodes", [40, 150])
def test_a_short_run_has_the_reference_runs_alpha_and_epsilon_episode_by_episode(episodes):
    ours = named_variant(PARAMS, "ours")
    reference = PARAMS["train"]["episodes"]
    # Validated again from its dict, as a worker process rebuilds it.
    short = Variant.model_validate(as_dict(same_schedules(ours, episodes, reference))).agent
    a = ours.agent

    def eps(c, n: int, ep: int) -> float:
        return epsilon_at(
            ep, c.epsilon0, c.epsilon_min, n, c.epsilon_decay_fraction, c.epsilon_schedule
        )

    for ep in range(1, episodes + 1):
        assert eps(short, episodes, ep) == pytest.approx(eps(a, reference, ep), rel=1e-12)
        assert boyan_alpha(ep, short.alpha0, short.n0, episodes) == pytest.approx(
            boyan_alpha(ep, a.alpha0, a.n0, reference), rel=1e-12
        )
    if episodes < a.epsilon_decay_fraction * reference:  # the short run ends with ε still falling
        assert eps(short, episodes, episodes) > 1.5 * a.epsilon_min
