"""Consistent initial states on the reference gait."""

from __future__ import annotations

import numpy as np

from prosthenv.params import CONTACT_RADIUS
from prosthenv.reference import GaitReference
from prosthenv.sim import WalkerSim


def reference_state(sim: WalkerSim, ref: GaitReference, s: float, speed: float | None = None,
                    rng: np.random.Generator | None = None, noise: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """qpos/qvel at phase ``s`` on the reference, hip moving forward at ``speed`` (target by default).

    The trunk is at the reference lean with zero pitch rate; the support foot (prosthesis for
    s < toe_off, else sound) rests on the ground and does not move: its leg's joint velocities are
    solved from the support-point Jacobian; the swing leg moves at the reference rate. ``noise``
    scales uniform perturbations (rad, rad/s, m/s) drawn from ``rng`` — drawn in a fixed order.
    """
    speed = ref.speed if speed is None else speed
    q = ref.pose(s)
    q[0] = 0.0
    qd = np.zeros(9)
    qd[3:] = ref.evaluate(s % 1.0).dq_ds / ref.stride_time
    if rng is not None and noise > 0.0:
        q[3:] += rng.uniform(-noise, noise, 6) * 0.5
        q[2] += rng.uniform(-noise, noise) * 0.5
        qd[3:] += rng.uniform(-noise, noise, 6)
        speed = speed * (1.0 + rng.uniform(-noise, noise))
    qd[0] = speed
    qd[1] = 0.0
    sim.set_state(q, qd)
    prosthesis_support = (s % 1.0) < ref.toe_off
    support = (2, 3) if prosthesis_support else (0, 1)
    # Joints that keep the support foot still: residual hip + prosthesis, or the sound leg.
    leg = np.array([6, 7, 8]) if prosthesis_support else np.array([3, 4, 5])
    # Lowest support point on the ground.
    pts = sim.contact_point_pos()
    q[1] -= min(pts[k][1] for k in support) - CONTACT_RADIUS
    sim.set_state(q, qd)
    Js, r = [], []
    for k in support:
        J, _ = sim.point_jacobian(k)
        Js.append(J)
        r.append(J @ qd)
    Js, r = np.vstack(Js), np.concatenate(r)
    dq = np.linalg.lstsq(Js[:, leg], -r, rcond=None)[0]
    qd[leg] += dq
    sim.set_state(q, qd)
    return q.copy(), qd.copy()
