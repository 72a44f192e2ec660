"""Replay into Rerun with the real ``rerun`` CLI checking the results (no mocks)."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import psutil
import pytest

from homing.records import RunMeta, RunRecorder, read_episode, synthetic
from homing.records.replay import replay

_BIN = Path(sys.executable).parent
RERUN = str(_BIN / "rerun") if (_BIN / "rerun").exists() else shutil.which("rerun")
HOMING = str(_BIN / "homing") if (_BIN / "homing").exists() else None
HOMING_CMD = [HOMING] if HOMING else [sys.executable, "-m", "homing.cli"]

pytestmark = pytest.mark.skipif(RERUN is None, reason="the rerun CLI is not installed")


def rerun(*args: str | Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "RUST_LOG": "warn"}
    return subprocess.run(
        [RERUN, *map(str, args)], capture_output=True, text=True, timeout=120, env=env
    )


@pytest.fixture(scope="module")
def run_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("run")
    rec = RunRecorder(root, RunMeta(params={"x": 1}, seed=0, arena=synthetic.ARENA_LAYOUT))
    for episode in (0, 1):
        with rec.episode(0, episode) as w:
            for s in synthetic.steps(30, height=48, width=64, seed=episode):
                w.write_step(s)
    return root


def entities(rrd: Path) -> str:
    proc = rerun("rrd", "print", rrd)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_saved_recording_verifies_and_has_every_panel(run_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "ep.rrd"
    replay(read_episode(run_root / "trial_00" / "episode_0001.mcap", jpeg=True), save=out)
    proc = rerun("rrd", "verify", out)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    printed = entities(out)
    for line in (
        "30 rows", "/camera/image - data columns: [EncodedImage:blob",
        "/map/world/trail", "/map/world/robot", "/map/world/walls", "/map/world/objects",
        "/map/world/home", "/map/world/stored_views", "/jdm/mean", "/jdm/psi ",
        "/reward", "/q", "/action", "/policy/epsilon", "/features/phi - data columns: [BarChart",
    ):  # fmt: skip
        assert line in printed, line


@pytest.mark.skipif(HOMING is None, reason="the homing console script is not installed")
def test_cli_replays_a_run_root_by_trial_and_episode(run_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "cli.rrd"
    proc = subprocess.run(
        [HOMING, "replay", str(run_root), "--trial", "0", "--episode", "0", "--save", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "trial 0 episode 0: 30 steps" in proc.stderr
    assert rerun("rrd", "verify", out).returncode == 0


def test_rerun_importer_decodes_our_mcap(run_root: Path, tmp_path: Path) -> None:
    """Rerun's own MCAP importer: the camera is an image, our Step a typed message."""
    out = tmp_path / "convert.rrd"
    proc = rerun("mcap", "convert", run_root / "trial_00" / "episode_0000.mcap", "-o", out)
    assert proc.returncode == 0, proc.stderr
    printed = entities(out)
    image_rows = [ln for ln in printed.splitlines() if " - /camera/image - " in ln]
    assert any("EncodedImage:blob" in ln and "EncodedImage:media_type" in ln for ln in image_rows)
    assert "homing.Step:message" in printed
    assert "InstancePoses3D:translations" in printed  # foxglove.PoseInFrame


# Ports for the serving tests: far from Rerun's defaults (9876, 9090), so a viewer a developer
# runs on this machine is not in the way; the tests bind only to 127.0.0.1.
GRPC, WEB = 19476, 19490


def listening(pid: int) -> set[tuple[str, int]]:
    """(address, port) of every listening TCP socket of a process and its children."""
    proc = psutil.Process(pid)
    return {
        (c.laddr.ip, c.laddr.port)
        for p in (proc, *proc.children(recursive=True))
        for c in p.net_connections("inet")
        if c.status == psutil.CONN_LISTEN
    }


