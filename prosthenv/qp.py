"""Small dense QPs solved with osqp every control step (the virtual human, the ID-CLF-QP baselines).

    min ½ xᵀ P x + qᵀ x   s.t.  l ≤ A x ≤ u

:class:`DenseQP` fixes the sparsity pattern once (the upper triangle of P, and A's pattern — full
unless a mask is given), then updates values in place and warm-starts. It calls osqp's compiled
solver object directly when available (the public ``update``/``solve`` wrappers cost as much Python
time as a small solve) and falls back to the public API otherwise.
"""

from __future__ import annotations

import time

import numpy as np
import osqp
import scipy.sparse as sp

#: osqp's infinity (bounds beyond it are clipped by osqp's own wrapper).
OSQP_INFTY = 1e30
#: Defaults. ``adaptive_rho_interval`` must be fixed: its default (0) is derived from measured setup
#: *time*, which would make trajectories depend on machine load.
DEFAULT_SETTINGS = dict(verbose=False, warm_starting=True, polishing=False, eps_abs=1e-5, eps_rel=1e-5,
                        max_iter=400, adaptive_rho=True, adaptive_rho_interval=25, check_termination=10)
ACCEPTED = (1, 2, 7)  # solved, solved inaccurate, maximum iterations reached (usable last iterate)


def _pattern(mask: np.ndarray) -> tuple[sp.csc_matrix, np.ndarray, np.ndarray]:
    M = sp.csc_matrix(mask.astype(float))
    rows = M.indices.copy()
    cols = np.repeat(np.arange(M.shape[1]), np.diff(M.indptr))
    return M, rows, cols


class DenseQP:
    """Fixed-pattern osqp problem; ``P_setup``/``A_setup`` are the values osqp scales with."""

    def __init__(self, P_setup: np.ndarray, A_setup: np.ndarray, l: np.ndarray, u: np.ndarray,
                 A_mask: np.ndarray | None = None, **settings) -> None:
        n = P_setup.shape[0]
        self.n, self.m = n, A_setup.shape[0]
        P_mask = np.triu(np.ones((n, n), dtype=bool))
        A_mask = np.ones(A_setup.shape, dtype=bool) if A_mask is None else A_mask
        _, self._P_rows, self._P_cols = _pattern(P_mask)
        _, self._A_rows, self._A_cols = _pattern(A_mask)
        P0 = sp.csc_matrix((P_setup[self._P_rows, self._P_cols], (self._P_rows, self._P_cols)), shape=(n, n))
        A0 = sp.csc_matrix((A_setup[self._A_rows, self._A_cols], (self._A_rows, self._A_cols)), shape=A_setup.shape)
        self.solver = osqp.OSQP()
        self.solver.setup(P=P0, q=np.zeros(n), A=A0, l=np.maximum(l, -OSQP_INFTY), u=np.minimum(u, OSQP_INFTY),
                          **{**DEFAULT_SETTINGS, **settings})
        ext = getattr(self.solver, "_solver", None)
        ok = ext is not None and all(hasattr(ext, a) for a in ("update_data_vec", "update_data_mat", "solve"))
        self._ext = ext if ok else None
        self.status = 0
        self.iterations = 0
        self.solve_time_us = 0.0

    def solve(self, P: np.ndarray | None, q: np.ndarray, l: np.ndarray, u: np.ndarray,
              A: np.ndarray | None = None) -> tuple[np.ndarray, bool]:
        """Update (P and A optional: same pattern, new values), solve; return ``(x, accepted)``.

        ``solve_time_us``: wall-clock time of this call (data update + solve), for the benchmarks."""
        t0 = time.perf_counter()
        Px = None if P is None else P[self._P_rows, self._P_cols]
        Ax = None if A is None else A[self._A_rows, self._A_cols]
        if self._ext is not None:
            self._ext.update_data_vec(q=q, l=l, u=u)
            if Px is not None or Ax is not None:
                self._ext.update_data_mat(P_x=Px, P_i=None, A_x=Ax, A_i=None)
            self._ext.solve()
            info = self._ext.info
            x = self._ext.solution.x
        else:
            kw = {k: v for k, v in (("Px", Px), ("Ax", Ax)) if v is not None}
            self.solver.update(q=q, l=np.maximum(l, -OSQP_INFTY), u=np.minimum(u, OSQP_INFTY), **kw)
            res = self.solver.solve(raise_error=False)
            info, x = res.info, res.x
        self.status, self.iterations = info.status_val, info.iter
        self.solve_time_us = (time.perf_counter() - t0) * 1e6
        return x, self.status in ACCEPTED
