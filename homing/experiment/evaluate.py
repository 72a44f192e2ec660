"""Evaluation: trained learners act, without learning, from many starts; ground truth judges.

Each trained learner acts greedily, then with the paper's final policy (ε-greedy + Gibbs at
the last training episode's ε), from the training start, from a fixed seeded set of start
poses spread over the arena, and in abduction episodes where the robot is displaced mid-way
(section VI). Success needs both: the JDM ended the episode, and the robot really is within
``success_radius`` / ``success_heading_deg`` of a stored-view pose; a JDM termination anywhere
else is a false termination. Path efficiency is SPL (Anderson et al. 2018):
SPL = mean_i S_i · ℓ_i / max(p_i, ℓ_i), with ℓ_i the shortest path from the planner.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from homing.experiment.config import EvaluateParams
from homing.experiment.spec import RunSpec

if TYPE_CHECKING:
    from homing.experiment.inputs import Inputs

POLICIES = ("greedy", "final")


@dataclass(frozen=True)
class Start:
    """Where an evaluation episode starts, and the planner's shortest path from there."""

    kind: str
    """'training', 'random' or 'abduction'."""
    pose: tuple[float, float, float]
    displaced_to: tuple[float, float, float] | None = None
    """An abduction's pose after ``abduct_after`` steps (section VI); homing starts there."""
    home_in_view: bool = False
    shortest_steps: int = -1
    """Fewest actions to a stored-view pose (-1: the planner found none)."""
    shortest_m: float = math.nan


def start_poses(world, views, p: EvaluateParams) -> list[Start]:
    """Training start, ``p.starts`` stratified random poses, ``p.abductions`` abductions."""
    from homing.sim.planner import clearance, near_any

    rng = np.random.default_rng(p.seed)
    sx, sy = world.arena.size
    cols = max(1, round(math.sqrt(p.starts * sx / sy))) if p.starts else 1
    rows = max(1, math.ceil(p.starts / cols)) if p.starts else 1
    need = world.robot.diameter / 2 + p.start_clearance

    def sample(cell: int | None) -> tuple[float, float, float]:
        for _ in range(1000):
            if cell is None:
                x, y = rng.uniform(0, sx), rng.uniform(0, sy)
            else:
                i, j = cell % cols, cell // cols
                x, y = (
                    rng.uniform(i * sx / cols, (i + 1) * sx / cols),
                    rng.uniform(j * sy / rows, (j + 1) * sy / rows),
                )
            yaw = rng.uniform(-math.pi, math.pi)
            near = near_any(
                views, np.array([x]), np.array([y]), np.array([yaw]), p.success_radius, math.pi
            )
            if clearance(world, np.array([x]), np.array([y]))[0] >= need and not near[0]:
                return (float(x), float(y), float(yaw))
        return sample(None) if cell is not None else (world.start.x, world.start.y, world.start.yaw)

    def in_view(pose) -> bool:
        return world.home_in_view(*pose)

    s = world.start
    out = [Start("training", (s.x, s.y, s.yaw))]
    cells = rng.permutation(cols * rows)[: p.starts]
    out += [
        Start("random", pose, None, in_view(pose))
        for pose in (sample(int(c)) for c in sorted(cells))
    ]
    for _ in range(p.abductions):
        to = sample(None)
        out.append(Start("abduction", (s.x, s.y, s.yaw), to, in_view(to)))
    return out


def planned(world, start: Start, views, p: EvaluateParams) -> Start:
    """``start`` with the planner's shortest path (actions, metres) to a stored-view pose."""
    from homing.sim.planner import shortest_path

    pose = start.displaced_to or start.pose
    plan = shortest_path(world, pose, views, p.planner_radius, p.planner_heading_deg)
    if plan.steps < 0:
        return start
    metres = float(np.hypot(*np.diff(plan.path[:, :2], axis=0).T).sum())
    return replace(start, shortest_steps=plan.steps, shortest_m=metres)


def spl(success: np.ndarray, shortest: np.ndarray, taken: np.ndarray) -> float:
    """Success weighted by (normalised inverse) Path Length (Anderson et al. 2018)."""
    ok = np.isfinite(shortest)
    ratio = np.where(ok, shortest / np.maximum(np.maximum(taken, shortest), 1e-9), 0.0)
    return float(np.mean(success * ratio)) if len(success) else math.nan


