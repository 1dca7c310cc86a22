"""Stop 43 probe (issue 4's ankle bar): how much of the ID-CLF-QP ankle error is the ankle's torque limit?

The transfemoral device's motor peak torque (``Prosthesis.motor_peak_torque``, published 1 N·m; × 175:1 = 175 N·m at
the ankle, 120 N·m at the knee) is scaled by 1, 1.5 and 2 in this process only (the env's ``Prosthesis`` is replaced;
the action space follows), and `idclfqp-sensor`, `idclfqp-nosensor` and the full-order `idclfqp-oracle` walk S1 and S2, seeds 200–201 ×
30 strides. Prints falls, speed and knee / ankle RMSE per limit; writes the episodes to the JSON path given.

    python results/probes/stop43_torque_limit_probe.py results/probes/stop43_torque_limit_probe.json
    python results/probes/stop43_torque_limit_probe.py results/probes/stop43_torque_limit_probe_5x100.json \
        --peaks 1,1.5 --policies idclfqp-sensor,idclfqp-oracle --seeds 0,1,2,3,4 --strides 100

(the second: the `full` suite's seeds and length). The first takes about 5 min on the 2-core machine. Nothing in the package imports it, and no benchmark number comes from it.
"""
import argparse
import json
from multiprocessing import Pool

import numpy as np


def run(task: tuple) -> tuple:
    """One episode: (peak scale, policy, subject, seed, strides) → (…, fell, speed, knee RMSE, ankle RMSE)."""
    peak, pol, subj, seed, strides = task
    import gymnasium as gym

    import prosthenv.envs.transfemoral as tf
    from prosthenv.baselines import make_policy, policy_env_kwargs
    from prosthenv.evaluate import run_episode
    from prosthenv.params import Prosthesis
    tf.Prosthesis = lambda: Prosthesis(motor_peak_torque=peak)
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject=subj, max_strides=strides, **policy_env_kwargs(pol))
    assert abs(env.unwrapped.action_space.high[1] - 175 * peak) < 1e-3, env.unwrapped.action_space
    r = run_episode(env, make_policy(pol, env), seed)
    env.close()
    return peak, pol, subj, seed, bool(r["fell"]), r["speed_mps"], r["rmse"]["knee"]["all"], r["rmse"]["ankle"]["all"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="JSON file for the episodes")
    ap.add_argument("--peaks", default="1,1.5,2", help="motor peak torque scales (1 = the published 1 N·m)")
    ap.add_argument("--policies", default="idclfqp-sensor,idclfqp-nosensor,idclfqp-oracle")
    ap.add_argument("--seeds", default="200,201")
    ap.add_argument("--strides", type=int, default=30)
    a = ap.parse_args()
    peaks = [float(x) for x in a.peaks.split(",")]
    policies, seeds = a.policies.split(","), [int(x) for x in a.seeds.split(",")]
    tasks = [(pk, p, s, sd, a.strides) for pk in peaks for p in policies for s in ("S1", "S2") for sd in seeds]
    tasks.sort(key=lambda t: t[1] != "idclfqp-oracle")  # the slowest first
    res = []
    with Pool(2) as pool:
        for x in pool.imap_unordered(run, tasks):
            res.append(x)
    for pk in peaks:
        for p in policies:
            for s in ("S1", "S2"):
                rs = [x for x in res if x[:3] == (pk, p, s)]
                print(f"ankle limit {175 * pk:5.0f} N·m {p:16s} {s}: falls {sum(x[4] for x in rs)}/{len(rs)} "
                      f"v {np.mean([x[5] for x in rs]):.2f} knee {np.mean([x[6] for x in rs]):.4f} "
                      f"ankle {np.mean([x[7] for x in rs]):.4f}")
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
