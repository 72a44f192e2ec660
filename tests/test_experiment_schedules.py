"""The study stage's set-up: schedules in absolute episodes, only current variants kept."""

from __future__ import annotations

import pytest

from homing.experiment.config import Variant, same_schedules
from homing.learner.schedules import boyan_alpha, epsilon_at


@pytest.mark.parametrize("episodes", [40, 150])
def test_a_short_run_has_the_reference_runs_alpha_and_epsilon_episode_by_episode(episodes, params):
    ours = params.variant("ours")
    reference = params.train.episodes
    # Validated again from its record, as a logged run would be read back.
    short = same_schedules(ours, episodes, reference)
    short = Variant.from_record(short.recorded(), short.features.recorded()).agent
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


def test_the_study_output_keeps_only_the_variants_it_runs(tmp_path):
    """A renamed variant's old trials must not linger in the persisted output."""
    from homing.experiment.train import remove_stale_runs

    for name in ("ours", "zero_init", "paper_init"):
        (tmp_path / name / "logs").mkdir(parents=True)
        (tmp_path / name / "run.json").write_text("{}")
    (tmp_path / "notes.txt").write_text("not a run")
    removed = remove_stale_runs(tmp_path, ["ours", "zero_init"])
    assert removed == [tmp_path / "paper_init"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt", "ours", "zero_init"]
    assert (tmp_path / "ours" / "run.json").exists()
    assert remove_stale_runs(tmp_path / "absent", ["ours"]) == []  # a first run has no output yet
