"""Training (section V): trials of Sarsa(λ) episodes from the training start, every step logged.

Reads top to bottom like a CleanRL script, but is importable: ``run_trial`` is one trial's
loop; ``run_trials`` runs several in worker processes with progress bars. After every episode
a trial saves a checkpoint (learner, σ statistics, metrics so far), so a killed run resumes
from its last finished episode and ends exactly as an uninterrupted run would.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import shutil
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
from pydantic import Field

from homing.errors import ENVIRONMENT, HomingError, Interrupted, write_failure
from homing.experiment import keep
from homing.experiment.config import ExecutorParams, LogParams, Variant
from homing.experiment.keep import SelectParams
from homing.experiment.parallel import JobFailed, run_parallel
from homing.experiment.spec import RunSpec
from homing.files import (
    DamagedFile,
    FileModel,
    atomic_write,
    damaged,
    read_json,
    read_npz,
    read_text,
    write_json,
)
from homing.records.meta import params_hash, seal, seal_holds

if TYPE_CHECKING:
    from homing.experiment.inputs import Inputs

CHECKPOINT = "checkpoint.npz"
EPISODES_TSV = "episodes.tsv"


@dataclass(frozen=True, kw_only=True)
class TrialSpec(RunSpec):
    """One trial: logs/trial_KK/*.mcap and trials/trial_KK/{checkpoint.npz,episodes.tsv}."""

    seed: int
    episodes: int
    near: tuple[float, float]
    """The termination region (calibrate's near radius, heading): no start is drawn inside."""
    stage: str = "train"
    """The DVC stage that runs the trial: the one to re-run to resume it."""
    select: SelectParams | None = None
    """Which θ the trial keeps (None: its last)."""

    @property
    def validates(self) -> bool:
        return self.select is not None and self.select.rule == "validation"


@dataclass(frozen=True)
class Budget:
    """Trials × episodes × steps of one configuration's run."""

    seeds: list[int]
    episodes: int
    max_episode_steps: int


def prepare_trials(
    inputs: Inputs,
    variant: Variant,
    budget: Budget,
    out: Path,
    log: LogParams,
    *,
    stage: str,
    select: SelectParams | None = None,
    **record: Any,
) -> tuple[list[TrialSpec], bool]:
    """One TrialSpec per seed of ``budget``, and whether ``out`` holds this run already.

    ``record`` names the stage's sections that shape the result; with the inputs they make
    the run's fingerprint: a run directory with another fingerprint is emptied, one with the
    same is resumed from its checkpoints."""
    recorded = inputs.recorded(variant, **record)
    resumed = prepare_run_dir(out, params_hash(recorded), stage)
    fields = inputs.run_fields(variant, out, recorded, log, budget.max_episode_steps)
    near = inputs.thresholds["near"]
    specs = [
        TrialSpec(
            trial=k,
            seed=seed,
            episodes=budget.episodes,
            near=(near["radius_m"], near["heading_deg"]),
            stage=stage,
            select=select,
            **fields,
        )
        for k, seed in enumerate(budget.seeds)
    ]
    return specs, resumed


def trial_dir(out: str | Path, trial: int) -> Path:
    return Path(out) / "trials" / f"trial_{trial:02d}"


def logs_dir(out: str | Path, trial: int) -> Path:
    return Path(out) / "logs" / f"trial_{trial:02d}"


def tsv_text(rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO(newline="")
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0]), delimiter="\t")
        w.writeheader()
        w.writerows(rows)
    return buf.getvalue()


def write_tsv(path: Path, rows: list[dict[str, Any]]) -> None:
    """Rows as a TSV with a header, written atomically."""
    with atomic_write(path, "w", newline="") as f:
        f.write(tsv_text(rows))


def read_tsv(
    path: Path, stage: str = "train", numeric: tuple[str, ...] | None = ()
) -> list[dict[str, Any]]:
    """Rows of a TSV that ``write_tsv`` wrote: numbers as int or float, True/False as bool,
    anything else as text. Every row must have the header's fields, and the ``numeric``
    columns (None: all) numbers or booleans: else one line naming the file and the stage that
    writes it."""
    text = read_text(path, stage)
    try:
        lines = list(csv.reader(io.StringIO(text, newline=""), delimiter="\t"))
    except csv.Error as err:
        raise damaged(path, f"not a TSV ({err})", stage) from None
    if not lines or not lines[0] or len(set(lines[0])) != len(lines[0]):
        raise damaged(path, "no header of distinct column names", stage)
    header, body = lines[0], lines[1:]
    numeric = tuple(header) if numeric is None else numeric
    missing = [c for c in numeric if c not in header]
    if missing:
        raise damaged(path, f"no column {missing[0]!r}", stage)
    rows = []
    for n, fields in enumerate(body, start=2):
        if len(fields) != len(header):
            what = f"line {n} has {len(fields)} fields, the header {len(header)}"
            raise damaged(path, what, stage)
        row = {k: _value(v) for k, v in zip(header, fields, strict=True)}
        wrong = [c for c in numeric if not isinstance(row[c], (int, float))]
        if wrong:
            raise damaged(path, f"line {n}: {wrong[0]} is {row[wrong[0]]!r}, not a number", stage)
        rows.append(row)
    return rows


def _value(v: str) -> Any:
    if v in ("True", "False"):
        return v == "True"
    for kind in (int, float):
        try:
            return kind(v)
        except ValueError:
            pass
    return v


def save_checkpoint(
    path: Path,
    agent,
    vision,
    rows: list[dict],
    next_episode: int,
    kept: dict[str, np.ndarray] | None = None,
) -> None:
    """The trial's whole state after ``next_episode`` episodes, written atomically: a kill or
    a full disk leaves the previous checkpoint, never half of one. ``kept``: the arrays of the
    policy it keeps (homing/experiment/keep.py), under keys of ``keep.PREFIX``."""
    state = {f"agent/{k}": v for k, v in agent.state_dict().items()}
    state.update({f"vision/{k}": v for k, v in vision.state_dict().items()})
    state.update(kept or {})
    state["next_episode"] = np.array(next_episode)
    state["rows"] = np.array(json.dumps(rows))
    with atomic_write(path, "wb") as f:
        np.savez(f, **state)


_CHECKPOINT_KEYS = ("next_episode", "rows", "agent/theta", "agent/meta", "vision/stored_hist")


def _restart(path: Path, stage: str) -> str:
    """How to train again a trial whose checkpoint cannot be used (``path``: the checkpoint)."""
    tdir = path.parent
    logs = tdir.parents[1] / "logs" / tdir.name  # out/trials/trial_KK -> out/logs/trial_KK
    return (
        f"delete {tdir} and {logs} to train that trial again (the others resume), "
        f"then run `dvc repro {stage}`"
    )


def read_checkpoint(path: Path, stage: str = "train") -> dict[str, np.ndarray]:
    """A checkpoint's arrays, every byte checked (ZIP CRCs) and its layout too."""
    fix = _restart(path, stage)
    state = read_npz(path, stage, fix=fix)

    def bad(what: str) -> DamagedFile:
        return damaged(path, f"not a checkpoint ({what})", stage, fix=fix)

    missing = [k for k in _CHECKPOINT_KEYS if k not in state]
    if missing:
        raise bad(f"no {missing[0]}")
    other = [
        k
        for k in state
        if k not in _CHECKPOINT_KEYS[:2] and k.split("/")[0] not in ("agent", "vision", "select")
    ]
    if other:
        raise bad(f"unexpected {other[0]}")
    n, rows = state["next_episode"], state["rows"]
    if n.shape != () or n.dtype.kind not in "iu" or int(n) < 1:
        raise bad(f"next_episode {n!r}")
    if rows.shape != () or rows.dtype.kind != "U":
        raise bad("rows not text")
    try:
        parsed = json.loads(str(rows))
    except (ValueError, RecursionError):
        raise bad("rows not JSON") from None
    first = 1  # the learner counts episodes from 1 (eq. 14)
    if (
        not isinstance(parsed, list)
        or len(parsed) != int(n)
        or any(
            not isinstance(r, dict) or r.get("episode") != first + i for i, r in enumerate(parsed)
        )
    ):
        raise bad(f"rows do not hold episodes 0-{int(n) - 1}")
    return state


def episodes_done(path: Path, stage: str = "train") -> int:
    """Episodes a checkpoint holds (0 if there is none): where a resumed trial starts."""
    if not path.exists():
        return 0
    return int(read_checkpoint(path, stage)["next_episode"])


def load_checkpoint(path: Path, agent, vision, stage: str = "train") -> tuple[list[dict], int]:
    """Restore ``agent`` and ``vision`` from a checkpoint; returns (metrics rows, next episode)."""
    return _restore(read_checkpoint(path, stage), path, agent, vision, stage)


def _restore(
    state: dict[str, np.ndarray], path: Path, agent, vision, stage: str
) -> tuple[list[dict], int]:
    """``load_checkpoint`` of a checkpoint's arrays already read (``path`` names it in errors)."""
    try:
        agent.load_state_dict({k[6:]: v for k, v in state.items() if k.startswith("agent/")})
        vision.load_state_dict({k[7:]: v for k, v in state.items() if k.startswith("vision/")})
    except (ValueError, KeyError, TypeError, AttributeError) as err:
        what = " ".join(str(err).split())[:160]
        raise damaged(
            path,
            f"does not fit this trial ({type(err).__name__}: {what})",
            stage,
            fix=_restart(path, stage),
        ) from None
    return json.loads(str(state["rows"])), int(state["next_episode"])


def kept_arrays(state: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A checkpoint's arrays of the kept policy (``keep.PREFIX`` keys; none: its last θ)."""
    return {k: v for k, v in state.items() if k.startswith(keep.PREFIX)}


def load_policy(path: Path, agent, vision, stage: str = "train") -> int:
    """Restore a trained trial for evaluation: its learner and σ, with Q the policy it kept.
    Returns the episode after which that Q stood."""
    state = read_checkpoint(path, stage)
    _, done = _restore(state, path, agent, vision, stage)
    kept = kept_arrays(state)
    if keep.KEPT not in kept:
        return done
    episode = int(kept[keep.KEPT])
    try:
        agent.set_q_weights(kept[keep.key(episode)])
    except (KeyError, ValueError) as err:
        fix = _restart(path, stage)
        raise damaged(path, f"its kept policy is unusable ({err})", stage, fix=fix) from None
    return episode


def _check_logs(spec: TrialSpec, start: int) -> None:
    """A trial resumes only if its logs are the checkpoint's: episodes 0..start-1 finished,
    none after ``start`` (the one a kill may have finished before its checkpoint)."""
    logs = logs_dir(spec.out, spec.trial)
    numbers = (p.stem.removeprefix("episode_") for p in logs.glob("episode_*.mcap"))
    found = {int(n) for n in numbers if n.isdigit()}
    ckpt = trial_dir(spec.out, spec.trial) / CHECKPOINT
    fix = _restart(ckpt, spec.stage)
    missing = sorted(set(range(start)) - found)
    if missing:
        held = f"{ckpt} holds episodes 0-{start - 1}"
        raise HomingError(f"{logs}: no log of episode {missing[0]}, though {held}; {fix}")
    ahead = sorted(e for e in found if e > start)
    if ahead:
        held = f"holds episodes 0-{start - 1}" if start else "is missing"
        raise HomingError(f"{logs}: a log of episode {ahead[0]}, but {ckpt} {held}; {fix}")


@contextlib.contextmanager
def _what_was_writing() -> Iterator[None]:
    """A full disk, a read-only output: an Interrupted saying so (the stage adds what it kept)."""
    try:
        yield
    except OSError as err:
        if err.errno not in ENVIRONMENT:
            raise
        raise write_failure(err) from None


def episode_row(
    trial: int,
    stats,
    sigma: dict,
    first: np.ndarray,
    last: np.ndarray,
    path: float,
    home: float,
    from_training_start: bool,
) -> dict:
    """One line of per-episode metrics (Fig. 5, Fig. 6 a–c), with ground-truth outcome."""
    s = stats.as_dict()
    row = {
        "trial": trial,
        "episode": stats.episode,
        "from_training_start": int(from_training_start),
        "start_x": float(first[0]),
        "start_y": float(first[1]),
        "steps": stats.steps,
        "return": stats.episode_return,
        "reached_home": int(stats.terminated),
        "epsilon": stats.epsilon,
        "alpha": stats.alpha,
        "explore_share": stats.exploratory_actions / max(stats.actions_chosen, 1),
        "mean_abs_delta": stats.mean_abs_delta,
        "path_length": path,
        "final_distance_to_view": home,
        "final_x": float(last[0]),
        "final_y": float(last[1]),
    }
    row.update({k: v for k, v in s.items() if k.startswith("theta")})
    row.update(sigma)
    return row


@_what_was_writing()  # a full disk, a read-only output: an Interrupted naming the file
def run_trial(
    spec: TrialSpec, progress: Callable[[str, int, int, int], None] | None = None
) -> list[dict]:
    """Train one trial (resuming from its checkpoint if there is one); returns its metrics rows."""
    # Imports here: worker processes import SAPIEN only after their environment is set.
    from homing.experiment.starts import StartSampler
    from homing.experiment.task import step_record
    from homing.records import RunMeta, RunRecorder, episode_path

    # ---- set-up: world, stored views, vision, reward, learner --------------------------
    x = spec.experiment(spec.episodes, spec.seed, learn_sigma=True)
    world, views, vision, agent, env = x.world, x.views, x.vision, x.agent, x.env
    run_meta = RunMeta(
        params=spec.params,
        seed=spec.seed,
        arena=x.arena,
        actions=world.actions.names,
        step_period=world.actions.control_period,
    )
    logs = Path(spec.out) / "logs"
    # fsync: a finished log is on disk before the checkpoint that counts it.
    log_options = {**spec.log.model_dump(), "fsync": True}
    fixed_recorder = RunRecorder(logs, run_meta, **log_options)
    starts = StartSampler(spec.variant.starts, world, views, spec.near, spec.seed)

    # ---- resume from the last finished episode -----------------------------------------
    tdir = trial_dir(spec.out, spec.trial)
    rows: list[dict] = []
    start = 0
    kept: dict[str, np.ndarray] = {}  # the candidates for the kept policy so far
    if (tdir / CHECKPOINT).exists():  # a damaged one stops the trial: never a silent restart
        state = read_checkpoint(tdir / CHECKPOINT, spec.stage)
        rows, start = _restore(state, tdir / CHECKPOINT, agent, vision, spec.stage)
        kept = kept_arrays(state)
    candidates = keep.candidates(spec.episodes, spec.select) if spec.select else []
    _check_logs(spec, start)
    tdir.mkdir(parents=True, exist_ok=True)
    for stale in [*logs_dir(spec.out, spec.trial).glob("*.part"), *tdir.glob("*.tmp")]:
        stale.unlink()  # the episode a kill interrupted is run again
    _rewrite_tsv(tdir / EPISODES_TSV, rows)  # killed between the checkpoint and the TSV

    # ---- the Sarsa(λ) loop of Fig. 3 -----------------------------------------------------
    for episode in range(start, spec.episodes):
        # Gymnasium's contract: seed once, at the first reset (the start is fixed, so a
        # resumed trial's first reset draws nothing the uninterrupted one would not).
        pose = starts.pose(episode, agent.arrivals)
        fixed = pose == starts.fixed
        if not fixed:  # the episode's log draws its own start on the map
            arena = {**x.arena, "start": dict(zip(("x", "y", "yaw"), pose, strict=True))}
            recorder = RunRecorder(logs, replace(run_meta, arena=arena), **log_options)
        else:
            recorder = fixed_recorder
        seed = spec.seed if episode == start else None
        obs, info = env.reset(seed=seed, options={"pose": pose})
        m = info["measures"]
        out = agent.begin_episode(m.phi)
        alpha, epsilon = agent.alpha, agent.epsilon
        poses = [info["pose"]]
        path = episode_path(logs, spec.trial, episode)
        if path.exists():  # finished before a kill, but its checkpoint was not written
            path.unlink()
        with recorder.episode(spec.trial, episode) as log:
            t = 0
            while True:
                t += 1
                q, action, exploratory = out.q_values, out.action, out.exploratory
                obs, r, terminated, truncated, info = env.step(action)
                truncated = truncated and not terminated  # home on the last step is home
                m = info["measures"]
                out = agent.step(r, m.phi, terminated)  # CRUCIAL: learns, then picks a_{t+1}
                poses.append(info["pose"])
                choice = dict(action=action, q=q, exploratory=exploratory, epsilon=epsilon)
                log.write_step(
                    step_record(t, obs, info, terminated, truncated, alpha=alpha, **choice)
                )
                if progress and t % 50 == 0:
                    progress("step", spec.trial, episode, t)
                if terminated or truncated:
                    break
        stats = agent.end_episode()
        xy = np.asarray(poses)
        length = float(np.hypot(*np.diff(xy[:, :2], axis=0).T).sum())
        last = xy[-1]
        d = min(math.hypot(last[0] - v.x, last[1] - v.y) for v in views)
        sigma = vision.sigma_stats()
        rows.append(episode_row(spec.trial, stats, sigma, xy[0], last, length, d, fixed))
        # The table first: a kill between the two repeats this episode from the checkpoint
        # before it, and both files agree again; the other order left the table a row short.
        write_tsv(tdir / EPISODES_TSV, rows)
        if episode + 1 in candidates:
            kept[keep.key(episode + 1)] = agent.q_weights()
        save_checkpoint(tdir / CHECKPOINT, agent, vision, rows, episode + 1, kept)
        if progress:
            progress("episode", spec.trial, episode, stats.steps)
    env.close()
    if spec.validates and not keep.validated(kept, spec.select):
        kept = keep.unvalidated(kept) | _validate(spec, kept, progress)
        save_checkpoint(tdir / CHECKPOINT, agent, vision, rows, spec.episodes, kept)
    return rows


def _validate(
    spec: TrialSpec, kept: dict[str, np.ndarray], progress: Callable | None
) -> dict[str, np.ndarray]:
    """The kept policy's arrays: each candidate's greedy policy from the validation starts in a
    frozen copy of the trained trial (its final checkpoint: centring and σ as they ended)."""
    from homing.experiment.starts import StartSampler

    assert spec.select is not None
    p = spec.select
    x = spec.experiment(spec.episodes, 0, learn_sigma=False)
    load_checkpoint(trial_dir(spec.out, spec.trial) / CHECKPOINT, x.agent, x.vision, spec.stage)
    sampler = StartSampler(spec.variant.starts, x.world, x.views, spec.near, spec.seed)
    starts = sampler.validation_poses(p.starts, p.seed)
    weights = {e: kept[keep.key(e)] for e in keep.candidates(spec.episodes, p)}
    total = len(weights) * len(starts)

    def report(done: int) -> None:
        if progress:
            progress("validate", spec.trial, done, total)

    v = keep.validate(x, weights, starts, x.views, spec.near, p.rank, report)
    x.env.close()
    arrays = {
        keep.KEPT: np.array(v.kept),
        keep.SUCCESSES: np.array(sorted(v.successes.items()), dtype=np.int64),
        keep.STEPS: np.array(sorted(v.steps.items()), dtype=np.int64),
        keep.RUNS: np.array(sorted(v.runs.items()), dtype=np.int64),
    }
    if p.rank != "arrivals":  # a checkpoint without it was ranked by arrivals
        arrays[keep.RANK] = np.array(p.rank)
    return arrays


# ---- running several trials ------------------------------------------------------------


class RunStamp(FileModel):
    """The schema of a run directory's ``run.json``: the fingerprint and its own CRC, so a
    damaged stamp is never taken for another run's (whose directory would be emptied)."""

    fingerprint: Annotated[str, Field(pattern="^[0-9a-f]{64}$")]
    crc32: Annotated[str, Field(pattern="^[0-9a-f]{8}$")] | None = None
    """Absent in stamps written before it was added; those are read as they are."""


def read_stamp(stamp: Path, stage: str = "train") -> str | None:
    """The fingerprint in a run directory's ``run.json`` (None if there is none)."""
    if not stamp.exists():
        return None
    fix = f"delete {stamp.parent} to start the run over, then run `dvc repro {stage}`"
    recorded = read_json(stamp, stage, RunStamp, fix=fix)
    if not seal_holds(recorded, required=False):
        raise damaged(stamp, "damaged (its CRC does not match)", stage, fix)
    return recorded["fingerprint"]


def prepare_run_dir(out: Path, fingerprint: str, stage: str = "train") -> bool:
    """Keep ``out`` if it holds a run with the same fingerprint (resume), else empty it.

    Returns True when resuming. The fingerprint covers everything that shapes the result. A
    damaged ``run.json`` stops the stage: it cannot tell whose episodes ``out`` holds, and
    emptying ``out`` on a guess could lose them."""
    stamp = out / "run.json"
    if read_stamp(stamp, stage) == fingerprint:
        return True
    with _what_was_writing():
        if out.exists():
            shutil.rmtree(out)
        out.mkdir(parents=True)
        write_json(stamp, seal({"fingerprint": fingerprint}))
    return False


def remove_stale_runs(root: Path, keep: list[str]) -> list[Path]:
    """Delete the run directories under ``root`` not named in ``keep`` (a renamed or dropped
    variant); returns them. A persisted output then holds only what its stage writes now."""
    if not root.is_dir():
        return []
    stale = [d for d in sorted(root.iterdir()) if d.is_dir() and d.name not in keep]
    for d in stale:
        shutil.rmtree(d)
    return stale


def _episodes(n: int) -> str:
    return "none" if n == 0 else "episode 0" if n == 1 else f"episodes 0-{n - 1}"


def kept(specs: list[TrialSpec]) -> str:
    """What a stopped stage keeps: each trial's finished episodes and their checkpoint."""
    runs: dict[Path, list[str]] = {}
    for s in specs:
        n = episodes_done(trial_dir(s.out, s.trial) / CHECKPOINT, s.stage)
        runs.setdefault(Path(s.out), []).append(f"trial {s.trial} {_episodes(n)}")
    where = "; ".join(f"{out}: {', '.join(trials)}" for out, trials in runs.items())
    return f"the finished episodes and the checkpoint after the last are kept ({where})"


@contextlib.contextmanager
def _stop_on_signals() -> Iterator[None]:
    """SIGTERM and SIGINT (Ctrl-C) stop the trials cleanly: worker processes get SIGTERM (their
    logs are closed as incomplete) and an Interrupted is raised here."""
    import multiprocessing
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, _frame: object) -> None:
        for sig in (signal.SIGTERM, signal.SIGINT):  # once: a second signal waits for the first
            signal.signal(sig, signal.SIG_IGN)
        for p in multiprocessing.active_children():
            p.terminate()
        raise Interrupted(f"stopped by {signal.Signals(signum).name}")

    old = {sig: signal.signal(sig, stop) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


def finished_rows(spec: TrialSpec) -> list[dict] | None:
    """A finished trial's metrics rows, from its checkpoint (its logs checked, its TSV
    rewritten if a kill came between the two); None if it has episodes to go."""
    tdir = trial_dir(spec.out, spec.trial)
    if episodes_done(tdir / CHECKPOINT, spec.stage) < spec.episodes:
        return None
    state = read_checkpoint(tdir / CHECKPOINT, spec.stage)
    if spec.validates and not keep.validated(state, spec.select):
        return None  # trained, not yet validated (or under another rank): the job validates it
    rows = json.loads(str(state["rows"]))
    _check_logs(spec, spec.episodes)
    with _what_was_writing():
        _rewrite_tsv(tdir / EPISODES_TSV, rows)
    return rows


def _rewrite_tsv(tsv: Path, rows: list[dict]) -> None:
    if rows and (not tsv.exists() or tsv.read_bytes() != tsv_text(rows).encode()):
        write_tsv(tsv, rows)


def train_trials(
    specs: list[TrialSpec], workers: int, desc: str, executor: ExecutorParams | None = None
) -> list[list[dict]]:
    """Run trials in ``workers`` processes (in this process if 1) or on Ray, with progress
    bars; each trial's metrics rows, in the order of ``specs``. Finished trials are read, not run.

    A trial that cannot go on (a signal, a full disk, a read-only output, a dead worker) stops
    them all with one line: what happened, what is kept, how to resume."""
    rows = [finished_rows(s) for s in specs]
    todo = [s for s, r in zip(specs, rows, strict=True) if r is None]
    total = sum(s.episodes for s in todo)
    done = sum(episodes_done(trial_dir(s.out, s.trial) / CHECKPOINT, s.stage) for s in todo)
    stage = specs[0].stage if specs else "train"
    try:
        with _stop_on_signals():
            trained = iter(
                run_parallel(run_trial, todo, workers, desc, total, done, executor) if todo else []
            )
    except Interrupted as err:
        first = f"{err.fix} and " if err.fix else ""
        raise HomingError(
            f"{err.what}: {kept(specs)}; {first}run `dvc repro {stage}` to resume"
        ) from None
    except JobFailed as err:
        s = todo[err.index]
        raise HomingError(
            f"trial {s.trial} of {s.out} stopped: {err.what}: {kept(specs)}; "
            f"run `dvc repro {stage}` to resume"
        ) from None
    return [r if r is not None else next(trained) for r in rows]


@contextlib.contextmanager
def writing_results(stage: str) -> Iterator[None]:
    """A stage's last writes, after every trial finished: a full disk or a read-only output
    there says that the trials are kept and a re-run only writes the results."""
    try:
        with _what_was_writing():
            yield
    except Interrupted as err:
        raise HomingError(
            f"{err.what}: every trial is finished and kept; {err.fix} and run "
            f"`dvc repro {stage}` (it trains no further, it writes the results)"
        ) from None


def run_trials(
    specs: list[TrialSpec],
    workers: int,
    desc: str = "train",
    executor: ExecutorParams | None = None,
) -> dict[int, list[dict]]:
    """``train_trials`` keyed by trial number (the specs of one run directory)."""
    results = train_trials(specs, workers, desc, executor)
    return {s.trial: r for s, r in zip(specs, results, strict=True)}


# ---- the train stage ------------------------------------------------------------------

CURVE_COLUMNS = ("steps", "return", "epsilon", "alpha", "explore_share", "reached_home")


@dataclass(frozen=True)
class TrainResult:
    metrics: dict[str, Any]
    """data/metrics/train.json: headline numbers per trial and over trials."""
    curves: list[dict[str, Any]]
    """data/plots/train.tsv: per episode, each column's mean and spread over trials."""
    resumed: bool


def train(inputs: Inputs, out: Path) -> TrainResult:
    """Section V: ``train.config`` trained for ``train.seeds`` × ``train.episodes`` into ``out``,
    resuming a run of the same fingerprint; its headline numbers against the planner."""
    from homing.experiment import summary
    from homing.sim.planner import shortest_path

    p = inputs.params.train
    variant = inputs.params.trained()
    budget = Budget(p.seeds, p.episodes, p.max_episode_steps)
    # Not `workers`: how many processes run the trials is not part of the run (same bytes);
    # nor `select` while a trial keeps its last θ, as every run did before it existed, nor
    # its rank, which trains nothing (a finished trial is validated again under a new one).
    exclude = {"workers": True, "select": True if p.select.rule == "last" else {"rank"}}
    record = p.model_dump(exclude=exclude)
    specs, resumed = prepare_trials(
        inputs, variant, budget, out, p.log, stage="train", select=p.select, train=record
    )
    per_trial = run_trials(specs, p.workers, f"train[{p.config}]", inputs.params.executor)

    world, near = inputs.params.world, inputs.thresholds["near"]
    start, views = (world.start.x, world.start.y, world.start.yaw), inputs.view_poses(variant)
    best = shortest_path(world, start, views)
    fewest = shortest_path(world, start, views, near["radius_m"], near["heading_deg"])
    metrics = summary.run_summary(per_trial, best.steps, fewest.steps)
    metrics["config"] = p.config
    return TrainResult(metrics, summary.curves(per_trial, CURVE_COLUMNS), resumed)
