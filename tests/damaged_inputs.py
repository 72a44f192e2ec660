"""Real input files the pipeline writes, damaged, and the one-line contract their loaders keep.

Shared by tests/test_fuzz_inputs.py (Hypothesis picks the damages) and benchmarks/fuzz_inputs.py
(a larger campaign, each case in a worker process under a timeout). ``write_sources`` writes
every kind of file a stage reads back, with the project's own writers: a checkpoint and an
episodes.tsv of a short real training (real learner, real vision front end, synthetic
frames), stored views (snapshots.save), a run stamp (prepare_run_dir); thresholds.json and
train.json are the calibrate and train stages' committed outputs; params.yaml is the tests'.

``run_case`` damages a copy and loads it the way the stages do. The contract, per case: the
loader refuses it with one HomingError line naming the file and a fix, or returns exactly
what the intact file gives, or, where a value is a measurement no check can tell from
another (a ψ in thresholds.json, a metric), the same structure with other numbers; params
are the user's own file, so any params.yaml that validates is a params file. Files are never
changed by reading them.
"""

from __future__ import annotations

import hashlib
import json
import math
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from homing.errors import HomingError
from homing.records import damage as dmg

ROOT = Path(__file__).resolve().parents[1]
FIXES = ("dvc repro", "git diff")
BYTE_KINDS = tuple(k for k in dmg.KINDS if k != "swap_chunks")
"""The ways a disk or a copy damages bytes (swapping MCAP chunks is for logs only)."""
SHAPE_KINDS = ("drop", "retype", "other_file")
"""The ways a file of the right format is wrong: a key or array gone, a value of another type,
another kind of file in its place."""
EPISODES, STEPS = 3, 5


@dataclass(frozen=True)
class Source:
    name: str
    root: Path
    """A directory with the intact files a load reads; each case damages a copy."""
    target: str
    """The file under ``root`` a case damages."""
    load: Callable[[Path], Any]
    """Reads a copy of ``root`` as the stages do."""
    form: str
    """'json', 'yaml', 'tsv', 'npz' or 'png': which shape damages apply."""
    numbers: bool = False
    """A changed number may pass: it holds a measurement."""
    any_valid: bool = False
    """Any value the loader accepts is fine (the user's own params.yaml)."""

    @property
    def data(self) -> bytes:
        return (self.root / self.target).read_bytes()


# -- the intact files ------------------------------------------------------------------------


def _mini_training(out: Path, params, images: list[np.ndarray], gamma: float | None = None):
    """A few real Sarsa(λ) episodes on synthetic frames: checkpoint and episodes.tsv as
    run_trial writes them."""
    from homing.experiment.train import (
        CHECKPOINT,
        EPISODES_TSV,
        episode_row,
        save_checkpoint,
        trial_dir,
        write_tsv,
    )
    from homing.learner import SarsaLambda
    from homing.records import synthetic
    from homing.vision import HomingVision

    vision, agent = _learner(params, images, gamma)
    pano = synthetic.panorama(images[0].shape[0], images[0].shape[1] * 12, seed=2)
    rng = np.random.default_rng(4)
    tdir = trial_dir(out, 0)
    tdir.mkdir(parents=True, exist_ok=True)
    rows = []
    for episode in range(EPISODES):
        yaw = float(rng.uniform(0, 2 * math.pi))
        out_ = agent.begin_episode(vision.observe(synthetic.view(pano, yaw, 32)).phi)
        for _ in range(STEPS):
            yaw += (0.3, -0.3, 0.0)[out_.action]
            m = vision.observe(synthetic.view(pano, yaw, 32))
            out_ = agent.step(-1.0 + float(m.jdm_bar.min()), m.phi, False)
        stats = agent.end_episode()
        pose = np.array([0.5, 0.5, yaw])
        rows.append(episode_row(0, stats, vision.sigma_stats(), pose, pose, 0.1 * STEPS, 0.3, True))
        save_checkpoint(tdir / CHECKPOINT, agent, vision, rows, episode + 1)
        write_tsv(tdir / EPISODES_TSV, rows)
    assert isinstance(agent, SarsaLambda) and isinstance(vision, HomingVision)
    return tdir


def _learner(params, images, gamma: float | None = None):
    from homing.learner import SarsaLambda
    from homing.vision import HomingVision

    vision = HomingVision(images, params.features, 0.05, params.termination.rule)
    config = params.agent.sized(vision.n_features, EPISODES, len(params.actions))
    if gamma is not None:
        config = config.model_copy(update={"gamma": gamma})
    return vision, SarsaLambda(config, rng=np.random.default_rng(0))


