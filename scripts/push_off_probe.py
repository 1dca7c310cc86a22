"""Which part of the stance starts the ID-CLF-QP walker's vault? Hybrid probe policies (diagnosis tool).

Each mode mixes ``pd`` and a QP controller (``--qp``, default ``idclfqp-sensor``) by the device's own
stance phase ``S`` (``--split``), runs one episode and prints its :mod:`gait_profile` (sound-foot landing
phase, push-off saturation, load under each foot, ...):

* ``pd-before``: ``pd`` for both joints in stance before ``S``, the QP elsewhere;
* ``pd-ankle-before``: the same for the ankle only;
* ``qp-push-off``: ``pd`` everywhere but in stance from ``S`` on (the QP's push-off only);
* ``hold``: the QP with its reference phase held at ``S`` in stance until the sound foot touches. This is
  a counterfactual: the sound contact is read from the simulator, which the device cannot sense.

    python scripts/push_off_probe.py --mode qp-push-off --split 0.45
    python scripts/push_off_probe.py --mode hold --split 0.47 --strides 12

results/STATUS.md, section "Stop 22", reports what they print: the stiffly tracked push-off alone starts
the vault, compliance before it does not prevent it, and holding the push-off stalls the walker.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from gait_profile import print_profile, profile  # scripts/ is on sys.path when this file is run
from prosthenv.baselines import make_policy, register_policy
from prosthenv.envs.observation import index

MODES = ("pd-before", "pd-ankle-before", "qp-push-off", "hold")


class PushOffProbe:
    """``pd`` / QP mix by stance phase (module docstring). In the mixing modes both are stepped every
    control step (the QP keeps its warm start and history)."""

    def __init__(self, env, mode: str, split: float, qp: str) -> None:
        if mode not in MODES:
            raise ValueError(f"unknown mode {mode!r}; allowed: {MODES}")
        self.mode, self.split, self.env = mode, split, env.unwrapped
        self.pd, self.qp = make_policy("pd", env), make_policy(qp, env)
        obs_mode = getattr(self.env, "obs_mode", "prosthesis")
        self.i = {n: index(n, obs_mode) for n in ("phase", "domain", "knee_desired_velocity", "ankle_desired_velocity")}

    def reset(self) -> None:
        for p in (self.pd, self.qp):
            if hasattr(p, "reset"):
                p.reset()

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        i, s = self.i, float(obs[self.i["phase"]])
        stance = obs[i["domain"]] > 0.5
        if self.mode == "hold":
            o = np.array(obs, dtype=np.float32)
            sound_down = bool(self.env._contacts.active[0] or self.env._contacts.active[1])
            if stance and self.split <= s < self.env.human.ref.toe_off and not sound_down:
                o[i["phase"]] = self.split
                o[i["knee_desired_velocity"]] = o[i["ankle_desired_velocity"]] = 0.0
            return self.qp.predict(o)
        a_qp, _ = self.qp.predict(obs)
        a_pd, _ = self.pd.predict(obs)
        if self.mode == "qp-push-off":
            return (a_qp if stance and s >= self.split else a_pd), state
        a = a_qp.copy()
        if stance and s < self.split:
            if self.mode == "pd-before":
                a = a_pd
            else:
                a[-1] = a_pd[-1]
        return a, state


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mode", choices=MODES, required=True)
    ap.add_argument("--split", type=float, default=0.45, help="device stance phase S")
    ap.add_argument("--qp", default="idclfqp-sensor")
    ap.add_argument("--env-kwargs", type=json.loads, default={"subject": "S1"})
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--strides", type=int, default=12)
    ap.add_argument("--skip", type=int, default=2)
    args = ap.parse_args()
    if not 0.0 < args.split < 0.62:
        ap.error("--split must be a stance phase in (0, 0.62)")
    name = f"push-off-probe:{args.mode}"
    register_policy(name, lambda env: PushOffProbe(env, args.mode, args.split, args.qp))
    print_profile(profile(name, "prosthenv/TransfemoralWalk-v0", args.env_kwargs, args.seed, args.strides, args.skip, 10))


if __name__ == "__main__":
    main()
