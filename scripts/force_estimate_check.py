"""How good is the residual-dynamics force estimate (thesis eqs. 7.1–7.3)? A diagnosis tool.

Runs ``idclfqp-sensor`` for one seeded episode and, every stance step, computes the estimate of the
previous control interval alongside (not fed back; the thesis's holonomic form, λ̄ from the flat-foot
constraint), then compares it with the load cell's generalised socket force. Both are projected onto
what the foot constraint cannot absorb, ``Pᵀ = I − J_cᵀ(J_c D⁻¹ J_cᵀ)⁻¹ J_c D⁻¹`` (a force in the range of
``J_cᵀ`` only changes the solved ground force), and compared at lags of −2…2 control steps. Prints the
RMS of estimate, load cell and their difference per generalised coordinate (x, z, pitch, knee, ankle).

    python scripts/force_estimate_check.py --subject S1 --seed 0 --strides 6

Stop 21 (results/STATUS.md): knee row 42 N·m RMS, error 1.7 N·m at lag −1 (the estimate of interval
k−1 → k against the load cell read at step k).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import prosthenv  # noqa: F401  (registers the envs)
from prosthenv.baselines import IDCLFQPConfig, IDCLFQPPolicy

ROWS = ("x", "z", "pitch", "knee", "ankle")


def collect(subject: str, seed: int, strides: int) -> tuple[dict[int, np.ndarray], dict[int, np.ndarray]]:
    """Projected estimates and projected load-cell forces, keyed by control step, for every stance step:
    the estimate at step k is of the interval k−1 → k, the load cell is the one read at step k − 1."""
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject=subject, max_strides=strides)
    # The sensor variant drives; the estimate is the thesis's holonomic form (forceest with
    # estimate_ground=False: the holonomic λ̄ of eq. 7.1), computed from the driving policy's last step.
    pol = IDCLFQPPolicy(env, IDCLFQPConfig(variant="sensor"))
    estimator = IDCLFQPPolicy(env, IDCLFQPConfig(variant="forceest", estimate_ground=False))
    obs, _ = env.reset(seed=seed)
    pol.reset()
    est, truth, prev_truth, k = {}, {}, None, 0
    try:
        while True:
            o = np.asarray(obs, dtype=np.float64)
            q, v = pol._state(o)
            p = estimator._prev = pol._prev
            f_hat = estimator._force_estimate(o, q, v) if p is not None else None
            if f_hat is not None and p["J_foot"] is not None and prev_truth is not None:
                D, J = p["D"], p["J_foot"]
                Dinv = np.linalg.inv(D)
                PT = np.eye(len(D)) - J.T @ np.linalg.solve(J @ Dinv @ J.T, J @ Dinv)
                est[k], truth[k] = PT @ f_hat, PT @ prev_truth
            prev_truth = pol._socket_force(o, q[2])
            obs, _, term, trunc, _ = env.step(pol.predict(obs)[0])
            k += 1
            if term or trunc:
                break
    finally:
        env.close()
    return est, truth


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subject", default="S1")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--strides", type=int, default=6)
    args = ap.parse_args()
    est, truth = collect(args.subject, args.seed, args.strides)
    print(f"{len(est)} stance steps; RMS of the projected estimate / load cell / difference (N, N·m)")
    for lag in (-2, -1, 0, 1, 2):
        # lag −1: the estimate of interval k−1 → k against the load cell read at step k; only pairs of
        # stance steps (never across a swing)
        keys = [k for k in est if k - lag in truth]
        e = np.array([est[k] for k in keys])
        t = np.array([truth[k - lag] for k in keys])
        cells = [f"{r} {np.sqrt(np.mean(e[:, j] ** 2)):6.1f} / {np.sqrt(np.mean(t[:, j] ** 2)):6.1f} / "
                 f"{np.sqrt(np.mean((e[:, j] - t[:, j]) ** 2)):6.1f}" for j, r in enumerate(ROWS)]
        print(f"lag {lag:+d}: " + " | ".join(cells))

if __name__ == "__main__":
    main()