@contextmanager
def serving(run_root: Path, *args: str) -> Iterator[tuple[subprocess.Popen, str]]:
    """``homing replay --serve`` until it prints its link; stopped (and its server) after."""
    proc = subprocess.Popen(
        [*HOMING_CMD, "replay", str(run_root), "--episode", "1", "--serve", *args],
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        lines = [proc.stderr.readline() for _ in range(2)]
        link = next((ln for ln in lines if "web viewer: open" in ln), None)
        assert link is not None, lines + [proc.stderr.read()]
        yield proc, link
    finally:
        children = psutil.Process(proc.pid).children(recursive=True) if proc.poll() is None else []
        proc.terminate()
        proc.wait(timeout=20)
        _, alive = psutil.wait_procs(children, timeout=20)
        assert not alive, f"the server outlived homing replay: {alive}"


def test_serve_listens_on_loopback_only_and_serves_the_viewer(run_root: Path) -> None:
    with serving(run_root, "--grpc-port", str(GRPC), "--web-port", str(WEB)) as (proc, link):
        assert (
            f"http://127.0.0.1:{WEB}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{GRPC}%2Fproxy" in link
        )
        sockets = listening(proc.pid)
        assert {port for _, port in sockets} == {GRPC, WEB}
        assert {ip for ip, _ in sockets} == {"127.0.0.1"}, sockets
        page = urllib.request.urlopen(f"http://127.0.0.1:{WEB}/", timeout=10).read()
        assert b"Rerun" in page
        # The recording was sent and the process waits: both servers live on.
        time.sleep(1.0)
        with socket.create_connection(("127.0.0.1", GRPC), timeout=5):
            pass
        assert proc.poll() is None
    for port in (GRPC, WEB):  # the server child stopped with homing replay
        with socket.socket() as s:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            s.bind(("127.0.0.1", port))


@pytest.mark.slow
def test_a_viewer_connecting_to_the_served_recording_gets_the_episode(
    run_root: Path, tmp_path: Path
) -> None:
    """A second rerun, connected to the served gRPC address, saves what a viewer would see."""
    from homing.records.serve import rerun_binary

    got = tmp_path / "served.rrd"
    with serving(run_root, "--grpc-port", str(GRPC + 4), "--web-port", str(WEB + 4)):
        url = f"rerun+http://127.0.0.1:{GRPC + 4}/proxy"
        client = subprocess.Popen(
            [str(rerun_binary()), url, "--bind", "127.0.0.1", "--port", str(GRPC + 5)]
            + ["--save", str(got)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            printed = ""
            for _ in range(100):  # the stream arrives within seconds; poll, bounded
                time.sleep(0.2)
                if got.exists() and got.stat().st_size:
                    printed = entities(got)
                    if "30 rows" in printed and "/features/phi" in printed:
                        break
        finally:
            client.terminate()
            client.wait(timeout=20)
    for line in ("/camera/image", "/map/world/robot", "/features/phi - data columns: [BarChart"):
        assert line in printed, line


@pytest.mark.slow
def test_sigterm_as_the_server_starts_still_stops_it(run_root: Path) -> None:
    """No window between starting the server child and handling SIGTERM."""
    proc = subprocess.Popen(
        [*HOMING_CMD, "replay", str(run_root), "--serve"]
        + ["--grpc-port", str(GRPC + 6), "--web-port", str(WEB + 6)],
        stderr=subprocess.DEVNULL,
    )
    parent = psutil.Process(proc.pid)
    try:
        deadline = time.monotonic() + 60  # until the server child exists (a loaded CI is slow)
        while time.monotonic() < deadline:
            children = parent.children(recursive=True)
            if children:
                break
            time.sleep(0.02)
        assert children, "the server never started"
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    _, alive = psutil.wait_procs(children, timeout=20)
    assert not alive, f"the server outlived homing replay: {alive}"


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("Xvfb") is None, reason="needs Xvfb for a native viewer")
def test_the_native_viewer_listens_on_loopback_only(run_root: Path) -> None:
    """Where there is a display, homing replay starts a native viewer on 127.0.0.1."""
    port = GRPC + 7
    xvfb = subprocess.Popen(["Xvfb", ":93", "-nolisten", "tcp", "-screen", "0", "800x600x24"])
    viewers: list[psutil.Process] = []
    try:
        env = {**os.environ, "DISPLAY": ":93", "WAYLAND_DISPLAY": ""}
        proc = subprocess.run(
            [*HOMING_CMD, "replay", str(run_root), "--grpc-port", str(port)],
            capture_output=True,
            text=True,
            timeout=120,
            env=env,
        )
        assert proc.returncode == 0, proc.stderr
        viewers = [
            p
            for p in psutil.process_iter(["name", "cmdline"])
            if p.info["name"] == "rerun" and str(port) in (p.info["cmdline"] or [])
        ]
        assert len(viewers) == 1, viewers
        sockets = listening(viewers[0].pid)
        assert sockets == {("127.0.0.1", port)}, sockets
    finally:
        for v in viewers:
            v.terminate()
        psutil.wait_procs(viewers, timeout=20)
        xvfb.terminate()
        xvfb.wait(timeout=20)


@pytest.mark.parametrize("taken, option", [(GRPC + 1, "--grpc-port"), (WEB + 1, "--web-port")])
def test_a_taken_port_is_one_line_naming_it_and_the_option(
    run_root: Path, taken: int, option: str
) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", taken))
        s.listen()
        proc = subprocess.run(
            [*HOMING_CMD, "replay", str(run_root), "--serve"]
            + ["--grpc-port", str(GRPC + 1), "--web-port", str(WEB + 1)],
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert f"port {taken} on 127.0.0.1 is already in use" in lines[0]
    assert f"choose another with {option} PORT" in lines[0]


@pytest.mark.slow
def test_a_second_serve_on_the_same_ports_is_refused_plainly(run_root: Path) -> None:
    ports = ["--grpc-port", str(GRPC + 2), "--web-port", str(WEB + 2)]
    with serving(run_root, *ports) as (first, _):
        second = subprocess.run(
            [*HOMING_CMD, "replay", str(run_root), "--serve", *ports],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert first.poll() is None  # the first one is untouched
    assert second.returncode == 2 and "Traceback" not in second.stderr
    (line,) = second.stderr.strip().splitlines()
    assert f"port {GRPC + 2} on 127.0.0.1 is already in use" in line and "--grpc-port" in line


def test_serve_waits_out_a_port_taken_after_the_check(run_root: Path) -> None:
    """The race: free when checked, taken when the server starts. Still one line."""
    from homing.errors import ServeError
    from homing.records.serve import ViewerServer

    server = ViewerServer("127.0.0.1", GRPC + 3, WEB + 3)
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", WEB + 3))
        s.listen()
        # check_port would see it; skip the checks to make the server meet it at start.
        with pytest.raises(ServeError, match=f"port {WEB + 3} on 127.0.0.1 is already in use"):
            server.launch()
    server.stop()


def test_a_port_that_only_listens_is_not_taken_for_the_viewer() -> None:
    """The launch waits for the web port to answer HTTP: a bare listener there (another
    program's, taken after the check) would otherwise pass for the started viewer."""
    import http.server
    import threading

    from homing.records.serve import _answers_http

    with socket.socket() as bare:
        bare.bind(("127.0.0.1", 0))
        bare.listen()
        assert not _answers_http("127.0.0.1", bare.getsockname()[1])
    web = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    threading.Thread(target=web.serve_forever, daemon=True).start()
    try:
        assert _answers_http("127.0.0.1", web.server_address[1])
    finally:
        web.shutdown()
        web.server_close()


def test_bind_help_says_what_another_address_exposes() -> None:
    proc = subprocess.run(
        [*HOMING_CMD, "replay", "--help"], capture_output=True, text=True, timeout=60
    )
    text = " ".join(proc.stdout.split())
    assert "--bind ADDRESS" in text and "default 127.0.0.1" in text
    assert "exposes the episode's images and data to anyone who can reach that address" in text


def test_a_sigterm_before_popen_returns_still_stops_the_server(monkeypatch) -> None:
    """The signal lands after the fork, before the handle is kept: the child is stopped too."""
    import signal

    from homing.records import serve

    started: list[subprocess.Popen] = []
    real = subprocess.Popen

    def popen_then_signal(*args, **kwargs):
        child = real(*args, **kwargs)
        started.append(child)
        os.kill(os.getpid(), signal.SIGTERM)  # as a scheduler would, at the worst moment
        time.sleep(0.1)  # the handler runs here unless the signal is held
        return child

    def interrupt(*_):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    monkeypatch.setattr(serve.subprocess, "Popen", popen_then_signal)
    try:
        with pytest.raises(KeyboardInterrupt), serve.ViewerServer("127.0.0.1", GRPC + 8, WEB + 8):
            pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        monkeypatch.undo()
    assert started and started[0].poll() is not None, "the server outlived the signal"
