import os

os.environ.setdefault("MUJOCO_GL", "osmesa")

import gymnasium as gym  # noqa: E402
import pytest  # noqa: E402

import prosthenv  # noqa: E402,F401

ENV_ID = "prosthenv/TransfemoralWalk-v0"


@pytest.fixture(autouse=True, scope="session")
def _sb3_logs_in_pytest_tmp(tmp_path_factory):
    """SB3's default logger makes an empty ``$TMPDIR/SB3-<time>`` folder per ``learn``; keep them in
    pytest's own temporary tree (cleaned by pytest) instead of the machine's /tmp."""
    old = os.environ.get("SB3_LOGDIR")
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3_logs"))
    yield
    if old is None:
        os.environ.pop("SB3_LOGDIR", None)
    else:
        os.environ["SB3_LOGDIR"] = old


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
