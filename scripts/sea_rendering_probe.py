"""Diagnostic: is the SEA walker's impedance-model error the adaptive law's or the actuator's?

``rmraic-pushoff`` on ``prosthenv/TranstibialWalk-v0`` (S1, flat) with or without the series-elastic ankle
(``--sea``), printing per seed the RMS and maximum of H19's tracking error φ − φ_m after the first stride, in
stance and in swing. ``--direct-stance`` replaces the law's stance torque by ``pushoff``'s own springs,
``τ = K(s) (θ(s) − φ) − B φ̇`` — the impedance the reference model describes, commanded directly — while the
policy keeps integrating its reference model (eq. 11, driven by the measured ground moment), so φ − φ_m then
measures how well the actuator renders that impedance, with no adaptive law in the loop. ``--sea-kp`` and
``--sea-kd`` set the SEA inner loop's gains (:class:`prosthenv.baselines.rmraic.SEAInnerLoop`), and
``--control-hz`` the device rate (the human stays at 200 Hz). ``--device KEY=VALUE`` overrides a field of
:class:`prosthenv.params.TranstibialProsthesis` in this process only (e.g. ``sea_inertia=0.03``, the motor's
load-side inertia, an assumption of ours): a sensitivity probe of the actuator, not a benchmark setting.
``--inner lqr`` replaces the policy's inner loop by :class:`prosthenv.sea.SpringTorqueLoop`, the device's
spring-torque loop designed on the sampled spring–motor model (``--lqr-q``, ``--lqr-qr`` its weights; the env's
``sea_command="torque"`` runs the same loop with the defaults).

    python scripts/sea_rendering_probe.py --sea --direct-stance --seeds 4
    python scripts/sea_rendering_probe.py --sea --direct-stance --inner lqr --seeds 8 --strides 20

Nothing in the package imports it, and no benchmark number comes from it (results/STATUS.md "Stop 33",
"Stop 34", "Stop 35").
"""

from __future__ import annotations

import argparse
import dataclasses
from multiprocessing import Pool

import numpy as np


def run(task: tuple) -> dict:
    import gymnasium as gym

    import prosthenv  # noqa: F401
    from prosthenv.baselines.pushoff import StanceSprings
    from prosthenv.baselines.rmraic import RMRAIC_PUSHOFF, RMRAICPolicy
    from prosthenv.envs.observation import index
    from prosthenv.sea import SpringTorqueLoop

    seed, sea, direct, kp, kd, hz, strides, device, inner_kind, lqr = task
    if device:
        import prosthenv.envs.transtibial as tt
        from prosthenv.params import TranstibialProsthesis

        tt.TranstibialProsthesis = lambda: dataclasses.replace(TranstibialProsthesis(), **device)
    cfg = dataclasses.replace(RMRAIC_PUSHOFF, sea_kp=kp, sea_kd=kd)
    env = gym.make("prosthenv/TranstibialWalk-v0", subject="S1", sea=sea, max_strides=strides,
                   control_hz=hz, human_hz=200.0)
    pol = RMRAICPolicy(env, cfg)
    springs = StanceSprings(cfg.pushoff, env.unwrapped.obs_mode)
    i_dom = pol._i["domain"]
    if not sea:
        def inner(tau: float, phi: float, phi_dot: float, o: np.ndarray) -> float:
            return tau
    elif inner_kind == "lqr":
        mode = env.unwrapped.obs_mode
        loop = SpringTorqueLoop(env.unwrapped.device, float(env.unwrapped.dt), *lqr)
        i_th, i_om = index("motor_angle", mode), index("motor_velocity", mode)

        def inner(tau: float, phi: float, phi_dot: float, o: np.ndarray) -> float:
            return loop(tau, phi, phi_dot, o[i_th], o[i_om])
    else:
        inner = pol.sea

    def command(tau: float, phi: float, phi_dot: float, o: np.ndarray) -> float:
        if direct and o[i_dom] > 0.5:
            k, theta = springs(o)
            tau = k * (theta - phi) - cfg.pushoff.damping * phi_dot
        return inner(tau, phi, phi_dot, o)

    pol.sea = command  # the policy hands its ankle torque to this (with the SEA: to the inner loop)
    obs, _ = env.reset(seed=seed)
    pol.reset()
    err, stance, stride = [], [], []
    term = trunc = False
    while not (term or trunc):
        stance.append(obs[i_dom] > 0.5)
        action, _ = pol.predict(obs)
        obs, _, term, trunc, info = env.step(action)
        err.append(abs(pol.last_diagnostics["impedance_error"]))
        stride.append(info["strides"])
    env.close()
    err, stance, later = np.asarray(err), np.asarray(stance), np.asarray(stride) >= 1
    out = {"seed": seed, "fell": bool(term), "strides": int(info["strides"])}
    for name, m in (("stance", later & stance), ("swing", later & ~stance)):
        out[name] = (float(np.sqrt(np.mean(err[m] ** 2))), float(err[m].max())) if m.any() else None
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sea", action="store_true", help="the series-elastic ankle in the loop")
    ap.add_argument("--direct-stance", action="store_true", help="pushoff's springs commanded directly in stance")
    ap.add_argument("--sea-kp", type=float, default=0.0)
    ap.add_argument("--sea-kd", type=float, default=20.0)
    ap.add_argument("--inner", choices=("policy", "lqr"), default="policy",
                    help="the SEA inner loop: the policy's own (SEAInnerLoop) or prosthenv.sea.SpringTorqueLoop")
    ap.add_argument("--lqr-q", type=float, default=0.3, help="SpringTorqueLoop: weight on the torque error [1/(N·m)²]")
    ap.add_argument("--lqr-qr", type=float, default=100.0, help="SpringTorqueLoop: weight on the deflection rate")
    ap.add_argument("--control-hz", type=float, default=200.0)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--strides", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--device", action="append", default=[], metavar="KEY=VALUE",
                    help="override a TranstibialProsthesis field (repeatable)")
    a = ap.parse_args()
    device = {k: float(v) for k, v in (kv.split("=", 1) for kv in a.device)}
    tasks = [(s, a.sea, a.direct_stance, a.sea_kp, a.sea_kd, a.control_hz, a.strides, device, a.inner,
              (a.lqr_q, a.lqr_qr)) for s in range(a.seeds)]
    with Pool(a.workers) as pool:
        rows = pool.map(run, tasks, chunksize=1)
    print(f"rmraic-pushoff, S1 flat, SEA {'on' if a.sea else 'off'}, stance torque "
          f"{'pushoff springs (direct)' if a.direct_stance else 'the law'}, {a.control_hz:g} Hz"
          + ((f", SpringTorqueLoop q {a.lqr_q:g}, q_r {a.lqr_qr:g}" if a.inner == "lqr" else
              f", sea_kp {a.sea_kp:g}, sea_kd {a.sea_kd:g}") if a.sea else "") + (f", device {device}" if device else ""))
    fmt = lambda v: "–" if v is None else f"{v[0]:.4f} / {v[1]:.3f}"  # noqa: E731
    for r in rows:
        print(f"  seed {r['seed']}: fell {r['fell']} at {r['strides']} strides | |φ − φ_m| RMS / max after stride 1: "
              f"stance {fmt(r['stance'])}, swing {fmt(r['swing'])}")
    st = [r["stance"][0] for r in rows if r["stance"]]
    print(f"  stance RMS over seeds {np.sqrt(np.mean(np.square(st))):.4f}; falls {sum(r['fell'] for r in rows)} / {len(rows)}")


if __name__ == "__main__":
    main()
