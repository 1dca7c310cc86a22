"""Stop 43 probe (issue 5, the SEA in the loop): what the prosthetic foot carries when it leaves the ground, and three
controller-side variants of ``rmraic-pushoff`` with ``sea=True`` (motor-torque action), none adopted.

    python results/probes/stop43_sea_toe_off_probe.py [--out results/probes/stop43_sea_toe_off_probe.json]

Part 1, per toe-off (the insole's first zero reading in late stance, device phase > 0.4; the first toe-off of an episode skipped), S1 flat,
seeds 0–1 × 10 strides, stiff drive (``sea=False``) and SEA: the insole load and ground moment one control step
before, the spring deflection then, the device's domain after it and how long the insole then reads load again.

Part 2, |φ − φ_m| after stride 1 (RMS, max, falls), S1 flat, seeds 0–1 × 10 strides, the SEA in the loop:

* ``shipped``: ``rmraic-pushoff`` as committed;
* ``free_foot_lqr``: in swing the inner loop regulates the spring deflection with a discrete LQR designed on the
  free-foot spring mode (ω² = K_s (1/J + 1/I_foot), zero-order hold at the control period, weights q K_s² on the
  deflection error, q_r on its rate, 1 on the motor torque), towards the deflection that makes foot and motor move as
  one body under the law's torque, d* = I_foot τ / ((J + I_foot) K_s); ``q=0.03, q_r=10`` and ``q=0.3, q_r=30``;
* ``debounced``: the stance (spring) reference model stays on until the insole has read no load for 3 control steps;
* ``taper``: the model's push-off spring released linearly over device phase 0.45 → 0.57 (the lift-offs come at
  0.57–0.59), so the rendered torque is ≈ 0 when the foot leaves;
* ``no swing ground moment``: in the swing domain the law reads the insole's moment as 0 (no feed-forward of a toe
  scuff's moment, none in the swing model).
"""

from __future__ import annotations

import argparse
import json
import math
from multiprocessing import Pool

import numpy as np

SEEDS, STRIDES = (0, 1), 10
I_FOOT = 0.008 + 1.09 * 0.02**2  # the foot about the ankle [kg·m²] (TranstibialProsthesis, H19 Table IV)
VARIANTS = {"shipped": {}, "free_foot_lqr q0.03 qr10": {"lqr": (0.03, 10.0)}, "free_foot_lqr q0.3 qr30": {"lqr": (0.3, 30.0)},
            "debounced 3 steps": {"debounce": 3}, "taper 0.45-0.57": {"taper": (0.45, 0.57)},
            "no swing ground moment": {"swing_moment": False}}


def free_foot_gains(p, dt: float, q: float, qr: float) -> dict:
    """Discrete LQR gains (per spring, keyed by the deflection's sign) on the free foot's spring mode (module doc)."""
    from scipy.linalg import expm, solve_discrete_are
    out = {}
    for sign in (1.0, -1.0):
        ks = p.sea_stiffness(sign)
        m = np.zeros((3, 3))
        m[0, 1], m[1, 0], m[1, 2] = 1.0, -ks * (1.0 / p.sea_inertia + 1.0 / I_FOOT), 1.0 / p.sea_inertia
        e = expm(m * dt)
        a, b = e[:2, :2], e[:2, 2:]
        pm = solve_discrete_are(a, b, np.diag([q * ks**2, qr]), np.eye(1))
        out[sign] = np.linalg.solve(np.eye(1) + b.T @ pm @ b, b.T @ pm @ a).ravel()
    return out


def free_foot_command(p, gains: dict, tau: float, phi: float, phi_dot: float, theta: float, omega: float) -> float:
    """Motor torque [N·m] regulating the spring deflection towards d* = I_foot τ / ((J + I_foot) K_s) (module doc)."""
    d = theta - phi
    k = gains[1.0 if d >= 0.0 else -1.0]
    d_star = I_FOOT * tau / ((p.sea_inertia + I_FOOT) * p.sea_stiffness(tau))
    u = tau + p.sea_damping * omega - k[0] * (d - d_star) - k[1] * (omega - phi_dot)
    return u / (p.sea_efficiency * p.sea_ratio)


