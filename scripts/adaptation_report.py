"""Adaptive controllers: tracking per stride and parameter-estimate convergence plots.

1. ``rmraic`` and its variants (``--policies``, default ``rmraic,rmraic-pushoff``) on
   ``prosthenv/TranstibialWalk-v0`` (S1, seeds 0–4, ``--strides`` strides) on flat ground and on
   Heidarzadeh et al.'s ``0.04 sin(2x)`` profile, without the SEA, with it and the motor torque as the action, and
   with it and its own spring-torque loop (``sea_command="torque"``): per stride the maximum and RMS
   of H19's tracking error φ − φ_m (the impedance model) and the RMSE against the reference φ_d; the
   acceptance number is the maximum |φ − φ_m| over all strides after the first (the table also gives the
   share of those control steps with |φ − φ_m| > 0.02 rad).
   The same runs give H19's motor torques (Fig. 12): T_m^NSE (eq. 9) and T_m (eq. 10 with their θ_L
   estimate, the spring moment equal to the ground moment in stance; :func:`prosthenv.sea.h19_motor_torques`)
   of the applied ankle torque, and with the SEA in the loop the motor torque actually commanded — RMS and
   peak after the first stride, in stance and swing (``motor_torque*.md``, ``h19_motor_torque*.png``).
2. Estimates θ̂ / θ (each rmraic policy, ``<policy>_parameters.png``) and p̂ / p (adc, rsac, aic on
   TransfemoralWalk-v0, S1 seed 0) over time, as PNGs.

    python scripts/adaptation_report.py --out results/adaptation --strides 20

``--control-hz F`` (default 200, the benchmark's device loop) runs part 1 with the device controller at F
(``control_hz=F``; the virtual human keeps re-planning at 200 Hz, ``human_hz=200``, and the physics at
1 kHz) and writes ``adaptation_<F>hz.json`` / ``rmraic_table_<F>hz.md`` / ``<policy>_parameters_<F>hz.png``
instead, without part 2: H19 simulated in continuous time, so their 0.02 rad claim is also measured on a
1 kHz loop (results/STATUS.md "Stop 32").
"""

from __future__ import annotations

import argparse
import json
import os
import time
from multiprocessing import Pool

import numpy as np

DEFAULT_HZ = 200.0  # the benchmark's control (and virtual-human) rate
#: (terrain, SEA): off, on with the motor torque as the action (the law's own inner loop), or on with the device's
#: spring-torque loop (``sea_command="torque"``: the law's torque is the action).
CONDITIONS = [(terrain, sea) for terrain in ("flat", "heidarzadeh") for sea in (False, True, "torque")]


def _sea_kwargs(sea) -> dict:
    return {"sea": bool(sea), "sea_command": "torque" if sea == "torque" else "motor"}


def _sea_label(sea) -> str:
    return "torque loop" if sea == "torque" else ("on" if sea else "off")


