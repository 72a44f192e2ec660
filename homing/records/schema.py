"""What a log contains: topics, the ``homing.Step`` protobuf schema and fixed names.

``homing.Step`` is built at runtime from a ``FileDescriptorProto`` (no protoc on the
machines), so the schema written into each MCAP file is exactly this description.
Field numbers are part of the file format: add new fields, never renumber.
"""

from __future__ import annotations

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

from homing.actions import ACTIONS as _ACTIONS

SCHEMA_VERSION = "2"
"""Bumped when a change to the layout needs the reader to branch. Version 2: every homing
metadata record carries its own CRC (``crc32``), and a record without one is damage."""
READABLE_VERSIONS = ("1", "2")
"""Versions this reader reads (1: metadata without CRCs)."""

ACTIONS = _ACTIONS
"""Default action names, in action-index order (homing.actions, section IV-D)."""

REWARD_PARTS = ("cost", "delta_jdm", "position", "punishment", "total")
"""The parts of the reward (paper eq. 12 plus the wandering punishment); ``total`` is r."""

TOPIC_IMAGE = "/camera/image"
TOPIC_POSE = "/robot/pose"
TOPIC_STEP = "/step"

META_RUN = "homing.run"
META_ARENA = "homing.arena"
META_EPISODE = "homing.episode"

FRAME_WORLD = "world"
FRAME_CAMERA = "camera"

PHI_DTYPES = {0: "float32", 1: "float16"}
"""``Step.phi_dtype`` → numpy dtype of the little-endian bytes in ``Step.phi``."""

_D = descriptor_pb2.FieldDescriptorProto
# (name, number, type, label); the label is LABEL_OPTIONAL unless given.
_STEP_FIELDS: list[tuple[str, int, int, int]] = [
    ("trial", 1, _D.TYPE_UINT32, _D.LABEL_OPTIONAL),
    ("episode", 2, _D.TYPE_UINT32, _D.LABEL_OPTIONAL),
    ("step", 3, _D.TYPE_UINT32, _D.LABEL_OPTIONAL),
    ("action", 4, _D.TYPE_UINT32, _D.LABEL_OPTIONAL),
    ("action_name", 5, _D.TYPE_STRING, _D.LABEL_OPTIONAL),
    ("reward_total", 6, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("reward_cost", 7, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("reward_delta_jdm", 8, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("reward_position", 9, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("reward_punishment", 10, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("jdm", 11, _D.TYPE_DOUBLE, _D.LABEL_REPEATED),  # m×3, row-major (view, channel)
    ("jdm_mean", 12, _D.TYPE_DOUBLE, _D.LABEL_REPEATED),  # m, eq. (10)
    ("q", 13, _D.TYPE_DOUBLE, _D.LABEL_REPEATED),  # |A|
    ("epsilon", 14, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("alpha", 15, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("exploratory", 16, _D.TYPE_BOOL, _D.LABEL_OPTIONAL),
    ("terminated", 17, _D.TYPE_BOOL, _D.LABEL_OPTIONAL),
    ("truncated", 18, _D.TYPE_BOOL, _D.LABEL_OPTIONAL),
    ("x", 19, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("y", 20, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("yaw", 21, _D.TYPE_DOUBLE, _D.LABEL_OPTIONAL),
    ("phi", 22, _D.TYPE_BYTES, _D.LABEL_OPTIONAL),  # little-endian, dtype from phi_dtype
    ("phi_dtype", 23, _D.TYPE_UINT32, _D.LABEL_OPTIONAL),  # key of PHI_DTYPES
]


def _build_step_class() -> type:
    fdp = descriptor_pb2.FileDescriptorProto(
        name="homing/step.proto", package="homing", syntax="proto3"
    )
    msg = fdp.message_type.add(name="Step")
    for name, number, ftype, label in _STEP_FIELDS:
        msg.field.add(name=name, number=number, type=ftype, label=label)
    # A private pool: another module may build a different "homing.Step" in the default one.
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fdp)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName("homing.Step"))


Step = _build_step_class()
"""The per-step protobuf message class (``homing.Step``)."""