def impedance_episode(env, policy, seed: int) -> tuple[bool, int, np.ndarray]:
    """One episode: (fell, strides, |φ − φ_m| after stride 1); NaN errors for a policy without that diagnostic."""
    obs, _ = env.reset(seed=seed)
    if hasattr(policy, "reset"):
        policy.reset()
    em, st = [], []
    while True:
        a, _ = policy.predict(obs)
        em.append(getattr(policy, "last_diagnostics", {}).get("impedance_error", np.nan))
        obs, _, term, trunc, info = env.step(a)
        st.append(info["strides"])
        if term or trunc:
            break
    return bool(term), int(info["strides"]), np.abs(em)[np.asarray(st) >= 1]


def _install(variant: dict) -> None:
    from prosthenv.baselines import pushoff as po
    from prosthenv.baselines import rmraic as rm
    from prosthenv.envs.observation import index
    if "lqr" in variant:
        q, qr = variant["lqr"]
        init0, call0 = rm.SEAInnerLoop.__init__, rm.SEAInnerLoop.__call__

        def init(self, env, config, mode):
            init0(self, env, config, mode)
            self._dom, self._gains = index("domain", mode), free_foot_gains(self.p, float(env.unwrapped.dt), q, qr)

        def call(self, tau, phi, phi_dot, o):
            if o[self._dom] > 0.5:
                return call0(self, tau, phi, phi_dot, o)
            return free_foot_command(self.p, self._gains, tau, phi, phi_dot, o[self._i[0]], o[self._i[1]])
        rm.SEAInnerLoop.__init__, rm.SEAInnerLoop.__call__ = init, call
    if "debounce" in variant:
        n = variant["debounce"]
        init0, reset0 = rm.RMRAICPolicy.__init__, rm.RMRAICPolicy.reset

        def init(self, env, config=None):
            self._ifz = index("insole_fz", env.unwrapped.obs_mode)
            init0(self, env, config)

        def reset(self):
            reset0(self)
            self._unloaded = 10**6

        def in_stance(self, o):
            self._unloaded = 0 if o[self._ifz] > 20.0 else self._unloaded + 1
            return self._springs is not None and (o[self._i["domain"]] > 0.5 or self._unloaded < n)
        rm.RMRAICPolicy.__init__, rm.RMRAICPolicy.reset, rm.RMRAICPolicy._in_stance_model = init, reset, in_stance
    if variant.get("swing_moment", True) is False:
        predict0 = rm.RMRAICPolicy.predict

        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            o = np.array(observation, dtype=np.float64)
            if o[self._i["domain"]] < 0.5:
                o[self._i["insole_my"]] = 0.0
            return predict0(self, o, state, episode_start, deterministic)
        rm.RMRAICPolicy.predict = predict
    if "taper" in variant:
        s1, s2 = variant["taper"]
        call0 = po.StanceSprings.__call__

        def springs(self, o):
            k, theta = call0(self, o)
            return k * min(max((s2 - o[self._i_phase]) / (s2 - s1), 0.0), 1.0), theta
        po.StanceSprings.__call__ = springs


