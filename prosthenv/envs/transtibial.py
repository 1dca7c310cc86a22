"""``prosthenv/TranstibialWalk-v0``: a transtibial amputee with a powered ankle (Heidarzadeh et al. 2019).

Everything as in :mod:`prosthenv.envs.transfemoral` (the same simulator, virtual human, terrain,
surfaces, sensors, disturbances, metrics) except the body and the actuator:

* Body (:func:`prosthenv.params.build_transtibial_body`): an intact thigh and the amputee's **own knee**
  on the prosthesis side (``p_knee``, driven by the virtual human like its other joints), the residual
  shank down to the socket (AP), then H19's prosthesis (Table IV): shank 0.24 m / 1.74 kg rigidly
  attached at the AP and a powered ankle ``p_ankle`` with a 1.09 kg foot.
* Action: ``Box(-150, 150, (1,))`` — the ankle torque [N·m] (+ dorsiflexing); with ``sea=True`` the
  **motor torque** [N·m] of H19's series-elastic actuator (Table V; ``Box(-1.58, 1.58, (1,))`` =
  150 N·m / (η N)) and the ankle receives the spring moment (:mod:`prosthenv.sea`). With ``sea=True,
  sea_command="torque"`` the action is again an ankle torque, ``Box(-150, 150, (1,))``: the **spring-torque
  command** τ*, which the device's own loop (:class:`prosthenv.sea.SpringTorqueLoop`, its firmware, at the
  control rate, reading the ankle and motor encoders and the insole's load) turns into the motor torque — so any ankle-torque
  controller runs on the series-elastic device unchanged, and the motor state stays inside the device (the
  observation is ``obs_mode`` "prosthesis" by default; "intent" and "sea" are allowed).
* Observation: the transfemoral fields (:data:`prosthenv.envs.observation.PROSTHESIS_FIELDS`); the
  IMU and load cell now sit at the socket on the shank (the IMU pitch is H19's shank angle θ), the
  knee channels are the intact knee (as a thigh–shank IMU pair would estimate it). With ``sea=True``
  and the motor-torque action (``obs_mode`` "sea") two fields follow: ``motor_angle`` θ_L = θ_m/N [rad] and ``motor_velocity``.
* ``info["torque"]`` is ``[0, ankle torque]`` (the knee is the human's), so the effort and work
  metrics count the device only; ``info["motor_torque"]`` is the SEA's motor torque (``sea=True``: the
  action, or the device loop's output with ``sea_command="torque"``);
  ``info["motor_torque_h19"]`` and ``info["motor_torque_h19_nse"]`` are H19's after-the-fact motor torques
  of the applied ankle torque, T_m (eq. 10, their θ_L estimate) and T_m^NSE (eq. 9) —
  :func:`prosthenv.sea.h19_motor_torques`, from the true ground moment and foot load. The knee RMSE in
  the metrics is the human's own knee tracking; the ankle RMSE is the device's.

Version history: v0 first release.
"""

from __future__ import annotations

import numpy as np

from prosthenv.envs.observation import OBS_MODES
from prosthenv.envs.transfemoral import TransfemoralWalkEnv
from prosthenv.params import TranstibialProsthesis, build_transtibial_body
from prosthenv.sea import SeriesElasticActuator, SpringTorqueLoop, h19_motor_torques

#: What the action commands with ``sea=True``: the motor torque, or the spring torque through the device's loop.
SEA_COMMANDS = ("motor", "torque")