def write_sources(root: Path, params) -> dict[str, Source]:
    """Every kind of input file, written under ``root``; by name."""
    from homing.experiment.analyze import read_train_metrics, read_trial_rows
    from homing.experiment.build import load_thresholds
    from homing.experiment.calibrate import check_calibrated
    from homing.experiment.config import Params
    from homing.experiment.train import (
        CHECKPOINT,
        EPISODES_TSV,
        load_checkpoint,
        prepare_run_dir,
        read_checkpoint,
        read_stamp,
    )
    from homing.records import synthetic
    from homing.sim import snapshots as snaps

    # stored views: the test params' poses, small synthetic frames
    camera = params.world.camera.model_copy(update={"width": 32, "height": 24})
    world = params.world.model_copy(update={"camera": camera})
    poses = snaps.stored_view_poses(world, params.snapshots)
    pano = synthetic.panorama(24, 32 * 12, seed=1)
    images = [synthetic.view(pano, p.yaw, 32) for p in poses]
    snaps.save(root / "snapshots", world, poses, images)

    def load_views(d: Path):
        got, meta = snaps.load(d)
        snaps.check_params(meta, world, params.snapshots, d)
        return got, meta

    # a short real training: checkpoint and episodes.tsv
    data = root / "train" / "data"
    tdir = _mini_training(data / "train", params, images)
    other = _mini_training(root / "other", params, images, gamma=0.5)  # another config's

    def load_checkpoint_fresh(d: Path):
        path = d / "data" / "train" / "trials" / "trial_00" / CHECKPOINT
        state = read_checkpoint(path)
        vision, agent = _learner(params, images)
        rows, n = load_checkpoint(path, agent, vision)
        return state, rows, n

    # the run stamp
    prepare_run_dir(root / "run", hashlib.sha256(b"a run").hexdigest())
    # committed stage outputs and the tests' params
    (root / "calibration").mkdir()
    shutil.copy(ROOT / "data/calibration/thresholds.json", root / "calibration")
    (root / "metrics").mkdir()
    shutil.copy(ROOT / "data/metrics/train.json", root / "metrics")
    (root / "params").mkdir()
    shutil.copy(ROOT / "tests/data/params.yaml", root / "params")

    def load_thresholds_checked(d: Path):
        t = load_thresholds(d / "thresholds.json")
        check_calibrated(t, params.calibrate, params.snapshots.m, d / "thresholds.json")
        return t

    ckpt = str(tdir.relative_to(root / "train") / CHECKPOINT)
    tsv = str(tdir.relative_to(root / "train") / EPISODES_TSV)
    sources = [
        Source("checkpoint.npz", root / "train", ckpt, load_checkpoint_fresh, "npz"),
        Source(
            "episodes.tsv",
            root / "train",
            tsv,
            lambda d: read_trial_rows(d / "data", 0, EPISODES),
            "tsv",
        ),
        Source("stored_views.json", root / "snapshots", "stored_views.json", load_views, "json"),
        Source("view PNG", root / "snapshots", "view_1.png", load_views, "png"),
        Source("run.json", root / "run", "run.json", lambda d: read_stamp(d / "run.json"), "json"),
        Source(
            "thresholds.json",
            root / "calibration",
            "thresholds.json",
            load_thresholds_checked,
            "json",
            numbers=True,
        ),
        Source(
            "train.json",
            root / "metrics",
            "train.json",
            lambda d: read_train_metrics(d / "train.json", params),
            "json",
            numbers=True,
        ),
        Source(
            "params.yaml",
            root / "params",
            "params.yaml",
            lambda d: Params.load(d / "params.yaml"),
            "yaml",
            any_valid=True,
        ),
    ]
    OTHER["npz"] = (other / CHECKPOINT).read_bytes()
    return {s.name: s for s in sources}


OTHER: dict[str, bytes] = {}
"""Files of another kind or configuration to put in a file's place, by form."""


