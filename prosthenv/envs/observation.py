"""Observation layout: one place that names every entry (policies index by name, not by number)."""

from __future__ import annotations

PROSTHESIS_FIELDS = (
    # joint encoders [rad, rad/s]
    "knee_angle", "ankle_angle", "knee_velocity", "ankle_velocity",
    # socket IMU: pitch of the socket frame [rad] (+ forward lean), pitch rate [rad/s],
    # specific force in the socket frame x / z [m/s²]
    "imu_pitch", "imu_pitch_rate", "imu_acc_x", "imu_acc_z",
    # socket load cell: planar interaction wrench in the socket frame [N, N, N·m]
    "socket_fx", "socket_fz", "socket_my",
    # insole under the prosthetic foot: vertical ground force [N], pitch moment about the ankle [N·m]
    # (+ dorsiflexing)
    "insole_fz", "insole_my",
    # phase estimate s ∈ [0, 1] (0 = prosthesis heel strike) and domain (1 stance, 0 swing)
    "phase", "domain",
    # reference at the estimated phase [rad, rad/s] — what the device's own controller computes
    "knee_desired", "ankle_desired", "knee_desired_velocity", "ankle_desired_velocity",
)
"""Default observation (``obs_mode="prosthesis"``): what the prosthesis itself can measure."""

FULL_EXTRA_FIELDS = (
    "hip_z", "torso_pitch", "l_hip", "l_knee", "l_ankle", "r_hip", "p_knee_q", "p_ankle_q",
    "hip_vx", "hip_vz", "torso_pitch_rate", "l_hip_v", "l_knee_v", "l_ankle_v", "r_hip_v",
    "p_knee_v", "p_ankle_v",
    "contact_l_heel", "contact_l_toe", "contact_p_heel", "contact_p_toe", "human_phase",
    "human_tau_l_hip", "human_tau_l_knee", "human_tau_l_ankle", "human_tau_r_hip",
)
"""Appended in ``obs_mode="full"``: the privileged full state (no global x), the contact flags, the
human's phase and its most recent joint torques (held until it re-plans at ``human_hz``; for oracles)."""

INTENT_FIELDS = ("mode_level", "mode_ramp_up", "mode_ramp_down", "mode_stairs_up", "mode_stairs_down",
                 "ground_angle", "stair_rise",
                 "sound_mode_level", "sound_mode_ramp_up", "sound_mode_ramp_down", "sound_mode_stairs_up",
                 "sound_mode_stairs_down", "sound_stair_rise")
"""Appended in ``obs_mode="intent"``: the terrain mode one-hot (:data:`prosthenv.terrain.MODES` order)
of the prosthesis's current step (the ground from its take-off to its next landing, re-read at every
prosthesis toe-off), the ramp ground angle ahead [rad, + uphill; low-passed, τ = 0.3 s], the stair
riser height of the step [m], and the same mode one-hot and rise of the sound leg's current step —
what an intent-recognition front end would report (here: exact). The terrain-appropriate reference
is :func:`prosthenv.adaptation.leg_offsets` of these."""

SEA_FIELDS = ("motor_angle", "motor_velocity")
"""Appended in ``obs_mode="sea"`` (``TranstibialWalk-v0`` with ``sea=True``): the series-elastic
actuator's load-side motor angle θ_L = θ_m / N [rad] and its rate [rad/s] (motor encoder)."""

OBS_MODES = {"prosthesis": PROSTHESIS_FIELDS, "full": PROSTHESIS_FIELDS + FULL_EXTRA_FIELDS,
             "intent": PROSTHESIS_FIELDS + INTENT_FIELDS, "sea": PROSTHESIS_FIELDS + SEA_FIELDS}


def index(name: str, mode: str = "prosthesis") -> int:
    """Index of observation field ``name`` in ``mode``."""
    fields = OBS_MODES[mode]
    if name not in fields:
        raise KeyError(f"unknown observation field {name!r}; fields: {fields}")
    return fields.index(name)