@dataclass(frozen=True, kw_only=True)
class EvalSpec(RunSpec):
    """One trained trial's evaluation: <out>/logs/<policy>/trial_KK/episode_EEEE.mcap, where
    the episode number is the start's index."""

    checkpoint: Path
    evaluate: EvaluateParams
    starts: list[Start]
    episodes_trained: int


def run_evaluation(spec: EvalSpec, progress=None) -> list[dict]:
    """Every policy × start of one trial; returns one row per episode."""
    import shutil

    from homing.experiment.task import step_record
    from homing.experiment.train import load_checkpoint
    from homing.learner import action_probabilities, sample_action
    from homing.records import RunMeta, RunRecorder, episode_path
    from homing.sim.planner import near_any

    p = spec.evaluate
    for policy in p.policies:  # a retried evaluation (executor.max_retries) starts over
        shutil.rmtree(episode_path(spec.out / "logs" / policy, spec.trial, 0).parent, True)
    x = spec.experiment(spec.episodes_trained, 0, learn_sigma=False)
    views, vision, agent, env, arena = x.views, x.vision, x.agent, x.env, x.arena
    step_period = x.world.actions.control_period  # the logs' clock (x is reused below)
    load_checkpoint(Path(spec.checkpoint), agent, vision)  # θ, centring and σ as trained
    # The paper's final policy: ε-greedy + Gibbs at the ε of the last training episode.
    cfg = agent.config
    final_epsilon = agent.episode_epsilon  # the ε of the last trained episode
    rng = np.random.default_rng([p.seed, spec.trial])
    tol = math.radians(p.success_heading_deg)
    rows = []
    for policy in p.policies:
        for index, start in enumerate(spec.starts):
            pose, displaced_to = start.pose, start.displaced_to
            episode_meta = RunMeta(
                params=spec.params,
                seed=p.seed,
                arena={**arena, "start": {"x": pose[0], "y": pose[1], "yaw": pose[2]}},
                step_period=step_period,
            )
            recorder = RunRecorder(
                spec.out / "logs" / policy, episode_meta, **spec.log.model_dump()
            )
            obs, info = env.reset(options={"pose": pose})
            m = info["measures"]
            poses, displaced_at = [info["pose"]], None
            with recorder.episode(spec.trial, index) as log:
                t = 0
                while True:
                    t += 1
                    if displaced_to is not None and t == p.abduct_after + 1:
                        m = vision.observe(env.unwrapped.place(*displaced_to), update_sigma=False)
                        poses, displaced_at = [np.array(displaced_to)], t
                    q = agent.q_values(m.phi)
                    if policy == "greedy":
                        action, exploratory = int(np.argmax(q)), False
                    else:
                        probs = action_probabilities(q, final_epsilon, cfg.temperature, cfg.policy)
                        action = sample_action(probs, rng)
                        exploratory = bool(q[action] < q.max())
                    obs, r, terminated, truncated, info = env.step(action)
                    truncated = truncated and not terminated  # home on the last step is home
                    m = info["measures"]
                    poses.append(info["pose"])
                    eps = final_epsilon if policy == "final" else 0.0
                    choice = dict(action=action, q=q, exploratory=exploratory, epsilon=eps)
                    log.write_step(
                        step_record(t, obs, info, terminated, truncated, alpha=0.0, **choice)
                    )
                    if terminated or truncated:
                        break
            xy = np.asarray(poses)
            x, y, yaw = xy[-1]
            at_home = bool(
                near_any(
                    views, np.array([x]), np.array([y]), np.array([yaw]), p.success_radius, tol
                )[0]
            )
            rows.append(
                {
                    "trial": spec.trial,
                    "policy": policy,
                    "start": index,
                    "kind": start.kind,
                    "home_in_view": start.home_in_view,
                    "terminated": bool(terminated),
                    "success": bool(terminated and at_home),
                    "false_termination": bool(terminated and not at_home),
                    "steps": t - (displaced_at - 1 if displaced_at else 0),
                    "path_m": float(np.hypot(*np.diff(xy[:, :2], axis=0).T).sum()),
                    "shortest_steps": start.shortest_steps,
                    "shortest_m": start.shortest_m,
                    "final_distance": float(min(math.hypot(x - v.x, y - v.y) for v in views)),
                }
            )
            if progress:
                progress("episode", spec.trial, len(rows) - 1, t)
    env.close()
    return rows


