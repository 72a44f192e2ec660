"""Run independent jobs (trials) in worker processes, with tqdm progress bars.

``dvc repro`` runs one stage at a time, so a stage uses both cores by itself: each job (one
trial) runs in its own spawned process with one lavapipe thread. Jobs report progress through
a queue as ``(kind, trial, episode, steps)``; ``kind`` is "step" or "episode".
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from queue import Empty
from typing import Any

from homing.errors import HomingError

Progress = Callable[[str, int, int, int], None]


_QUEUE = None


def _init(queue) -> None:
    global _QUEUE
    _QUEUE = queue
    os.environ.setdefault("LP_NUM_THREADS", "1")  # the jobs themselves use the cores
    import signal
    import sys

    # SIGTERM (from dvc or a scheduler) becomes SystemExit, so open logs are closed cleanly.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    if sys.platform.startswith("linux"):  # and a worker must not outlive its stage
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def _call(fn: Callable[[Any, Progress], Any], spec: Any) -> Any:
    try:
        return fn(spec, lambda *msg: _QUEUE.put(msg))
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
        queue = ctx.Queue()  # reaches the workers through the initializer
        with ProcessPoolExecutor(
            max_workers=workers, mp_context=ctx, initializer=_init, initargs=(queue,)
        ) as pool:
            futures = [pool.submit(_call, fn, s) for s in specs]
            pending = set(futures)

            def drain() -> None:
                while True:
                    try:
                        progress(*queue.get_nowait())
                    except Empty:
                        return

            while pending:
                _, pending = wait(pending, timeout=0.2)
                drain()
                for i, f in enumerate(futures):
                    if f.done() and f.exception() is not None:
                        err = f.exception()
                        for other in pending:
                            other.cancel()
                        if isinstance(err, HomingError):
                            raise err
                        raise HomingError(f"job {i} failed: {type(err).__name__}: {err}") from err
            drain()
            return [f.result() for f in futures]
    finally:
        for b in bars.values():
            b.close()
        overall.close()
