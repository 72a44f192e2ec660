"""``homing replay PATH``: pick one episode from a file or a run root and show it in Rerun."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from homing.records.errors import RecordError
from homing.records.reader import EpisodeRef, find_episode, list_episodes, read_episode

_TRIAL_DIR = "trial_"


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "replay",
        help="replay an episode log in the Rerun viewer",
        description="Replay one recorded episode in Rerun (a native viewer where there is a "
        "display, a saved .rrd, or a local web viewer).",
    )
    p.add_argument(
        "path", type=Path, help="an episode .mcap file, a trial_KK directory or a run root"
    )
    p.add_argument("--trial", type=int, help="trial number (default: the lowest present)")
    p.add_argument("--episode", type=int, help="episode number (default: the trial's last one)")
    out = p.add_mutually_exclusive_group()
    out.add_argument("--save", type=Path, metavar="OUT.rrd", help="write a recording, no viewer")
    out.add_argument("--serve", action="store_true", help="serve a web viewer on localhost")
    p.add_argument("--web-port", type=int, default=9090, help="web viewer port for --serve")
    p.add_argument(
        "--recover",
        action="store_true",
        help="read a torn file (writer killed) up to its last complete chunk",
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


def run(args: argparse.Namespace) -> int:
    episode_file = select(args.path, args.trial, args.episode)
    if args.save is None and not args.serve and not _has_display():
        raise RecordError("no display for a viewer here; use --save OUT.rrd or --serve")
    ep = read_episode(episode_file, jpeg=True, recover=args.recover)
    if not len(ep):
        raise RecordError(f"{episode_file}: no complete step to replay")
    from homing.records.replay import replay  # rerun is slow to import; only when needed

    note = "" if ep.meta.complete else f" [incomplete: {ep.meta.reason}]"
    print(
        f"replaying trial {ep.meta.trial} episode {ep.meta.episode}: {len(ep)} steps "
        f"from {episode_file}{note}",
        file=sys.stderr,
    )
    # Keep the recording alive: with --serve its gRPC server lives only as long as it does.
    rec, link = replay(ep, save=args.save, serve=args.serve, web_port=args.web_port)
    if args.save is not None:
        print(f"wrote {args.save}", file=sys.stderr)
    elif args.serve:
        print(f"web viewer: open {link} (Ctrl-C to stop)", file=sys.stderr)
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            pass
    del rec  # shuts the gRPC server down
    return 0
