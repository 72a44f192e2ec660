"""The action space A (section IV-D): three fixed pairs of wheel speeds, in the paper's order,
and, as an option of ours, two turns on the spot after them.

One home for the names and indices that the simulator (wheel speeds per action), the learner
(one network θ(a) per action) and the logs (action names) share.
"""

from enum import IntEnum

ACTIONS = ("Left_Forward", "Right_Forward", "Go_Forward")
"""A = [Left_Forward, Right_Forward, Go_Forward]: the action index is the position here."""

TURNS = ("Turn_Left", "Turn_Right")
"""Ours, an option: turns on the spot, indices 3 and 4 when the world defines them. Every
forward arc moves the robot on, so at the door it circles; a turn costs no path (SPL is in
metres). docs/notebook.md, 2026-12-22: a turn on the spot, measured."""


def misnamed(names: set[str] | dict | list) -> str | None:
    """Why ``names`` are not the paper's three and optionally the turns; None if they are."""
    unknown = sorted(set(names) - set(ACTIONS) - set(TURNS))
    missing = sorted(set(ACTIONS) - set(names))
    if unknown or missing:
        return (
            f"unknown actions {unknown}, missing {missing}; expected {list(ACTIONS)}"
            f" and optionally {list(TURNS)}"
        )
    return None


def action_set(names: set[str] | dict) -> tuple[str, ...]:
    """The paper's actions, then the turns among ``names``: the order of the action indices."""
    return ACTIONS + tuple(t for t in TURNS if t in names)


class Action(IntEnum):
    """Indices into A and into θ's first axis."""

    LEFT_FORWARD = 0
    RIGHT_FORWARD = 1
    GO_FORWARD = 2
