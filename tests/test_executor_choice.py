"""The executor section: processes by default, with no Ray imported; a Ray address that does
not answer, a bad key or a job that fails is one line naming it, and earlier files stay."""

from __future__ import annotations

import hashlib
import importlib.util
import socket
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from homing.errors import HomingError, ParamsError
from homing.experiment.config import ExecutorParams, Params
from homing.experiment.parallel import check_reachable, run_parallel
from homing.params import read_params, validate
from tests.conftest import PARAMS_FILE, ROOT


@dataclass(frozen=True)
class Job:
    trial: int
    out: Path


def square(job: Job, progress) -> int:
    progress("episode", job.trial, 0, 1)
    if job.trial == 3:
        raise ValueError("three is not allowed\nsecond line")
    return job.trial**2


def dead_address() -> str:
    """host:port of a port on this machine that nothing listens on."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"127.0.0.1:{s.getsockname()[1]}"  # closed again when this returns


def on_ray(address: str | None, dashboard: bool = False) -> ExecutorParams:
    return ExecutorParams(backend="ray", address=address, max_retries=1, dashboard=dashboard)


def tree(root: Path) -> dict[str, str]:
    return {
        p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in root.rglob("*")
        if p.is_file()
    }


def test_the_default_is_the_process_pool(params):
    assert params.executor == ExecutorParams(
        backend="processes", address=None, max_retries=3, dashboard=False
    )
    live = Params.load(ROOT / "params.yaml").executor
    assert live.backend == "processes" and not live.dashboard


@pytest.mark.parametrize(
    ("key", "value", "named"),
    [
        ("backend", "dask", "executor.backend"),
        ("address", "ray://10.0.0.5:10001", "executor.address: the Ray head as host:port"),
        ("address", "10.0.0.5", "executor.address: the Ray head as host:port"),
        ("max_retries", -1, "executor.max_retries"),
    ],
)
def test_a_bad_executor_key_is_one_line_naming_it(key, value, named):
    data = read_params(PARAMS_FILE)
    data["executor"][key] = value
    with pytest.raises(ParamsError) as err:
        validate(Params, data, "")
    assert named in str(err.value) and "\n" not in str(err.value)


def test_the_default_run_imports_no_ray():
    code = (
        "import sys\n"
        "from pathlib import Path\n"
        "from homing.experiment.config import Params\n"
        "from homing.experiment.parallel import run_parallel\n"
        "from tests.test_executor_choice import Job, square\n"
        "executor = Params.load('tests/data/params.yaml').executor\n"
        "jobs = [Job(k, Path('x')) for k in range(2)]\n"
        "assert run_parallel(square, jobs, 2, 't', 2, executor=executor) == [0, 1]\n"
        "print('ray' in sys.modules)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"


def test_a_failed_job_in_the_pool_is_one_line_naming_its_trial(tmp_path):
    jobs = [Job(k, tmp_path) for k in (2, 3)]
    with pytest.raises(HomingError) as err:
        run_parallel(square, jobs, 2, "t", 2)
    assert str(err.value) == f"trial 3 of {tmp_path} failed: ValueError: three is not allowed"


def test_an_address_that_does_not_answer_is_named_and_earlier_files_stay(tmp_path):
    import ray

    run = tmp_path / "run"
    (run / "trials" / "trial_00").mkdir(parents=True)
    (run / "trials" / "trial_00" / "episodes.tsv").write_text("episode\n0\n")
    before = tree(run)
    address = dead_address()
    with pytest.raises(HomingError) as err:
        run_parallel(square, [Job(0, run)], 1, "t", 1, executor=on_ray(address))
    message = str(err.value)
    assert message.startswith(f"Ray cluster at {address} does not answer")
    assert "executor.address" in message and "\n" not in message
    assert not ray.is_initialized()
    assert tree(run) == before


def test_ray_address_names_the_cluster_when_the_params_do_not(monkeypatch, tmp_path):
    address = dead_address()
    monkeypatch.setenv("RAY_ADDRESS", address)
    with pytest.raises(HomingError, match=f"^Ray cluster at {address} does not answer"):
        run_parallel(square, [Job(0, tmp_path)], 1, "t", 1, executor=on_ray(None))


def test_the_reachability_check_is_bounded():
    # 192.0.2.0/24 is TEST-NET-1 (RFC 5737): nothing answers there; the check gives up.
    with pytest.raises(HomingError, match=r"^Ray cluster at 192\.0\.2\.123:6379 does not answer"):
        check_reachable("192.0.2.123:6379", timeout=0.5)


@pytest.mark.skipif(
    importlib.util.find_spec("aiohttp_cors") is not None, reason="ray[default] is installed"
)
def test_a_dashboard_asked_of_minimal_ray_is_one_line_and_starts_nothing(tmp_path):
    import ray

    with pytest.raises(HomingError, match=r"^executor\.dashboard: Ray's dashboard needs ray"):
        run_parallel(square, [Job(0, tmp_path)], 1, "t", 1, executor=on_ray(None, True))
    assert not ray.is_initialized()
