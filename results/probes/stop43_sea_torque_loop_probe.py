"""Stop 43 probe (issue 5): the device's spring-torque loop (``sea_command="torque"``) with its free-foot branch (the
damped stiff-drive command, ``SpringTorqueLoop.free_kd``) replaced by a discrete LQR on the free foot's spring mode
(as in ``stop43_sea_toe_off_probe.py``'s ``free_foot_lqr``, here inside the device), for `pushoff`, `rmraic-pushoff` and
`pd`. S1, flat and the 0.04 sin(2x) profile, seeds 0–4 × 20 strides; falls, strides walked per seed, and `rmraic-pushoff`'s
RMS |φ − φ_m| after stride 1. Rows ``None`` are the shipped loop.

    python results/probes/stop43_sea_torque_loop_probe.py results/probes/stop43_sea_torque_loop_probe.json

About 8 min on the 2-core machine. ``SpringTorqueLoop`` is patched in the worker processes only (one per episode).
"""
import json
import math
import os
import sys
from multiprocessing import Pool

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stop43_sea_toe_off_probe import free_foot_command, free_foot_gains, impedance_episode  # noqa: E402


def install(q: float, qr: float) -> None:
    """Replace the device loop's free-foot branch (the damped stiff-drive command) by the free-foot LQR."""
    from prosthenv import sea
    call0 = sea.SpringTorqueLoop.__call__

    def call(self, tau, phi, phi_dot, theta, omega, foot_load=math.inf):
        if foot_load >= self.load_threshold:
            return call0(self, tau, phi, phi_dot, theta, omega, foot_load)
        self.reset()
        if not hasattr(self, "_ff"):
            self._ff = free_foot_gains(self.p, self.dt, q, qr)
        return free_foot_command(self.p, self._ff, tau, phi, phi_dot, theta, omega)
    sea.SpringTorqueLoop.__call__ = call


def run(task):
    variant, pol, terrain, seed = task
    import gymnasium as gym
    import prosthenv  # noqa: F401  (registers the env ids)
    if variant is not None:
        install(*variant)
    from prosthenv.baselines import make_policy
    env = gym.make("prosthenv/TranstibialWalk-v0", subject="S1", terrain=terrain, sea=True, sea_command="torque", max_strides=20)
    fell, strides, em = impedance_episode(env, make_policy(pol, env), seed)
    env.close()
    rms = float(np.sqrt(np.nanmean(em ** 2))) if len(em) and not np.all(np.isnan(em)) else float("nan")
    return variant, pol, terrain, seed, fell, strides, rms
if __name__ == "__main__":
    variants = [None, (0.03, 10.0), (0.3, 100.0)]
    tasks = [(v, p, t, s) for v in variants for p in ("pushoff", "rmraic-pushoff", "pd") for t in ("flat", "heidarzadeh") for s in range(5)]
    res = []
    with Pool(2, maxtasksperchild=1) as pool:
        for x in pool.imap_unordered(run, tasks): res.append(x)
    for v in variants:
        for p in ("pushoff", "rmraic-pushoff", "pd"):
            for t in ("flat", "heidarzadeh"):
                rs = [x for x in res if x[0] == v and x[1] == p and x[2] == t]
                print(v, p, t, "falls", sum(x[4] for x in rs), "/", len(rs), "strides", [x[5] for x in sorted(rs, key=lambda r: r[3])], "rms", round(float(np.sqrt(np.nanmean([x[6]**2 for x in rs]))), 4) if p == "rmraic-pushoff" else "")
    json.dump(res, open(sys.argv[1], "w"), indent=1)
