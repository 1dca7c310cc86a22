"""Re-tuning of A19's 3-phase variable-impedance knee (``vi`` → ``vi-tuned``), reproducible, training seeds only.

A19's published eq. 40 values (``vi``) fall within two strides on our walker (results/STATUS.md). The
search keeps A19's law, phases and sign convention (k, b ≤ 0: restoring / dissipative) and the `pd`
baseline's ankle PD; it runs on training seeds (never the benchmark's 0–19), in four stages, each
ranked by (mean strides walked, mean knee RMSE):

1. ``--stage 1``: 80 random draws from :data:`RANGES` (numpy seed 0), seeds 100–102, 10 strides;
2. ``--stage 2``: the best 3 of stage 1 and 21 draws within ±20 % (relative, per value) of them
   (seed 1), seeds 100–104, 30 strides;
3. ``--stage 3``: the best 5 of stage 2; the same 5 with A19's published *stance* stiffness and damping
   (k = −250.81, b = −21.0) put back; and 10 draws within ±15 % of them with the published stance k, b
   (seed 7); seeds 100–107, 40 strides;
4. ``--stage 4``: both subjects (the best of stage 3 fell on S2): the best 4 stage-3 candidates with the
   published stance k, b and 12 draws within ±15 % of them, stance k, b kept (seed 11); S1 and S2 ×
   seeds 100–107, 40 strides.
5. ``--stage 5`` (stop 23: the virtual human changed since stage 4 and the stage-4 winner fell on 1 of 5
   benchmark episodes on each subject): the stage-4 winner (the shipped ``vi-tuned`` until then), the next
   3 of stage 4, and 12 draws within ±15 % of the winner, stance k, b kept (seed 23); S1 and S2 × seeds
   100–105, 40 strides, with the current human.

``vi-tuned`` (:data:`prosthenv.baselines.variable_impedance.VI_TUNED`) is the best of stage 5: the
published law with A19's stance stiffness and damping, re-tuned elsewhere. Each stage reads the previous
stage's output file.

    python scripts/tune_vi.py --stage 1 --out results/vi_tuning   # ≈ 2 min on 2 cores
    python scripts/tune_vi.py --stage 2 --out results/vi_tuning   # ≈ 2 min
    python scripts/tune_vi.py --stage 3 --out results/vi_tuning   # ≈ 5 min
    python scripts/tune_vi.py --stage 4 --out results/vi_tuning   # ≈ 8 min
    python scripts/tune_vi.py --stage 5 --out results/vi_tuning   # ≈ 13 min (stage 4's file as input)
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os

import numpy as np

#: (low, high) of stage 1: stance stiffness / equilibrium [rad] / damping, then swing-back, swing-forward.
RANGES = {"k1": (-2000, -200), "e1": (0.0, 0.4), "b1": (-40, -5), "k2": (-300, -10), "e2": (0.6, 1.3), "b2": (-15, 0),
          "k3": (-400, -20), "e3": (-0.05, 0.3), "b3": (-15, 0)}
PUBLISHED_STANCE = {"k": -250.81, "b": -21.0}  # A19 eq. 40, stance
STAGES = {1: {"seeds": (100, 101, 102), "strides": 10, "subjects": ("S1",)},
          2: {"seeds": tuple(range(100, 105)), "strides": 30, "subjects": ("S1",)},
          3: {"seeds": tuple(range(100, 108)), "strides": 40, "subjects": ("S1",)},
          4: {"seeds": tuple(range(100, 108)), "strides": 40, "subjects": ("S1", "S2")},
          5: {"seeds": tuple(range(100, 106)), "strides": 40, "subjects": ("S1", "S2")}}


def episode(job: tuple[dict, int, int, str]) -> dict:
    """One episode of the candidate ``{"k", "b", "q_eq"}`` (A19's per-phase tuples)."""
    import gymnasium as gym

    import prosthenv  # noqa: F401
    from prosthenv.baselines.variable_impedance import VariableImpedancePolicy, VIConfig
    from prosthenv.evaluate import run_episode

    params, seed, strides, subject = job
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject=subject, max_strides=strides)
    policy = VariableImpedancePolicy(env, VIConfig(**{k: tuple(v) for k, v in params.items()}))
    rec = run_episode(env, policy, seed)
    env.close()
    return rec


