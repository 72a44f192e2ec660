"""The ``homing`` command: one argparse subcommand per task.

To add a subcommand, write ``add_parser(sub)`` in its package (it calls
``sub.add_parser(name, ...)`` and ``set_defaults(func=run)`` with ``run(args) -> int``)
and list the module in ``SUBCOMMANDS``. Subcommand modules are imported when the parser
is built, so keep their heavy imports (sapien) inside ``run``; ``replay`` imports rerun
for its parser, to offer Rerun's own script options.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from homing.errors import HomingError

SUBCOMMANDS = ("homing.records.cli_replay", "homing.analysis.dvc_plots", "homing.experiment.probe")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="homing", description="Visual robot homing with Sarsa(λ), JDM and RBF features."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(name).add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except HomingError as err:
        # A user-fixable problem: one line, no traceback, exit code 2 (as argparse uses).
        message = " ".join(str(err).split())
        print(f"homing {args.command}: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
