"""A fuzz campaign on damaged episode logs: counts of cases, tracebacks, hangs and files changed.

    .venv/bin/python benchmarks/fuzz_logs.py [--cases 1200] [--seed 0] [--timeout 30]
                                             [--source synthetic|sim|auto]

Writes real logs with the project's writer (a 300-step episode of 120x160 frames with the
default chunks, and a 90-step one of 24x32 frames with 32 KiB chunks), then damages copies
of them in the ways of homing.records.damage, one kind per case drawn in turn. Each case runs
in a worker process under a timeout (a case that overruns it is a hang; the worker is
replaced): read_episode, read_meta, read_episode(recover=True), and
``homing replay FILE --save OUT.rrd`` through ``homing.cli.main`` with file descriptor 2
captured. A case passes when every read is refused in one line naming the file and the fix
(or, recovering, returns the written steps before the damage), the command exits 2 with one
stderr line, and neither the damaged file nor an existing OUT.rrd changed. Exit code 1 if any
case did not pass. tests/test_fuzz_logs.py runs the same checks, smaller, as tests.
"""

from __future__ import annotations

import argparse
import hashlib
import multiprocessing as mp
import os
import re
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from homing.records import EpisodeWriter, RunMeta, synthetic
from homing.records import damage as dmg

FIXES = ("--recover", "re-run the stage that wrote it")


def write_sources(root: Path, source: str, seed: int) -> dict[str, Path]:
    """The intact logs the campaign damages copies of."""
    sys.path.insert(0, str(Path(__file__).parent))
    from bench_records import get_steps  # the same frames bench_records.py measures

    steps, layout, what = get_steps(source, 300, seed)
    print(f"frames: {what}")
    meta = RunMeta(params={"train": {"alpha0": 0.05}}, seed=seed, arena=layout)
    small = list(synthetic.steps(90, height=24, width=32, seed=seed))
    out = {}
    for name, sts, chunk in (("episode", steps, None), ("small", small, 32 * 1024)):
        path = root / f"{name}.mcap"
        opts = {} if chunk is None else {"chunk_size": chunk}
        with EpisodeWriter(path, meta, trial=0, episode=0, **opts) as w:
            for s in sts:
                w.write_step(s)
        spans = len(dmg.chunk_spans(path.read_bytes()))
        print(f"source {name}: {len(sts)} steps, {path.stat().st_size} bytes, {spans} chunks")
        out[name] = path
    return out


# -- the worker: one case at a time, reporting what happened -----------------------------------


def _one_line(message: str, path: Path) -> bool:
    return "\n" not in message.strip() and str(path) in message and any(f in message for f in FIXES)


def _prefix(ep, ref) -> bool:
    t = len(ep)
    same_meta = (ep.meta.trial, ep.meta.episode, ep.meta.seed, ep.meta.params) == (
        ref.meta.trial,
        ref.meta.episode,
        ref.meta.seed,
        ref.meta.params,
    ) and ep.meta.arena in (ref.meta.arena, None)
    if not (ep.recovered and t <= len(ref) and same_meta):
        return False
    cols = ("step", "action", "q", "jdm", "pose", "phi", "epsilon")
    return (
        all(np.array_equal(getattr(ep, c), getattr(ref, c)[:t]) for c in cols if t)
        and (ep.jpeg or []) == ref.jpeg[:t]
    )


def _cli(path: Path, out: Path) -> tuple[int | str, str]:
    """``homing replay PATH --save OUT`` in this process, with fd 2 captured."""
    from homing.cli import main

    with tempfile.TemporaryFile() as cap:
        saved = os.dup(2)
        sys.stderr.flush()
        os.dup2(cap.fileno(), 2)
        try:
            code: int | str = main(["replay", str(path), "--save", str(out)])
        except BaseException as err:  # noqa: BLE001 - a traceback is what is being counted
            code = f"traceback: {type(err).__name__}: {str(err)[:120]}"
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
        cap.seek(0)
        return code, cap.read().decode(errors="replace")


def worker(conn, sources: dict[str, str]) -> None:
    from homing.records import RecordError, read_episode, read_meta

    refs = {k: read_episode(p, jpeg=True) for k, p in sources.items()}
    conn.send("ready")
    while True:
        job = conn.recv()
        if job is None:
            return
        path, key, out = Path(job[0]), job[1], Path(job[2])
        result: dict[str, str] = {}
        for check, call in (
            ("read", lambda p=path: read_episode(p, jpeg=True)),
            ("meta", lambda p=path: read_meta(p)),
            ("recover", lambda p=path: read_episode(p, jpeg=True, recover=True)),
        ):
            try:
                got = call()
            except RecordError as err:
                ok = _one_line(str(err), path)
                said = re.sub(r"\d+", "N", str(err)[len(str(path)) + 2 :].split(";")[0])
                result[check] = f"refused: {said}" if ok else f"bad line: {err}"
            except BaseException as err:  # noqa: BLE001
                result[check] = f"traceback: {type(err).__name__}: {str(err)[:120]}"
            else:
                if check == "recover":
                    result[check] = "recovered" if _prefix(got, refs[key]) else "recovered wrong"
                else:
                    result[check] = "read silently"
        code, err = _cli(path, out)
        lines = err.strip().splitlines()
        if isinstance(code, str):
            result["cli"] = code
        elif code == 2 and len(lines) == 1 and _one_line(lines[0], path):
            result["cli"] = "exit 2, one line"
        else:
            result["cli"] = f"exit {code}, {len(lines)} lines: {err.strip()[:200]}"
        conn.send(result)


