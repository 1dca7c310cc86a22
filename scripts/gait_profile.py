"""Gait profile of one episode, binned by gait phase, against the virtual human's reference walk (diagnosis tool).

Runs one seeded episode of a registered policy and averages, per bin of the prosthesis gait phase
(the human's phase, 0 = prosthetic heel strike), after skipping the first ``--skip`` strides:

* the tracking error of the joints ``info`` reports (actual − desired; RMS and mean per joint) [rad]
  and, per actuated device joint, the fraction of control steps with its torque within 2 % of the
  limit (saturation);
* contact fractions of the four points (sound heel/toe, prosthetic heel/toe) and the vertical ground
  force under each foot [× body weight];
* the world pitch of each foot (heel-to-toe line, + = toe up) [rad] beside the same quantity in the
  reference walk (:class:`prosthenv.reference.GaitReference`'s joint angles at that phase, torso at
  its reference lean) — on level ground a foot pitched further toe-up than the reference means the
  leg is rotated back about the heel (the body behind its foot);
* hip height against the reference walk's, and hip forward speed;

and, per leg, the mean landing geometry: the phase of each heel strike, the heel's distance ahead of
the hip against the reference walk's landing reach, and the hip speed there; and per actuated joint
(human and device) the positive and negative work per stride [J/kg] — the applied torque times the
joint velocity, sampled at the control rate.

    python scripts/gait_profile.py --policy idclfqp-sensor --strides 12
    python scripts/gait_profile.py --policy pd --env-kwargs '{"subject": "S2"}' --bins 20 --json /tmp/pd_S2.json

results/STATUS.md, section "Stop 22", uses it to show why the force-sensing ID-CLF-QP cannot track
push-off (the sound foot lands after the prosthetic toe-off).
"""

from __future__ import annotations

import argparse
import json
import math

import mujoco
import numpy as np

from trace_episode import episode  # scripts/ is on sys.path when this file is run

#: Contact points in :data:`prosthenv.params.CONTACT_NAMES` order.
POINTS = ("sound_heel", "sound_toe", "pros_heel", "pros_toe")


def _pitch(heel: np.ndarray, toe: np.ndarray) -> float:
    """World pitch of a foot's heel-to-toe line [rad] (+ = toe up)."""
    return math.atan2(toe[1] - heel[1], toe[0] - heel[0])


class ReferenceWalk:
    """The reference walk's foot pitches and hip height at a prosthesis phase (forward kinematics of
    :meth:`GaitReference.pose`; scratch ``MjData``, the simulation is not touched)."""

    def __init__(self, env) -> None:
        self.model, self.ref = env.sim.model, env.human.ref
        self.geoms = env.sim.contact_geoms
        self.data = mujoco.MjData(self.model)

    def __call__(self, s: float) -> tuple[float, float, float]:
        d, ref = self.data, self.ref
        d.qpos[:] = ref.pose(s % 1.0)
        mujoco.mj_kinematics(self.model, d)
        p = [d.geom_xpos[g][[0, 2]] for g in self.geoms]
        return _pitch(p[0], p[1]), _pitch(p[2], p[3]), float(ref.hip(s % 1.0)[1])


