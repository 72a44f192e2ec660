"""A fuzz campaign on damaged inputs other than logs: counts of cases, tracebacks, hangs and
files changed.

    .venv/bin/python benchmarks/fuzz_inputs.py [--cases 4000] [--seed 0] [--timeout 30]

Writes every kind of file a stage reads back with the project's own code (tests/damaged_inputs.py:
a checkpoint and episodes.tsv of a short real training, stored_views.json and its PNGs, run.json,
and the committed thresholds.json, train.json and tests/data/params.yaml), then damages copies,
each case one file, one kind in turn (flipped, cut, zeroed, inserted, deleted or swapped bytes;
a key or array dropped, a value retyped, another kind of file in its place), a third of the
cases with a second byte damage on top. Each case loads in a worker process under a timeout (a
case that overruns it is a hang; the worker is replaced), the way the stages load it. A case
passes when the loader refuses it in one HomingError line naming the file and a fix, or gives
exactly what the intact file gives (or, in thresholds.json and train.json, other measured
numbers; in params.yaml, any params file that validates), and no file changed. Exit code 1 if
any case did not pass. tests/test_fuzz_inputs.py runs the same checks, smaller, as tests.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests import damaged_inputs as di  # noqa: E402

PASSING = ("refused", "same", "numbers", "valid")


def _sources(root: Path) -> dict[str, di.Source]:
    from homing.experiment.config import Params

    return di.write_sources(root, Params.load(ROOT / "tests/data/params.yaml"))


def worker(conn) -> None:
    with tempfile.TemporaryDirectory(prefix="fuzz_inputs_worker_") as tmp:
        sources = _sources(Path(tmp) / "sources")
        originals = {name: s.load(s.root) for name, s in sources.items()}
        conn.send("ready")
        while True:
            job = conn.recv()
            if job is None:
                return
            name, data = job
            try:
                outcome = di.run_case(sources[name], data, Path(tmp) / "case", originals[name])
            except di.Broken as broken:
                outcome = f"{broken.what}: {str(broken)[:200]}"
            conn.send(outcome)


class Worker:
    def __init__(self) -> None:
        ctx = mp.get_context("spawn")
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=worker, args=(child,), daemon=True)
        self.proc.start()
        if not self.conn.poll(300) or self.conn.recv() != "ready":
            raise RuntimeError("the fuzz worker did not start")

    def run(self, job: tuple[str, bytes], timeout: float) -> str | None:
        """The case's outcome, or None when it overran the timeout (a hang)."""
        self.conn.send(job)
        return self.conn.recv() if self.conn.poll(timeout) else None

    def stop(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=4000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds a case may take")
    args = ap.parse_args()

    rng = np.random.default_rng(args.seed)
    kinds = di.BYTE_KINDS + di.SHAPE_KINDS
    with tempfile.TemporaryDirectory(prefix="fuzz_inputs_") as tmp:
        sources = _sources(Path(tmp))
        names = list(sources)
        work = Worker()
        per_file: dict[str, Counter] = defaultdict(Counter)
        per_kind: dict[str, Counter] = defaultdict(Counter)
        failures: list[str] = []
        t0 = time.perf_counter()
        try:
            for i in range(args.cases):
                name = names[i % len(names)]
                kind = kinds[(i // len(names)) % len(kinds)]
                seed = int(rng.integers(2**32))
                data = di.damage(sources[name], kind, seed)
                if rng.random() < 1 / 3:
                    again = di.BYTE_KINDS[int(rng.integers(len(di.BYTE_KINDS)))]
                    data = di.damage(sources[name], again, seed + 1, data)
                    kind = f"{kind}+{again}"
                outcome = work.run((name, data), args.timeout)
                if outcome is None:
                    outcome = "hang"
                    work.stop()
                    work = Worker()
                what = outcome.split(":")[0]
                per_file[name][what] += 1
                per_kind[kind.split("+")[0]][what] += 1
                if what not in PASSING:
                    failures.append(f"case {i} ({name}, {kind}, seed {seed}): {outcome}")
        finally:
            work.stop()
        elapsed = time.perf_counter() - t0

    cols = ("cases", *PASSING, "traceback", "hang", "files changed", "other failures")

    def row(label: str, c: Counter) -> str:
        other = sum(v for k, v in c.items() if k not in (*PASSING, "traceback", "hang"))
        other -= c["files changed"]
        cells = [sum(c.values()), *(c[k] for k in cols[1:-1]), other]
        return f"{label:<18}" + "".join(f"{v:>11}" for v in cells)

    print(f"{'file':<18}" + "".join(f"{c[:10]:>11}" for c in cols))
    total: Counter = Counter()
    for name in names:
        total.update(per_file[name])
        print(row(name, per_file[name]))
    print(row("total", total))
    print(f"\n{'damage':<18}" + "".join(f"{c[:10]:>11}" for c in cols))
    for kind in kinds:
        print(row(kind, per_kind[kind]))
    n = sum(total.values())
    print(f"{n} cases in {elapsed:.0f} s ({elapsed / max(1, n) * 1e3:.0f} ms each)")
    for line in failures[:20]:
        print("FAILED", line)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
