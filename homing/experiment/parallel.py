"""Run independent jobs (trials) in worker processes, with tqdm progress bars.

``dvc repro`` runs one stage at a time, so a stage uses both cores by itself: each job (one
trial) runs in its own spawned process with one lavapipe thread. Jobs report progress through
a pipe as ``(kind, trial, episode, steps)``; ``kind`` is "step" or "episode". A pipe, not a
Queue: a message this small is one atomic write, so a worker killed mid-send holds no lock the
others then wait on, and the pipe leaves no semaphore behind when the stage exits at an error.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from homing.errors import HomingError

Progress = Callable[[str, int, int, int], None]


class JobFailed(HomingError):
    """Job ``index`` raised an exception that is not a HomingError, or its worker died."""

    def __init__(self, index: int, what: str) -> None:
        super().__init__(f"job {index} failed: {what}")
        self.index, self.what = index, what


_PIPE = None


def _init(pipe) -> None:
    global _PIPE
    _PIPE = pipe
    os.environ.setdefault("LP_NUM_THREADS", "1")  # the jobs themselves use the cores
    import signal
    import sys

    # SIGTERM (from dvc or a scheduler) becomes SystemExit, so open logs are closed cleanly.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C: the stage stops its workers itself
    if sys.platform.startswith("linux"):  # and a worker must not outlive its stage
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def _call(fn: Callable[[Any, Progress], Any], spec: Any, index: int) -> Any:
    _PIPE.send(("job", index, os.getpid(), 0))  # which process runs which job, should it die
    try:
        return fn(spec, lambda *msg: _PIPE.send(msg))
    except SystemExit as stop:  # SIGTERM: the job's logs are closed by now; leave the pool
        os._exit(stop.code if isinstance(stop.code, int) else 1)


def run_parallel(
    fn: Callable[[Any, Progress], Any],
    specs: Sequence[Any],
    workers: int,
    desc: str,
    total: int,
    initial: int = 0,
) -> list[Any]:
    """``[fn(spec, progress) for spec in specs]``, in ``workers`` processes (here if 1)."""
    from tqdm import tqdm

    overall = tqdm(
        total=total, initial=initial, desc=desc, unit="ep", dynamic_ncols=True, mininterval=1
    )
    bars: dict[int, Any] = {}

    def progress(kind: str, trial: int, episode: int, steps: int) -> None:
        if trial not in bars:
            bars[trial] = tqdm(
                desc=f"  trial {trial}",
                position=len(bars) + 1,
                leave=False,
                bar_format="{desc}: {postfix}",
            )
        what = f"step {steps}" if kind == "step" else f"done in {steps} steps"
        bars[trial].set_postfix_str(f"episode {episode + 1}, {what}")
        if kind == "episode":
            overall.update(1)

    try:
        if workers <= 1 or len(specs) <= 1:
            return [fn(s, progress) for s in specs]
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, wait

        ctx = mp.get_context("spawn")
        reader, writer = ctx.Pipe(duplex=False)  # the writer reaches the workers' initializer
        pids: dict[int, int] = {}  # job -> its worker's pid
        workers_seen: dict[int, Any] = {}  # pid -> multiprocessing.Process
        failed: tuple[int, BaseException] | None = None

        def drain() -> None:
            while reader.poll():
                msg = reader.recv()
                if msg[0] == "job":
                    pids[msg[1]] = msg[2]
                else:
                    progress(*msg)

        with ProcessPoolExecutor(
            max_workers=workers, mp_context=ctx, initializer=_init, initargs=(writer,)
        ) as pool:
            futures = [pool.submit(_call, fn, s, i) for i, s in enumerate(specs)]
            pending = set(futures)
            while pending and failed is None:
                _, pending = wait(pending, timeout=0.2)
                workers_seen.update({p.pid: p for p in mp.active_children()})
                drain()
                failed = next(
                    ((i, f.exception()) for i, f in enumerate(futures) if _failed(f)), None
                )
            if failed is not None:  # stop the other jobs now (SIGTERM: they close their logs)
                for other in pending:
                    other.cancel()
                for p in mp.active_children():
                    p.terminate()
        drain()
        if failed is None:
            return [f.result() for f in futures]
        i, err = failed
        if isinstance(err, HomingError):
            raise err
        if isinstance(err, BrokenProcessPool):  # a worker died: whose job was it running?
            i, how = _dead_job(pids, workers_seen, futures, i)
            raise JobFailed(i, f"its worker process died ({how})") from err
        raise JobFailed(i, f"{type(err).__name__}: {err}") from err
    finally:
        for b in bars.values():
            b.close()
        overall.close()


def _failed(f: Any) -> bool:
    return f.done() and not f.cancelled() and f.exception() is not None


def _dead_job(
    pids: dict[int, int], procs: dict[int, Any], futures: list[Any], default: int
) -> tuple[int, str]:
    """The job whose worker died, not by the pool's SIGTERM, and how; jobs start in order, so
    a worker's last job is the one it was running."""
    import signal

    last = {pid: job for job, pid in sorted(pids.items())}
    for pid, job in last.items():
        code = procs[pid].exitcode if pid in procs else None
        if code in (None, 0, 143, -signal.SIGTERM) or not _failed(futures[job]):
            continue
        how = f"killed by {signal.Signals(-code).name}" if code < 0 else f"exit code {code}"
        return job, how
    return default, "killed"
