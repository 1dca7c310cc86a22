"""Exact solver for small, strictly convex, box-constrained QPs (the virtual human's QP).

    min_x  ½ xᵀ P x + qᵀ x     s.t.  lo ≤ x ≤ hi,        P symmetric positive definite.

Primal active-set method (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Alg. 16.3,
specialised to bound constraints): the working set W holds variables fixed at a bound; each
iteration solves the equality-constrained subproblem on the free variables with a Cholesky
factorisation, then either steps to the first blocking bound (adding it to W) or, at a subproblem
optimum, releases the bound with the most negative multiplier. The working set of the previous
call warm-starts the next one, so a control loop usually needs one or two factorisations.

It terminates in finitely many iterations with the exact optimum (to round-off) — unlike an ADMM
solver, the result does not depend on a tolerance, which keeps the simulated gait independent of
solver settings.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dposv


class BoxQP:
    """Warm-started active-set solver for ``n`` variables (see the module docstring)."""

    def __init__(self, n: int, max_iter: int = 100) -> None:
        self.n = n
        self.max_iter = max_iter
        self._at_lo = np.zeros(n, dtype=bool)
        self._at_hi = np.zeros(n, dtype=bool)
        self.iterations = 0

    def reset(self) -> None:
        """Forget the warm-start working set."""
        self._at_lo[:] = False
        self._at_hi[:] = False

    def solve(self, P: np.ndarray, q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, bool]:
        """Return ``(x, converged)``. Variables with ``lo == hi`` are fixed."""
        if np.any(lo > hi):
            raise ValueError("BoxQP: lower bound above upper bound")
        fixed = lo == hi
        at_hi = self._at_hi & ~fixed
        at_lo = (self._at_lo | fixed) & ~at_hi
        x = np.where(at_hi, hi, lo)  # working-set values; free entries are overwritten below
        # Start from the warm working set's subproblem optimum projected on the box (feasible).
        y = self._subproblem(P, q, x, at_lo | at_hi)
        x = np.minimum(np.maximum(y, lo), hi)
        clipped_lo, clipped_hi = y < lo, y > hi
        optimal = not (clipped_lo.any() or clipped_hi.any())  # x is the subproblem optimum of W
        at_lo |= clipped_lo
        at_hi |= clipped_hi & ~at_lo
        converged = False
        it = 0
        for it in range(1, self.max_iter + 1):
            if optimal:
                # Multipliers of the working set: at a lower bound the gradient must be ≥ 0, at an
                # upper bound ≤ 0; release the worst violator or stop.
                g = P @ x + q
                viol = np.where(at_lo & ~fixed, -g, 0.0) + np.where(at_hi, g, 0.0)
                i = int(np.argmax(viol))
                if viol[i] <= 1e-12 * (1.0 + float(np.max(np.abs(g)))):
                    converged = True
                    break
                at_lo[i] = at_hi[i] = False
            W = at_lo | at_hi
            y = self._subproblem(P, q, x, W)
            d = y - x
            # Step towards y until the first free variable hits a bound.
            with np.errstate(divide="ignore", invalid="ignore"):
                a = np.where(d > 0, (hi - x) / d, np.where(d < 0, (lo - x) / d, np.inf))
            a[W] = np.inf
            j = int(np.argmin(a))
            if a[j] >= 1.0:
                x, optimal = y, True
            else:
                x = x + max(float(a[j]), 0.0) * d
                if d[j] > 0:
                    at_hi[j], x[j] = True, hi[j]
                else:
                    at_lo[j], x[j] = True, lo[j]
                optimal = False
        self.iterations = it
        self._at_lo, self._at_hi = at_lo & ~fixed, at_hi
        return x, converged

    @staticmethod
    def _subproblem(P: np.ndarray, q: np.ndarray, x: np.ndarray, W: np.ndarray) -> np.ndarray:
        """Minimiser over the free variables with the working-set variables held at ``x``: one
        solve of the full-size system with the working-set rows/columns replaced by identity."""
        xw = np.where(W, x, 0.0)
        r = -(q + P @ xw)
        r[W] = x[W]
        Pm = P.copy()
        Pm[W, :] = 0.0
        Pm[:, W] = 0.0
        Pm[W, W] = 1.0
        _, y, info = dposv(Pm, r)  # Cholesky (LAPACK); P is positive definite
        if info != 0:
            raise np.linalg.LinAlgError(f"BoxQP: reduced Hessian not positive definite (dposv info={info})")
        return y
