"""Stop 43 probe (issue 3): per control step of the intact-human probe (the human's QP drives the prosthesis joints
too), from t0 to t1: the human's phase, which contact points are active (sound heel, sound toe, prosthetic heel,
prosthetic toe), each point's height above the ground (contact at ≈ 0.016 m, the sphere radius), the forward and
vertical speed, the hip height above the ground and the human's torques.

    python results/probes/stop43_intact_slope_trace.py '{"type": "slope", "angle_deg": 2}' 100 3.2 3.6

(the +2° fall of results/STATUS.md "Stop 43", item 3; an optional 5th argument is a human_config dict).
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from trace_episode import episode
from intact_human_probe import patch_intact
patch_intact()
terrain = json.loads(sys.argv[1]); seed = int(sys.argv[2]); t0, t1 = float(sys.argv[3]), float(sys.argv[4])
hc = json.loads(sys.argv[5]) if len(sys.argv) > 5 else {}
kw = {"terrain": terrain}
if hc: kw["human_config"] = hc
for u, _p, info in episode("pd", "prosthenv/TransfemoralWalk-v0", kw, seed, 12):
    t = info["time"]
    if t < t0: continue
    if t > t1: break
    sim = u.sim; c = u._contacts.active; pts = sim.contact_point_pos()
    gh = [pts[k, 1] - u.terrain.height_at(float(pts[k, 0])) for k in range(4)]
    h = u.human
    print(f"t={t:.3f} ph={h.phase%1:.3f} c={''.join('1' if x else '0' for x in c)} z(sh,st,ph,pt)={gh[0]:+.3f},{gh[1]:+.3f},{gh[2]:+.3f},{gh[3]:+.3f} v={sim.qvel[0]:.2f} vz={sim.qvel[1]:+.2f} hip={sim.qpos[1]-u.terrain.height_at(float(sim.qpos[0])):.3f} tau={[round(float(x)) for x in h.last_tau]}")
