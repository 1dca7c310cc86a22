"""Is the device's stance phase consistent with the leg's geometry? (diagnosis tool)

The device's phase estimate (:mod:`prosthenv.phase`, hip progression since heel strike) indexes the
prosthesis reference. This script compares it in prosthesis stance with a *geometric* phase: the
horizontal offset of the hip over the prosthetic ankle — from the socket IMU pitch ψ and the knee
angle κ, ``L_thigh sin ψ + L_shank sin(ψ + κ)`` — mapped through the same offset in the reference pose
(trunk at the reference lean). It prints, per bin of the device phase, the mean geometric phase, how
often the prosthetic toe touches the ground and the toe's mean height above it. A device phase running
ahead of the geometric one means the ankle reference dorsiflexes before the shank has rotated over
the foot: the foot stays on its heel (``results/STATUS.md`` and the closing note of the stop that added
this script).

    python scripts/phase_consistency.py --policy pd --strides 10
    python scripts/phase_consistency.py --policy idclfqp-sensor --env-kwargs '{"subject": "S2"}'
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from trace_episode import episode, prosthesis_foot_clearance

BIN = 0.05


def hip_over_ankle(thigh: float, shank: float, pitch: float, knee: float) -> float:
    """Horizontal hip − ankle offset [m] from the socket pitch and the knee angle (planar chain)."""
    return thigh * math.sin(pitch) + shank * math.sin(pitch + knee)


def geometric_phase_map(env) -> tuple[np.ndarray, np.ndarray]:
    """(offsets, phases) over the reference stance of ``env`` (unwrapped), offsets made monotone for the
    inverse lookup."""
    ref, g = env.reference, env.body_model.geometry
    grid = np.linspace(0.0, ref.toe_off, 400)
    off = [hip_over_ankle(g["thigh"], g["shank"], ref.torso_lean - ref.leg_at(s)[0], ref.leg_at(s)[1]) for s in grid]
    return np.maximum.accumulate(np.asarray(off)), grid


def measure(policy: str, env_id: str, env_kwargs: dict, seed: int, strides: int, skip: int) -> list[tuple]:
    """Per stance control step after ``skip`` strides: (device phase, geometric phase, toe down, toe height)."""
    rows, phase_map = [], None
    for u, _, info in episode(policy, env_id, env_kwargs, seed, strides):
        if phase_map is None:
            phase_map = geometric_phase_map(u)
        if info["domain"] == "stance" and info["strides"] >= skip:
            g, sensed = u.body_model.geometry, u._sensed  # the device measures IMU pitch (4), knee angle (0)
            off = hip_over_ankle(g["thigh"], g["shank"], float(sensed[4]), float(sensed[0]))
            toe_z = float(prosthesis_foot_clearance(u)[1])
            rows.append((info["phase"], float(np.interp(off, *phase_map)), bool(u._contacts.active[3]), toe_z))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", default="pd")
    ap.add_argument("--env", default="prosthenv/TransfemoralWalk-v0")
    ap.add_argument("--env-kwargs", type=json.loads, default={})
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--strides", type=int, default=10)
    ap.add_argument("--skip", type=int, default=2, help="strides left out at the start")
    args = ap.parse_args()
    rows = np.array(measure(args.policy, args.env, args.env_kwargs, args.seed, args.strides, args.skip), dtype=float)
    if len(rows) == 0:
        raise SystemExit("no stance steps after the skipped strides (did the walker fall?)")
    print(f"{args.policy} seed {args.seed}: {len(rows)} stance steps")
    print("| device phase | geometric phase | toe on the ground | toe height (mm) |")
    print("|---|---|---|---|")
    for lo in np.arange(0.0, rows[:, 0].max() + 1e-9, BIN):
        sel = (rows[:, 0] >= lo) & (rows[:, 0] < lo + BIN)
        if sel.any():
            r = rows[sel]
            print(f"| {lo:.2f}–{lo + BIN:.2f} | {r[:, 1].mean():.3f} | {r[:, 2].mean():.0%} | {1000 * r[:, 3].mean():.1f} |")
    print(f"mean device − geometric phase: {float(np.mean(rows[:, 0] - rows[:, 1])):+.3f}")


if __name__ == "__main__":
    main()