def summarise(rows: list[dict]) -> dict:
    """Per policy: success rates (overall, by start kind), false terminations, steps, SPL."""
    out: dict = {}
    for policy in sorted({r["policy"] for r in rows}):
        rs = [r for r in rows if r["policy"] == policy]
        success = np.array([r["success"] for r in rs], dtype=float)
        shortest = np.array([r["shortest_m"] for r in rs], dtype=float)
        taken = np.array([r["path_m"] for r in rs], dtype=float)
        ok = success.astype(bool)
        planned = ok & np.isfinite(shortest)  # a start the planner found no path from has no ratio
        by_kind = {}
        for kind in ("training", "random", "abduction"):
            sel = [r for r in rs if r["kind"] == kind]
            if sel:
                by_kind[kind] = float(np.mean([r["success"] for r in sel]))
        hidden = [r for r in rs if r["kind"] != "training" and not r["home_in_view"]]
        out[policy] = {
            "episodes": len(rs),
            "success_rate": float(success.mean()),
            "success_by_start": by_kind,
            "success_home_out_of_view": float(np.mean([r["success"] for r in hidden]))
            if hidden
            else None,
            "training_start_successes": int(
                sum(r["success"] for r in rs if r["kind"] == "training")
            ),
            "trials": len({r["trial"] for r in rs}),
            "false_terminations": int(sum(r["false_termination"] for r in rs)),
            "mean_steps_success": float(np.mean([r["steps"] for r in rs if r["success"]]))
            if ok.any()
            else None,
            "mean_path_ratio_success": float(np.mean(taken[planned] / shortest[planned]))
            if planned.any()
            else None,
            "spl": spl(success, shortest, taken),
        }
    return out


@dataclass(frozen=True)
class EvaluationResult:
    summary: dict[str, Any]
    """data/metrics/evaluate.json."""
    rows: list[dict[str, Any]]
    """One per episode: evaluate/episodes.tsv."""
    starts: list[dict[str, Any]]
    """evaluate/starts.json: every start with its shortest path."""


def evaluate(inputs: Inputs, train_dir: Path, out: Path) -> EvaluationResult:
    """Every trained trial of ``train_dir``, each policy of ``evaluate.policies``, from the
    training start, the stratified starts and the abductions; logs under ``out``."""
    import shutil

    from tqdm import tqdm

    from homing.errors import HomingError
    from homing.experiment.parallel import run_parallel
    from homing.experiment.train import CHECKPOINT, trial_dir

    params, p = inputs.params, inputs.params.evaluate
    train, world = params.train, params.world
    variant = params.trained()
    views = inputs.view_poses(variant)
    checkpoints = [trial_dir(train_dir, k) / CHECKPOINT for k in range(len(train.seeds))]
    missing = [str(c) for c in checkpoints if not c.exists()]
    if missing:
        raise HomingError(f"no trained learner at {missing[0]}; run 'dvc repro train' first")

    if out.exists():  # a fresh evaluation: stale logs would mix with the new ones
        shutil.rmtree(out)
    poses = tqdm(start_poses(world, views, p), desc="shortest paths", unit="start", leave=False)
    starts = [planned(world, s, views, p) for s in poses]
    recorded = {"evaluate": p.model_dump(), "train": train.model_dump()}
    fields = inputs.run_fields(variant, out, recorded, train.log, p.max_episode_steps)
    specs = [
        EvalSpec(
            trial=k,
            checkpoint=c,
            evaluate=p,
            starts=starts,
            episodes_trained=train.episodes,
            **fields,
        )
        for k, c in enumerate(checkpoints)
    ]
    total = len(specs) * len(starts) * len(p.policies)
    results = run_parallel(
        run_evaluation, specs, train.workers, "evaluate episodes", total, 0, params.executor
    )
    rows = [r for rs in results for r in rs]
    summary = summarise(rows)
    summary["success_radius_m"] = p.success_radius
    summary["success_heading_deg"] = p.success_heading_deg
    listed = [{"index": i, **asdict(s)} for i, s in enumerate(starts)]
    return EvaluationResult(summary, rows, listed)