class TranstibialWalkEnv(TransfemoralWalkEnv):
    """See the module docstring. Extra kwargs ``sea`` (bool, default False) and ``sea_command`` ("motor", the
    default, or "torque"; only with ``sea=True``)."""

    OBS_MODES_ALLOWED = ("prosthesis", "intent", "sea")  # "full" carries the transfemoral human's 4 torques

    def __init__(self, sea: bool = False, sea_command: str = "motor", obs_mode: str | None = None, **kwargs) -> None:
        if not isinstance(sea, bool):
            raise ValueError(f"sea must be True or False, got {sea!r}")
        if sea_command not in SEA_COMMANDS:
            raise ValueError(f"sea_command must be one of {SEA_COMMANDS}, got {sea_command!r}")
        if sea_command == "torque" and not sea:
            raise ValueError("sea_command='torque' needs sea=True (without the SEA the action is the ankle torque)")
        motor = sea and sea_command == "motor"
        if obs_mode is None:
            obs_mode = "sea" if motor else "prosthesis"
        if motor and obs_mode not in ("prosthesis", "sea"):
            raise ValueError(f"with sea=True the observation is obs_mode='sea' (prosthesis fields + motor state), "
                             f"got obs_mode={obs_mode!r}")
        if not sea and obs_mode == "sea":
            raise ValueError("obs_mode='sea' needs sea=True")
        #: The series-elastic actuator is simulated (``sea=True``), whatever the action commands.
        self.sea_in_loop = sea
        #: The action is the SEA's motor torque (``sea=True``, ``sea_command="motor"``): what a policy reads to
        #: know it must run its own torque loop. False on the stiff drive and with ``sea_command="torque"``.
        self.sea_enabled = motor
        self.device = TranstibialProsthesis()
        super().__init__(obs_mode="sea" if motor else obs_mode, **kwargs)
        limit = self.device.motor_torque_limit if motor else self.device.torque_peak
        self.torque_limit = np.array([limit])
        self.action_space = type(self.action_space)(-self.torque_limit.astype(np.float32),
                                                    self.torque_limit.astype(np.float32), dtype=np.float32)
        self.sea = SeriesElasticActuator(self.device)
        #: The device's spring-torque loop (``sea_command="torque"``), at the control rate.
        self.torque_loop = SpringTorqueLoop(self.device, float(self.dt)) if sea and not motor else None
        self._motor_cmd = 0.0
        self.ACTION_DOC = ("[SEA motor torque] in N·m" if motor else
                           "[ankle spring-torque command] in N·m" if sea else "[ankle torque] in N·m")

    def _body(self, subject):
        return build_transtibial_body(subject, self.device, sea=self.sea_in_loop)

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed, options=options)
        self.sea.reset(float(self.sim.qpos[8]), float(self.sim.qvel[8]))
        self._motor_cmd = 0.0
        if self.torque_loop is not None:
            self.torque_loop.reset()
        if self.obs_mode == "sea":
            obs = self._observation()
        return obs, info

    def _actuate(self, tau_h: np.ndarray, command: np.ndarray) -> np.ndarray:
        sim = self.sim
        if not self.sea_in_loop:
            sim.finish_step(np.concatenate([tau_h, command]), self.n_substeps)
            return np.array([0.0, float(command[0])])
        # SEA in the loop: the ankle gets the spring moment, updated at every physics step.
        tm, h = float(command[0]), 1.0 / self._physics_hz
        if self.torque_loop is not None:  # the device's firmware: its encoders now, its insole's last reading
            p = self.device
            tm = self.torque_loop(tm, float(sim.qpos[8]), float(sim.qvel[8]), self.sea.theta, self.sea.omega,
                                  float(self._sensed[11]))
            tm = min(max(tm, -p.motor_torque_limit), p.motor_torque_limit)
        self._motor_cmd = tm
        applied = [self.sea.step(tm, float(sim.qpos[8]), h)]

        def hook() -> None:
            tau = self.sea.step(tm, float(sim.qpos[8]), h)
            sim.data.ctrl[5] = tau
            applied.append(tau)

        sim.finish_step(np.concatenate([tau_h, applied[:1]]), self.n_substeps, substep_hook=hook)
        return np.array([0.0, float(np.mean(applied))])

    def _observation(self) -> np.ndarray:
        obs = super()._observation()
        if self.obs_mode == "sea":
            obs[len(OBS_MODES["prosthesis"]):] = (self.sea.theta, self.sea.omega)
        return obs

    def _info(self, fall: bool, terms: dict) -> dict:
        info = super()._info(fall, terms)
        fz, my = self._true_sensors[11], self._true_sensors[12]  # the prosthetic foot's load and ground moment
        nse, tm = h19_motor_torques(self.device, float(self._last_action[1]), float(my), bool(fz > 0.0))
        info["motor_torque_h19"], info["motor_torque_h19_nse"] = tm, nse
        if self.sea_in_loop:
            info["motor_torque"] = self._motor_cmd
        return info
