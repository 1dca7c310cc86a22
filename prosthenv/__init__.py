"""prosthenv — an open benchmark for powered lower-limb prosthesis control.

Importing the package registers the Gymnasium environments (``prosthenv/TransfemoralWalk-v0`` and
its presets, :data:`PRESETS`).
"""

from importlib.metadata import PackageNotFoundError, version

import gymnasium as gym

try:
    __version__ = version("prosthenv")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+src"

#: Registered ids → their preset kwargs (any kwarg can still be overridden in ``gymnasium.make``).
PRESETS: dict[str, dict] = {
    "prosthenv/TransfemoralWalk-v0": {},
    # The thesis's hardware loop: 166 Hz control (physics 1 kHz / 6), insole 200 Hz + 5 ms, IMU 750 Hz.
    "prosthenv/TransfemoralWalkRealistic-v0": {"sensors": "realistic", "control_hz": 1000.0 / 6},
    "prosthenv/TransfemoralWalkRough-v0": {"terrain": {"type": "rough", "amplitude_m": 0.02}},
    "prosthenv/TransfemoralWalkSlope-v0": {"terrain": "slope"},
    "prosthenv/TransfemoralWalkStairs-v0": {"terrain": "stairs"},
    "prosthenv/TransfemoralWalkMixed-v0": {"terrain": "mixed", "obs_mode": "intent"},
    "prosthenv/TransfemoralWalkRandomSubject-v0": {"subject": "random"},
    # Heidarzadeh et al. 2019: transtibial amputee, powered ankle (sea=True: series-elastic actuator).
    "prosthenv/TranstibialWalk-v0": {},
}
_ENTRY = {"prosthenv/TranstibialWalk-v0": "prosthenv.envs.transtibial:TranstibialWalkEnv"}
ENV_IDS = tuple(PRESETS)

for _id, _kwargs in PRESETS.items():
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=_ENTRY.get(_id, "prosthenv.envs.transfemoral:TransfemoralWalkEnv"), kwargs=_kwargs,
                     disable_env_checker=False)
