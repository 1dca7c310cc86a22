"""Random search over the virtual human's gains (:class:`prosthenv.human.HumanConfig`) on a battery of
training episodes (seeds 100+; the benchmark's seeds 0–19 are never used to choose).

    python scripts/tune_human.py --out results/human_tuning/search.json [--seed 1] [--iterations 8]
    python scripts/tune_human.py --validate '[{}, {"speed_gain": 3.0}]' --first-seed 200 --out val.json

Search: a (1+1) random search from :data:`START` (the human before stop 19). Each iteration perturbs 4
of the :data:`SPACE` parameters of the incumbent (log-normal, σ = 0.35, clipped to the range) and keeps
the candidate if it walks more strides over :data:`BATTERY` (strides capped per episode, summed,
divided by the maximum) — ten conditions, four controllers, both envs, 28 episodes. The battery is
fixed (same seeds for every candidate), so a score is deterministic and the search reproducible; it
also means the search can fit those episodes, hence ``--validate`` on held-out seeds (:data:`VALIDATION`).
``--validate`` takes a JSON list of override dicts (relative to :data:`START`); ``{}`` is the
pre-tuning human. Two worker processes.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import time
from multiprocessing import Pool

#: The virtual human's searched gains before stop 19 (the search starts here).
START = {"fp_kv": 0.25, "fp_kx": 0.25, "w_speed": 20.0, "w_speed_pros": 2.0, "speed_gain": 6.0, "w_height": 5.0,
         "height_kp": 100.0, "height_kd": 20.0, "w_torso": 50.0, "w_stance": 0.2, "stance_kp": 100.0,
         "stance_kd": 20.0, "w_swing": 5.0, "w_foot": 20.0, "entrain_rate": 4.0, "min_rate": 0.6,
         "w_stance_tt_knee": 0.02, "contact_kd": 20.0, "w_pros_toe": 10.0,
         "fp_ki": 0.0}  # fp_ki: stop 20's foot-placement speed integral (not searched; absent before)
#: Search ranges (each parameter is drawn log-normally around the incumbent and clipped to its range).
SPACE = {"fp_kv": (0.1, 0.5), "fp_kx": (0.1, 0.5), "w_speed": (5, 60), "w_speed_pros": (0.5, 10),
         "speed_gain": (2, 12), "w_height": (1, 20), "height_kp": (30, 300), "height_kd": (5, 40),
         "w_torso": (20, 200), "w_stance": (0.05, 1.0), "stance_kp": (30, 300), "stance_kd": (5, 40),
         "w_swing": (2, 15), "w_foot": (5, 60), "entrain_rate": (1, 10), "min_rate": (0.3, 0.8),
         "w_stance_tt_knee": (0.005, 0.2), "contact_kd": (5, 50), "w_pros_toe": (3, 30)}
TF, TT = "prosthenv/TransfemoralWalk-v0", "prosthenv/TranstibialWalk-v0"
_INTENT = {"obs_mode": "intent"}
#: (name, env id, policy, env kwargs, episodes, strides) — S1 unless the kwargs say otherwise.
BATTERY = [
    ("tf_up3", TF, "pd-mode", {**_INTENT, "terrain": {"type": "slope", "angle_deg": 3}}, 4, 20),
    ("tf_rough", TF, "pd-mode", {**_INTENT, "terrain": {"type": "rough", "amplitude_m": 0.02}}, 4, 20),
    ("tf_sine", TF, "pd-mode", {**_INTENT, "terrain": {"type": "heidarzadeh"}}, 4, 20),
    ("tf_grass", TF, "pd-mode", {**_INTENT, "surface": "grass"}, 2, 20),
    ("tf_flat_S1", TF, "pd", {}, 2, 20),
    ("tf_flat_S2", TF, "pd", {"subject": "S2"}, 2, 20),
    ("tf_sensor", TF, "idclfqp-sensor", {}, 2, 20),
    ("tf_adc", TF, "adc", {}, 2, 20),
    ("tt_flat", TT, "pd", {}, 3, 20),
    ("tt_sine", TT, "pd", {"terrain": {"type": "heidarzadeh"}}, 3, 20),
]
#: The held-out check (``--validate``): more episodes, the benchmark's stride counts.
VALIDATION = [
    ("tf_up3", TF, "pd-mode", {**_INTENT, "terrain": {"type": "slope", "angle_deg": 3}}, 10, 30),
    ("tf_rough", TF, "pd-mode", {**_INTENT, "terrain": {"type": "rough", "amplitude_m": 0.02}}, 10, 30),
    ("tf_sine", TF, "pd-mode", {**_INTENT, "terrain": {"type": "heidarzadeh"}}, 10, 30),
    ("tf_grass", TF, "pd-mode", {**_INTENT, "surface": "grass"}, 10, 30),
    ("tf_down8", TF, "pd-mode", {**_INTENT, "terrain": {"type": "slope", "angle_deg": -8}}, 5, 30),
    ("tf_flat_pd", TF, "pd", {}, 5, 40),
    ("tf_adc", TF, "adc", {}, 5, 40),
    ("tf_aic", TF, "aic", {}, 5, 40),
    ("tf_sensor", TF, "idclfqp-sensor", {}, 3, 40),
    ("tt_flat", TT, "pd", {}, 5, 20),
    ("tt_sine", TT, "pd", {"terrain": {"type": "heidarzadeh"}}, 5, 20),
]


def run_condition(task: tuple) -> tuple[str, list]:
    """One battery row for one human: [(strides, fell, speed)] per episode."""
    overrides, (name, env_id, policy, kwargs, episodes, strides), first = task
    import gymnasium as gym

    import prosthenv  # noqa: F401  (registers the env ids)
    from prosthenv.baselines import make_policy
    from prosthenv.evaluate import run_episode

    human = {**START, **overrides}
    env = gym.make(env_id, **{"subject": "S1", **kwargs, "human_config": human, "max_strides": strides})
    pol = make_policy(policy, env)
    rows = []
    for seed in range(first, first + episodes):
        r = run_episode(env, pol, seed)
        rows.append((r["strides"], bool(r["fell"]), r["speed_mps"]))
    env.close()
    return name, rows


def score(pool: Pool, overrides: dict, battery: list, first: int) -> tuple[float, dict]:
    """(strides walked / strides possible, {row: per-episode results})."""
    res = dict(pool.map(run_condition, [(overrides, b, first) for b in battery], chunksize=1))
    walked = sum(min(st, b[5]) for b in battery for st, _, _ in res[b[0]])
    return walked / sum(b[4] * b[5] for b in battery), res


def falls(res: dict) -> dict:
    """Falls per battery row of :func:`score`'s results."""
    return {name: sum(f for _, f, _ in rows) for name, rows in res.items()}