def _rmraic(task: tuple) -> dict:
    import gymnasium as gym

    import prosthenv  # noqa: F401
    from prosthenv.baselines import make_policy

    policy, terrain, sea, seed, strides, control_hz = task
    env = gym.make("prosthenv/TranstibialWalk-v0", subject="S1", terrain=terrain, **_sea_kwargs(sea), max_strides=strides,
                   control_hz=control_hz, human_hz=DEFAULT_HZ)
    pol = make_policy(policy, env)
    obs, _ = env.reset(seed=seed)
    pol.reset()
    em, ed, st, tq = [], [], [], []
    while True:
        a, _ = pol.predict(obs)
        obs, _, term, trunc, info = env.step(a)
        tq.append((info["motor_torque_h19_nse"], info["motor_torque_h19"], info.get("motor_torque", np.nan),
                   info["domain"] == "stance"))
        em.append(pol.last_diagnostics["impedance_error"])
        ed.append(info["actual"][1] - info["desired"][1])
        st.append(info["strides"])
        if term or trunc:
            break
    em, ed, st = np.abs(em), np.abs(ed), np.asarray(st)
    per = [{"stride": int(k), "max_impedance_error": float(em[st == k].max()),
            "rms_impedance_error": float(np.sqrt(np.mean(em[st == k] ** 2))),
            "rmse_reference": float(np.sqrt(np.mean(ed[st == k] ** 2)))} for k in np.unique(st)]
    later = st >= 1
    env.close()
    tq = np.asarray(tq, dtype=float)
    motor = {f"{name}_{dom}": _rms_peak(tq[later & mask, col]) for col, name in ((0, "h19_nse"), (1, "h19"), (2, "commanded"))
             for dom, mask in (("stance", tq[:, 3] > 0.5), ("swing", tq[:, 3] <= 0.5))}
    return {"policy": policy, "terrain": terrain, "sea": sea, "seed": seed, "fell": bool(term), "strides": int(info["strides"]),
            "max_impedance_error_after_first": float(em[later].max()) if later.any() else None,
            "rms_impedance_error_after_first": float(np.sqrt(np.mean(em[later] ** 2))) if later.any() else None,
            "steps_after_first": int(later.sum()), "steps_over_0_02_after_first": int((em[later] > 0.02).sum()),
            "rmse_reference_after_first": float(np.sqrt(np.mean(ed[later] ** 2))) if later.any() else None,
            "motor_torque": motor, "motor_trace": tq[:, :3].tolist() if seed == 0 and terrain == "flat" else None,
            "dt": float(env.unwrapped.dt), "per_stride": per, "p_true": list(pol.theta_true), "names": param_names(("foot",), ("ankle",)),
            "param_log": [(t, list(p), g) for t, p, g in pol.param_log] if seed == 0 else None}


def _rms_peak(x: np.ndarray) -> tuple[float, float] | None:
    """(RMS, peak |x|) of the finite values of ``x``; None if there are none."""
    x = x[np.isfinite(x)]
    return (float(np.sqrt(np.mean(x**2))), float(np.abs(x).max())) if len(x) else None


def _motor_table(runs: list[dict], policies: list[str]) -> list[str]:
    """Motor torque RMS / peak [N·m] after stride 1, worst seed for the peak, RMS over the seeds' steps."""
    lines = ["| policy | terrain | SEA | stance: T_m^NSE (eq. 9) | stance: T_m (eq. 10, H19's θ_L) | stance: commanded "
             "| swing: T_m^NSE = T_m | swing: commanded |", "|---|---|---|---|---|---|---|---|"]

    def cell(rs: list[dict], key: str) -> str:
        v = [r["motor_torque"][key] for r in rs if r["motor_torque"][key] is not None]
        if not v:
            return "–"
        return f"{np.sqrt(np.mean([x[0] ** 2 for x in v])):.3f} / {max(x[1] for x in v):.2f}"

    for policy, (terrain, sea) in ((p, c) for p in policies for c in CONDITIONS):
        rs = [r for r in runs if r["policy"] == policy and r["terrain"] == terrain and r["sea"] == sea]
        lines.append(f"| {policy} | {terrain} | {_sea_label(sea)} | {cell(rs, 'h19_nse_stance')} | "
                     f"{cell(rs, 'h19_stance')} | {cell(rs, 'commanded_stance')} | {cell(rs, 'h19_swing')} | "
                     f"{cell(rs, 'commanded_swing')} |")
    return lines


