"""Run independent jobs (trials, evaluations) in worker processes or on Ray, with tqdm bars.

``dvc repro`` runs one stage at a time, so a stage uses both cores by itself: each job runs in
its own spawned process with one lavapipe thread (``executor.backend: processes``), or as one
Ray task of one CPU on a Ray cluster (``ray``). Either way jobs report progress to this
process as ``(kind, trial, episode, steps)``, ``kind`` being "step" or "episode" (or
"validate", with the validation episodes done and in all), and a job's files are the same
bytes: the executor only decides where a job runs.

Worker processes report through a pipe, not a Queue: a message this small is one atomic
write, so a worker killed mid-send holds no lock the others then wait on, and the pipe leaves
no semaphore behind when the stage exits at an error.

On Ray, a job whose worker or node dies runs again (``executor.max_retries``); a trial then
resumes from its last checkpoint, since every job reads and writes the run directory, which
every node sees at the same path (README, "Running on a cluster").
"""

from __future__ import annotations

import os
import socket
import sys
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING, Any

from homing.errors import HomingError

if TYPE_CHECKING:
    from homing.experiment.config import ExecutorParams

Progress = Callable[[str, int, int, int], None]

WORKER_ENV = {"LP_NUM_THREADS": "1"}  # the jobs themselves use the cores
CONNECT_TIMEOUT = 10.0
"""Seconds a Ray head may take to accept a connection (ray.init itself waits for minutes)."""

GCS_WAIT = "RAY_gcs_server_port_wait_time_s"
"""Ray reads it when a driver joins: how many one-second-spaced tries it makes at the head."""


class JobFailed(HomingError):
    """Job ``index`` raised an exception that is not a HomingError, or its worker died."""

    def __init__(self, index: int, name: str, what: str) -> None:
        super().__init__(f"{name} failed: {what}")
        self.index, self.what = index, what


_PIPE = None
_IN_JOB = False


def _on_sigterm(*_: Any) -> None:
    if _IN_JOB:  # SystemExit closes the job's open logs on its way out (_call then exits)
        sys.exit(143)
    # Idle: nothing is open. Leave at once, before the pool closes its call queue, which an
    # idle worker would read as EOFError and print as a traceback under the stage's one line.
    os._exit(143)


def _init(pipe) -> None:
    global _PIPE
    _PIPE = pipe
    for key, value in WORKER_ENV.items():
        os.environ.setdefault(key, value)
    import signal

    # SIGTERM (from dvc, a scheduler, or this stage stopping its pool at a failed job).
    signal.signal(signal.SIGTERM, _on_sigterm)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C: the stage stops its workers itself
    if sys.platform.startswith("linux"):  # and a worker must not outlive its stage
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def _call(fn: Callable[[Any, Progress], Any], spec: Any, index: int) -> Any:
    global _IN_JOB
    _IN_JOB = True
    try:
        _PIPE.send(("job", index, os.getpid(), 0))  # which process runs which job, should it die
        return fn(spec, lambda *msg: _PIPE.send(msg))
    except SystemExit as stop:  # SIGTERM: the job's logs are closed by now; leave the pool
        os._exit(stop.code if isinstance(stop.code, int) else 1)
    finally:
        _IN_JOB = False


def job_name(spec: Any, index: int) -> str:
    """'trial 3 of data/train' for a RunSpec; 'job 3' for anything else."""
    if hasattr(spec, "trial") and hasattr(spec, "out"):
        return f"trial {spec.trial} of {spec.out}"
    return f"job {index}"


def run_parallel(
    fn: Callable[[Any, Progress], Any],
    specs: Sequence[Any],
    workers: int,
    desc: str,
    total: int,
    initial: int = 0,
    executor: ExecutorParams | None = None,
) -> list[Any]:
    """``[fn(spec, progress) for spec in specs]``: in ``workers`` processes (here if 1), or as
    Ray tasks when ``executor.backend`` is 'ray'. ``fn`` and the specs must pickle."""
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
                bar_format="{desc}{postfix}",  # tqdm puts ", " before the postfix
            )
        if kind == "validate":  # (done, of) validation episodes of the kept policy
            bars[trial].set_postfix_str(f"validation episode {episode} of {steps}")
            return
        what = f"step {steps}" if kind == "step" else f"done in {steps} steps"
        bars[trial].set_postfix_str(f"episode {episode + 1}, {what}")
        if kind == "episode":
            overall.update(1)

    try:
        if executor is not None and executor.backend == "ray":
            return _run_ray(fn, specs, workers, executor, progress)
        if workers <= 1 or len(specs) <= 1:
            return [fn(s, progress) for s in specs]
        return _run_processes(fn, specs, workers, progress)
    finally:
        for b in bars.values():
            b.close()
        overall.close()


def _run_processes(
    fn: Callable[[Any, Progress], Any], specs: Sequence[Any], workers: int, progress: Progress
) -> list[Any]:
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
            failed = next(((i, f.exception()) for i, f in enumerate(futures) if _failed(f)), None)
        if failed is not None:  # stop the other jobs now (SIGTERM: they close their logs)
            for other in pending:
                other.cancel()
            children = mp.active_children()
            for p in children:
                p.terminate()
            for p in children:  # gone before the pool's shutdown closes the queues they read
                p.join(timeout=30)
    drain()
    if failed is None:
        return [f.result() for f in futures]
    i, err = failed
    if isinstance(err, HomingError):
        raise err
    if isinstance(err, BrokenProcessPool):  # a worker died: whose job was it running?
        i, how = _dead_job(pids, workers_seen, futures, i)
        raise JobFailed(i, job_name(specs[i], i), f"its worker process died ({how})") from err
    raise JobFailed(i, job_name(specs[i], i), f"{type(err).__name__}: {_line(err)}") from err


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