def _episode(task: tuple) -> dict:
    name, sea, seed = task
    import gymnasium as gym

    import prosthenv  # noqa: F401
    from prosthenv.baselines import make_policy
    from prosthenv.envs.observation import index
    _install(VARIANTS[name])
    env = gym.make("prosthenv/TranstibialWalk-v0", subject="S1", terrain="flat", sea=sea, max_strides=STRIDES)
    u = env.unwrapped
    pol = make_policy("rmraic-pushoff", env)
    obs, _ = env.reset(seed=seed)
    pol.reset()
    i = {n: index(n, u.obs_mode) for n in ("insole_fz", "insole_my", "domain", "phase")}
    em, st, fz, my, dom, defl, ph = [], [], [], [], [], [], []
    while True:
        phi = float(u.sim.qpos[8])
        defl.append(u.sea.theta - phi if sea else 0.0)
        fz.append(float(obs[i["insole_fz"]]))
        my.append(float(obs[i["insole_my"]]))
        dom.append(float(obs[i["domain"]]))
        ph.append(float(obs[i["phase"]]))
        a, _ = pol.predict(obs)
        em.append(pol.last_diagnostics["impedance_error"])
        obs, _, term, trunc, info = env.step(a)
        st.append(info["strides"])
        if term or trunc:
            break
    env.close()
    em, st, fz = np.abs(em), np.asarray(st), np.asarray(fz)
    later = st >= 1
    lifts = []
    for k in range(1, len(fz)):
        if fz[k - 1] > 0.0 and fz[k] == 0.0 and dom[k - 1] > 0.5 and ph[k - 1] > 0.4:  # late stance
            back = next((j - k for j in range(k + 1, min(k + 20, len(fz))) if fz[j] > 0.0), None)
            reload = sum(1 for j in range(k + 1, min(k + 10, len(fz))) if fz[j] > 0.0)
            lifts.append({"fz_before": float(fz[k - 1]), "moment_before": float(my[k - 1]),
                          "deflection_before": float(defl[k - 1]), "domain_after": float(dom[k]),
                          "reload_after_steps": back, "loaded_steps_in_next_9": reload,
                          "max_fz_next_9": float(max(fz[k + 1:k + 10], default=0.0)),
                          "max_error_next_200ms": float(em[k:k + 40].max())})
    return {"variant": name, "sea": sea, "seed": seed, "fell": bool(term), "strides": int(info["strides"]),
            "rms": float(np.sqrt(np.mean(em[later] ** 2))), "max": float(em[later].max()), "toe_offs": lifts[1:]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/probes/stop43_sea_toe_off_probe.json")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    tasks = [("shipped", False, s) for s in SEEDS] + [(v, True, s) for v in VARIANTS for s in SEEDS]
    runs = []
    with Pool(a.workers, maxtasksperchild=1) as pool:  # one process per episode: the variants patch classes
        for r in pool.imap_unordered(_episode, tasks):
            runs.append(r)
    runs.sort(key=lambda r: (r["variant"], r["sea"], r["seed"]))
    print("toe-offs (shipped rmraic-pushoff): mean of the step before the insole's first zero reading")
    for sea in (False, True):
        t = [x for r in runs if r["variant"] == "shipped" and r["sea"] == sea for x in r["toe_offs"]]
        rel = [x for x in t if x["reload_after_steps"] is not None]
        print(f"  {'SEA  ' if sea else 'stiff'}: {len(t)} toe-offs, load {np.mean([x['fz_before'] for x in t]):.0f} N "
              f"(min {min(x['fz_before'] for x in t):.0f}), |moment| {np.mean([abs(x['moment_before']) for x in t]):.1f} N·m, "
              f"|deflection| {np.mean([abs(x['deflection_before']) for x in t]):.4f} rad (max "
              f"{max(abs(x['deflection_before']) for x in t):.4f}); reloaded within 9 steps: {len(rel)} "
              f"(max load then {max([x['max_fz_next_9'] for x in t]):.0f} N), domain swing after: "
              f"{sum(x['domain_after'] < 0.5 for x in t)}")
        big = [x for x in t if abs(x["deflection_before"]) > 0.01]
        print(f"         max |φ − φ_m| in the 200 ms after: mean {np.mean([x['max_error_next_200ms'] for x in t]):.3f}; "
              f"after the {len(big)} with |deflection| > 0.01 rad {np.mean([x['max_error_next_200ms'] for x in big]) if big else float('nan'):.3f}, "
              f"after the others {np.mean([x['max_error_next_200ms'] for x in t if x not in big]):.3f}")
    print("|φ − φ_m| after stride 1, SEA in the loop (S1 flat, seeds 0–1 × 10 strides): RMS / max / falls")
    for v in VARIANTS:
        rs = [r for r in runs if r["variant"] == v and r["sea"]]
        print(f"  {v:26s} {math.sqrt(np.mean([r['rms'] ** 2 for r in rs])):.4f} / {max(r['max'] for r in rs):.3f} / "
              f"{sum(r['fell'] for r in rs)} of {len(rs)}")
    with open(a.out, "w") as f:
        json.dump(runs, f, indent=1)


if __name__ == "__main__":
    main()
