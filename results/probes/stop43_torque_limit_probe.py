"""Stop 43 probe (issue 4's ankle bar): how much of the ID-CLF-QP ankle error is the ankle's torque limit?

The transfemoral device's motor peak torque (``Prosthesis.motor_peak_torque``, published 1 N·m; × 175:1 = 175 N·m at
the ankle, 120 N·m at the knee) is scaled by 1, 1.5 and 2 in this process only (the env's ``Prosthesis`` is replaced;
the action space follows), and `idclfqp-sensor`, `idclfqp-nosensor` and the full-order `idclfqp-oracle` walk S1 and S2, seeds 200–201 ×
30 strides. Prints falls, speed and knee / ankle RMSE per limit; writes the episodes to the JSON path given.

    python results/probes/stop43_torque_limit_probe.py results/probes/stop43_torque_limit_probe.json

About 5 min on the 2-core machine. Nothing in the package imports it, and no benchmark number comes from it.
"""
import json
import sys
from multiprocessing import Pool

import numpy as np


def run(task):
    peak, pol, subj, seed = task
    import gymnasium as gym
    import prosthenv.envs.transfemoral as tf
    from prosthenv.params import Prosthesis
    tf.Prosthesis = lambda: Prosthesis(motor_peak_torque=peak)
    from prosthenv.baselines import make_policy, policy_env_kwargs
    from prosthenv.evaluate import run_episode
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject=subj, max_strides=30, **policy_env_kwargs(pol))
    assert abs(env.unwrapped.action_space.high[1] - 175 * peak) < 1e-3, env.unwrapped.action_space
    r = run_episode(env, make_policy(pol, env), seed); env.close()
    return peak, pol, subj, seed, bool(r["fell"]), r["speed_mps"], r["rmse"]["knee"]["all"], r["rmse"]["ankle"]["all"]
POLICIES = ("idclfqp-sensor", "idclfqp-nosensor", "idclfqp-oracle")


if __name__ == "__main__":
    tasks = [(pk, p, s, sd) for pk in (1.0, 1.5, 2.0) for p in POLICIES for s in ("S1", "S2") for sd in (200, 201)]
    res = []
    with Pool(2) as pool:
        for x in pool.imap_unordered(run, tasks):
            res.append(x)
    for pk in (1.0, 1.5, 2.0):
        for p in POLICIES:
            for s in ("S1", "S2"):
                rs = [x for x in res if x[:3] == (pk, p, s)]
                print(f"ankle limit {175*pk:5.0f} N·m {p:15s} {s}: falls {sum(x[4] for x in rs)}/{len(rs)} v {np.mean([x[5] for x in rs]):.2f} knee {np.mean([x[6] for x in rs]):.4f} ankle {np.mean([x[7] for x in rs]):.4f}")
    json.dump(res, open(sys.argv[1], "w"), indent=1)
