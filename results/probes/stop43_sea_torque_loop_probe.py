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
import sys
from multiprocessing import Pool

import numpy as np

I_FOOT = 0.008 + 1.09 * 0.02**2
def gains(p, dt, q, qr):
    from scipy.linalg import expm, solve_discrete_are
    out = {}
    for sign in (1.0, -1.0):
        ks = p.sea_stiffness(sign)
        m = np.zeros((3, 3)); m[0, 1], m[1, 0], m[1, 2] = 1.0, -ks * (1 / p.sea_inertia + 1 / I_FOOT), 1 / p.sea_inertia
        e = expm(m * dt); a, b = e[:2, :2], e[:2, 2:]
        P = solve_discrete_are(a, b, np.diag([q * ks**2, qr]), np.eye(1))
        out[sign] = np.linalg.solve(np.eye(1) + b.T @ P @ b, b.T @ P @ a).ravel()
    return out
def install(q, qr):
    from prosthenv import sea
    call0 = sea.SpringTorqueLoop.__call__
    def call(self, tau, phi, phi_dot, theta, omega, foot_load=math.inf):
        if foot_load >= self.load_threshold:
            return call0(self, tau, phi, phi_dot, theta, omega, foot_load)
        self.reset()
        if not hasattr(self, "_ff"):
            self._ff = gains(self.p, self.dt, q, qr)
        p = self.p
        d = theta - phi
        k = self._ff[1.0 if d >= 0 else -1.0]
        d_star = I_FOOT * tau / ((p.sea_inertia + I_FOOT) * p.sea_stiffness(tau))
        u = tau + p.sea_damping * omega - k[0] * (d - d_star) - k[1] * (omega - phi_dot)
        return u / (p.sea_efficiency * p.sea_ratio)
    sea.SpringTorqueLoop.__call__ = call
def run(task):
    variant, pol, terrain, seed = task
    import gymnasium as gym
    import prosthenv  # noqa: F401  (registers the env ids)
    if variant is not None:
        install(*variant)
    from prosthenv.baselines import make_policy
    env = gym.make("prosthenv/TranstibialWalk-v0", subject="S1", terrain=terrain, sea=True, sea_command="torque", max_strides=20)
    p = make_policy(pol, env)
    obs, _ = env.reset(seed=seed)
    if hasattr(p, "reset"): p.reset()
    em, st = [], []
    while True:
        a, _ = p.predict(obs)
        em.append(getattr(p, "last_diagnostics", {}).get("impedance_error", np.nan))
        obs, _, term, trunc, info = env.step(a)
        st.append(info["strides"])
        if term or trunc: break
    env.close()
    em, st = np.abs(em), np.array(st); later = st >= 1
    rms = float(np.sqrt(np.nanmean(em[later] ** 2))) if later.any() and not np.all(np.isnan(em)) else float("nan")
    return variant, pol, terrain, seed, bool(term), int(info["strides"]), rms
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
