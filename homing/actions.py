"""The action space A (section IV-D): three fixed pairs of wheel speeds, in the paper's order.

One home for the names and indices that the simulator (wheel speeds per action), the learner
(one network θ(a) per action) and the logs (action names) share.
"""

from enum import IntEnum

ACTIONS = ("Left_Forward", "Right_Forward", "Go_Forward")
"""A = [Left_Forward, Right_Forward, Go_Forward]: the action index is the position here."""


class Action(IntEnum):
    """Indices into A and into θ's first axis."""

    LEFT_FORWARD = 0
    RIGHT_FORWARD = 1
    GO_FORWARD = 2
