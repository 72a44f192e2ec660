"""Evaluation: a trained run's learners act, without learning, on the held-out yardstick.

Each trained learner acts greedily, then with the paper's final policy (ε-greedy + Gibbs at
the last training episode's ε), from the training start, from every held-out start of
``data/heldout/yardstick.json`` and in abduction episodes where the robot is displaced
mid-way (section VI); every step is logged. The greedy policy of ``evaluate.catchment_trials``
also runs every pose of the catchment grid (not logged: ``homing probe`` re-runs any one).

Success needs both: the JDM ended the episode, and the robot really is within
``heldout.success_radius`` / ``success_heading_deg`` of a stored-view pose; a JDM termination
anywhere else is a false termination. Path efficiency is SPL (Anderson et al. 2018):
SPL = mean_i S_i · ℓ_i / max(p_i, ℓ_i), with ℓ_i the planner's shortest path. Every figure over
trials carries a bootstrap interval over trials (``homing.experiment.stats``).

Any run directory can be measured (the train stage's, a study variant's, a paper-scale run
of the paper's configuration): a run describes itself through its logs' params record.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from homing.errors import HomingError
from homing.experiment.config import EvaluateParams, HeldoutParams, LogParams, Params, Variant
from homing.experiment.spec import RunSpec
from homing.experiment.stats import interval
from homing.sim.config import Pose2D

if TYPE_CHECKING:
    from homing.baselines.policy import Policy
    from homing.experiment.build import Experiment
    from homing.experiment.inputs import Inputs
    from homing.learner import SarsaLambda

POLICIES = ("greedy", "final")

CATCHMENT_CHUNK = 35
"""Catchment poses per worker job: small enough that the pool does not end on one core."""


# ---- a trained run, as its files describe it ----------------------------------------------


@dataclass(frozen=True)
class TrainedRun:
    """A directory of trained trials: trials/trial_KK/{checkpoint.npz, episodes.tsv} and
    logs/trial_KK/*.mcap (the train stage's layout, which the study shares)."""

    path: Path
    name: str
    """The configuration's name (``train.config`` as recorded), else the directory's."""
    variant: Variant
    thresholds: tuple[float, float]
    """(ψ, ψ′) the run was trained with."""
    trials: list[int]
    episodes: int
    """Episodes each trial trained (the learner's schedules are sized for them)."""
    fingerprint: str


def checkpoint_path(run: Path, trial: int) -> Path:
    from homing.experiment.train import CHECKPOINT, trial_dir

    return trial_dir(run, trial) / CHECKPOINT


def trained_run(path: Path, params: Params) -> TrainedRun:
    """Read a run directory; one HomingError naming what is wrong (missing, partly trained,
    another world than ``params``')."""
    from homing.experiment.build import thresholds_for
    from homing.experiment.train import read_checkpoint, read_stamp
    from homing.records import find_episode, read_meta

    trials_dir = path / "trials"
    found = sorted(
        int(d.name[6:])
        for d in (trials_dir.iterdir() if trials_dir.is_dir() else [])
        if d.name.startswith("trial_") and d.name[6:].isdigit()
    )
    if not found:
        raise HomingError(f"{path}: no trained trials (trials/trial_KK); run 'dvc repro train'")
    missing = [k for k in found if not checkpoint_path(path, k).is_file()]
    if missing:
        raise HomingError(f"{checkpoint_path(path, missing[0])}: missing; finish training first")
    try:
        meta = read_meta(find_episode(path / "logs", found[0], 0).path)
    except HomingError as err:
        raise HomingError(f"{path}: no readable episode log of trial {found[0]} ({err})") from None
    recorded = meta.params
    if "variant" not in recorded:
        raise HomingError(f"{meta.path}: its params record names no configuration")
    # A run recorded before the starts section trained every episode from the training start.
    fixed = {**params.starts.model_dump(), "rule": "fixed"}
    variant = Variant.from_record({"starts": fixed, **recorded["variant"]}, recorded["features"])
    here = params.world.model_dump(mode="json", exclude={"max_episode_steps"})
    there = {k: v for k, v in recorded["world"].items() if k != "max_episode_steps"}
    if json.loads(json.dumps(here)) != there:
        key = next(k for k in here if here[k] != there.get(k))
        raise HomingError(
            f"{path}: trained in another world (world.{key} differs from params.yaml); "
            "the yardstick is defined for params.yaml's world"
        )
    episodes = []
    for k in found:
        ckpt = read_checkpoint(checkpoint_path(path, k))  # checked: one line if damaged
        done = int(ckpt["next_episode"])
        planned = json.loads(str(ckpt["agent/meta"]))["config"]["final_episode"]
        if done < planned:
            raise HomingError(
                f"{checkpoint_path(path, k)}: trained {done} of {planned} episodes; finish "
                "training first"
            )
        episodes.append(planned)
    fingerprint = read_stamp(path / "run.json") or ""
    return TrainedRun(
        path=path,
        name=str(recorded.get("train", {}).get("config") or path.name),
        variant=variant,
        thresholds=thresholds_for(variant, recorded["thresholds"]),
        trials=found,
        episodes=max(episodes),
        fingerprint=fingerprint,
    )


# ---- one episode ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Outcome:
    terminated: bool
    steps: int
    """Steps from where homing starts (after an abduction's displacement)."""
    poses: np.ndarray
    """(steps + 1, 3) poses from where homing starts."""


class Greedy:
    """The trained learner's greedy policy: argmax_a Q(φ, a), no learning."""

    def __init__(self, agent: SarsaLambda):
        self.agent = agent
        self.choice: dict[str, Any] = {}

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> int:
        q = self.agent.q_values(info["measures"].phi)
        action = int(np.argmax(q))
        self.choice = dict(q=q, exploratory=False, epsilon=0.0)
        return action


class Final:
    """The paper's final policy: ε-greedy + Gibbs (eq. 15–17) at ``epsilon``, drawn from
    ``rng`` (which runs on across episodes), no learning."""

    def __init__(self, agent: SarsaLambda, epsilon: float, rng: np.random.Generator):
        self.agent, self.epsilon, self.rng = agent, epsilon, rng
        self.choice: dict[str, Any] = {}

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> int:
        from homing.learner import action_probabilities, sample_action

        cfg = self.agent.config
        q = self.agent.q_values(info["measures"].phi)
        probs = action_probabilities(q, self.epsilon, cfg.temperature, cfg.policy)
        action = sample_action(probs, self.rng)
        self.choice = dict(q=q, exploratory=bool(q[action] < q.max()), epsilon=self.epsilon)
        return action


def learner_policy(name: str, agent: SarsaLambda, epsilon: float, rng) -> Greedy | Final:
    """The trained learner's policy called ``name`` ('greedy' or 'final')."""
    return Greedy(agent) if name == "greedy" else Final(agent, epsilon, rng)


def run_episode(
    x: Experiment,
    pose: tuple[float, float, float],
    policy: Policy,
    displaced_to: tuple[float, float, float] | None = None,
    abduct_after: int = 0,
    log=None,
) -> Outcome:
    """One episode of ``policy`` (homing.baselines.policy) from ``pose``. With ``displaced_to``
    the robot is put down there after ``abduct_after`` steps (an abduction; the policy is
    not told). ``log``: an open EpisodeWriter, or None (a logged policy sets ``choice``)."""
    from homing.experiment.task import step_record

    env, vision = x.env, x.vision
    policy.reset()
    obs, info = env.reset(options={"pose": pose})
    poses, displaced_at = [info["pose"]], None
    t = 0
    while True:
        t += 1
        if displaced_to is not None and t == abduct_after + 1:
            obs = env.unwrapped.place(*displaced_to)
            m = vision.observe(obs, update_sigma=False)
            info = {**info, "measures": m, "pose": np.array(displaced_to)}
            poses, displaced_at = [np.array(displaced_to)], t
        action = policy.act(obs, info)
        obs, _, terminated, truncated, info = env.step(action)
        truncated = truncated and not terminated  # home on the last step is home
        poses.append(info["pose"])
        if log is not None:
            choice = dict(action=action, **policy.choice)
            log.write_step(step_record(t, obs, info, terminated, truncated, alpha=0.0, **choice))
        if terminated or truncated:
            break
    steps = t - (displaced_at - 1 if displaced_at else 0)
    return Outcome(bool(terminated), steps, np.asarray(poses))


def at_home(views: list[Pose2D], pose, radius: float, heading_deg: float) -> bool:
    """Whether ``pose`` is in the success region: near a stored-view pose, facing its way."""
    from homing.sim.planner import near_any

    x, y, yaw = (np.array([v]) for v in pose[:3])
    return bool(near_any(views, x, y, yaw, radius, math.radians(heading_deg))[0])


def path_length(poses: np.ndarray) -> float:
    return float(np.hypot(*np.diff(poses[:, :2], axis=0).T).sum())


def spl(success: np.ndarray, shortest: np.ndarray, taken: np.ndarray) -> float:
    """Success weighted by (normalised inverse) Path Length (Anderson et al. 2018)."""
    ok = np.isfinite(shortest)
    ratio = np.where(ok, shortest / np.maximum(np.maximum(taken, shortest), 1e-9), 0.0)
    return float(np.mean(success * ratio)) if len(success) else math.nan


def judged(o: Outcome, views: list[Pose2D], h: HeldoutParams) -> dict[str, Any]:
    """The success rule: the JDM ended the episode and the robot is in the success region."""
    home = at_home(views, o.poses[-1], h.success_radius, h.success_heading_deg)
    return {
        "terminated": o.terminated,
        "success": o.terminated and home,
        "false_termination": o.terminated and not home,
        "steps": o.steps,
    }


def start_row(
    trial: int, policy: str, s: dict, o: Outcome, views: list[Pose2D], h: HeldoutParams
) -> dict[str, Any]:
    """One episode from a yardstick start (``s``), judged: a row of episodes.tsv."""
    last = o.poses[-1]
    return {
        "trial": trial,
        "policy": policy,
        "start": s["index"],
        "kind": s["kind"],
        "home_in_view": s["home_in_view"],
        "home_distance_m": s["home_distance_m"],
        **judged(o, views, h),
        "path_m": path_length(o.poses),
        "shortest_steps": s["shortest_steps"],
        "shortest_m": math.nan if s["shortest_m"] is None else s["shortest_m"],
        "final_distance": float(min(math.hypot(last[0] - v.x, last[1] - v.y) for v in views)),
    }


def grid_row(
    trial: int, index: int, pose, o: Outcome, views: list[Pose2D], h: HeldoutParams
) -> dict[str, Any]:
    """One episode from a catchment-grid pose, judged: a row of catchment.tsv."""
    return {"trial": trial, "pose": index, "x": pose[0], "y": pose[1], "yaw": pose[2]} | judged(
        o, views, h
    )


# ---- one trial's evaluation (a worker's job) ------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class EvalSpec(RunSpec):
    """One trial's episodes on the yardstick: the starts under every policy, logged to
    <out>/logs/<policy>/trial_KK/episode_EEEE.mcap (EEEE: the start's index), and/or the
    catchment grid under the greedy policy, unlogged."""

    checkpoint: Path
    evaluate: EvaluateParams
    heldout: HeldoutParams
    judge_views: list[Pose2D]
    """Every stored view: the success region, the same for every configuration."""
    starts: list[dict[str, Any]]
    grid: list[tuple[int, tuple[float, float, float]]]
    """(index into the yardstick's catchment poses, pose)."""
    episodes_trained: int


def run_evaluation(spec: EvalSpec, progress=None) -> dict[str, list[dict]]:
    """Every policy × start, then the grid, of one trial; one row per episode of each."""
    import shutil

    from homing.experiment.train import load_policy
    from homing.records import RunMeta, RunRecorder, episode_path

    p, h = spec.evaluate, spec.heldout
    for policy in p.policies if spec.starts else ():  # a retried job starts over (its logs)
        shutil.rmtree(episode_path(spec.out / "logs" / policy, spec.trial, 0).parent, True)
    x = spec.experiment(spec.episodes_trained, 0, learn_sigma=False)
    load_policy(Path(spec.checkpoint), x.agent, x.vision)  # the kept Q; centring and σ as trained
    final_epsilon = x.agent.episode_epsilon  # the ε of the last trained episode
    rng = np.random.default_rng([p.seed, spec.trial])
    out: dict[str, list[dict]] = {"episodes": [], "catchment": []}

    policies = {q: learner_policy(q, x.agent, final_epsilon, rng) for q in POLICIES}
    done = 0
    for policy in p.policies if spec.starts else ():
        for s in spec.starts:
            pose = tuple(s["pose"])
            meta = RunMeta(
                params=spec.params,
                seed=p.seed,
                arena={**x.arena, "start": {"x": pose[0], "y": pose[1], "yaw": pose[2]}},
                actions=x.world.actions.names,
                step_period=x.world.actions.control_period,
            )
            recorder = RunRecorder(spec.out / "logs" / policy, meta, **spec.log.model_dump())
            displaced = tuple(s["displaced_to"]) if s["displaced_to"] else None
            with recorder.episode(spec.trial, s["index"]) as log:
                o = run_episode(x, pose, policies[policy], displaced, p.abduct_after, log)
            out["episodes"].append(start_row(spec.trial, policy, s, o, spec.judge_views, h))
            done += 1
            if progress:
                progress("episode", spec.trial, done - 1, o.steps)
    for index, pose in spec.grid:
        o = run_episode(x, pose, policies["greedy"])
        out["catchment"].append(grid_row(spec.trial, index, pose, o, spec.judge_views, h))
        done += 1
        if progress:
            progress("episode", spec.trial, done - 1, o.steps)
    x.env.close()
    return out


# ---- the numbers ---------------------------------------------------------------------------


def _per_trial(rows: list[dict], fn) -> np.ndarray:
    """``fn(rows of one trial)`` for each trial (NaN where it has no rows)."""
    trials = sorted({r["trial"] for r in rows})
    return np.array([fn([r for r in rows if r["trial"] == k]) for k in trials], dtype=float)


def _success(rs: list[dict]) -> float:
    return float(np.mean([r["success"] for r in rs])) if rs else math.nan


def _spl(rs: list[dict]) -> float:
    a = np.array([[r["success"], r["shortest_m"], r["path_m"]] for r in rs], dtype=float)
    return spl(a[:, 0], a[:, 1], a[:, 2]) if rs else math.nan


def _ratio(rs: list[dict]) -> float:
    ok = [r for r in rs if r["success"] and np.isfinite(r["shortest_m"]) and r["shortest_m"] > 0]
    return float(np.mean([r["path_m"] / r["shortest_m"] for r in ok])) if ok else math.nan


def _listed(values: np.ndarray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in values]


def summarise(rows: list[dict], trials: list[int], p: EvaluateParams) -> dict:
    """Per policy: over all episodes (pooled), and on the held-out starts per trial with
    intervals: success, SPL, path ratio on successes, false terminations, success by distance
    to home, and the gap between the training start's success and the held-out success."""

    def est(values) -> dict:
        return interval(values, p.confidence, p.resamples, p.seed).as_dict()

    out: dict = {}
    edges = [0.0, *p.distance_edges, math.inf]
    named = [q for q in POLICIES if any(r["policy"] == q for r in rows)]
    others = [q for q in dict.fromkeys(r["policy"] for r in rows) if q not in POLICIES]
    for policy in named + others:  # the learner's policies, then any other (a baseline)
        rs = [r for r in rows if r["policy"] == policy]
        kinds = {k: [r for r in rs if r["kind"] == k] for k in ("training", "heldout", "abduction")}
        held, train = kinds["heldout"], kinds["training"]
        success = np.array([r["success"] for r in rs], dtype=float)
        shortest = np.array([r["shortest_m"] for r in rs], dtype=float)
        taken = np.array([r["path_m"] for r in rs], dtype=float)
        hidden = [r for r in held if not r["home_in_view"]]
        held_success, train_success = _per_trial(held, _success), _per_trial(train, _success)
        held_spl = _per_trial(held, _spl)
        gap = train_success - held_success
        by_distance = []
        for lo, hi in zip(edges, edges[1:], strict=False):
            sel = [r for r in held if lo <= r["home_distance_m"] < hi]
            if sel:
                by_distance.append(
                    {
                        "from_m": lo,
                        "to_m": None if math.isinf(hi) else hi,
                        "starts": len({r["start"] for r in sel}),
                        "success": est(_per_trial(sel, _success)),
                    }
                )
        out[policy] = {
            "episodes": len(rs),
            "trials": len(trials),
            "success_rate": float(success.mean()),
            "success_by_start": {k: _success(v) for k, v in kinds.items() if v},
            "training_start_successes": int(sum(r["success"] for r in train)),
            "false_terminations": int(sum(r["false_termination"] for r in rs)),
            "mean_steps_success": float(np.mean([r["steps"] for r in rs if r["success"]]))
            if success.any()
            else None,
            "spl": spl(success, shortest, taken),
            "heldout": {
                "starts": len({r["start"] for r in held}),
                "success": est(held_success),
                "spl": est(held_spl),
                "per_trial_success": _listed(held_success),
                "per_trial_spl": _listed(held_spl),
                "path_ratio_success": est(_per_trial(held, _ratio)),
                "false_terminations": int(sum(r["false_termination"] for r in held)),
                "success_home_out_of_view": est(_per_trial(hidden, _success)),
                "success_by_distance": by_distance,
            },
            "training_start": {
                "success": est(train_success),
                "per_trial_success": _listed(train_success),
            },
            "abduction": {"success": est(_per_trial(kinds["abduction"], _success))},
            "gap_training_minus_heldout": est(gap),
        }
    return out


def catchment_summary(rows: list[dict], yardstick: dict, p: EvaluateParams) -> dict | None:
    """The greedy policy's catchment: per trial the share of grid poses it gets home from,
    its mean over trials with an interval, and as an area (that share of the free floor)."""
    if not rows:
        return None
    share = _per_trial(rows, _success)
    free = yardstick["free_area_m2"]
    e = interval(share, p.confidence, p.resamples, p.seed).as_dict()
    c = yardstick["catchment"]
    return {
        "trials": sorted({r["trial"] for r in rows}),
        "poses": len(c["poses"]),
        "spacing_m": c["spacing"],
        "headings": c["headings"],
        "per_trial": _listed(share),
        "share": e,
        "free_area_m2": free,
        "area_m2": {k: (v * free if isinstance(v, float) else v) for k, v in e.items()},
        "false_terminations": int(sum(r["false_termination"] for r in rows)),
    }


def stability(run: TrainedRun, shortest_steps: int, p: EvaluateParams) -> dict:
    """Per trial, its last ``stability.window`` training episodes: the share that reached
    home and their mean steps against the planner's shortest path from the training start;
    stable if both meet ``stability``. Beside it the convergence test of section V-C as this
    project reads it (last-window mean steps at most a third of the first window's), which a
    trial that finds home within its first window cannot pass."""
    from homing.experiment.summary import from_training_start
    from homing.experiment.train import EPISODES_TSV, read_tsv, trial_dir

    s = p.stability
    per = {}
    for k in run.trials:
        # Only the episodes that began at the training start compare with its shortest path.
        rows = from_training_start(read_tsv(trial_dir(run.path, k) / EPISODES_TSV))
        w = min(s.window, len(rows))
        if w == 0:  # exploring starts only: no episode to judge
            per[str(k)] = {"window": 0, "home_share": None, "mean_steps_home": None}
            per[str(k)] |= {"steps_ratio": None, "stable": False, "converged_old_test": False}
            continue
        last, first = rows[-w:], rows[:w]
        home = [r for r in last if r["reached_home"]]
        steps = float(np.mean([r["steps"] for r in home])) if home else None
        ratio = steps / shortest_steps if steps is not None and shortest_steps > 0 else None
        share = len(home) / w
        per[str(k)] = {
            "window": w,
            "home_share": share,
            "mean_steps_home": steps,
            "steps_ratio": ratio,
            "stable": bool(share >= s.home_share and ratio is not None and ratio <= s.steps_ratio),
            "converged_old_test": bool(
                np.mean([r["steps"] for r in last]) <= np.mean([r["steps"] for r in first]) / 3
            ),
        }
    vals = list(per.values())

    def est(key: str) -> dict:
        got = [math.nan if v[key] is None else v[key] for v in vals]
        return interval(got, p.confidence, p.resamples, p.seed).as_dict()

    return {
        "window": s.window,
        "home_share_target": s.home_share,
        "steps_ratio_target": s.steps_ratio,
        "shortest_path_steps": shortest_steps,
        "trials": per,
        "stable_trials": sum(v["stable"] for v in vals),
        "converged_trials_old_test": sum(v["converged_old_test"] for v in vals),
        "n_trials": len(vals),
        "home_share": est("home_share"),
        "steps_ratio": est("steps_ratio"),
    }


# ---- the evaluate stage --------------------------------------------------------------------


@dataclass(frozen=True)
class EvaluationResult:
    summary: dict[str, Any]
    """The run's metrics (data/metrics/evaluate.json for the train stage's run)."""
    rows: list[dict[str, Any]]
    """One per start episode: <out>/episodes.tsv."""
    catchment: list[dict[str, Any]]
    """One per catchment episode: <out>/catchment.tsv."""


def evaluate(inputs: Inputs, yardstick_path: Path, run_dir: Path, out: Path) -> EvaluationResult:
    """Every trial of ``run_dir`` on the yardstick: each policy of ``evaluate.policies`` from
    the training start, the held-out starts and the abductions, logged under ``out``; the
    greedy policy of ``evaluate.catchment_trials`` on the catchment grid; and the training
    stability of each trial from its episodes.tsv."""
    import shutil

    from homing.experiment import heldout
    from homing.experiment.parallel import run_parallel
    from homing.sim.snapshots import view_poses

    params = inputs.params
    p, h, world = params.evaluate, params.heldout, params.world
    judge_views = view_poses(inputs.views)  # every stored view
    yardstick = heldout.load(yardstick_path, world, judge_views, h)
    run = trained_run(run_dir, params)
    chosen = run.trials[: p.catchment_trials]  # None: every trial
    if out.exists():  # a fresh evaluation: stale logs would mix with the new ones
        shutil.rmtree(out)

    recorded = {
        "run": {"name": run.name, "fingerprint": run.fingerprint},
        "world": world.model_dump(),
        "features": run.variant.features.recorded(),
        "variant": run.variant.recorded(),
        "evaluate": p.model_dump(),
        "heldout": h.model_dump(),
    }
    fields = dict(
        out=out,
        world=world.model_copy(update={"max_episode_steps": p.max_episode_steps}),
        variant=run.variant,
        thresholds=run.thresholds,
        snapshots=inputs.snapshots,
        params=recorded,
        log=LogParams.model_validate(params.train.log.model_dump()),
        evaluate=p,
        heldout=h,
        judge_views=judge_views,
        episodes_trained=run.episodes,
    )
    starts = yardstick["starts"]
    grid = list(enumerate(tuple(g) for g in yardstick["catchment"]["poses"]))
    chunks = [grid[i : i + CATCHMENT_CHUNK] for i in range(0, len(grid), CATCHMENT_CHUNK)]
    # Longest jobs first, the grid in chunks: the pool's last job is a short one.
    specs = [
        EvalSpec(trial=k, **fields, checkpoint=checkpoint_path(run_dir, k), starts=starts, grid=[])
        for k in run.trials
    ]
    specs += [
        EvalSpec(trial=k, **fields, checkpoint=checkpoint_path(run_dir, k), starts=[], grid=chunk)
        for k in chosen
        for chunk in chunks
    ]
    total = len(run.trials) * len(starts) * len(p.policies) + len(chosen) * len(grid)
    results = run_parallel(
        run_evaluation,
        specs,
        params.train.workers,
        "evaluate episodes",
        total,
        0,
        params.executor,
    )
    rows = [r for res in results for r in res["episodes"]]
    catch = [r for res in results for r in res["catchment"]]
    summary = summarise(rows, run.trials, p)
    summary["catchment"] = catchment_summary(catch, yardstick, p)
    training = next(s for s in starts if s["kind"] == "training")
    summary["stability"] = stability(run, training["shortest_steps"], p)
    summary["run"] = {"name": run.name, "trials": len(run.trials), "episodes": run.episodes}
    summary["confidence"] = p.confidence
    summary["success_radius_m"] = h.success_radius
    summary["success_heading_deg"] = h.success_heading_deg
    return EvaluationResult(summary, rows, catch)
