"""Step-to-step diagnosis of a walk: one line per foot landing and lift-off of a seeded episode.

For every landing (a foot touching down after being off the ground) it prints the time, which foot, the
landing heel's distance ahead of the whole-body centre of mass, the forward speed, the hip height above
the ground, the landing leg's knee flexion, the human's gait phase (the reference walk lands the sound
foot at 0.5 and the prosthetic foot at 0.0), and whether the *other* foot's heel and toe are loaded — a
trailing foot whose toe is not on the ground cannot push off. Lift-offs print the time and speed.

Two options make it a climbing diagnosis (results/STATUS.md, "Stop 30"):

* ``--assist-slope F`` applies a forward force of ``F · m g sin(ground angle)`` to the torso at every
  control step (F = 1 cancels the along-slope component of the walker's weight). It is a *diagnostic
  only* — the env has no such option and no benchmark number uses it: if a walker that falls on a ramp
  still falls with ``F = 1``, the fall is not a lack of propulsion;
* ``--intact`` runs the intact-human probe (``scripts/intact_human_probe.py``: the human's QP drives the
  prosthesis joints too; the policy is ignored).

    python scripts/landing_probe.py --policy pd-mode --terrain '{"type": "slope", "angle_deg": 8}' --seed 100
    python scripts/landing_probe.py --policy pd-mode --terrain '{"type": "slope", "angle_deg": 8}' --assist-slope 1
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from trace_episode import episode  # noqa: E402  (scripts/ is not a package)

FEET = ((0, "sound", 4), (2, "pros", 7))  # (first contact index, name, knee dof)


def landings(policy: str, env_kwargs: dict, seed: int, strides: int, assist: float = 0.0,
             env_id: str = "prosthenv/TransfemoralWalk-v0") -> tuple[list[dict], dict]:
    """Every landing and lift-off of one seeded episode (dicts, in time order, from the end of the first
    control step on) and the last ``info``."""
    events: list[dict] = []
    prev = None
    for u, _pol, info in episode(policy, env_id, env_kwargs, seed, strides):
        sim = u.sim
        if assist:  # for the next control step (the force stays applied until it is set again)
            sim.data.xfrc_applied[sim.torso_body, 0] = assist * sim.weight * math.sin(
                math.atan(u.terrain.slope(float(sim.qpos[0]), 0.6)))
        c = u._contacts.active
        if prev is not None:
            pts = sim.contact_point_pos()
            for k, name, knee in FEET:
                was, now, other = prev[k] or prev[k + 1], c[k] or c[k + 1], 2 - k
                if now and not was:
                    com = float(sim.data.subtree_com[sim.torso_body][0])
                    events.append({"t": info["time"], "event": "land", "foot": name,
                                   "heel_ahead_of_com": float(pts[k, 0]) - com, "speed": float(sim.qvel[0]),
                                   "hip_height": float(sim.qpos[1]) - u.terrain.height_at(float(sim.qpos[0])),
                                   "knee": float(sim.qpos[knee]), "human_phase": u.human.phase % 1.0,
                                   "other_heel": bool(c[other]), "other_toe": bool(c[other + 1])})
                elif was and not now:
                    events.append({"t": info["time"], "event": "lift", "foot": name, "speed": float(sim.qvel[0])})
        prev = c.copy()
    return events, info


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", default="pd-mode")
    ap.add_argument("--terrain", type=json.loads, default="flat", help="the env's terrain kwarg, as JSON")
    ap.add_argument("--env-kwargs", type=json.loads, default={}, help="further env kwargs, as JSON")
    ap.add_argument("--seed", type=int, default=100)
    ap.add_argument("--strides", type=int, default=10)
    ap.add_argument("--assist-slope", type=float, default=0.0,
                    help="diagnostic forward push, as a fraction of m g sin(ground angle) (not an env option)")
    ap.add_argument("--intact", action="store_true", help="the human's QP drives the prosthesis (policy ignored)")
    a = ap.parse_args()
    policy = a.policy
    if a.intact:
        from intact_human_probe import patch_intact

        patch_intact()
        policy = "passive"
    kwargs = {"subject": "S1", "terrain": a.terrain, **a.env_kwargs}
    events, info = landings(policy, kwargs, a.seed, a.strides, a.assist_slope)
    for e in events:
        if e["event"] == "lift":
            print(f"t={e['t']:5.2f} {e['foot']:5s} lift   speed {e['speed']:5.2f}")
        else:
            print(f"t={e['t']:5.2f} {e['foot']:5s} land   heel-COM {e['heel_ahead_of_com']:+.3f} m  speed "
                  f"{e['speed']:5.2f}  hip {e['hip_height']:.3f} m  knee {e['knee']:+.2f}  human phase "
                  f"{e['human_phase']:.2f}  other foot heel/toe loaded {int(e['other_heel'])}/{int(e['other_toe'])}")
    print(f"{'intact human' if a.intact else policy}, seed {a.seed}, assist {a.assist_slope:g}: "
          f"{info['strides']} strides, fell: {info['fall']}")


if __name__ == "__main__":
    main()
