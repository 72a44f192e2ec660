"""Rerun viewers for one recording, listening on loopback unless told otherwise.

Rerun 0.41's Python ``serve_grpc`` and ``serve_web_viewer`` listen on every interface
(0.0.0.0) and take no address, and so does the native viewer ``rr.spawn`` starts (its
gRPC port, measured under Xvfb), so anyone who can reach the machine could read the
episode. The ``rerun`` binary shipped in the rerun-sdk wheel takes ``--bind``:
``ViewerServer`` runs ``rerun --serve-web --bind ADDRESS`` as a child process (its gRPC
proxy buffers what the SDK sends for viewers that connect later) and stops it on exit;
``spawn_viewer`` starts a native viewer the same way and leaves it to the user. The episode
reaches either by Rerun's own ``--connect --url`` path (``rr.script_setup``).
"""

from __future__ import annotations

import contextlib
import errno
import ipaddress
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType
from urllib.parse import quote, urlsplit

from homing.errors import ServeError

LOOPBACK = "127.0.0.1"
GRPC_PORT = 9876
WEB_PORT = 9090
START_TIMEOUT = 30.0
"""Seconds the rerun binary may take to listen on both ports."""

_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def rerun_binary() -> Path:
    """The ``rerun`` executable inside the rerun-sdk wheel (not the Python wrapper on PATH:
    that one forwards to it in a subprocess and leaves it running when terminated)."""
    import rerun_cli

    exe = Path(rerun_cli.__file__).with_name("rerun.exe" if sys.platform == "win32" else "rerun")
    if not exe.exists():
        raise ServeError(f"{exe}: the rerun binary is missing; reinstall rerun-sdk")
    return exe


def parse_address(text: str) -> str:
    """An IP address to bind (argparse type): one line naming the problem otherwise."""
    try:
        return str(ipaddress.ip_address(text))
    except ValueError:
        raise ServeError(
            f"--bind {text}: not an IP address (e.g. 127.0.0.1, or 0.0.0.0 for every interface)"
        ) from None


def _family(host: str) -> socket.AddressFamily:
    return socket.AF_INET6 if ipaddress.ip_address(host).version == 6 else socket.AF_INET


def _local(host: str) -> str:
    """Where this machine reaches a server bound to ``host`` (a wildcard: via loopback)."""
    ip = ipaddress.ip_address(host)
    if ip.is_unspecified:
        return "::1" if ip.version == 6 else LOOPBACK
    return host


def _url_host(host: str) -> str:
    return f"[{host}]" if ":" in host else host


def check_port(host: str, port: int, option: str) -> None:
    """Fail with one line if ``host:port`` cannot be listened on (taken, or not ours).

    Binds with SO_REUSEADDR like the rerun binary does, so a port whose last server has
    just closed (TIME_WAIT) counts as free, and one with a live listener does not.
    """
    with socket.socket(_family(host), socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as err:
            if err.errno == errno.EADDRINUSE:
                raise ServeError(
                    f"port {port} on {host} is already in use (another `homing replay --serve` "
                    f"or Rerun viewer?); choose another with {option} PORT"
                ) from None
            if err.errno == errno.EADDRNOTAVAIL:
                raise ServeError(f"--bind {host}: not an address of this machine") from None
            raise ServeError(
                f"cannot listen on {host}:{port} ({err.strerror}); choose another with {option}"
            ) from None


def _listening(host: str, port: int) -> bool:
    try:
        with socket.create_connection((_local(host), port), timeout=1.0):
            return True
    except OSError:
        return False


def _answers_http(host: str, port: int) -> bool:
    """Whether an HTTP server answers on ``host:port``: a port that only listens may be another
    program's (taken between the check and the launch), and the viewer's answers."""
    try:
        with socket.create_connection((_local(host), port), timeout=1.0) as s:
            s.settimeout(1.0)
            s.sendall(b"HEAD / HTTP/1.0\r\n\r\n")
            return s.recv(5) == b"HTTP/"
    except OSError:
        return False


def check_reachable(url: str) -> None:
    """One line if nothing listens at a ``rerun+http://host:port/proxy`` URL.

    Checked before connecting: the SDK would otherwise retry for seconds and log its own
    errors on stderr after ours.
    """
    parts = urlsplit(url)
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if not parts.scheme.startswith("rerun") or host is None:
        raise ServeError(
            f"--url {url}: expected rerun+http://HOST:PORT/proxy (a Rerun viewer's gRPC address)"
        )
    port = port or GRPC_PORT
    try:
        with socket.create_connection((host, port), timeout=3.0):
            pass
    except OSError as err:
        raise ServeError(
            f"--url {url}: no Rerun viewer answers at {host}:{port} ({err.strerror or err}); "
            "start one with `rerun`, or use --serve or --save"
        ) from None


def spawn_viewer(host: str = LOOPBACK, port: int = GRPC_PORT) -> str:
    """A native viewer listening on ``host:port`` (one already there is reused, as
    ``rr.spawn`` does); returns its gRPC URL. The viewer outlives this process."""
    url = f"rerun+http://{_url_host(_local(host))}:{port}/proxy"
    if _listening(host, port):
        return url
    check_port(host, port, "--grpc-port")
    with tempfile.TemporaryFile() as log:
        proc = subprocess.Popen(
            [str(rerun_binary()), "--bind", host, "--port", str(port), "--expect-data-soon"],
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=log,
            start_new_session=True,  # the user's window: not closed with this process
        )
        deadline = time.monotonic() + START_TIMEOUT
        while not _listening(host, port):
            if proc.poll() is not None:
                log.seek(0)
                raise ServeError(
                    f"the Rerun viewer exited at start: {_last_line(log.read())}; "
                    "use --save OUT.rrd or --serve instead"
                )
            if time.monotonic() > deadline:
                proc.terminate()
                raise ServeError(f"the Rerun viewer did not listen on {host}:{port} in time")
            time.sleep(0.05)
    return url


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """SIGTERM, SIGINT and SIGHUP held while the block runs, then handled as they came.

    A handler that raises inside ``subprocess.Popen`` after the fork loses the child: Popen
    never returns its handle, so nothing can stop it. Held, the signal is handled once the
    handle is kept, and stopping the server then stops the child too."""
    if threading.current_thread() is not threading.main_thread():
        yield  # handlers run in the main thread only; nothing to hold here
        return
    came: list[int] = []
    held = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)
    previous = {s: signal.signal(s, lambda n, _: came.append(n)) for s in held}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        for n in came:
            signal.raise_signal(n)


