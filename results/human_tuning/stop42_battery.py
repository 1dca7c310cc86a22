"""Stop 42's transfemoral battery for a human change (a probe, kept so its numbers can be re-made).

Rows: flat ground S1 / S2 × 100 strides (seeds 200–202) for the ID-CLF-QP family, `pd`, the Azimi laws and the
tuned impedance / VI controllers; the thesis's 166 Hz loop (`TransfemoralWalkRealistic-v0`) for six of them; and
`pd-mode` × 30 strides (seeds 200–207) on −8°, +3°, −3°, ±2 cm rough ground and the four surfaces. Usage, from a
checkout with the change applied (e.g. `git apply results/human_tuning/stop42_tf_heel_brake.patch`):

    python results/human_tuning/stop42_battery.py '{}' /tmp/brake.json
    python results/human_tuning/stop42_battery.py '{"heel_brake": 0.0}' /tmp/base.json

The first argument is a JSON dict of HumanConfig overrides. About 20 min per human on the 2-core machine.
"""
import sys, json
from multiprocessing import Pool
import numpy as np
TF, TFR = "prosthenv/TransfemoralWalk-v0", "prosthenv/TransfemoralWalkRealistic-v0"
I = {"obs_mode": "intent"}
ROWS = []
for p in ("idclfqp-sensor","idclfqp-forceest","pd"):
    for s in ("S1","S2"): ROWS.append((f"{p}_{s}", TF, p, {"subject": s}, 100))
for p in ("idclfqp-nosensor_S2","idclfqp-oracle_S1","idclfqp-ess_S1","aic_S1","rsac_S1","adc_S1","rpc_S1","rsc_S1","vi-tuned_S1","impedance-fsm-tuned_S1","aic_S2","rsac_S2"):
    pol,s=p.rsplit("_",1); ROWS.append((p, TF, pol, {"subject": s}, 100))
for p in ("idclfqp-sensor","pd","aic","rsac","rpc","adc"):
    ROWS.append((f"R_{p}", TFR, p, {"subject":"S1"}, 100))
TER = {"dn8":{"terrain":{"type":"slope","angle_deg":-8}}, "up3":{"terrain":{"type":"slope","angle_deg":3}},
       "rough":{"terrain":{"type":"rough","amplitude_m":0.02}}, "rubber":{"surface":"rubber_floor"}, "track":{"surface":"track"},
       "grass":{"surface":"grass"}, "sidewalk":{"surface":"sidewalk"}, "dn3":{"terrain":{"type":"slope","angle_deg":-3}}}
for k,v in TER.items(): ROWS.append((f"pdm_{k}", TF, "pd-mode", {**I, **v}, 30))
def run_one(task):
    try:
        return _run_one(task)
    except Exception as e:
        return task[1][0], task[2], None, repr(e), None, None
def _run_one(task):
    hc, (name, env_id, pol, kw, strides), seed = task
    import gymnasium as gym, prosthenv  # noqa: F401  (registers the env ids)
    from prosthenv.baselines import make_policy, policy_env_kwargs
    from prosthenv.evaluate import run_episode
    env = gym.make(env_id, **{"subject": "S1", **policy_env_kwargs(pol), **kw, "human_config": hc, "max_strides": strides})
    r = run_episode(env, make_policy(pol, env), seed); env.close()
    return name, seed, bool(r["fell"]), r["speed_mps"], r["rmse"]["knee"]["all"], r["rmse"]["ankle"]["all"]
if __name__ == "__main__":
    hc = json.loads(sys.argv[1]); out = sys.argv[2]; sel = sys.argv[3] if len(sys.argv) > 3 else ""
    seeds = {r[0]: (range(200, 203) if r[4] == 100 else range(200, 208)) for r in ROWS}
    rows = [r for r in ROWS if not sel or any(r[0].startswith(x) for x in sel.split(","))]
    tasks = [(hc, r, s) for r in rows for s in seeds[r[0]]]
    tasks.sort(key=lambda t: -t[1][4])
    res = []
    with Pool(2) as pool:
        for x in pool.imap_unordered(run_one, tasks, chunksize=1):
            res.append(x); print("ep", x, flush=True)
    summ = {}
    for r in rows:
        rs = [x for x in res if x[0] == r[0] and x[2] is not None]
        if not rs: print(r[0], "no result", [x for x in res if x[0] == r[0]][:1]); continue
        summ[r[0]] = {"falls": sum(x[2] for x in rs), "n": len(rs), "v": round(float(np.mean([x[3] for x in rs])),4),
                      "knee": round(float(np.mean([x[4] for x in rs])),4), "ankle": round(float(np.mean([x[5] for x in rs])),4)}
        print(r[0], summ[r[0]], flush=True)
    json.dump({"human_config": hc, "rows": summ, "raw": res}, open(out, "w"), indent=1)
