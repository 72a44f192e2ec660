"""Shared fixtures: the test params (a fixed copy, so tuning params.yaml breaks no unit test)
and one real SAPIEN world per test run (shader set-up costs seconds)."""

from __future__ import annotations

from pathlib import Path

import pytest

from homing.params import read_params, validate
from homing.sim.config import WorldConfig

ROOT = Path(__file__).resolve().parents[1]
PARAMS_FILE = ROOT / "tests" / "data" / "params.yaml"
"""A copy of params.yaml as the unit tests know it."""


@pytest.fixture(scope="session")
def params():
    from homing.experiment.config import Params

    return Params.load(PARAMS_FILE)


def world_params(**camera) -> dict:
    """The world section of the test params, with camera overrides."""
    data = read_params(PARAMS_FILE)["world"]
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
