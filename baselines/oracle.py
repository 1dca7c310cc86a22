"""``idclfqp-oracle``: the full-order ID-CLF-QP (thesis eq. 3.30) — an upper bound, not a device.

The same outputs, RES-CLF and cost as :mod:`prosthenv.baselines.idclfqp`, but on the *whole*
human–prosthesis model (Pinocchio :func:`~prosthenv.model.pinocchio_model.full_model`) with perfect
knowledge: the privileged full state, the ground contacts that are active, and the torques the
virtual human applies (``obs_mode="full"`` is required; all of it comes from that observation).
Decision variables ``Y = (q̈ ∈ R⁹, u ∈ R², f ∈ R⁸, ζ)``:

    min  ‖q̈_j − ν_pd‖² + w_c Σ_active ‖J_k q̈ + J̇_k q̇‖² + σ_u ‖u‖² + σ_λ ‖f‖² + ρ ζ + σ_ζ ζ²
    s.t. M q̈ + h = S_hᵀ τ_h + S_pᵀ u + J_cᵀ f,   |f_x| ≤ μ f_z, f_z ≥ 0 (active), f = 0 (inactive)
         L_F V + L_G V (q̈_j − ÿ_d) ≤ −γ/ε V + ζ,   |u| ≤ u_max, ζ ≥ 0

The prosthesis torques ``u`` of the solution are applied.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pinocchio as pin

from prosthenv.baselines.idclfqp import IDCLFQPConfig, OutputCLF
from prosthenv.envs.observation import FULL_EXTRA_FIELDS, index
from prosthenv.model.pinocchio_model import dynamics_terms, full_model
from prosthenv.qp import DenseQP
from prosthenv.reference import GaitReference

NQ, NU, NF = 9, 2, 8
NY = NQ + NU + NF + 1
CONTACT_FRAMES = ("l_heel", "l_toe", "p_heel", "p_toe")
MU = 0.9  # the simulated ground's friction coefficient (the oracle knows it)


class OraclePolicy:
    """Full-order ID-CLF-QP; requires ``obs_mode="full"``."""

    def __init__(self, env: gym.Env, config: IDCLFQPConfig | None = None) -> None:
        u = env.unwrapped
        if getattr(u, "obs_mode", "prosthesis") != "full":
            raise ValueError('idclfqp-oracle needs the privileged observation: make the env with obs_mode="full" '
                             '(e.g. prosthenv evaluate --env-kwargs \'{"obs_mode": "full"}\')')
        self.config = c = config or IDCLFQPConfig(variant="sensor")
        self.model = full_model(u.body_model)
        self.data = self.model.createData()
        self.frames = [self.model.getFrameId(n) for n in CONTACT_FRAMES]
        self.reference = GaitReference(u.body_model)
        self.outputs = OutputCLF(self.reference, float(u.dt), c, "full")
        self.u_max = np.asarray(env.action_space.high, dtype=float)
        f = FULL_EXTRA_FIELDS
        self._iq = [index(n, "full") for n in f[0:8]]
        self._iv = [index(n, "full") for n in f[8:17]]
        self._ic = [index(n, "full") for n in f[17:21]]
        self._it = [index(n, "full") for n in f[22:26]]
        self.Sh = np.zeros((NQ, 4))
        self.Sh[[3, 4, 5, 6], [0, 1, 2, 3]] = 1.0
        self.Sp = np.zeros((NQ, NU))
        self.Sp[[7, 8], [0, 1]] = 1.0
        # Constraint rows: 9 dynamics, 1 CLF, 8 friction cone, NY bounds. Constant parts set once.
        self._m = NQ + 1 + 8 + NY
        iu, iF = slice(NQ, NQ + NU), slice(NQ + NU, NQ + NU + NF)
        A = self._A = np.zeros((self._m, NY))
        l, u = self._l, self._u = np.zeros(self._m), np.zeros(self._m)
        A[:NQ, iu] = -self.Sp
        A[NQ, -1] = -1.0
        l[NQ] = -1e30
        for k in range(4):  # friction cone rows: f_x − μ f_z ≤ 0, −f_x − μ f_z ≤ 0
            j, r = NQ + NU + 2 * k, NQ + 1 + 2 * k
            A[r, [j, j + 1]] = (1.0, -MU)
            A[r + 1, [j, j + 1]] = (-1.0, -MU)
            l[r:r + 2], u[r:r + 2] = -1e30, 0.0
        self._b = NQ + 9  # first bound row
        A[self._b:, :] = np.eye(NY)
        lb, ub = l[self._b:], u[self._b:]
        lb[:NQ], ub[:NQ] = -1e4, 1e4
        lb[iu], ub[iu] = -self.u_max, self.u_max
        lb[-1], ub[-1] = 0.0, 1e30
        self._P0 = np.zeros((NY, NY))
        self._P0[7:9, 7:9] = 2.0 * np.eye(2)
        self._P0[iu, iu] = 2.0 * c.sigma_u * np.eye(NU)
        self._P0[iF, iF] = 2.0 * c.sigma_lambda * np.eye(NF)
        self._P0[-1, -1] = 2.0 * c.sigma_zeta
        self._reg_qdd = 1e-8 * np.eye(NQ)  # added after the contact terms (keeps the summation order)
        self._A_mask = self._structural_mask(A)
        self.reset()

    def _structural_mask(self, A: np.ndarray) -> np.ndarray:
        """Entries of the constraint matrix that can be nonzero, from the kinematic tree.

        M_ij is structurally zero unless one of dof i, j supports the other (CRBA), and a contact
        point's Jacobian column j is zero unless dof j supports that point. Passing this pattern to osqp
        instead of a dense one shrinks its KKT system about 4× (the bound rows are an identity)."""
        m = self.model
        joint_of = [next(j for j in range(1, m.njoints) if m.idx_vs[j] == i) for i in range(NQ)]
        supports = [set(m.supports[j]) for j in range(m.njoints)]
        mask = A != 0.0
        for i in range(NQ):
            for j in range(NQ):
                mask[i, j] = joint_of[i] in supports[joint_of[j]] or joint_of[j] in supports[joint_of[i]]
        for k, fid in enumerate(self.frames):
            sup = supports[m.frames[fid].parentJoint]
            for j in range(NQ):
                mask[j, NQ + NU + 2 * k:NQ + NU + 2 * k + 2] = joint_of[j] in sup
        mask[NQ, 7:9] = True  # the CLF row's L_G V
        return mask

    def reset(self) -> None:
        self.qp = DenseQP(np.eye(NY), self._A_mask.astype(float), self._l, self._u, A_mask=self._A_mask)
        self.outputs.reset()
        self.qp_failures = 0
        self._last = np.zeros(NY)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        c, m, d = self.config, self.model, self.data
        o = np.asarray(observation, dtype=np.float64)
        q = np.concatenate([[0.0], o[self._iq]])
        v = o[self._iv]
        active = o[self._ic] > 0.5
        tau_h = o[self._it]
        M, h = dynamics_terms(m, d, q, v)
        V, LfV, LgV, nu, ydd_d = self.outputs(o, q[7:9], v[7:9])

        P = self._P0.copy()
        qv = np.zeros(NY)
        qv[7:9] = -2.0 * nu
        qv[-1] = c.rho
        Jc = np.zeros((NF, NQ))
        for k, fid in enumerate(self.frames):
            J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)[[0, 2]]
            Jc[2 * k:2 * k + 2] = J
            if active[k]:
                a = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
                drift = np.array([a.linear[0], a.linear[2]])
                P[:NQ, :NQ] += 2.0 * c.w_contact * J.T @ J
                qv[:NQ] += 2.0 * c.w_contact * J.T @ drift
        P[:NQ, :NQ] += self._reg_qdd

        # Constraints (constant parts set in __init__): dynamics, CLF row, contact-force bounds.
        A, l, u = self._A, self._l, self._u
        A[:NQ, :NQ] = M
        A[:NQ, NQ + NU:NQ + NU + NF] = -Jc.T
        l[:NQ] = u[:NQ] = self.Sh @ tau_h - h
        A[NQ, 7:9] = LgV
        u[NQ] = -LfV + float(LgV @ ydd_d) - self.outputs.rate * V
        lb, ub = l[self._b:], u[self._b:]
        big = 1e5
        for k in range(4):
            j = NQ + NU + 2 * k
            lb[j:j + 2] = (-big, 0.0) if active[k] else (0.0, 0.0)
            ub[j:j + 2] = (big, big) if active[k] else (0.0, 0.0)
        x, ok = self.qp.solve(P, qv, l, u, A=A)
        if not ok or not np.all(np.isfinite(x)):
            self.qp_failures += 1
            x = self._last
        self._last = x.copy()
        self.last_diagnostics = self.outputs.diagnostics(V, x[-1], self.qp)
        return np.clip(x[NQ:NQ + NU], -self.u_max, self.u_max).astype(np.float32), state
