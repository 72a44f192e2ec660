"""``homing replay PATH``: pick one episode from a file or a run root and show it in Rerun.

The viewer options are Rerun's own script options (``rr.script_add_args``: ``--save``,
``--connect``/``--url``, ``--stdout``, ``--headless``, ``--serve``), set up by
``rr.script_setup`` and closed by ``rr.script_teardown``, with two changes:

* ``--save`` writes to a temporary name and renames it over OUT.rrd only when complete.
* ``--serve`` and the native viewer listen on 127.0.0.1 unless ``--bind`` says otherwise:
  Rerun's Python serving and ``rr.spawn`` listen on every interface and take no address, so
  the ``rerun`` binary serves instead (see ``homing.records.serve``) and the episode reaches
  it through ``--connect``.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from homing.errors import HomingError, ServeError
from homing.records.errors import RecordError
from homing.records.reader import EpisodeRef, find_episode, list_episodes, read_episode
from homing.records.serve import (
    GRPC_PORT,
    LOOPBACK,
    WEB_PORT,
    ViewerServer,
    check_port,
    check_reachable,
    parse_address,
    spawn_viewer,
)

_TRIAL_DIR = "trial_"


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        port = 0
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not a TCP port (1-65535)")
    return port


def _address(text: str) -> str:
    try:
        return parse_address(text)
    except ServeError as err:
        raise argparse.ArgumentTypeError(str(err).removeprefix(f"--bind {text}: ")) from None


def add_parser(sub: argparse._SubParsersAction) -> None:
    import rerun as rr  # for its script options; imported only as the parser is built

    p = sub.add_parser(
        "replay",
        help="replay an episode log in the Rerun viewer",
        description="Replay one recorded episode in Rerun: a native viewer where there is a "
        "display, a saved .rrd (--save), a web viewer on this machine (--serve), or a running "
        "viewer (--connect).",
        conflict_handler="resolve",  # our --serve help replaces Rerun's
    )
    p.add_argument(
        "path", type=Path, help="an episode .mcap file, a trial_KK directory or a run root"
    )
    p.add_argument("--trial", type=int, help="trial number (default: the lowest present)")
    p.add_argument("--episode", type=int, help="episode number (default: the trial's last one)")
    p.add_argument(
        "--recover",
        action="store_true",
        help="read a torn or damaged file up to its last complete, undamaged chunk",
    )
    viewer = p.add_argument_group("viewer (Rerun's script options; choose one)")
    rr.script_add_args(viewer)
    viewer.add_argument(
        "--serve",
        action="store_true",
        help="serve a web viewer and the recording on this machine (127.0.0.1 unless --bind); "
        "prints the link to open",
    )
    serving = p.add_argument_group("where the viewer listens (--serve, or a native viewer)")
    serving.add_argument(
        "--bind",
        type=_address,
        default=LOOPBACK,
        metavar="ADDRESS",
        help=f"address to listen on (default {LOOPBACK}: this machine only). Any other address "
        "exposes the episode's images and data to anyone who can reach that address "
        "(0.0.0.0: every network this machine is on)",
    )
    serving.add_argument(
        "--web-port", type=_port, default=WEB_PORT, help=f"web viewer port (default {WEB_PORT})"
    )
    serving.add_argument(
        "--grpc-port",
        type=_port,
        default=GRPC_PORT,
        help=f"port of the viewer's gRPC server, which the web viewer reads from "
        f"(default {GRPC_PORT})",
    )
    p.set_defaults(func=run)


def select(path: Path, trial: int | None, episode: int | None) -> Path:
    """The episode file that PATH, --trial and --episode name (or one clear RecordError)."""
    if not path.exists():
        raise RecordError(f"{path}: no such file or directory")
    if path.is_file():
        if trial is not None or episode is not None:
            raise RecordError(f"{path}: is one episode file; --trial/--episode need a run root")
        return path
    root = path
    if path.name.startswith(_TRIAL_DIR) and path.name[len(_TRIAL_DIR) :].isdigit():
        root, in_dir = path.parent, int(path.name[len(_TRIAL_DIR) :])
        if trial is not None and trial != in_dir:
            raise RecordError(f"{path}: is trial {in_dir}, but --trial {trial} was given")
        trial = in_dir
    refs = list_episodes(root)
    if not refs:
        raise RecordError(f"{root}: no episode files (expected trial_KK/episode_EEEE.mcap)")
    if trial is None:
        trial = refs[0].trial
    if episode is None:
        in_trial = [r for r in refs if r.trial == trial]
        if not in_trial:
            find_episode(root, trial, 0)  # raises, listing the trials present
        episode = _last(in_trial).episode
    return find_episode(root, trial, episode).path


def _last(refs: list[EpisodeRef]) -> EpisodeRef:
    finished = [r for r in refs if r.finished]
    return (finished or refs)[-1]


def _has_display() -> bool:
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def check_args(args: argparse.Namespace) -> None:
    """Combinations and paths that cannot work, refused before any file is read."""
    if args.url is not None:
        args.connect = True  # a URL to connect to says --connect
    chosen = [
        name
        for name, on in (
            ("--save", args.save is not None),
            ("--serve", args.serve),
            ("--connect", args.connect),
            ("--stdout", args.stdout),
        )
        if on
    ]
    if len(chosen) > 1:
        raise HomingError(f"{' and '.join(chosen)} cannot be combined; choose one")
    if args.save is not None:
        out = Path(args.save)
        if out.is_dir():
            raise HomingError(f"--save {out}: is a directory; give a file name such as ep.rrd")
        if not out.parent.is_dir():
            raise HomingError(f"--save {out}: no directory {out.parent}; create it first")
    if not chosen and not args.headless and not _has_display():
        raise RecordError("no display for a viewer here; use --save OUT.rrd or --serve")
    if args.connect:
        check_reachable(args.url or f"rerun+http://{LOOPBACK}:{GRPC_PORT}/proxy")
    if args.serve:
        if args.grpc_port == args.web_port:
            raise ServeError(
                f"--grpc-port and --web-port are both {args.web_port}; they must differ"
            )
        check_port(args.bind, args.grpc_port, "--grpc-port")
        check_port(args.bind, args.web_port, "--web-port")


def run(args: argparse.Namespace) -> int:
    check_args(args)
    episode_file = select(args.path, args.trial, args.episode)
    ep = read_episode(episode_file, jpeg=True, recover=args.recover)
    if not len(ep):
        raise RecordError(
            f"{episode_file}: no complete step to replay; re-run the stage that wrote it"
        )

    import rerun as rr  # slow to import: only once the episode is known to be readable

    from homing.records import replay

    note = "" if ep.meta.complete else f" [incomplete: {ep.meta.reason}]"
    note = " [recovered]" + note if ep.recovered else note

    def say() -> None:  # once the sink is up: a failure before it stays one line
        print(
            f"replaying trial {ep.meta.trial} episode {ep.meta.episode}: {len(ep)} steps "
            f"from {episode_file}{note}",
            file=sys.stderr,
        )

    bp = replay.blueprint(len(ep.meta.actions))
    # Rerun's helpers take the sink from the namespace; copies keep the user's args intact.
    sink = argparse.Namespace(**vars(args))

    def setup() -> rr.RecordingStream:
        return rr.script_setup(
            sink, replay.APP_ID, recording_id=replay.recording_id(ep), default_blueprint=bp
        )

    if args.serve:
        code = None
        # Signals first: a SIGTERM between the server's start and the wait must stop it too.
        with _stop_on_signals(), ViewerServer(args.bind, args.grpc_port, args.web_port) as server:
            sink.serve, sink.connect, sink.url = False, True, server.grpc_url
            rec = setup()
            try:
                say()
                replay.send(rec, ep)
                rr.script_teardown(sink)
                where = "this machine only" if args.bind == LOOPBACK else f"{args.bind}: exposed"
                print(
                    f"web viewer: open {server.link} (listening on {where}; Ctrl-C to stop)",
                    file=sys.stderr,
                )
                code = server.wait()
            finally:
                rec.disconnect()  # before the server goes: no reconnecting client left behind
        if code is not None and code not in (0, -signal.SIGINT, -signal.SIGTERM):
            raise ServeError(f"the rerun server stopped with exit code {code}")
        return 0
    if args.save is not None:
        with replay.atomic_rrd(args.save) as tmp:
            sink.save = str(tmp)
            rec = setup()
            say()
            replay.send(rec, ep)
            rr.script_teardown(sink)
            rec.disconnect()  # closes the file (footer written) before it is renamed
        print(f"wrote {args.save}", file=sys.stderr)
        return 0
    if not (args.connect or args.stdout or args.headless):
        # A native viewer of our own on --bind (rr.spawn's listens on 0.0.0.0), then connect.
        sink.connect, sink.url = True, spawn_viewer(args.bind, args.grpc_port)
    rec = setup()
    say()
    try:
        replay.send(rec, ep)
    except RuntimeError as err:  # the viewer went away mid-send
        first = str(err).splitlines()[0]
        raise ServeError(f"the Rerun viewer stopped taking data: {first}") from None
    rr.script_teardown(sink)
    return 0


@contextmanager
def _stop_on_signals() -> Iterator[None]:
    """SIGTERM and SIGHUP end the wait like Ctrl-C does, so the server child is stopped."""

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    if sys.platform == "win32":
        previous = {}
    else:
        previous = {s: signal.signal(s, interrupt) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        yield
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