def perturb(incumbent: dict, rng: random.Random, k: int = 4, sigma: float = 0.35) -> dict:
    """The incumbent with ``k`` of the searched parameters drawn log-normally (clipped to their ranges)."""
    d = dict(incumbent)
    for name in rng.sample(sorted(SPACE), k):
        lo, hi = SPACE[name]
        d[name] = float(min(max(math.exp(math.log(d.get(name, START[name])) + rng.gauss(0.0, sigma)), lo), hi))
    return d


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--iterations", type=int, default=8)
    ap.add_argument("--first-seed", type=int, default=100)
    ap.add_argument("--validate", default="", help="JSON list of override dicts: run VALIDATION instead")
    args = ap.parse_args()
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with Pool(2) as pool:
        if args.validate:
            doc = {}
            for ov in json.loads(args.validate):
                _, res = score(pool, ov, VALIDATION, args.first_seed)
                doc[json.dumps(ov, sort_keys=True)] = res
                print(json.dumps(ov, sort_keys=True))
                fell = falls(res)
                for name, rows in res.items():
                    print(f"  {name:10s} falls {fell[name]}/{len(rows)} strides "
                          f"{[s for s, _, _ in rows]} speed {sum(v for _, _, v in rows) / len(rows):.2f}", flush=True)
            with open(args.out, "w") as f:
                json.dump({"first_seed": args.first_seed, "results": doc}, f, indent=1)
            return
        rng = random.Random(args.seed)
        t0 = time.time()
        best: dict = {}
        best_score, res = score(pool, best, BATTERY, args.first_seed)
        log = [{"iteration": 0, "overrides": best, "score": best_score, "falls": falls(res)}]
        print(f"  0 {best_score:.3f} (the pre-tuning human)", flush=True)
        for it in range(1, args.iterations + 1):
            cand = perturb(best, rng)
            sc, res = score(pool, cand, BATTERY, args.first_seed)
            log.append({"iteration": it, "overrides": cand, "score": sc, "falls": falls(res)})
            kept = sc > best_score
            if kept:
                best, best_score = cand, sc
            print(f"{it:3d} {sc:.3f} best {best_score:.3f}{' kept' if kept else ''} ({time.time() - t0:.0f} s)", flush=True)
            with open(args.out, "w") as f:
                json.dump({"seed": args.seed, "best": best, "best_score": best_score, "log": log}, f, indent=1)


if __name__ == "__main__":
    main()
