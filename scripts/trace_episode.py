"""Per-step trace of one episode's last seconds — how a policy walks into a fall (diagnosis tool).

Runs one seeded episode of a registered policy and prints, every ``--every`` control steps over the
last ``--last`` seconds: time, stride, the human's gait phase, the policy's own state where it has
one (the impedance FSM's state), the four contacts (sound heel/toe, prosthetic heel/toe), prosthesis
knee/ankle angle and the terrain-appropriate desired angles [rad], the applied torques [N·m], the
prosthetic heel and toe heights above the ground under them [m], hip forward speed [m/s] and hip
height [m].

    python scripts/trace_episode.py --policy impedance-fsm-tuned --env-kwargs '{"subject": "S2"}' --seed 1
    python scripts/trace_episode.py --policy pd-mode --env-kwargs '{"terrain": "stairs", "obs_mode": "intent"}' --strides 5
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator

import gymnasium as gym
import numpy as np

import prosthenv  # noqa: F401  (registers the envs)
from prosthenv.baselines import make_policy, policy_env_kwargs
from prosthenv.params import CONTACT_RADIUS

COLUMNS = ("t", "stride", "phase", "state", "contacts", "knee", "knee_d", "ankle", "ankle_d", "tau_knee",
           "tau_ankle", "p_heel_z", "p_toe_z", "hip_vx", "hip_z")


def prosthesis_foot_clearance(env) -> np.ndarray:
    """Heights [m] of the prosthetic heel and toe contact spheres above the ground under each (0 in contact)."""
    pts = env.sim.contact_point_pos()[2:]
    return pts[:, 1] - CONTACT_RADIUS - env.terrain.height(pts[:, 0])


def episode(policy: str, env_id: str, env_kwargs: dict, seed: int, strides: int) -> Iterator[tuple]:
    """Run one seeded episode of a registered policy; yield ``(env.unwrapped, policy, info)`` after every
    control step (the env is closed when the episode ends)."""
    env = gym.make(env_id, **{**policy_env_kwargs(policy), **env_kwargs, "max_strides": strides})
    try:
        u = env.unwrapped
        pol = make_policy(policy, env)
        obs, _ = env.reset(seed=seed)
        if hasattr(pol, "reset"):
            pol.reset()
        while True:
            action, _ = pol.predict(obs)
            obs, _, term, trunc, info = env.step(action)
            yield u, pol, info
            if term or trunc:
                return
    finally:
        env.close()


def trace(policy: str, env_id: str, env_kwargs: dict, seed: int, strides: int) -> tuple[list[tuple], dict]:
    """Every control step of one episode as a row of :data:`COLUMNS`, and the last ``info``."""
    rows = []
    for u, pol, info in episode(policy, env_id, env_kwargs, seed, strides):
        heel_z, toe_z = prosthesis_foot_clearance(u)
        rows.append((info["time"], info["strides"], u.human.phase % 1.0, getattr(pol, "state", None),
                     "".join(str(int(c)) for c in u._contacts.active), *np.ravel(
                         [[info["actual"][j], info["desired"][j]] for j in range(2)]),
                     *info["torque"], heel_z, toe_z, u.sim.qvel[0], u.sim.qpos[1]))
    return rows, info


def _cell(v) -> str:
    if v is None:
        return f"{'-':>9}"
    return f"{v:>9}" if isinstance(v, (str, int)) else f"{v:9.3f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", required=True)
    ap.add_argument("--env", default="prosthenv/TransfemoralWalk-v0")
    ap.add_argument("--env-kwargs", type=json.loads, default={})
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--strides", type=int, default=100)
    ap.add_argument("--last", type=float, default=1.5, help="seconds before the episode's end to print")
    ap.add_argument("--every", type=int, default=5, help="print every N-th control step")
    args = ap.parse_args()
    rows, info = trace(args.policy, args.env, args.env_kwargs, args.seed, args.strides)
    t_end = rows[-1][0]
    print(f"{args.policy} seed {args.seed}: {info['strides']} strides, fell: {info['fall']}")
    print(" ".join(f"{c:>9}" for c in COLUMNS))
    for i, r in enumerate(rows):
        if r[0] >= t_end - args.last and (i % args.every == 0 or i == len(rows) - 1):
            print(" ".join(_cell(v) for v in r))


if __name__ == "__main__":
    main()