def _last_line(output: bytes) -> str:
    lines = [_ANSI.sub("", ln).strip() for ln in output.decode(errors="replace").splitlines()]
    return next((ln for ln in reversed(lines) if ln), "no output")[-200:]


class ViewerServer:
    """``rerun --serve-web`` on ``host`` as a child process, for the life of a ``with`` block.

    Both ports are checked before it starts; a failure to start (a port taken in between)
    becomes one ServeError too.
    """

    def __init__(
        self, host: str = LOOPBACK, grpc_port: int = GRPC_PORT, web_port: int = WEB_PORT
    ) -> None:
        if grpc_port == web_port:
            raise ServeError(f"--grpc-port and --web-port are both {grpc_port}; they must differ")
        self.host, self.grpc_port, self.web_port = host, grpc_port, web_port
        self._proc: subprocess.Popen | None = None
        self._log = tempfile.TemporaryFile()  # the child's log: a pipe nobody reads would fill

    @property
    def grpc_url(self) -> str:
        """Where this process sends the recording."""
        return f"rerun+http://{_url_host(_local(self.host))}:{self.grpc_port}/proxy"

    @property
    def link(self) -> str:
        """The page that opens the recording (``?url=`` skips the viewer's welcome screen)."""
        ip = ipaddress.ip_address(self.host)
        name = socket.gethostname() if ip.is_unspecified else _url_host(self.host)
        data = f"rerun+http://{name}:{self.grpc_port}/proxy"
        return f"http://{name}:{self.web_port}/?url={quote(data, safe='')}"

    def _ports(self) -> list[tuple[int, str]]:
        return [(self.grpc_port, "--grpc-port"), (self.web_port, "--web-port")]

    def start(self) -> ViewerServer:
        """Check both ports, then launch."""
        for port, option in self._ports():
            check_port(self.host, port, option)
        return self.launch()

    def launch(self) -> ViewerServer:
        """Start the server and wait until it listens; a port taken by then is one line too."""
        cmd = [
            str(rerun_binary()),
            "--serve-web",
            "--bind",
            self.host,
            "--port",
            str(self.grpc_port),
            "--web-viewer-port",
            str(self.web_port),
        ]
        if not ipaddress.ip_address(self.host).is_loopback:
            # The gRPC proxy answers only pages from localhost unless told which origin to trust.
            name = "*" if ipaddress.ip_address(self.host).is_unspecified else _url_host(self.host)
            cmd += ["--cors-allow-origin", f"http://{name}:{self.web_port}"]
        env = {**os.environ, "RUST_LOG": os.environ.get("RUST_LOG", "warn")}
        # Its own process group (start_new_session): a Ctrl-C in the terminal reaches only
        # this process, which then disconnects its recording before stopping the server
        # (else both log errors).
        with _signals_deferred():  # a SIGTERM inside Popen would leave the child unstoppable
            self._proc = subprocess.Popen(
                cmd,
                stdin=subprocess.DEVNULL,
                stdout=self._log,
                stderr=self._log,
                env=env,
                start_new_session=True,
            )
        deadline = time.monotonic() + START_TIMEOUT
        while not (
            _listening(self.host, self.grpc_port) and _answers_http(self.host, self.web_port)
        ):
            if self._proc.poll() is not None:
                self._failed()
            if time.monotonic() > deadline:
                self.stop()
                raise ServeError(
                    f"the rerun server did not listen on {self.host} within {START_TIMEOUT:.0f} s"
                )
            time.sleep(0.05)
        return self

    def _failed(self) -> None:
        """The child exited at start: name the taken port if that is why."""
        code = self._proc.returncode if self._proc is not None else None
        self._proc = None
        for port, option in self._ports():
            check_port(self.host, port, option)  # raises for a port now taken
        self._log.seek(0)
        last = _last_line(self._log.read())
        raise ServeError(f"the rerun server exited at start (code {code}): {last}")

    def wait(self) -> int:
        """Block until the server exits (Ctrl-C or SIGTERM end the wait); its exit code."""
        assert self._proc is not None
        return self._proc.wait()

    def stop(self) -> None:
        if self._proc is not None and self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._proc = None
        self._log.close()

    @property
    def pid(self) -> int | None:
        return self._proc.pid if self._proc is not None else None

    def __enter__(self) -> ViewerServer:
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()
