import os

os.environ.setdefault("MUJOCO_GL", "osmesa")

import gymnasium as gym  # noqa: E402
import pytest  # noqa: E402

import prosthenv  # noqa: E402,F401

ENV_ID = "prosthenv/TransfemoralWalk-v0"


@pytest.fixture
def make_env():
    envs = []

    def _make(**kwargs):
        env = gym.make(ENV_ID, **kwargs)
        envs.append(env)
        return env

    yield _make
    for e in envs:
        e.close()
