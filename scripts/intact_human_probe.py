"""Diagnostic: can the virtual human walk a terrain at all when the prosthesis is as good as its own leg?

The transfemoral walker is run with the virtual human's QP driving the prosthesis knee and ankle too, as
joints of its own (the action is ignored): the prosthesis side keeps its swing tasks (the SIMBICON thigh
angle, toe clearance, footholds) and gets the sound leg's joint-tracking tasks for the knee and ankle, in
stance and in swing, on the terrain-adapted reference. It tells whether the virtual human's own gait
controller handles a terrain when nothing on the prosthesis side is weaker than its sound leg's tasks. It
is *not* an upper bound on the benchmark (a stiff device can do better: `pd-mode` walks +3° where this
walker falls; results/STATUS.md "Stop 29") and not a model of an intact person (the legs' task sets differ).

    python scripts/intact_human_probe.py --terrain '{"type": "slope", "angle_deg": 3}' --episodes 4 --strides 10

It patches :class:`prosthenv.human.VirtualHuman` in this process only (its ``torques`` source is edited
at two anchors; the script stops with an error if they are gone) and changes nothing on disk. Nothing in
the package imports it, and no benchmark number comes from it.
"""

from __future__ import annotations

import argparse
import inspect
import json
import textwrap

import numpy as np

import prosthenv.envs.transfemoral as transfemoral
import prosthenv.human as human
from prosthenv.evaluate import evaluate

#: The right leg's human-driven joint count (hip[, knee]) becomes hip, knee, ankle.
_NR_ANCHOR, _NR_INTACT = "nr = 2 if self.transtibial else 1", "nr = 3"
#: The transtibial branch (the amputee's own knee) is replaced by knee *and* ankle tasks.
_TT_ANCHOR = "    if self.transtibial:  # the amputee"
_END_ANCHOR = "    # Contact points: no acceleration"
_PROS_JOINT_TASKS = """    for dof, i in ((7, 4), (8, 5)):  # prosthesis knee, ankle: reference indices of the right leg
        kp, kd, w = ((cfg.stance_kp, cfg.stance_kd, cfg.w_stance) if pros_contact
                     else (cfg.swing_kp, cfg.swing_kd, cfg.w_swing))
        T.add_dof(dof, qdd_ref[i] + kp * (q_ref[i] - q[dof]) + kd * (qd_ref[i] - v[dof]), w)
"""


def patch_intact() -> None:
    """Make every VirtualHuman created from now on drive dofs 3–8 (both legs) in this process."""
    src = textwrap.dedent(inspect.getsource(human.VirtualHuman.torques))
    for anchor in (_NR_ANCHOR, _TT_ANCHOR, _END_ANCHOR):
        if anchor not in src:
            raise SystemExit(f"prosthenv.human.VirtualHuman.torques changed: anchor {anchor!r} not found")
    src = src.replace(_NR_ANCHOR, _NR_INTACT)
    src = src[:src.index(_TT_ANCHOR)] + _PROS_JOINT_TASKS + src[src.index(_END_ANCHOR):]
    namespace: dict = {}
    exec(src, human.__dict__, namespace)  # the module's globals: the edited method sees what the original does
    human.VirtualHuman.torques = namespace["torques"]
    human._I_Q, human._I_DQ, human._I_D2Q = (np.array([0, 1, 2, 9, 10, 11]), np.array([3, 4, 5, 12, 13, 14]),
                                             np.array([6, 7, 8, 15, 16, 17]))
    init = human.VirtualHuman.__init__

    def intact_init(self, sim, reference, config=None):
        init(self, sim, reference, config)
        if self.transtibial:
            raise SystemExit("the intact probe is for the transfemoral walker")
        self.human_dof, self.pros_dof = np.arange(3, 9), np.array([], dtype=int)
        self.nu = 6
        self.nx = self.nu + human.NF
        lim = human.human_torque_limits(sim.body_model.subject)  # hip, knee, ankle, hip
        self.tau_max = np.concatenate([lim, lim[1:3]])  # + the sound knee's and ankle's limits
        self.reset()

    human.VirtualHuman.__init__ = intact_init
    # The human's torques are all the actuators' commands; the policy's action is ignored.
    transfemoral.TransfemoralWalkEnv._actuate = (
        lambda self, tau_h, command: (self.sim.finish_step(tau_h, self.n_substeps), np.zeros(2))[1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--terrain", default='"flat"', help="the env's terrain kwarg, as JSON")
    p.add_argument("--env-kwargs", default="{}", help="further env kwargs, as JSON")
    p.add_argument("--episodes", type=int, default=4)
    p.add_argument("--strides", type=int, default=10)
    p.add_argument("--seed", type=int, default=100, help="first seed (training seeds by default)")
    args = p.parse_args()
    patch_intact()
    kwargs = {"subject": "S1", "terrain": json.loads(args.terrain), **json.loads(args.env_kwargs)}
    doc = evaluate("passive", "prosthenv/TransfemoralWalk-v0", kwargs, args.episodes, args.strides, args.seed)
    eps = doc["episodes"]
    print(f"intact virtual human, {json.dumps(kwargs)}: falls {sum(e['fell'] for e in eps)} / {len(eps)}, "
          f"strides {[e['strides'] for e in eps]}, speed {[round(e['speed_mps'], 2) for e in eps]} m/s")


if __name__ == "__main__":
    main()
