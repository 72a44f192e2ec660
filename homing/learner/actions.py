"""The action space A (section IV-D), in the paper's order."""

from enum import IntEnum


class Action(IntEnum):
    """A = [Left_Forward, Right_Forward, Go_Forward]; indices into θ's first axis."""

    LEFT_FORWARD = 0
    RIGHT_FORWARD = 1
    GO_FORWARD = 2