def perturbed(base: dict, rng: np.random.Generator, spread: float) -> dict:
    return {k: [float(x * (1 + rng.uniform(-spread, spread))) for x in v] for k, v in base.items()}


def with_published_stance(c: dict) -> dict:
    return {"k": [PUBLISHED_STANCE["k"]] + c["k"][1:], "b": [PUBLISHED_STANCE["b"]] + c["b"][1:], "q_eq": c["q_eq"]}


def keeps_published_stance(c: dict) -> bool:
    return c["k"][0] == PUBLISHED_STANCE["k"] and c["b"][0] == PUBLISHED_STANCE["b"]


def candidates(stage: int, previous: list[dict]) -> list[dict]:
    if stage == 1:
        rng = np.random.default_rng(0)
        out = []
        for _ in range(80):
            p = {k: float(rng.uniform(*v)) for k, v in RANGES.items()}
            out.append({"k": [p["k1"], p["k2"], p["k3"]], "b": [p["b1"], p["b2"], p["b3"]],
                        "q_eq": [p["e1"], p["e2"], p["e3"]]})
        return out
    if stage == 2:
        rng, tops = np.random.default_rng(1), previous[:3]
        out = list(tops)
        while len(out) < 24:
            out.append(perturbed(tops[len(out) % len(tops)], rng, 0.2))
        return out
    if stage == 3:
        rng, tops = np.random.default_rng(7), previous[:5]
        out = list(tops) + [with_published_stance(t) for t in tops]
        for _ in range(10):
            out.append(with_published_stance(perturbed(tops[int(rng.integers(len(tops)))], rng, 0.15)))
        return out
    if stage == 5:
        rng, tops = np.random.default_rng(23), previous[:4]
        return list(tops) + [with_published_stance(perturbed(tops[0], rng, 0.15)) for _ in range(12)]
    rng = np.random.default_rng(11)
    keep = [c for c in previous if keeps_published_stance(c)][:4]
    out = list(keep)
    for i in range(12):
        out.append(with_published_stance(perturbed(keep[i % len(keep)], rng, 0.15)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stage", type=int, choices=tuple(STAGES), required=True)
    ap.add_argument("--out", default="results/vi_tuning")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    previous = []
    if args.stage > 1:
        with open(os.path.join(args.out, f"stage{args.stage - 1}.json")) as f:
            previous = [r["params"] for r in json.load(f)]
    cands = candidates(args.stage, previous)
    st = STAGES[args.stage]
    jobs = [(c, s, st["strides"], subj) for c in cands for subj in st["subjects"] for s in st["seeds"]]
    with mp.Pool(args.workers) as pool:
        recs = pool.map(episode, jobs)
    n = len(st["seeds"]) * len(st["subjects"])
    rows = []
    for i, c in enumerate(cands):
        r = recs[i * n:(i + 1) * n]
        rows.append({"strides": float(np.mean([x["strides"] for x in r])),
                     "knee_rmse": float(np.mean([x["rmse"]["knee"]["all"] for x in r])),
                     "speed_mps": float(np.mean([x["speed_mps"] for x in r])),
                     "published_stance": keeps_published_stance(c),
                     "params": c})
    rows.sort(key=lambda r: (-r["strides"], r["knee_rmse"]))
    with open(os.path.join(args.out, f"stage{args.stage}.json"), "w") as f:
        json.dump(rows, f, indent=1)
    for r in rows[:8]:
        print(f"strides {r['strides']:5.2f}  knee RMSE {r['knee_rmse']:.4f}  speed {r['speed_mps']:.2f} m/s  "
              f"published stance {r['published_stance']!s:5}  {json.dumps(r['params'])}")
    if args.stage >= 4:
        print("vi-tuned (the best; all keep the published stance k, b):", json.dumps(rows[0]["params"]))


if __name__ == "__main__":
    main()
