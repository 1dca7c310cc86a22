"""Random search for the ``impedance-fsm-tuned`` parameters (reproducible; prints the best config).

The state machine and its transition thresholds stay as published (Open Source Leg); stiffnesses
and equilibrium angles per state are drawn from the ranges below (dampings fixed at the `pd`
baseline's per-domain values), each candidate is run on S1 *training* seeds (100–102, never the
evaluation seeds 0–4) for up to 20 strides, and ranked by (mean strides walked, −knee/ankle RMSE).
``--around`` refines around a found configuration (relative perturbations), optionally on both
subjects and more strides. ``--rank speed`` ranks by strides, then by the mean relative deviation
from each subject's target speed (the over-propulsion of a push-off that is too strong), instead of RMSE;
``--rank clearance`` by the mid-swing toe clearance (1st percentile over all swings: the trip margin).

    python scripts/tune_impedance_fsm.py [--samples 80] [--seed 0] [--workers 2]
    python scripts/tune_impedance_fsm.py --around '{...best...}' --subjects S1,S2 --strides 30
    python scripts/tune_impedance_fsm.py --around '{...}' --subjects S1,S2 --strides 100 --rank speed
    python scripts/tune_impedance_fsm.py --around '{...}' --candidates '[{"knee_k4": 250.0}, ...]' ...

``--candidates`` evaluates named changes of the ``--around`` configuration (each a dict of overrides;
the unchanged configuration is evaluated too) instead of random samples.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp

import numpy as np

# (low, high) per parameter: knee/ankle stiffness [N·m/rad] and equilibrium [deg] of states 1–4.
RANGES = {
    "knee_k1": (300.0, 2000.0), "knee_eq1": (0.0, 15.0),
    "knee_k2": (100.0, 1500.0), "knee_eq2": (5.0, 30.0),
    "knee_k3": (50.0, 300.0), "knee_eq3": (40.0, 70.0),
    "knee_k4": (50.0, 300.0), "knee_eq4": (0.0, 10.0),
    "ankle_k1": (100.0, 600.0), "ankle_eq1": (-5.0, 5.0),
    "ankle_k2": (100.0, 600.0), "ankle_eq2": (-25.0, -5.0),
    "ankle_k34": (50.0, 200.0), "ankle_eq3": (0.0, 15.0), "ankle_eq4": (0.0, 10.0),
}
DAMPING = {"knee_stance": 30.0, "knee_swing": 12.0, "ankle_stance": 10.0, "ankle_swing": 6.0}
TRAIN_SEEDS = (100, 101, 102)
SETTINGS = {"subjects": ("S1",), "strides": 20}


def config_from(p: dict):
    from prosthenv.baselines.impedance import OSL_PUBLISHED, JointImpedance
    from dataclasses import replace

    d = DAMPING
    knee = (JointImpedance(p["knee_k1"], d["knee_stance"], p["knee_eq1"]),
            JointImpedance(p["knee_k2"], d["knee_stance"], p["knee_eq2"]),
            JointImpedance(p["knee_k3"], d["knee_swing"], p["knee_eq3"]),
            JointImpedance(p["knee_k4"], d["knee_swing"], p["knee_eq4"]))
    ankle = (JointImpedance(p["ankle_k1"], d["ankle_stance"], p["ankle_eq1"]),
             JointImpedance(p["ankle_k2"], d["ankle_stance"], p["ankle_eq2"]),
             JointImpedance(p["ankle_k34"], d["ankle_swing"], p["ankle_eq3"]),
             JointImpedance(p["ankle_k34"], d["ankle_swing"], p["ankle_eq4"]))
    return replace(OSL_PUBLISHED, knee=knee, ankle=ankle)


class ToeClearance:
    """Wraps a policy and records, per prosthesis swing, the prosthetic toe's lowest height above the
    ground over the middle of the swing (15–75 % of its duration) — the trip margin. A toe that
    drags in early swing (the impedance FSM's S2 fall, results/STATUS.md) shows as ≈ 0."""

    WINDOW = (0.15, 0.75)

    def __init__(self, policy, env) -> None:
        from trace_episode import prosthesis_foot_clearance  # this folder's diagnosis tool

        self.policy, self.env = policy, env.unwrapped
        self._clearance = prosthesis_foot_clearance
        self.minima: list[float] = []
        self._swing: list[float] = []

    def reset(self) -> None:
        self._swing = []
        self.policy.reset()

    def predict(self, obs, **kw):
        u = self.env
        if not u._contacts.active[2:].any():
            self._swing.append(float(self._clearance(u)[1]))
        elif self._swing:
            n = len(self._swing)
            if n > 20:  # a swing, not a flicker of the contact
                self.minima.append(min(self._swing[int(self.WINDOW[0] * n):int(self.WINDOW[1] * n)]))
            self._swing = []
        return self.policy.predict(obs, **kw)


def score(job: tuple[dict, tuple[str, ...], int, tuple[int, ...]]) -> tuple[float, float, float, float, dict]:
    """(mean strides, mean knee + ankle RMSE, mean |speed − target| / target, 1st percentile of the
    mid-swing toe clearance [m] over all swings, parameters) of a candidate."""
    import gymnasium as gym

    import prosthenv  # noqa: F401
    from prosthenv.baselines.impedance import ImpedanceFSMPolicy
    from prosthenv.evaluate import run_episode

    p, subjects, max_strides, seeds = job
    recs, dev, minima = [], [], []
    for subject in subjects:
        env = gym.make("prosthenv/TransfemoralWalk-v0", subject=subject, max_strides=max_strides)
        pol = ToeClearance(ImpedanceFSMPolicy(env, config_from(p)), env)
        target = float(env.unwrapped.reference.speed)
        for s in seeds:
            recs.append(run_episode(env, pol, s))
            dev.append(abs((recs[-1]["speed_mps"] or 0.0) - target) / target)
        minima += pol.minima
    strides = float(np.mean([r["strides"] for r in recs]))
    rmse = float(np.mean([(r["rmse"]["knee"]["all"] or 1.0) + (r["rmse"]["ankle"]["all"] or 1.0) for r in recs]))
    clearance = float(np.percentile(minima, 1)) if minima else 0.0
    return strides, rmse, float(np.mean(dev)), clearance, p


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=80)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--subjects", default="S1", help="comma-separated training subjects")
    ap.add_argument("--strides", type=int, default=20)
    ap.add_argument("--around", type=json.loads, default=None,
                    help="refine: sample within ±spread (relative) of this parameter dict instead of RANGES")
    ap.add_argument("--spread", type=float, default=0.2)
    ap.add_argument("--candidates", type=json.loads, default=None,
                    help="JSON list of parameter overrides of --around to evaluate (instead of random samples)")
    ap.add_argument("--train-seeds", default=",".join(map(str, TRAIN_SEEDS)),
                    help="comma-separated training seeds (keep them disjoint from the benchmark's 0–19)")
    ap.add_argument("--rank", choices=("rmse", "speed", "clearance"), default="rmse",
                    help="tie-break after strides walked: knee + ankle RMSE, deviation from the target speed, "
                         "or the mid-swing toe clearance (1st percentile, larger first)")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    if args.candidates is not None:
        if args.around is None:
            raise ValueError("--candidates are overrides of the --around configuration; give --around")
        unknown = {k for c in args.candidates for k in c} - set(RANGES)
        if unknown:
            raise ValueError(f"unknown parameters {sorted(unknown)}; known: {sorted(RANGES)}")
        cands = [dict(args.around)] + [{**args.around, **c} for c in args.candidates]
    elif args.around is None:
        cands = [{k: round(float(rng.uniform(lo, hi)), 1) for k, (lo, hi) in RANGES.items()} for _ in range(args.samples)]
    else:
        c0 = args.around
        cands = [c0] + [{k: round(float(v + rng.uniform(-args.spread, args.spread) * max(abs(v), 5.0)), 1)
                         for k, v in c0.items()} for _ in range(args.samples - 1)]
    subjects = tuple(args.subjects.split(","))
    seeds = tuple(int(x) for x in args.train_seeds.split(","))
    if any(0 <= x < 20 for x in seeds):
        raise ValueError(f"training seeds {seeds} overlap the benchmark seeds 0–19")
    with mp.Pool(args.workers) as pool:
        results = pool.map(score, [(c, subjects, args.strides, seeds) for c in cands])
    tie = {"rmse": lambda r: r[1], "speed": lambda r: r[2], "clearance": lambda r: -r[3]}[args.rank]
    results.sort(key=lambda r: (-r[0], tie(r)))
    for s, e, dv, cl, p in results[:5 if args.candidates is None else len(results)]:
        print(f"strides {s:5.1f}  rmse(knee+ankle) {e:.3f}  speed deviation {dv:.3f}  toe clearance p1 "
              f"{1000 * cl:.1f} mm  {json.dumps(p)}")


if __name__ == "__main__":
    main()
