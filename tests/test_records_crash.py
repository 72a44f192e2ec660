"""A writer process killed with SIGKILL mid-episode: finished episodes stay readable, the
unfinished one is a ``.part`` file that is refused plainly and read with recovery."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from homing.records import RecordError, list_episodes, read_episode

CHILD = textwrap.dedent(
    """
    import sys
    import time
    from homing.records import RunMeta, RunRecorder, synthetic

    steps = list(synthetic.steps(400, height=60, width=80))
    rec = RunRecorder(sys.argv[1], RunMeta(params={"crash": True}, seed=1))
    for episode in range(3):
        with rec.episode(0, episode) as w:
            for i, s in enumerate(steps):
                w.write_step(s)
                if episode == 2 and i == 300:
                    print("ready", flush=True)
                    time.sleep(60)  # killed here: steps 0..300 written, a chunk half full
    """
)

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL is POSIX")


@pytest.fixture(scope="module")
def killed_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("killed")
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(root)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "ready"
        child.send_signal(signal.SIGKILL)
    finally:
        child.wait(timeout=30)
    assert child.returncode == -signal.SIGKILL
    return root


def test_finished_episodes_are_intact(killed_run: Path) -> None:
    refs = list_episodes(killed_run)
    assert [(r.episode, r.finished) for r in refs] == [(0, True), (1, True), (2, False)]
    for ref in refs[:2]:
        ep = read_episode(ref.path)
        assert ep.meta.complete and len(ep) == 400 and ep.meta.steps == 400


def test_unfinished_episode_is_marked_and_recoverable(killed_run: Path) -> None:
    part = list_episodes(killed_run)[2].path
    assert part.name == "episode_0002.mcap.part"
    with pytest.raises(RecordError, match="torn MCAP file.*--recover"):
        read_episode(part)
    ep = read_episode(part, recover=True, images=True)
    assert ep.recovered and not ep.meta.complete
    assert (ep.meta.trial, ep.meta.episode, ep.meta.params) == (0, 2, {"crash": True})
    # Every complete chunk survives: only the open one (128 KiB, ~50 steps here) is lost.
    assert 200 <= len(ep) <= 301
    np.testing.assert_array_equal(ep.step, np.arange(len(ep)))
    assert ep.images is not None and ep.images.shape == (len(ep), 60, 80, 3)
