"""Robustness of the virtual human with a prosthesis policy: random initial states and torso pushes.

For each seed, one episode with a larger initial-state perturbation (``init_noise``) and a
horizontal push on the torso (force ``F`` for ``duration`` s, forward or backward by the seed's
parity) applied once, after ``push_after`` strides, at the prosthesis's mid-stance (phase 0.3).
The push is applied here through MuJoCo's ``xfrc_applied`` between env steps — a measurement
harness, not an env feature (the disturbance protocol of the adaptive-controller issue will make
pushes an env option). Prints the fall rate per push magnitude.

    python benchmarks/robustness.py [--policy pd] [--subject S1] [--seeds 10] [--forces 0,50,100,150]
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import prosthenv  # noqa: F401
from prosthenv.baselines import make_policy


def episode(env, policy, seed: int, force: float, duration: float, push_after: int, strides: int) -> tuple[bool, int]:
    u = env.unwrapped
    obs, info = env.reset(seed=seed)
    policy.reset()
    sign = 1.0 if seed % 2 == 0 else -1.0
    pushed, t_end = False, -1.0
    torso = u.sim.torso_body
    while True:
        if not pushed and info["strides"] >= push_after and info["domain"] == "stance" and info["phase"] >= 0.3:
            u.sim.data.xfrc_applied[torso, 0] = sign * force
            pushed, t_end = True, info["time"] + duration
        if pushed and info["time"] >= t_end:
            u.sim.data.xfrc_applied[torso, 0] = 0.0
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, term, trunc, info = env.step(action)
        if term or trunc or info["strides"] >= strides:
            u.sim.data.xfrc_applied[torso, 0] = 0.0
            return bool(term), int(info["strides"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", default="pd")
    ap.add_argument("--subject", default="S1")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--forces", default="0,50,100,150", help="push magnitudes [N], comma-separated")
    ap.add_argument("--duration", type=float, default=0.1, help="push duration [s]")
    ap.add_argument("--init-noise", type=float, default=0.05)
    ap.add_argument("--push-after", type=int, default=3, help="strides before the push")
    ap.add_argument("--strides", type=int, default=10, help="strides to survive (after the push)")
    args = ap.parse_args()
    env = gym.make("prosthenv/TransfemoralWalk-v0", subject=args.subject, init_noise=args.init_noise,
                   max_strides=args.push_after + args.strides)
    policy = make_policy(args.policy, env)
    print(f"policy={args.policy} subject={args.subject} init_noise={args.init_noise} push {args.duration}s "
          f"at stride {args.push_after}, mid-stance; survive {args.push_after + args.strides} strides")
    for f in (float(x) for x in args.forces.split(",")):
        res = [episode(env, policy, s, f, args.duration, args.push_after, args.push_after + args.strides)
               for s in range(args.seeds)]
        falls = [r[0] for r in res]
        print(f"push {f:6.0f} N ({f * args.duration:5.1f} N·s): fall rate {np.mean(falls):.2f} "
              f"({sum(falls)}/{len(falls)}), strides {[r[1] for r in res]}", flush=True)


if __name__ == "__main__":
    main()
