"""Control-rate robustness of a policy: falls, knee tracking and knee-torque chatter per seeded episode.

A gain tuned at one control rate can put a sampled loop past its margin at another: the torque then
alternates sign from one control step to the next. This diagnosis tool runs seeded S1 episodes of a
registered policy on one loop and prints, per episode:

* whether and at which stride it fell;
* ``alt``: the fraction of control steps at which the knee-torque increment changes sign (white noise:
  2/3; a smooth torque: near 0);
* ``hf``: the knee torque's high-frequency amplitude [N·m], RMS of its second difference / 4 (a ±a
  alternation gives a);
* the knee RMSE against the reference and, for the adaptive laws, the final parameter error
  ‖p̂ − p‖/‖p‖ (10 % at the start).

Everything after the first stride counts. Loops (``--loop``): ``ideal`` (``TransfemoralWalk-v0`` at
``--control-hz``, default 200), ``realistic`` (``TransfemoralWalkRealistic-v0``: 166 Hz, the thesis's
sensors), or ``sensors:GROUP`` (200 Hz, only that sensor group of the realistic preset, e.g. ``sensors:imu``).
``--config`` overrides fields of an Azimi law's :class:`~prosthenv.baselines.adaptive.AdaptiveConfig` (JSON;
``stance`` / ``swing`` take dicts of :class:`DomainGains` fields).

    python scripts/rate_probe.py --policy aic --loop realistic --seeds 100-114 --strides 30
    python scripts/rate_probe.py --policy aic --loop realistic --seeds 100-114 --strides 30 --config '{"kd_scaling": "none"}'
    python scripts/rate_probe.py --policy rsac --loop ideal --control-hz 166.667 --seeds 0-1 --strides 3
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from trace_episode import episode  # noqa: E402  (scripts/ is not a package)

from prosthenv.sensors import REALISTIC  # noqa: E402


def loop_env(loop: str, control_hz: float) -> tuple[str, dict]:
    """``--loop`` → (env id, env kwargs) for subject S1."""
    if loop == "ideal":
        return "prosthenv/TransfemoralWalk-v0", {"subject": "S1", "control_hz": control_hz}
    if loop == "realistic":
        return "prosthenv/TransfemoralWalkRealistic-v0", {"subject": "S1"}
    if loop.startswith("sensors:") and loop[8:] in REALISTIC:
        return "prosthenv/TransfemoralWalk-v0", {"subject": "S1", "sensors": {loop[8:]: REALISTIC[loop[8:]]}}
    raise ValueError(f"unknown loop {loop!r}; allowed: ideal, realistic, sensors:<{'|'.join(REALISTIC)}>")


def configured_policy(policy: str, config: dict) -> str:
    """Register ``policy`` with AdaptiveConfig overrides under a probe name (once per process); returns the
    name to run."""
    if not config:
        return policy
    from prosthenv.baselines import register_policy
    from prosthenv.baselines.adaptive import LAWS, make_adaptive

    if policy not in LAWS:
        raise ValueError(f"--config applies to the Azimi laws only ({', '.join(LAWS)}), not {policy!r}")
    overrides = dict(config)
    for domain in ("stance", "swing"):
        if domain in overrides:
            overrides[domain] = replace(getattr(LAWS[policy], domain), **overrides[domain])
    name = f"{policy}-probe"
    register_policy(name, make_adaptive(policy, **overrides))
    return name


def probe_episode(policy: str, env_id: str, env_kwargs: dict, seed: int, strides: int) -> dict:
    """One seeded episode's fall, knee-torque chatter, knee RMSE and final parameter error."""
    tau, err, param_error = [], [], float("nan")
    for _u, pol, info in episode(policy, env_id, env_kwargs, seed, strides):
        if info["strides"] >= 1:
            tau.append(float(info["torque"][0]))
            err.append(float(info["actual"][0] - info["desired"][0]))
            param_error = getattr(pol, "last_diagnostics", {}).get("param_error", float("nan"))
    d = np.diff(tau)
    return {"seed": seed, "fell": bool(info["fall"]), "strides": int(info["strides"]),
            "alt": float(np.mean(d[1:] * d[:-1] < 0)) if d.size > 1 else float("nan"),
            "hf": float(np.sqrt(np.mean(np.square(np.diff(tau, 2))))) / 4 if len(tau) > 2 else float("nan"),
            "rmse_knee": float(np.sqrt(np.mean(np.square(err)))) if err else float("nan"),
            "param_error": float(param_error)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", required=True)
    ap.add_argument("--loop", default="realistic")
    ap.add_argument("--control-hz", type=float, default=200.0, help="control rate of the ideal loop")
    ap.add_argument("--seeds", default="100-104", help="first-last (inclusive)")
    ap.add_argument("--strides", type=int, default=30)
    ap.add_argument("--config", type=json.loads, default={}, help="AdaptiveConfig overrides (JSON)")
    a = ap.parse_args()
    env_id, kwargs = loop_env(a.loop, a.control_hz)
    name = configured_policy(a.policy, a.config)
    first, last = map(int, a.seeds.split("-"))
    rows = []
    for seed in range(first, last + 1):
        r = probe_episode(name, env_id, kwargs, seed, a.strides)
        rows.append(r)
        print(f"seed {seed}: {'fell at stride ' + str(r['strides']) if r['fell'] else 'walked ' + str(r['strides'])}"
              f"  alt {r['alt']:.2f}  hf {r['hf']:.1f} N·m  knee {r['rmse_knee']:.3f} rad"
              f"  param error {r['param_error']:.2f}", flush=True)
    print(f"{a.policy} {a.loop} {json.dumps(a.config)}: falls {sum(r['fell'] for r in rows)}/{len(rows)}, "
          f"median hf {np.median([r['hf'] for r in rows]):.1f} N·m")


if __name__ == "__main__":
    main()