class Worker:
    def __init__(self, sources: dict[str, Path]) -> None:
        ctx = mp.get_context("spawn")
        self.conn, child = ctx.Pipe()
        args = (child, {k: str(p) for k, p in sources.items()})
        self.proc = ctx.Process(target=worker, args=args, daemon=True)
        self.proc.start()
        if not self.conn.poll(300) or self.conn.recv() != "ready":
            raise RuntimeError("the fuzz worker did not start")

    def run(self, job: tuple[str, str, str], timeout: float) -> dict[str, str] | None:
        """The case's results, or None when it overran the timeout (a hang)."""
        self.conn.send(job)
        if self.conn.poll(timeout):
            return self.conn.recv()
        return None

    def stop(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join()


# -- the campaign ------------------------------------------------------------------------------


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


PASS = {
    "read": ("refused: ",),
    "meta": ("refused: ",),
    "recover": ("refused: ", "recovered"),
    "cli": ("exit 2, one line",),
}


def passed(check: str, outcome: str) -> bool:
    return outcome != "recovered wrong" and outcome.startswith(PASS[check])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=1200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds a case may take")
    ap.add_argument("--source", choices=["auto", "sim", "synthetic"], default="synthetic")
    args = ap.parse_args()

    rng = np.random.default_rng(args.seed)
    with tempfile.TemporaryDirectory(prefix="fuzz_logs_") as tmp:
        root = Path(tmp)
        sources = write_sources(root, args.source, args.seed)
        intact = {k: p.read_bytes() for k, p in sources.items()}
        outdir = root / "out"
        outdir.mkdir()
        out = outdir / "existing.rrd"
        from homing.cli import main as homing_main

        assert homing_main(["replay", str(sources["small"]), "--save", str(out)]) == 0
        out_hash = digest(out)

        work = Worker(sources)
        per_kind: dict[str, Counter] = defaultdict(Counter)
        outcomes: dict[str, Counter] = defaultdict(Counter)
        failures: list[str] = []
        t0 = time.perf_counter()
        try:
            for i in range(args.cases):
                kind = dmg.KINDS[i % len(dmg.KINDS)]
                key = ("episode", "small")[(i // len(dmg.KINDS)) % 2]
                kind, data = dmg.random_damage(rng, intact[key], kind)
                if data == intact[key]:
                    data = dmg.flip(data, [len(data) // 2], [0xFF])
                bad = root / f"case_{key}.mcap"
                bad.write_bytes(data)
                before = digest(bad)
                c = per_kind[kind]
                c["cases"] += 1
                result = work.run((str(bad), key, str(out)), args.timeout)
                if result is None:
                    c["hangs"] += 1
                    failures.append(f"case {i} ({kind}, {key}): no answer in {args.timeout:.0f} s")
                    work.stop()
                    work = Worker(sources)
                    continue
                changed = digest(bad) != before or digest(out) != out_hash
                changed |= sorted(p.name for p in outdir.iterdir()) != [out.name]
                c["files changed"] += changed
                for check, outcome in result.items():
                    outcomes[check][
                        outcome.split(":")[0] if "refused" not in outcome else outcome
                    ] += 1
                    if outcome.startswith("traceback"):
                        c["tracebacks"] += 1
                    if not passed(check, outcome):
                        c["failed checks"] += 1
                        failures.append(f"case {i} ({kind}, {key}) {check}: {outcome}")
                if changed:
                    failures.append(f"case {i} ({kind}, {key}): a file changed")
        finally:
            work.stop()
        elapsed = time.perf_counter() - t0

    cols = ("cases", "tracebacks", "hangs", "files changed", "failed checks")
    print(f"\n{'damage':<12}" + "".join(f"{c:>15}" for c in cols))
    total: Counter = Counter()
    for kind in dmg.KINDS:
        if kind in per_kind:
            total.update(per_kind[kind])
            print(f"{kind:<12}" + "".join(f"{per_kind[kind][c]:>15}" for c in cols))
    print(f"{'total':<12}" + "".join(f"{total[c]:>15}" for c in cols))
    for check in ("read", "meta", "recover", "cli"):
        said = "; ".join(f"{n}x {o}" for o, n in outcomes[check].most_common())
        print(f"{check}: {said}")
    per_case = elapsed / max(1, total["cases"]) * 1e3
    print(f"{total['cases']} cases in {elapsed:.0f} s ({per_case:.0f} ms each)")
    for line in failures[:20]:
        print("FAILED", line)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
