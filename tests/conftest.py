"""Shared fixtures: one real SAPIEN world per test session (shader set-up costs seconds)."""

from __future__ import annotations

from pathlib import Path

import pytest

from homing.params import read_params, validate
from homing.sim.config import WorldConfig

ROOT = Path(__file__).resolve().parents[1]


def world_params(**camera) -> dict:
    """The world section of the project's params.yaml, with camera overrides."""
    data = read_params(ROOT / "params.yaml")["world"]
    data["camera"] = {**data["camera"], **camera}
    return data


@pytest.fixture(scope="session")
def world_cfg() -> WorldConfig:
    # Small images keep the tests fast; the geometry is the project's own.
    return validate(WorldConfig, world_params(width=80, height=60), "world")


@pytest.fixture(scope="session")
def env(world_cfg):
    from homing.sim import HomingEnv

    env = HomingEnv(config=world_cfg)
    yield env
    env.close()