# ---- Ray ------------------------------------------------------------------------------


def ray_address(executor: ExecutorParams) -> str | None:
    """The cluster to join: ``executor.address``, else RAY_ADDRESS; None: start Ray here."""
    return executor.address or os.environ.get("RAY_ADDRESS") or None


def check_reachable(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """A HomingError naming ``address`` unless a TCP connection to it opens within
    ``timeout`` seconds: ray.init would otherwise retry a dead address for minutes."""
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        return  # 'auto' and the like: ray.init resolves them and fails fast if it cannot
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as err:
        raise HomingError(
            f"Ray cluster at {address} does not answer ({err.strerror or err}); start it "
            f"('ray start --head' there) or fix executor.address / RAY_ADDRESS"
        ) from None


def connect_ray(executor: ExecutorParams, workers: int) -> bool:
    """Join the cluster at ``ray_address`` or start Ray here with ``workers`` CPUs; False if
    this process is connected already (the caller then leaves the connection open)."""
    import ray

    if ray.is_initialized():
        return False
    address = ray_address(executor)
    common: dict[str, Any] = {"runtime_env": {"env_vars": WORKER_ENV}}  # on every node
    if address is not None:
        check_reachable(address)
        if executor.dashboard:
            print(f"executor.dashboard: a cluster serves its own; not started for {address}")
        # One attempt at the head, not twenty: a port that accepts connections but is no Ray
        # head (or a proxy on the way to it) then fails in seconds, not minutes.
        previous = os.environ.get(GCS_WAIT)
        os.environ.setdefault(GCS_WAIT, "1")
        try:
            ray.init(address=address, include_dashboard=False, **common)
        except Exception as err:  # ConnectionError, RuntimeError, a token mismatch, ...
            raise HomingError(
                f"Ray cluster at {address}: could not join ({type(err).__name__}: "
                f"{_line(err)}); check executor.address / RAY_ADDRESS and that the cluster "
                f"runs ray=={ray.__version__}"
            ) from None
        finally:
            if previous is None:
                os.environ.pop(GCS_WAIT, None)
        return True
    if executor.dashboard and not _has_dashboard():
        raise HomingError(
            "executor.dashboard: Ray's dashboard needs ray[default] "
            f"(pip install 'ray[default]=={ray.__version__}'), or set executor.dashboard: false"
        )
    ray.init(
        address="local",  # a new Ray, not one some other program started on this machine
        num_cpus=workers,
        include_dashboard=executor.dashboard,
        dashboard_host="127.0.0.1",  # served to this machine only
        **common,
    )
    return True


def _has_dashboard() -> bool:
    import importlib.util

    return importlib.util.find_spec("aiohttp_cors") is not None


def _ray_call(fn: Callable[[Any, Progress], Any], spec: Any, queue, cwd: str) -> Any:
    """One job as a Ray task, in the driver's working directory (relative paths in a spec are
    the driver's): the run directory must be at the same path on every node."""
    for key, value in WORKER_ENV.items():  # also in the runtime_env: a joined cluster's too
        os.environ.setdefault(key, value)
    try:
        os.chdir(cwd)
    except OSError:
        raise HomingError(
            f"{cwd} is not on Ray node {socket.gethostname()}; every node needs the project "
            f"at the same path on a shared filesystem (README, 'Running on a cluster')"
        ) from None
    return fn(spec, lambda *msg: queue.put(msg))


def _run_ray(
    fn: Callable[[Any, Progress], Any],
    specs: Sequence[Any],
    workers: int,
    executor: ExecutorParams,
    progress: Progress,
) -> list[Any]:
    import ray
    from ray.util.queue import Queue
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    started = connect_ray(executor, workers)
    try:
        here = ray.get_runtime_context().get_node_id()
        # The progress queue is an actor on this node: it lives as long as this process.
        queue = Queue(
            actor_options={
                "num_cpus": 0,
                "scheduling_strategy": NodeAffinitySchedulingStrategy(here, soft=False),
            }
        )
        task = ray.remote(_ray_call).options(
            num_cpus=1, max_retries=executor.max_retries, retry_exceptions=False
        )
        refs = [task.remote(fn, s, queue, os.getcwd()) for s in specs]
        index = {ref: i for i, ref in enumerate(refs)}
        results: dict[int, Any] = {}

        def drain() -> None:
            n = queue.qsize()
            if n:
                for msg in queue.get_nowait_batch(n):
                    progress(*msg)

        pending = list(refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1, timeout=0.2)
            drain()
            for ref in ready:
                i = index[ref]
                try:
                    results[i] = ray.get(ref)
                except Exception as err:
                    for other in pending:
                        ray.cancel(other)
                    raise _ray_failure(err, job_name(specs[i], i), executor) from None
        drain()
        return [results[i] for i in range(len(specs))]
    finally:
        if started:
            ray.shutdown()


def _ray_failure(err: Exception, name: str, executor: ExecutorParams) -> HomingError:
    """One line for a task that failed for good: its own error, or how its worker died."""
    from ray.exceptions import RayTaskError

    if isinstance(err, RayTaskError):  # the job raised: no retry would change that
        cause = err.cause
        if isinstance(cause, HomingError):
            return HomingError(_line(cause))
        return HomingError(f"{name} failed: {type(cause).__name__}: {_line(cause)}")
    return HomingError(
        f"{name} failed on Ray after {executor.max_retries} retries: {type(err).__name__}: "
        f"{_line(err)}; its finished episodes are kept, run the stage again to resume"
    )


def _line(err: BaseException) -> str:
    """An error's first non-empty line (Ray's messages run to many)."""
    lines = [s.strip() for s in str(err).splitlines() if s.strip()]
    return lines[0] if lines else type(err).__name__
