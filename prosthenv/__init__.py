"""prosthenv — an open benchmark for powered lower-limb prosthesis control.

Importing the package registers the Gymnasium environments (``prosthenv/TransfemoralWalk-v0``).
"""

from importlib.metadata import PackageNotFoundError, version

import gymnasium as gym

try:
    __version__ = version("prosthenv")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+src"

ENV_IDS = ("prosthenv/TransfemoralWalk-v0",)

if "prosthenv/TransfemoralWalk-v0" not in gym.registry:
    gym.register(id="prosthenv/TransfemoralWalk-v0",
                 entry_point="prosthenv.envs.transfemoral:TransfemoralWalkEnv",
                 disable_env_checker=False)
