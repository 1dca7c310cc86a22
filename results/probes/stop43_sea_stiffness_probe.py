"""Stop 43 probe (issue 5): `rmraic-pushoff` with the SEA in the loop (motor-torque action) and the series springs
scaled from H19's published K_E = 6e5, K_F = 3e5 N/m (Table V) by the factors given, the law's and its inner loop's
gains as tuned for the published springs. S1, flat and the 0.04 sin(2x) profile, seeds 0–4 × 20 strides (the
adaptation report's episodes): falls, RMS and max |φ − φ_m| after stride 1, strides walked per seed.

    python results/probes/stop43_sea_stiffness_probe.py results/probes/stop43_sea_stiffness_probe.json 0.25,0.5,1,2,4

The env's ``TranstibialProsthesis`` is replaced in this process only. About 3 min on the 2-core machine.
"""
import json
import os
import sys
from multiprocessing import Pool

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stop43_sea_toe_off_probe import impedance_episode  # noqa: E402


def run(task):
    scale, terrain, seed = task
    import gymnasium as gym

    import prosthenv.envs.transtibial as tt
    from prosthenv.params import TranstibialProsthesis
    base = TranstibialProsthesis()
    tt.TranstibialProsthesis = lambda: TranstibialProsthesis(sea_k_extension=base.sea_k_extension * scale, sea_k_flexion=base.sea_k_flexion * scale)
    from prosthenv.baselines import make_policy
    env = gym.make("prosthenv/TranstibialWalk-v0", subject="S1", terrain=terrain, sea=True, max_strides=20)
    assert abs(env.unwrapped.device.sea_k_extension - base.sea_k_extension * scale) < 1e-6
    fell, strides, em = impedance_episode(env, make_policy("rmraic-pushoff", env), seed)
    env.close()
    if not len(em):
        return scale, terrain, seed, fell, float("nan"), float("nan"), strides
    return scale, terrain, seed, fell, float(np.sqrt(np.mean(em ** 2))), float(em.max()), strides


SCALES = tuple(float(x) for x in sys.argv[2].split(",")) if len(sys.argv) > 2 else (0.25, 0.5, 1.0, 2.0, 4.0)
if __name__ == "__main__":
    tasks = [(k, t, s) for k in SCALES for t in ("flat", "heidarzadeh") for s in range(5)]
    res = []
    with Pool(2) as pool:
        for x in pool.imap_unordered(run, tasks): res.append(x)
    for k in SCALES:
        for t in ("flat", "heidarzadeh"):
            rs = [x for x in res if x[:2] == (k, t)]
            print(f"springs x{k:5.2f} {t:11s}: falls {sum(x[3] for x in rs)}/{len(rs)} RMS {np.sqrt(np.nanmean([x[4]**2 for x in rs])):.4f} max {np.nanmax([x[5] for x in rs]):.4f} strides {[x[6] for x in sorted(rs, key=lambda r: r[2])]}")
    json.dump(res, open(sys.argv[1], "w"), indent=1)
