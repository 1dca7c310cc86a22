"""``prosthenv/TransfemoralWalk-v0``: a virtual amputee walks on whatever the prosthesis does.

## Description
A planar (sagittal) human–prosthesis walker in MuJoCo: head–arms–trunk with an unactuated floating
base at the hips, a sound left leg (hip, knee, ankle), a residual right thigh (hip) rigidly attached
to an AMPRO3-like powered knee–ankle prosthesis. A built-in virtual human
(:mod:`prosthenv.human`, a whole-body inverse-dynamics QP) drives the four human joints every
control step to walk at a target speed while keeping balance; **the agent controls only the
prosthesis knee and ankle torques**. A dead or badly-controlled device makes the person fall.

## Action space
``Box(-τ_max, τ_max, (2,), float32)``: prosthesis [knee, ankle] torque in N·m, bounded by the
torque limits (≈ 120 / 175 N·m: motor 1 N·m × 120:1 / 175:1). Out-of-range actions are clipped
(and counted in ``info["clipped"]``); NaN/inf actions raise ``ValueError``. Agents should rescale
(e.g. ``gymnasium.wrappers.RescaleAction``). Positive = knee flexion / ankle dorsiflexion.

## Observation space
``Box(-inf, inf, (19,), float32)`` by default (``obs_mode="prosthesis"``), field names and units in
:data:`prosthenv.envs.observation.PROSTHESIS_FIELDS`:

| idx | field | unit |
|---|---|---|
| 0–3 | knee, ankle angle; knee, ankle velocity (encoders) | rad, rad/s |
| 4–7 | socket IMU: pitch, pitch rate, specific force x, z (socket frame) | rad, rad/s, m/s² |
| 8–10 | socket load cell: Fx, Fz, My (socket frame) | N, N, N·m |
| 11–12 | insole: vertical ground force, pitch moment about the ankle | N, N·m |
| 13–14 | phase estimate s ∈ [0, 1], domain (1 stance / 0 swing) | – |
| 15–18 | desired knee, ankle angle and velocity at s | rad, rad/s |

``obs_mode="full"`` appends the privileged state (26 entries,
:data:`~prosthenv.envs.observation.FULL_EXTRA_FIELDS`).

## Rewards (every term also in ``info["reward_terms"]``)
``r = w_track · exp(-(e_knee² + e_ankle²) / σ²) + w_alive − w_effort · Σ (τ_i / τ_max,i)²
− w_speed · ((v̄ − v*) / v*)²``,
``e`` the tracking error against the reference at the estimated phase, σ = 0.1 rad; ``v̄`` the
human's forward speed low-passed over one stride (``VirtualHuman.mean_speed``), ``v*`` the target
speed; defaults ``w_track = 1, w_alive = 1, w_effort = 0.1, w_speed = 0`` (kwarg ``reward_weights``).
Why: tracking is the benchmark's metric, ``alive`` pays for every step not fallen (a fall ends the
episode and forfeits the rest), the effort term keeps torques off the limits. ``speed`` (off by
default) is for agents: a residual agent can buy tracking by changing the walking speed, and a gait
far from the human's chosen speed is closer to a fall (results/STATUS.md, issue 7).
A fall step pays only its effort term.

## Termination and truncation
``terminated`` on a fall: hip below 60 % of the reference hip height, trunk pitched more than 0.7 rad,
or any body other than the feet touching the ground. ``truncated`` after ``max_strides`` completed
strides (prosthesis heel strike to the next) or ``max_time`` seconds.

## Info
``phase``, ``domain`` ("stance"/"swing"), ``desired`` and ``actual`` prosthesis angles (rad),
``fall``, ``strides``, ``reward_terms``, ``clipped`` (count this episode), ``torque`` (applied),
``time``, ``hip_x``, ``grf_z`` (total vertical ground force, N), ``weight`` (N), ``human_phase``,
``event`` ("heel_strike"/"toe_off"/""), ``qp_failures`` (human QP steps that kept the previous
torques), ``dt`` (control period, s).

## Arguments (all ``gymnasium.make`` kwargs)
``subject`` ("S1", "S2" or a dict height/mass/sex), ``speed`` (m/s, default Froude-scaled ≈ 1.2),
``max_strides`` (100), ``max_time`` (s, default from the stride time), ``control_hz`` (200),
``human_hz`` (None = ``control_hz``: the virtual human re-solves its QP at this rate and holds its
torques in between; a lower rate must divide ``control_hz`` — at 100 Hz, the default before, the
10 ms hold made the walker fragile: ``results/STATUS.md``, "The human re-plans at the control rate"),
``physics_hz`` (1000), ``obs_mode`` ("prosthesis"|"full"), ``reward_weights`` (dict),
``init_noise`` (0.02: uniform initial-state perturbation scale), ``render_mode`` ("rgb_array"),
``width``/``height`` of renders,
``terrain`` (name or dict, :mod:`prosthenv.terrain`: flat, slope, stairs, rough, heidarzadeh, mixed),
``surface`` (rubber_floor, track, grass, sidewalk or a dict of overrides), ``subject="random"``
(drawn at every reset, :data:`prosthenv.params.RANDOM_SUBJECT_RANGES`), ``controller_subject``
(the subject the device's model-based controllers are built for — model mismatch; default: the
simulated one), ``sensors`` ("ideal" | "realistic" | dict, :mod:`prosthenv.sensors`),
``obs_mode="intent"`` (appends the terrain mode one-hot and stair rise of the prosthesis's current step,
the ramp ground angle, and the sound leg's step mode and rise — :data:`prosthenv.envs.observation.INTENT_FIELDS`),
``disturbance`` (dict, :mod:`prosthenv.disturbance`: pushes on the torso at every prosthesis toe-off
and an obstacle appearing at every prosthesis heel strike — Azimi et al. 2019's protocol; or
horizontal pushes at random times, a seeded domain randomisation for training agents),
``human_config`` (a :class:`prosthenv.human.HumanConfig` or a dict of overrides of its defaults, e.g.
``{"fp_kv": 0.4}`` — the virtual human's gains; every published number uses the defaults).

Terrain: the observation's reference fields stay the *level* reference (a device without intent
recognition); ``info["desired"]`` — the RMSE target — is the terrain-appropriate reference
(:mod:`prosthenv.adaptation`), and ``info`` carries ``mode`` (the terrain mode of the prosthesis's current step:
from its take-off to the landing the person plans), ``ground_angle``, ``terrain`` (id and
parameters), ``surface``, ``subject`` and ``disturbance`` (the last four in the reset info). Draw order at reset (all from ``np_random``): subject,
terrain, initial state, sensor biases.

## Version history
* v0: first release (flat ground); terrain/surface/subject/sensor kwargs added with defaults that
  leave the flat-ground trajectories bitwise unchanged.
* v0, later change (terrain only; flat ground still bitwise unchanged): the terrain context is per leg
  (each leg's step, :class:`prosthenv.adaptation.TerrainContext`), the virtual human plans footholds
  (:mod:`prosthenv.footholds`), and the ``obs_mode="intent"`` block grew from 7 to 13 entries (the sound
  leg's step added). Terrain results and intent-trained agents from before are not comparable.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from prosthenv.adaptation import TerrainContext
from prosthenv.disturbance import OBSTACLE_MAX_M, parse_disturbance
from prosthenv.envs.observation import OBS_MODES, index
from prosthenv.human import HumanConfig, VirtualHuman, parse_human_config
from prosthenv.initial import reference_state
from prosthenv.params import CONTACT_RADIUS, Prosthesis, build_body, make_subject, random_subject
from prosthenv.sensors import N_SENSOR, SensorModel
from prosthenv.model.mujoco_model import HFIELD_Z_RANGE
from prosthenv.terrain import MODES, height_bound, make_terrain, parse_surface, parse_terrain
from prosthenv.phase import STANCE, PhaseEstimator
from prosthenv.reference import GaitReference
from prosthenv.sim import WalkerSim

DEFAULT_REWARD_WEIGHTS = {"track": 1.0, "alive": 1.0, "effort": 0.1, "speed": 0.0}
START_PHASE = 0.8  # start in prosthesis mid-swing, sound foot flat in mid-stance
TRACK_SIGMA = 0.1
ALPHA_TAU = 0.3  # s, low-pass of the ground angle the human (and intent recognition) perceives
ANGLE_SNAP = 1e-4  # rad: a low-passed angle this close to its target is set to it (0 again off the ramp)
MIN_STANCE_S = 0.15  # s on the ground before a foot's lift-off counts as a toe-off (a new step)
TERRAIN_DX = 0.04  # m, terrain height-field resolution


def _low_pass(y: float, target: float, a: float) -> float:
    """One first-order low-pass step with gain ``a``, snapped to the target within ``ANGLE_SNAP``."""
    y += a * (target - y)
    return target if abs(target - y) < ANGLE_SNAP else y


class TransfemoralWalkEnv(gym.Env):
    """See the module docstring (it is this environment's documentation)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, subject: str | dict = "S1", speed: float | None = None, max_strides: int = 100,
                 max_time: float | None = None, control_hz: float = 200.0, physics_hz: float = 1000.0,
                 human_hz: float | None = None,
                 obs_mode: str = "prosthesis", reward_weights: dict | None = None, init_noise: float = 0.02,
                 render_mode: str | None = None, width: int = 640, height: int = 480,
                 human_config: HumanConfig | dict | None = None, terrain: str | dict | None = None,
                 surface: str | dict | None = None, sensors: str | dict | None = None,
                 controller_subject: str | dict | None = None, disturbance: dict | None = None) -> None:
        if obs_mode not in self.OBS_MODES_ALLOWED:
            raise ValueError(f"unknown obs_mode {obs_mode!r}; allowed: {list(self.OBS_MODES_ALLOWED)}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        ratio = physics_hz / control_hz
        if control_hz <= 0 or physics_hz <= 0 or abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"physics_hz ({physics_hz}) must be a positive integer multiple of control_hz ({control_hz})")
        if human_hz is None:
            human_hz = control_hz
        hratio = control_hz / human_hz if human_hz > 0 else 0.0
        if human_hz <= 0 or abs(hratio - round(hratio)) > 1e-9 or round(hratio) < 1:
            raise ValueError(f"control_hz ({control_hz}) must be a positive integer multiple of human_hz ({human_hz})")
        self.human_every = int(round(hratio))
        if not (isinstance(max_strides, int) and max_strides >= 1):
            raise ValueError(f"max_strides must be a positive int, got {max_strides!r}")
        weights = dict(DEFAULT_REWARD_WEIGHTS)
        for k, v in (reward_weights or {}).items():
            if k not in weights:
                raise ValueError(f"unknown reward weight {k!r}; allowed: {sorted(weights)}")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"reward weight {k!r} must be a finite number, got {v!r}")
            weights[k] = float(v)
        self.reward_weights = weights
        self.terrain_params = parse_terrain(terrain)
        self.surface = parse_surface(surface)
        self.disturbance = parse_disturbance(disturbance)
        self.random_subject = subject == "random"
        self._speed_arg, self._human_config, self._physics_hz = speed, parse_human_config(human_config), physics_hz
        self.n_substeps = int(round(ratio))
        self.dt = 1.0 / control_hz
        self.max_strides = max_strides
        self._max_time_arg = max_time
        self.sensors = SensorModel(sensors, self.dt)
        self._controller_subject = None if controller_subject is None else make_subject(controller_subject)
        # A random subject is drawn at every reset; until then the walker is built for S1.
        self._renderer: mujoco.Renderer | None = None
        self._build(make_subject("S1" if self.random_subject else subject))
        self.obs_mode = obs_mode
        self.init_noise = float(init_noise)
        self.torque_limit = self.body_model.prosthesis.torque_limit.astype(np.float64)
        self.action_space = gym.spaces.Box(-self.torque_limit.astype(np.float32), self.torque_limit.astype(np.float32),
                                           dtype=np.float32)
        n = len(OBS_MODES[obs_mode])
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (n,), dtype=np.float32)
        self.render_mode = render_mode
        self._width, self._height = width, height
        self._terrain_dirty = False
        self._true_sensors = np.zeros(N_SENSOR)
        self._last_action = np.zeros(2)  # prosthesis joint torques (knee, ankle) applied last step
        self._contacts = None
        self._i_desired = [index("knee_desired"), index("ankle_desired")]
        self._i_actual = [index("knee_angle"), index("ankle_angle")]

    def _build(self, subject) -> None:
        """(Re)build everything that depends on the simulated subject (one compiled model per subject;
        terrain heights are rewritten into it at every reset)."""
        self.subject = subject
        self.body_model = self._body(subject)
        self.reference = GaitReference(self.body_model, speed=self._speed_arg)
        ref = self.reference
        self.max_time = (self._max_time_arg if self._max_time_arg is not None
                         else 1.5 * (self.max_strides + 1) * ref.stride_time)
        grid = None
        if self.terrain_params["type"] != "flat":
            length = 1.5 * 1.5 * ref.speed * self.max_time + 10.0  # walkway for a 50 % faster walker
            length = TERRAIN_DX * math.ceil(length / TERRAIN_DX)
            z_range = max(HFIELD_Z_RANGE, 2.0 * (height_bound(self.terrain_params, length) + 1.0))
            grid = (-2.0, length, int(round(length / TERRAIN_DX)) + 1, z_range)
        self._terrain_grid = grid
        surf = self.surface
        dist = self.disturbance
        obstacle = (dist["obstacle_length_m"], OBSTACLE_MAX_M) if dist and dist["obstacle_m"] > 0 else None
        self.sim = WalkerSim(self.body_model, timestep=1.0 / self._physics_hz, friction=surf["friction"],
                             solref=(surf["timeconst"], surf["dampratio"]), terrain_grid=grid, obstacle=obstacle)
        self.human = VirtualHuman(self.sim, ref, self._human_config)
        self._felt = self.human.pros_dof - 7  # (knee, ankle) entries the human feels through the socket
        self.phase = PhaseEstimator(ref.phase_at, ref.toe_off, self.sim.weight, dt=self.dt,
                                    heel_strike_cop_max=0.5 * self.body_model.geometry["toe_x"])
        self._fall_height = 0.6 * ref.hip_height
        if self._renderer is not None:  # a new model: the renderer's GPU copy is stale
            self._renderer.close()
            self._renderer = None

    @property
    def controller_subject(self):
        """The subject the *device* is configured for (``controller_subject`` kwarg; default: the
        simulated one). Model-based baselines build their models from :attr:`controller_body_model`."""
        return self._controller_subject or self.subject

    @property
    def controller_body_model(self):
        if self._controller_subject is None:
            return self.body_model
        return self._body(self._controller_subject)

    #: Observation layouts this env builds (:data:`prosthenv.envs.observation.OBS_MODES`).
    OBS_MODES_ALLOWED: tuple[str, ...] = ("prosthesis", "full", "intent")
    #: What one action is (for error messages); subclasses with other actuators override it.
    ACTION_DOC = "[knee, ankle] torque in N·m"

    def _body(self, subject):
        """The simulated body for ``subject`` (the transfemoral amputee with the AMPRO3-like device)."""
        return build_body(subject, Prosthesis())

    def _actuate(self, tau_h: np.ndarray, command: np.ndarray) -> np.ndarray:
        """Integrate one control period with the human torques and the (clipped) prosthesis command;
        return the prosthesis joint torques (knee, ankle) actually applied."""
        self.sim.finish_step(np.concatenate([tau_h, command]), self.n_substeps)
        return command

    # -- gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        # Draw order (fixed): subject, terrain, initial state, sensor biases.
        if self.random_subject:
            self._build(random_subject(rng))
        if self._terrain_grid is not None:
            x0, length = self._terrain_grid[:2]
            self.terrain = make_terrain(self.terrain_params, length, rng, x0=x0, dx=TERRAIN_DX)
            self.sim.use_terrain(self.terrain)
            self._terrain_dirty = True
        else:
            self.terrain = make_terrain(self.terrain_params, 0.0, rng)
        self.human.terrain = self.terrain
        self._alpha = self._pitch = 0.0
        self.context = self.human.context = TerrainContext()
        self._down_time = [0.0, 0.0]
        self._takeoff: list[float | None] = [None, None]  # toe x at each foot's last toe-off
        self._step_key: list[tuple | None] = [None, None]  # (take-off, landing) the step mode was read for
        ref = self.reference
        q, qd = reference_state(self.sim, ref, START_PHASE, rng=self.np_random, noise=self.init_noise)
        s_start = ref.toe_off if START_PHASE >= ref.toe_off else 0.0
        self.phase.reset(START_PHASE, q[0], ref.hip(START_PHASE)[0] - ref.hip(s_start)[0])
        self.human.reset(START_PHASE)
        self._last_action = np.zeros(2)
        self._clipped = 0
        self._time = 0.0
        self._step_count = 0
        self._tau_h = np.zeros(self.human.nu)
        self._x0 = float(q[0])
        self._contacts = self.sim.contacts()
        self._p_down = bool(self._contacts.active[2:].any())  # prosthetic foot on the ground (true)
        self._push_left = 0
        self.sim.push(None)
        if self.sim.obstacle_mocap >= 0:
            self.sim.place_obstacle(-10.0, -1.0, 0.0)  # parked under the floor behind the start
        self.sensors.reset(rng)
        self._update_context()
        self._measure()
        obs = self._observation()
        info = self._info(fall=False, terms={k: 0.0 for k in DEFAULT_REWARD_WEIGHTS})
        # The episode's world (reset info only): terrain id + parameters, surface, subject.
        info.update(terrain=self.terrain.info(), surface=dict(self.surface), disturbance=self.disturbance,
                    subject={"name": self.subject.name, "height": self.subject.height, "mass": self.subject.mass,
                             "sex": self.subject.sex})
        return obs, info

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape} = {self.ACTION_DOC}, "
                             f"got shape {np.shape(action)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite (no NaN/inf), got {a.tolist()}")
        clipped = np.clip(a, -self.torque_limit, self.torque_limit)
        if np.any(clipped != a):
            self._clipped += 1
        sim = self.sim
        sim.begin_step()
        ev = self.phase.event
        self.human.advance_phase(self.dt, ev == "heel_strike", ev == "toe_off")
        self.human.felt_prosthesis_torque = self._last_action[self._felt]
        if self._step_count % self.human_every == 0:  # the human re-plans at human_hz (zero-order hold)
            self._tau_h = self.human.torques(sim.contacts(forces=False))
        tau_h = self._tau_h
        self._step_count += 1
        if self._push_left > 0:  # a disturbance push in progress (A19 protocol)
            self._push_left -= 1
            if self._push_left == 0:
                sim.push(None)
        self._last_action = self._actuate(tau_h, clipped)
        self._time += self.dt

        self._contacts = sim.contacts()
        if self.disturbance is not None:
            self._disturb()
        self._update_context()
        self._measure()
        self.phase.update(float(sim.qpos[0]), self._sensed[11], self._sensed[12])

        q = sim.qpos
        ground = self.terrain.height_at(float(q[0])) if math.isfinite(q[0]) else 0.0
        fall = bool(not np.all(np.isfinite(q)) or q[1] - ground < self._fall_height or abs(q[2]) > 0.7
                    or self._contacts.other)
        obs = self._observation()
        e = obs[self._i_desired] - obs[self._i_actual]
        w = self.reward_weights
        terms = {
            "track": w["track"] * math.exp(-float(e @ e) / TRACK_SIGMA**2),
            "alive": w["alive"],
            "effort": -w["effort"] * float(np.sum((clipped / self.torque_limit) ** 2)),
            "speed": -w["speed"] * float((self.human.mean_speed - self.human.speed) / self.human.speed) ** 2,
        }
        reward = float(sum(terms.values())) if not fall else terms["effort"]
        truncated = bool(not fall and (self.strides >= self.max_strides or self._time >= self.max_time - 1e-9))
        return obs, reward, fall, truncated, self._info(fall, terms)

    # -- helpers ---------------------------------------------------------------------------------
    @property
    def mode(self) -> str:
        """Terrain mode of the prosthesis's current step (``info["mode"]``)."""
        return self.context.steps[1][0]

    @property
    def strides(self) -> int:
        """Completed prosthesis strides (heel strike to heel strike) this episode."""
        return max(self.phase.heel_strikes - 1, 0)

    def _disturb(self) -> None:
        """Pushes at true prosthesis toe-off, an obstacle at true prosthesis heel strike
        (:mod:`prosthenv.disturbance`); acts from the next control step on."""
        d, sim = self.disturbance, self.sim
        if d["random_push_rate_hz"] > 0.0 and self.strides >= d["start_stride"] and self._push_left == 0:
            if self.np_random.random() < d["random_push_rate_hz"] * self.dt:
                sim.push((float(self.np_random.uniform(-1.0, 1.0)) * d["random_push_n"], 0.0))
                self._push_left = max(int(round(d["random_push_duration_s"] / self.dt)), 1)
        down = bool(self._contacts.active[2:].any())
        if down != self._p_down and self.strides >= d["start_stride"]:
            if not down and (d["push_x_n"] or d["push_z_n"]):
                sim.push((d["push_x_n"], d["push_z_n"]))
                self._push_left = max(int(round(d["push_duration_s"] / self.dt)), 1)
            elif down and d["obstacle_m"] > 0:
                x = float(sim.contact_point_pos()[3, 0]) + CONTACT_RADIUS + d["obstacle_gap_m"]
                ground = self.terrain.ground_max(x, x + d["obstacle_length_m"])
                sim.place_obstacle(x, ground, d["obstacle_m"])
        self._p_down = down

    def _update_context(self) -> None:
        """The terrain context (:class:`prosthenv.adaptation.TerrainContext`) — what the human sees (it
        adapts its gait) and what the terrain-appropriate reference is built from: each leg's step
        (the ground from the toe at its take-off to the toe at the landing the person plans, read
        through the swing and kept through the following stance), the ramp
        ground angle and the stair pitch ahead of the hip (both low-passed)."""
        t = self.terrain
        if t.flat:
            return
        x = float(self.sim.qpos[0])
        if not math.isfinite(x):
            x = 0.0
        a = min(self.dt / ALPHA_TAU, 1.0)
        target = math.atan(t.slope(x + 0.3, 1.0)) if t.mode(x) in ("ramp_up", "ramp_down") else 0.0
        self._alpha = _low_pass(self._alpha, target, a)
        self._pitch = _low_pass(self._pitch, t.pitch(x), a)
        steps = list(self.context.steps)
        active = self._contacts.active
        for k in (0, 1):  # sound, prosthesis
            if active[2 * k] or active[2 * k + 1]:
                self._down_time[k] += self.dt
                continue
            if self._down_time[k] >= MIN_STANCE_S:  # a toe-off (not the end of a scuff)
                self._takeoff[k] = float(self.sim.data.geom_xpos[self.sim.contact_geoms[2 * k + 1], 0])
            self._down_time[k] = 0.0
            land = self.human.foothold[k]  # where the person will put this foot (heel x), None = not planned
            if land is not None and self._takeoff[k] is not None:
                key = (self._takeoff[k], round(land * 100.0) / 100.0)  # to the cm
                if key != self._step_key[k]:
                    self._step_key[k] = key
                    steps[k] = t.step_mode(self._takeoff[k], key[1] + self.human.foot_length)
        c = self.context
        if (steps[0], steps[1]) != c.steps or self._alpha != c.alpha or self._pitch != c.pitch:
            self.context = self.human.context = TerrainContext((steps[0], steps[1]), self._alpha, self._pitch)

    def _measure(self) -> None:
        """The 13 sensor channels, true and as measured (:mod:`prosthenv.sensors`)."""
        sim = self.sim
        q, v = sim.qpos, sim.qvel
        fz, my = sim.foot_load(self._contacts, "p")
        true = self._true_sensors
        true[0:2], true[2:4] = q[7:9], v[7:9]
        true[4:8], true[8:11], true[11], true[12] = sim.socket_imu(), sim.socket_wrench(), fz, my
        self._sensed = self.sensors(true, self.np_random)

    def _observation(self) -> np.ndarray:
        sim, ph, ref = self.sim, self.phase, self.reference
        q, v = sim.qpos, sim.qvel
        s = ph.s
        r = ref.leg_at(s)  # [q(3), dq/ds(3), ...] of the prosthesis leg at its phase
        s_dot = max(float(v[0]), 0.0) / ref.hip(s)[2]
        # The observation carries the *level* reference (a device without intent recognition); the
        # RMSE target is the terrain-appropriate one (level + adaptation offsets, prosthenv.adaptation).
        self._desired = r[1:3].copy()
        ctx = self.context
        if not ctx.level:
            self._desired += ctx.offsets(1, s)[1:]
        obs = np.empty(self.observation_space.shape[0], dtype=np.float32)
        obs[:N_SENSOR] = self._sensed
        obs[N_SENSOR:N_SENSOR + 6] = (s, float(ph.domain == STANCE), r[1], r[2], r[4] * s_dot, r[5] * s_dot)
        if self.obs_mode == "full":
            obs[19:] = np.concatenate([q[1:], v, self._contacts.active.astype(float), [self.human.phase % 1.0],
                                       self._tau_h])
        elif self.obs_mode == "intent":
            (pm, pr), (sm, sr) = ctx.steps[1], ctx.steps[0]
            obs[19:] = [float(pm == m) for m in MODES] + [ctx.alpha, pr] + [float(sm == m) for m in MODES] + [sr]
        return obs

    def _info(self, fall: bool, terms: dict[str, float]) -> dict[str, Any]:
        sim, ph = self.sim, self.phase
        desired = self._desired  # set by _observation at the same phase
        grf = float(self._contacts.force[:, 1].sum())
        return {
            "phase": float(ph.s), "domain": "stance" if ph.domain == STANCE else "swing",
            "desired": desired.astype(float), "actual": sim.qpos[7:9].copy(),
            "joint_velocity": sim.qvel[7:9].copy(), "fall": fall,
            "strides": self.strides, "reward_terms": terms, "clipped": self._clipped,
            "torque": self._last_action.copy(), "time": self._time, "hip_x": float(sim.qpos[0]),
            "distance": float(sim.qpos[0]) - self._x0, "grf_z": grf, "weight": sim.weight,
            "human_phase": float(self.human.phase % 1.0), "event": ph.event,
            "qp_failures": self.human.qp_failures, "dt": self.dt, "mode": self.mode,
            "ground_angle": self._alpha,
        }

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.sim.model, self._height, self._width)
            self._terrain_dirty = True
        if self._terrain_grid is not None and self._terrain_dirty:  # new heights → GPU copy
            mujoco.mjr_uploadHField(self.sim.model, self._renderer._mjr_context, self.sim.hfield)
            self._terrain_dirty = False
        self._renderer.update_scene(self.sim.data, camera="side")
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
