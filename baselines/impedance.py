"""``impedance-fsm`` / ``impedance-fsm-tuned``: the 4-state impedance finite-state machine.

Per joint and state (``../shared/reference/impedance-fsm-osl.md``, Open Source Leg walking
controller; the same numbers as MyoSuite's MyoChallenge-2024 prosthesis controller):

    τ = −K (θ − θ_eq) − B θ̇        (K in N·m/rad, B in N·m·s/rad, θ_eq published in degrees)

States 1 early stance, 2 late stance, 3 early swing, 4 late swing. Transitions from the socket
load cell's axial force ``fz`` (negative under load, as in the published code and in our
``socket_fz`` observation) and the joint encoders, thresholds scaled to the user's weight ``BW``:

* 1 → 2 (foot flat): ``fz < −0.25 BW`` and ankle > 6° (dorsiflexed);
* 2 → 3 (unloading): ``fz > −0.15 BW``;
* 3 → 4 (knee extending): knee > 50° and knee velocity < 3 °/s;
* 4 → 1 (heel strike): ``fz < −0.4 BW`` or knee < 30° (``impedance-fsm-tuned``: knee < 10°).

The machine reads only the device's own sensors (no phase estimate, no reference). ``BW`` is the
user's body weight (``subject.mass · g``, configured on the device for its user). Torques are clipped to the device
limits. :data:`OSL_PUBLISHED` holds the published parameters (``impedance-fsm``), :data:`TUNED`
the same machine tuned for our model (``impedance-fsm-tuned``; how: its docstring).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from prosthenv.envs.observation import index
from prosthenv.params import GRAVITY

EARLY_STANCE, LATE_STANCE, EARLY_SWING, LATE_SWING = 1, 2, 3, 4


@dataclass(frozen=True)
class JointImpedance:
    """Stiffness K [N·m/rad], damping B [N·m·s/rad], equilibrium angle [deg]."""

    k: float
    b: float
    theta_eq_deg: float


@dataclass(frozen=True)
class ImpedanceFSMConfig:
    """Impedances per state (knee, ankle) and the transition thresholds (fractions of BW, degrees)."""

    knee: tuple[JointImpedance, JointImpedance, JointImpedance, JointImpedance]
    ankle: tuple[JointImpedance, JointImpedance, JointImpedance, JointImpedance]
    load_foot_flat: float = 0.25  # ×BW, 1 → 2
    ankle_foot_flat_deg: float = 6.0  # 1 → 2
    load_unload: float = 0.15  # ×BW, 2 → 3
    knee_extending_deg: float = 50.0  # 3 → 4
    knee_extending_vel_dps: float = 3.0  # °/s, 3 → 4
    load_heel_strike: float = 0.4  # ×BW, 4 → 1
    knee_heel_strike_deg: float = 30.0  # 4 → 1


OSL_PUBLISHED = ImpedanceFSMConfig(
    knee=(JointImpedance(99.372, 3.180, 5.0), JointImpedance(99.372, 1.272, 8.0),
          JointImpedance(39.749, 0.063, 60.0), JointImpedance(15.899, 3.816, 5.0)),
    ankle=(JointImpedance(19.874, 0.0, -2.0), JointImpedance(79.498, 0.063, -20.0),
           JointImpedance(7.949, 0.0, 25.0), JointImpedance(7.949, 0.0, 15.0)),
)
"""The published Open Source Leg parameters (for a 60 kg user; thresholds scale with BW)."""


TUNED = ImpedanceFSMConfig(
    knee=(JointImpedance(1550.3, 30.0, 3.0), JointImpedance(664.8, 30.0, 28.4),
          JointImpedance(181.8, 12.0, 51.6), JointImpedance(250.0, 12.0, 3.0)),
    ankle=(JointImpedance(291.2, 10.0, 3.7), JointImpedance(297.9, 10.0, -8.9),
           JointImpedance(80.9, 6.0, 18.0), JointImpedance(80.9, 6.0, -0.2)),
    knee_heel_strike_deg=10.0,
)
"""The same machine and thresholds, stiffnesses/equilibria tuned for our model in four stages:
``python scripts/tune_impedance_fsm.py --samples 80 --seed 0`` (random search over the script's
ranges; S1, training seeds 100–102, 20 strides), ``--samples 40 --seed 1 --subjects S1,S2
--strides 30 --around <best of stage 1>`` (±20 % refinement on both subjects), both ranked by strides
walked, then knee + ankle RMSE; and a third stage against over-speed (the diagnosed cause of the S2
falls: the walker at 1.55–2.4 m/s lands on a bent knee): one- and two-parameter changes of the
push-off and late-swing parameters, ``--around <stage 2> --candidates '[...]' --subjects S1,S2
--strides 100 --rank speed --train-seeds 100,…,107`` (16 training episodes, ranked by strides, then the
deviation from the target speed). Stage 3 changed state 4's knee (late swing) from 150.8 N·m/rad at
8.2° to 250 N·m/rad at 3°: 16/16 training episodes walked 100 strides (stage 2: 96.0 strides on
average), speed deviation 0.163 (0.240). Stage 4, against trips: the one S2 fall left was a toe drag in
early swing at over-speed (results/STATUS.md), so candidates that lift the toe sooner were ranked by
strides, then the mid-swing toe clearance (``--rank clearance``: 1st percentile over all swings) on
S1 and S2 × training seeds 100–109 × 100 strides; the early-swing ankle equilibrium 13° → 18° won
(20/20 episodes, clearance p1 19.6 mm vs 17.2). Stage 5 (stop 26), against the falls on the thesis's
166 Hz loop (``TransfemoralWalkRealistic-v0``): there the machine entered early stance in the air — the
late-swing knee passes 30° well before the foot lands, and the stance impedance then meets the ground
late in the control period — and fell at the first heel strike. With the knee threshold of the 4 → 1
transition at 10° instead of 30° (the load threshold unchanged): realistic loop, S1 and S2 × training
seeds 100–129 × 30 strides, 0 / 60 falls against 3 / 60 (at the first strides), 1.26 / 1.34 m/s against
1.18 / 1.30; ideal 200 Hz loop, S1 and S2 × training seeds 100–107 × 100 strides, 0 / 16 falls both ways,
knee RMSE 0.196 / 0.238 rad against 0.193 / 0.255 (results/STATUS.md "Stop 26"). Dampings fixed at the `pd` baseline's per-domain values.
Stiffer than published: the AMPRO3-like device and a 66–75 kg user need a stance knee of
≈ 1300 N·m/rad (published ≈ 99: the knee buckles, see results/)."""


class ImpedanceFSMPolicy:
    """Stateful policy: call :meth:`reset` at the start of every episode."""

    def __init__(self, env: gym.Env, config: ImpedanceFSMConfig = OSL_PUBLISHED) -> None:
        self.config = config
        u = env.unwrapped
        mode = getattr(u, "obs_mode", "prosthesis")
        self._i = {n: index(n, mode) for n in ("knee_angle", "ankle_angle", "knee_velocity", "ankle_velocity",
                                                "socket_fz", "domain")}
        self.bw = float(u.controller_subject.mass) * GRAVITY  # the user's weight, as configured on the device
        self._low, self._high = env.action_space.low, env.action_space.high
        c = config
        self._k = np.array([[j.k for j in c.knee], [j.k for j in c.ankle]])  # (2, 4)
        self._b = np.array([[j.b for j in c.knee], [j.b for j in c.ankle]])
        self._eq = np.radians([[j.theta_eq_deg for j in c.knee], [j.theta_eq_deg for j in c.ankle]])
        self.state: int | None = None

    def reset(self) -> None:
        self.state = None

    def _transition(self, knee_deg: float, knee_vel_dps: float, ankle_deg: float, fz: float) -> None:
        c, bw, s = self.config, self.bw, self.state
        if s == EARLY_STANCE and fz < -c.load_foot_flat * bw and ankle_deg > c.ankle_foot_flat_deg:
            self.state = LATE_STANCE
        elif s == LATE_STANCE and fz > -c.load_unload * bw:
            self.state = EARLY_SWING
        elif s == EARLY_SWING and knee_deg > c.knee_extending_deg and knee_vel_dps < c.knee_extending_vel_dps:
            self.state = LATE_SWING
        elif s == LATE_SWING and (fz < -c.load_heel_strike * bw or knee_deg < c.knee_heel_strike_deg):
            self.state = EARLY_STANCE

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        o = np.asarray(observation, dtype=np.float64)
        i = self._i
        q = np.array([o[i["knee_angle"]], o[i["ankle_angle"]]])
        qd = np.array([o[i["knee_velocity"]], o[i["ankle_velocity"]]])
        if self.state is None:  # first step of an episode: start in the state matching the load
            self.state = EARLY_STANCE if o[i["domain"]] > 0.5 else LATE_SWING
        self._transition(math.degrees(q[0]), math.degrees(qd[0]), math.degrees(q[1]), float(o[i["socket_fz"]]))
        k = self.state - 1
        tau = -self._k[:, k] * (q - self._eq[:, k]) - self._b[:, k] * qd
        return np.clip(tau, self._low, self._high).astype(np.float32), state
