"""A template for benchmarking your own prosthesis controller with prosthenv (nothing to register).

Any file defining a class (or function) that takes the env and returns an object with
``predict(observation) -> (action, state)`` and ``reset()`` is a policy, named ``py:FILE.py:NAME``:

    prosthenv evaluate --policy py:examples/my_controller.py:SpringDamper --episodes 2 --strides 10
    prosthenv leaderboard --suite quick --policies pd,py:examples/my_controller.py:SpringDamper --out my_results
    MUJOCO_GL=osmesa prosthenv render --policy py:examples/my_controller.py:SpringDamper --out walk.mp4

or, from Python, ``prosthenv.baselines.make_policy("py:examples/my_controller.py:SpringDamper", env)``.
An importable module works too: ``py:mypackage.controllers:SpringDamper``. The leaderboard fingerprints
the file: edit it and ``prosthenv leaderboard ... --rerun-stale`` re-runs its runs.

The law here is spring-damper tracking of the reference the device computes at its phase estimate,
with stiffness and damping per domain (stance / swing, from the device's insole):

    τ_j = K_j(domain) · (q_j^ref(s) − q_j) + B_j(domain) · (q̇_j^ref(s) − q̇_j),      j ∈ {knee, ankle}

With these gains it is the built-in ``pd`` baseline written from scratch (its actions equal ``pd``'s;
``tests/test_user_policies.py``), so its leaderboard rows show what the template starts from. Replace
:meth:`SpringDamper.predict` with your law. The observation's fields are listed in
``prosthenv/envs/observation.py`` (``index(name, obs_mode)`` finds one); actions are torques in N·m.
(Damping the joint velocity instead of the tracking error's rate — a pure impedance — fell in 2 of 3
20-stride walks, S1 seeds 100–102, with stance / swing damping 5 / 3 and 3 / 2 N·m·s/rad.)
"""

from __future__ import annotations

from typing import Any

import numpy as np

from prosthenv.envs.observation import index


class SpringDamper:
    """Spring-damper tracking of the device's reference, gains per domain (see the module docstring)."""

    #: Env kwargs this controller needs, added unless the caller sets them (e.g. {"obs_mode": "intent"}
    #: for the terrain mode an intent-recognition front end would report).
    ENV_KWARGS: dict = {}
    #: What it can command: "knee_ankle" (the transfemoral envs), "ankle" (transtibial), "sea_motor".
    ACTUATIONS = ("knee_ankle",)
    #: (knee, ankle) stiffness [N·m/rad] and damping [N·m·s/rad] per domain.
    STIFFNESS = {"stance": (1500.0, 400.0), "swing": (250.0, 150.0)}
    DAMPING = {"stance": (30.0, 10.0), "swing": (12.0, 6.0)}

    def __init__(self, env) -> None:
        mode = env.unwrapped.obs_mode
        self._q = [index("knee_angle", mode), index("ankle_angle", mode)]
        self._v = [index("knee_velocity", mode), index("ankle_velocity", mode)]
        self._ref = [index("knee_desired", mode), index("ankle_desired", mode)]
        self._ref_v = [index("knee_desired_velocity", mode), index("ankle_desired_velocity", mode)]
        self._domain = index("domain", mode)
        self._low, self._high = env.action_space.low, env.action_space.high

    def reset(self) -> None:
        """Called at the start of every episode (this law keeps no state)."""

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        o = np.asarray(observation, dtype=np.float64)
        domain = "stance" if o[self._domain] > 0.5 else "swing"
        k, b = np.array(self.STIFFNESS[domain]), np.array(self.DAMPING[domain])
        tau = k * (o[self._ref] - o[self._q]) + b * (o[self._ref_v] - o[self._v])
        return np.clip(tau, self._low, self._high).astype(np.float32), state
