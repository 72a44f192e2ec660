"""Episode logs: MCAP writer, numpy reader and Rerun replay (see docs/records.md).

Takes numpy arrays and plain values only; never imports the simulator or the learner.
"""

from homing.records.errors import RecordError
from homing.records.meta import EpisodeMeta, RunMeta, canonical_json, params_hash
from homing.records.reader import (
    Episode,
    EpisodeRef,
    find_episode,
    iter_episodes,
    list_episodes,
    read_episode,
    read_meta,
    trials,
)
from homing.records.schema import ACTIONS, REWARD_PARTS
from homing.records.writer import (
    EpisodeWriter,
    RunRecorder,
    StepRecord,
    episode_path,
)

__all__ = [
    "ACTIONS",
    "REWARD_PARTS",
    "Episode",
    "EpisodeMeta",
    "EpisodeRef",
    "EpisodeWriter",
    "RecordError",
    "RunMeta",
    "RunRecorder",
    "StepRecord",
    "canonical_json",
    "episode_path",
    "find_episode",
    "iter_episodes",
    "list_episodes",
    "params_hash",
    "read_episode",
    "read_meta",
    "trials",
]
