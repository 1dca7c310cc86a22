"""Stop 42's probe of the ID-CLF-QP walker's push-off (kept so STATUS "Stop 42", item 5 can be re-made).

For each policy and subject, one episode (seed 0, 12 strides, strides 2 on): the mean speed, the prosthesis phase at
which the sound foot lands, the ankle RMSE in the 0.45–0.66 push-off window and the fraction of those steps with the
ankle torque at its limit (> 170 N·m).

    python results/human_tuning/stop42_push_off_probe.py idclfqp-sensor S1,S2 '{"fp_kv": 0.4}'

The third argument (optional) is a JSON dict of HumanConfig overrides.
"""
import sys, json, numpy as np, gymnasium as gym, prosthenv
from prosthenv.baselines import make_policy
def run(pol, subj, seed=0, strides=12, hc=None):
    kw=dict(subject=subj, max_strides=strides)
    if hc: kw["human_config"]=hc
    env=gym.make("prosthenv/TransfemoralWalk-v0", **kw)
    p=make_policy(pol, env); o,_=env.reset(seed=seed)
    u=env.unwrapped; lands=[]; prev=True; po=[]; sat=[]; t0=None
    while True:
        a,_=p.predict(o); o,r,te,tr,info=env.step(a)
        f=u._contacts.force[:,1]; sd=(f[0]+f[1])>1
        if info["strides"]>=2:
            if sd and not prev: lands.append(info["phase"])
            if 0.45<info["phase"]<0.66: po.append(info["actual"][1]-info["desired"][1]); sat.append(abs(info["torque"][1])>170)
            if t0 is None: t0=(info["time"],info["hip_x"])
        prev=sd
        if te or tr: break
    lands=np.array(lands); lands=lands[(lands>0.3)&(lands<0.8)]
    sp=(info["hip_x"]-t0[1])/(info["time"]-t0[0])
    env.close()
    return dict(pol=pol,subj=subj,fell=bool(te),speed=round(sp,3),land=round(float(np.mean(lands)),3),land_sd=round(float(np.std(lands)),3),po_rms=round(float(np.sqrt(np.mean(np.square(po)))),4),sat=round(float(np.mean(sat)),3))
if __name__=="__main__":
    hc=json.loads(sys.argv[3]) if len(sys.argv)>3 else None
    for pol in sys.argv[1].split(","):
        for s in sys.argv[2].split(","):
            print(run(pol,s,hc=hc),flush=True)