def profile(policy: str, env_id: str, env_kwargs: dict, seed: int, strides: int, skip: int,
            bins: int) -> dict:
    """Per-phase-bin averages and per-leg landing geometry of one episode (module docstring)."""
    rows, landings = [], {"sound": [], "prosthesis": []}
    prev, work = None, None
    for u, _pol, info in episode(policy, env_id, env_kwargs, seed, strides):
        c = u.sim.contacts()
        if prev is not None and info["strides"] >= skip:
            m, d = u.sim.model, u.sim.data
            if work is None:
                dofs = m.jnt_dofadr[m.actuator_trnid[:, 0]]
                names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in m.actuator_trnid[:, 0]]
                work, stride0 = np.zeros((len(dofs), 2)), info["strides"]
                mass = float(m.body_subtreemass[1])
                lim = np.asarray(u.action_space.high)  # the device's joints are the last of info["torque"]
                ref_walk = ReferenceWalk(u)
            p = d.ctrl * d.qvel[dofs] * u.dt
            work[:, 0] += np.clip(p, 0.0, None)
            work[:, 1] += np.clip(p, None, 0.0)
            stride1 = info["strides"]
            h, q, pts = u.human, u.sim.qpos, u.sim.contact_point_pos()
            bw = mass * 9.81
            err = np.asarray(info["actual"]) - np.asarray(info["desired"])
            tau = np.asarray(info["torque"])[-len(lim):]
            rows.append(np.r_[h.phase % 1.0, err, np.abs(tau) >= 0.98 * lim, c.active,
                              u.sim.foot_load(c, "l")[0] / bw, u.sim.foot_load(c, "p")[0] / bw,
                              _pitch(pts[0], pts[1]), _pitch(pts[2], pts[3]), q[1], u.sim.qvel[0]])
            for leg, k in (("sound", 0), ("prosthesis", 2)):
                if c.active[k] and not prev[k] and not prev[k + 1]:  # heel strike after a swing
                    landings[leg].append((h.phase % 1.0, pts[k, 0] - q[0], u.sim.qvel[0],
                                          h._reach(0 if leg == "sound" else 1)))
        prev = c.active.copy()
    if not rows:
        raise SystemExit(f"the episode ended before stride {skip}: nothing to profile (lower --skip)")
    r = np.array(rows, dtype=float)
    nj = len(err)  # tracked joints; the saturation columns are the device's (len(lim))
    edges = np.linspace(0.0, 1.0, bins + 1)
    table = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (r[:, 0] >= a) & (r[:, 0] < b)
        if not m.any():
            continue
        x = r[m]
        e, sat = x[:, 1:1 + nj], x[:, 1 + nj:1 + nj + len(lim)]
        rest = x[:, 1 + nj + len(lim):].mean(0)
        sound_ref, pros_ref, hip_ref = ref_walk(0.5 * (a + b))
        table.append({
            "phase": [round(a, 3), round(b, 3)], "steps": int(m.sum()),
            "err_rms": np.sqrt((e ** 2).mean(0)).round(4).tolist(), "err_mean": e.mean(0).round(4).tolist(),
            "saturated": sat.mean(0).round(3).tolist(),
            "contact": dict(zip(POINTS, rest[0:4].round(2).tolist())),
            "fz_bw": {"sound": round(rest[4], 3), "prosthesis": round(rest[5], 3)},
            "foot_pitch": {"sound": round(rest[6], 3), "sound_ref": round(sound_ref, 3),
                           "prosthesis": round(rest[7], 3), "prosthesis_ref": round(pros_ref, 3)},
            "hip_z": round(rest[8], 4), "hip_z_ref": round(hip_ref, 4), "hip_vx": round(rest[9], 3),
        })
    land = {}
    for leg, ev in landings.items():
        if ev:
            e = np.array(ev)
            land[leg] = {"n": len(ev), "phase": round(float(e[:, 0].mean()), 3),
                         "heel_ahead_of_hip": round(float(e[:, 1].mean()), 3),
                         "reference_reach": round(float(e[:, 3].mean()), 3), "hip_vx": round(float(e[:, 2].mean()), 3)}
    n = max(stride1 - stride0, 1)
    work = {k: [round(a / n / mass, 3), round(b / n / mass, 3)] for k, (a, b) in zip(names, work)}
    return {"policy": policy, "env_id": env_id, "env_kwargs": env_kwargs, "seed": seed, "strides": strides,
            "skip": skip, "speed_mps": round(float(r[:, -1].mean()), 3), "bins": table, "landings": land,
            "work_per_stride_J_per_kg": work}


def print_profile(doc: dict) -> None:
    print(f"{doc['policy']} seed {doc['seed']} {doc['env_kwargs']}: strides {doc['skip']}–{doc['strides']}, "
          f"mean hip speed {doc['speed_mps']} m/s")
    print(" phase      err_rms          sat        contacts sh st ph pt   Fz/BW s  p   "
          "foot pitch sound (ref)   pros (ref)    hip_z (ref)    hip_vx")
    for b in doc["bins"]:
        c, f, p = b["contact"], b["fz_bw"], b["foot_pitch"]
        err = " ".join(f"{v:.4f}" for v in b["err_rms"])
        sat = " ".join(f"{v:.2f}" for v in b["saturated"])
        print(f" {b['phase'][0]:.2f}-{b['phase'][1]:.2f}  {err:>15}  {sat:>9}   "
              f"{c['sound_heel']:.2f} {c['sound_toe']:.2f} {c['pros_heel']:.2f} {c['pros_toe']:.2f}  "
              f"{f['sound']:4.2f} {f['prosthesis']:4.2f}   {p['sound']:+.3f} ({p['sound_ref']:+.3f})  "
              f"{p['prosthesis']:+.3f} ({p['prosthesis_ref']:+.3f})  {b['hip_z']:.3f} ({b['hip_z_ref']:.3f})  {b['hip_vx']:.2f}")
    for leg, l in doc["landings"].items():
        print(f" {leg} heel strikes: {l['n']}, at phase {l['phase']:.3f}, heel {l['heel_ahead_of_hip']:.3f} m ahead "
              f"of the hip (reference walk {l['reference_reach']:.3f}), hip speed {l['hip_vx']:.2f} m/s")
    print(" work per stride [J/kg] (+ / −): " + ", ".join(
        f"{k} {a:+.3f} / {b:+.3f}" for k, (a, b) in doc["work_per_stride_J_per_kg"].items()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", required=True)
    ap.add_argument("--env", default="prosthenv/TransfemoralWalk-v0")
    ap.add_argument("--env-kwargs", type=json.loads, default={"subject": "S1"})
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--strides", type=int, default=12)
    ap.add_argument("--skip", type=int, default=2, help="strides to skip at the start (the gait settling)")
    ap.add_argument("--bins", type=int, default=10)
    ap.add_argument("--json", help="also write the profile to this file")
    args = ap.parse_args()
    if args.bins < 1 or args.skip < 0 or args.strides <= args.skip:
        ap.error("need --bins >= 1, --skip >= 0 and --strides > --skip")
    doc = profile(args.policy, args.env, args.env_kwargs, args.seed, args.strides, args.skip, args.bins)
    print_profile(doc)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(doc, f, indent=1)


if __name__ == "__main__":
    main()