def _plot_motor(runs: list[dict], policy: str, out: str, suffix: str) -> str | None:
    """H19 Fig. 12 for our walker: T_m^NSE and T_m (H19's θ_L) of the stiff drive, and the SEA's commanded
    motor torque, from t = 2 s to 5 s of the flat seed-0 walks."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pick = {sea: next((r for r in runs if r["policy"] == policy and r["terrain"] == "flat" and r["sea"] == sea
                       and r["seed"] == 0), None) for sea in (False, True)}
    if pick[False] is None:
        return None
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    panels = ((False, ((0, "T_m^NSE = τ/(η N), eq. 9"), (1, "T_m, eq. 10 with H19's θ_L estimate")),
               "stiff drive (no SEA): H19's after-the-fact motor torques (their Fig. 12)"),
              (True, ((0, "spring moment / (η N)"), (2, "commanded motor torque")),
               "SEA in the loop (sea=True): what the motor must do"))
    for ax, (sea, cols, title) in zip(axes, panels):
        r = pick[sea]
        if r is None or r["motor_trace"] is None:
            continue
        tr, dt = np.asarray(r["motor_trace"]), r["dt"]
        n0, n1 = int(2.0 / dt), int(5.0 / dt)  # 3 s from t = 2 s (strides 1–4)
        for col, label in cols:
            ax.plot(np.arange(len(tr))[n0:n1] * dt, tr[n0:n1, col], lw=1.0, label=label)
        ax.set_ylabel("motor torque [N·m]")
        ax.set_title(f"{policy}, S1 seed 0, flat — {title}", fontsize=10)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    return _save(fig, os.path.join(out, f"h19_motor_torque{suffix}.png"))


PIN_NAMES = ("m", "m·c_x", "m·c_y", "m·c_z", "I_xx", "I_xy", "I_yy", "I_xz", "I_yz", "I_zz")


def param_names(bodies: tuple[str, ...], joints: tuple[str, ...]) -> list[str]:
    """Labels of :func:`prosthenv.baselines.regressor.true_parameters` entries (Pinocchio order)."""
    return [f"{b} {n}" for b in bodies for n in PIN_NAMES] + [f"{j} armature" for j in joints]


def _azimi(task: tuple) -> dict:
    import gymnasium as gym

    import prosthenv  # noqa: F401
    from prosthenv.baselines import make_policy
    from prosthenv.evaluate import run_episode

    law, strides = task
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject="S1", max_strides=strides)
    pol = make_policy(law, env)
    r = run_episode(env, pol, 0)
    env.close()
    return {"law": law, "fell": r["fell"], "strides": r["strides"], "p_true": list(pol.p_true),
            "names": param_names(("shank", "foot"), ("knee", "ankle")),
            "log": [(t, list(ph)) for t, ph in pol.param_log]}


def _panel(ax, t, est, p_true, names, title):
    """Estimates of the parameters that matter (|p| ≥ 1 % of the largest) as p̂/p, labelled, and the
    relative error ‖p̂ − p‖/‖p‖ of all of them (dashed, right axis)."""
    est, p = np.asarray(est), np.asarray(p_true)
    keep = np.abs(p) >= 0.01 * np.abs(p).max()
    for i in np.flatnonzero(keep):
        ax.plot(t, est[:, i] / p[i], lw=0.9, label=names[i])
    ax.axhline(1.0, color="grey", lw=0.5)
    ax.set_ylabel("p̂ᵢ / pᵢ")
    ax.set_xlabel("time [s]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=6, ncol=2, loc="upper left")
    ax2 = ax.twinx()
    ax2.plot(t, np.linalg.norm(est - p, axis=1) / np.linalg.norm(p), "k--", lw=1.2)
    ax2.set_ylabel("‖p̂ − p‖ / ‖p‖ (dashed)")


def _save(fig, path: str) -> str:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _plot(rm: dict, policies: list[str], az: list[dict], out: str, suffix: str = "") -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for policy in policies:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4))
        for ax, sea in zip(axes, (False, True)):
            run = rm.get((policy, "flat", sea))
            if not run:
                continue
            t = [x[0] for x in run["param_log"]]
            _panel(ax, t, [x[1] for x in run["param_log"]], run["p_true"], run["names"],
                   f"{policy}, flat, SEA {'on' if sea else 'off'} (S1 seed 0); final γ̂ = {run['param_log'][-1][2]:.2f} N·m")
        paths.append(_save(fig, os.path.join(out, f"{policy}_parameters{suffix}.png")))
    if not az:
        return paths
    fig, axes = plt.subplots(1, len(az), figsize=(4.6 * len(az), 4), squeeze=False)
    for ax, d in zip(axes[0], az):
        _panel(ax, [x[0] for x in d["log"]], [x[1] for x in d["log"]], d["p_true"], d["names"],
               f"{d['law']} (S1 seed 0, {d['strides']} strides{', fell' if d['fell'] else ''})")
    paths.append(_save(fig, os.path.join(out, "azimi_parameters.png")))
    return paths


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/adaptation")
    ap.add_argument("--strides", type=int, default=20)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--policies", default="rmraic,rmraic-pushoff", help="comma-separated rmraic policies")
    ap.add_argument("--control-hz", type=float, default=DEFAULT_HZ,
                    help="device control rate for part 1 [Hz]: a multiple of the human's 200 Hz that divides the 1 kHz "
                         "physics rate, i.e. 200 or 1000 (the env checks); not 200: part 1 only")
    a = ap.parse_args()
    default_rate = a.control_hz == DEFAULT_HZ
    suffix = "" if default_rate else f"_{a.control_hz:g}hz"
    policies = [p for p in a.policies.split(",") if p]
    os.makedirs(a.out, exist_ok=True)
    t0 = time.perf_counter()
    tasks = [(p, t, s, seed, a.strides, a.control_hz) for p in policies for t, s in CONDITIONS for seed in range(a.seeds)]
    with Pool(a.workers) as pool:
        runs = pool.map(_rmraic, tasks, chunksize=1)
        az = pool.map(_azimi, [(law, 40) for law in ("adc", "rsac", "aic")], chunksize=1) if default_rate else []
    rows, logs = [], {}
    lines = ["| policy | terrain | SEA | falls | max \\|φ − φ_m\\| after stride 1 (rad, worst seed) | RMS φ − φ_m after "
             "stride 1 | steps with \\|φ − φ_m\\| > 0.02 | RMSE vs reference after stride 1 |", "|---|---|---|---|---|---|---|---|"]
    for policy, (terrain, sea) in ((p, c) for p in policies for c in CONDITIONS):
        rs = [r for r in runs if r["policy"] == policy and r["terrain"] == terrain and r["sea"] == sea]
        vals = lambda k: [r[k] for r in rs if r[k] is not None]  # noqa: E731
        row = {"policy": policy, "terrain": terrain, "sea": sea, "fall_rate": float(np.mean([r["fell"] for r in rs])),
               "share_over_0_02": sum(r["steps_over_0_02_after_first"] for r in rs) / max(1, sum(r["steps_after_first"] for r in rs)),
               "max_impedance_error": max(vals("max_impedance_error_after_first"), default=None),
               "rms_impedance_error": float(np.sqrt(np.mean(np.square(vals("rms_impedance_error_after_first"))))),
               "rmse_reference": float(np.sqrt(np.mean(np.square(vals("rmse_reference_after_first")))))}
        rows.append(row)
        logs[(policy, terrain, sea)] = next(r for r in rs if r["seed"] == 0)
        lines.append(f"| {policy} | {terrain} | {_sea_label(sea)} | {row['fall_rate']:.2f} | {row['max_impedance_error']:.4f} "
                     f"| {row['rms_impedance_error']:.4f} | {row['share_over_0_02']:.3f} | {row['rmse_reference']:.4f} |")
    plots = _plot(logs, policies, az, a.out, suffix)
    motor_lines = _motor_table(runs, policies)
    motor_plot = _plot_motor(runs, "rmraic-pushoff" if "rmraic-pushoff" in policies else policies[0], a.out, suffix)
    plots += [motor_plot] if motor_plot else []
    doc = {"command": f"python scripts/adaptation_report.py --out {a.out} --strides {a.strides} --seeds {a.seeds} "
                      f"--policies {','.join(policies)}" + ("" if default_rate else f" --control-hz {a.control_hz:g}"),
           "control_hz": a.control_hz, "human_hz": DEFAULT_HZ,
           "wall_s": time.perf_counter() - t0, "rmraic": rows,
           "runs": [{k: v for k, v in r.items() if k not in ("param_log", "names", "motor_trace")} for r in runs],
           "azimi": [{k: v for k, v in d.items() if k != "log"} for d in az], "plots": plots}
    with open(os.path.join(a.out, f"adaptation{suffix}.json"), "w") as f:
        json.dump(doc, f, indent=2)
    with open(os.path.join(a.out, f"rmraic_table{suffix}.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(a.out, f"motor_torque{suffix}.md"), "w") as f:
        f.write(f"Motor torque RMS / peak [N·m] after stride 1 (S1, {a.seeds} seeds × {a.strides} strides; "
                f"`{doc['command']}`)\n\n" + "\n".join(motor_lines) + "\n")
    print("\n".join(lines))
    print("\n".join(motor_lines))
    print("plots:", ", ".join(plots))


if __name__ == "__main__":
    main()