# -- damage ------------------------------------------------------------------------------------


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path to a value inside parsed JSON/YAML."""
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, (*prefix, i))
    return out


def _get(node: Any, path: tuple) -> Any:
    for p in path:
        node = node[p]
    return node


def _other_type(value: Any, rng: np.random.Generator) -> Any:
    choices = ["text", 7, 2.5, None, True, [1, 2], {"a": 1}]
    kinds = [c for c in choices if type(c) is not type(value)]
    return kinds[int(rng.integers(len(kinds)))]


def _shape_damage(source: Source, kind: str, rng: np.random.Generator) -> bytes:
    data = source.data
    if source.form in ("json", "yaml"):
        parse = json.loads if source.form == "json" else yaml.safe_load
        tree = parse(data.decode())
        if kind == "other_file":
            others = [ROOT / "data/metrics/train.json", ROOT / "data/calibration/thresholds.json"]
            others += [ROOT / "tests/data/params.yaml"]
            return others[int(rng.integers(len(others)))].read_bytes()
        paths = [p for p in _paths(tree) if p]
        path = paths[int(rng.integers(len(paths)))]
        parent = _get(tree, path[:-1])
        if kind == "drop":
            del parent[path[-1]]
        else:
            parent[path[-1]] = _other_type(parent[path[-1]], rng)
        if source.form == "json":
            return (json.dumps(tree, indent=2) + "\n").encode()
        return yaml.safe_dump(tree, sort_keys=False).encode()
    if source.form == "tsv":
        lines = data.decode().splitlines(keepends=True)
        if kind == "other_file":
            return (ROOT / "data/plots/train.tsv").read_bytes()
        i = int(rng.integers(len(lines)))
        cells = lines[i].rstrip("\n").split("\t")
        j = int(rng.integers(len(cells)))
        if kind == "drop":
            del cells[j]
        else:
            cells[j] = "text"
        lines[i] = "\t".join(cells) + "\n"
        return "".join(lines).encode()
    if source.form == "npz":
        import io

        if kind == "other_file":
            return OTHER["npz"]
        with np.load(io.BytesIO(data)) as z:
            state = {k: z[k] for k in z.files}
        key = sorted(state)[int(rng.integers(len(state)))]
        if kind == "drop":
            del state[key]
        else:
            state[key] = np.array(["text"]) if state[key].dtype.kind != "U" else np.arange(3)
        buf = io.BytesIO()
        np.savez(buf, **state)
        return buf.getvalue()
    # png: another size, another format, another mode
    import cv2

    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if kind == "other_file":
        return cv2.imencode(".jpg", img)[1].tobytes()
    if kind == "drop":
        return cv2.imencode(".png", img[:, :-4])[1].tobytes()
    return cv2.imencode(".png", cv2.cvtColor(img, cv2.COLOR_BGR2GRAY))[1].tobytes()


def damage(source: Source, kind: str, seed: int, data: bytes | None = None) -> bytes:
    """The intact file (or ``data``, for byte damage on top of another) damaged one way
    (``kind`` of BYTE_KINDS or SHAPE_KINDS); never left as it was."""
    rng = np.random.default_rng(seed)
    data = source.data if data is None else data
    if kind in SHAPE_KINDS:
        out = _shape_damage(source, kind, rng)
    elif len(data) < 2:  # cut to nothing already: an empty file is the damage
        out = b""
    else:
        _, out = dmg.random_damage(rng, data, kind)
    if len(out) and out == data:
        out = dmg.flip(data, [len(data) // 2], [0xFF])
    return out


# -- the contract ------------------------------------------------------------------------------


def same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (
            isinstance(a, np.ndarray)
            and isinstance(b, np.ndarray)
            and a.dtype == b.dtype
            and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
        )
    if isinstance(a, dict) and isinstance(b, dict):
        return list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def numbers_only(a: Any, b: Any) -> bool:
    """The same structure, keys and text; numbers may differ."""
    if isinstance(a, dict) and isinstance(b, dict):
        return list(a) == list(b) and all(numbers_only(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(numbers_only(x, y) for x, y in zip(a, b, strict=True))
    number = (int, float)
    if isinstance(a, number) and isinstance(b, number):
        return not isinstance(a, bool) and not isinstance(b, bool) or a == b
    return same(a, b)


def digests(root: Path) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


class Broken(AssertionError):
    """A case broke the contract; ``what`` names how (for the campaign's counts)."""

    def __init__(self, what: str, detail: str) -> None:
        super().__init__(f"{what}: {detail}")
        self.what = what


def run_case(source: Source, data: bytes, case: Path, original: Any) -> str:
    """Load a copy of ``source`` whose target holds ``data``; the outcome ('refused', 'same',
    'numbers', 'valid'), or Broken saying how the contract broke."""
    if case.exists():
        shutil.rmtree(case)
    shutil.copytree(source.root, case)
    target = case / source.target
    target.write_bytes(data)
    before = digests(case)
    try:
        value = source.load(case)
    except HomingError as err:
        message = str(err)
        outcome = "refused"
        if "\n" in message or str(target) not in message or not any(f in message for f in FIXES):
            raise Broken("not one line naming the file and a fix", message) from None
    except Exception as err:  # what the user would see as a traceback
        raise Broken("traceback", f"{type(err).__name__}: {err}") from err
    else:
        if same(value, original):
            outcome = "same"
        elif source.any_valid:
            outcome = "valid"
        elif source.numbers and numbers_only(value, original):
            outcome = "numbers"
        else:
            raise Broken("accepted other contents", f"{source.name} loaded as something else")
    if digests(case) != before:
        raise Broken("files changed", str(case))
    return outcome
