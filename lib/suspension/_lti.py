"""Exact discrete-time solution of linear time-invariant systems.

``x' = A x + B u`` with the input ``u`` piecewise linear between samples (a
first-order hold) has the exact sampled solution

    x[k+1] = Phi x[k] + Gamma1 u+[k] + Gamma2 (u-[k+1] - u+[k])

where ``u+[k]`` is the input just after ``t[k]`` and ``u-[k+1]`` just before
``t[k+1]``; ``Phi``, ``Gamma1`` and ``Gamma2`` are blocks of one matrix
exponential (Van Loan's method). A step that falls on a sample time is thus
represented exactly, and so is any piecewise-linear input whose corners are
sample times. The recursion is run mode by mode with ``scipy.signal.lfilter``
(compiled), falling back to a plain loop when the eigenvectors of ``A`` are
close to dependent (for example at exactly critical damping).
"""

from __future__ import annotations

import numpy as np
from scipy import linalg, signal

__all__ = ["foh_matrices", "propagate"]

# Above this condition number of the eigenvector matrix the modal recursion
# could lose more than ~1e-8 of relative accuracy; use the direct loop instead.
_MAX_MODAL_CONDITION = 1e7


def foh_matrices(A: np.ndarray, B: np.ndarray, h: float):
    """``(Phi, Gamma1, Gamma2)`` for one interval of length ``h`` [s]."""
    n, m = B.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = A * h
    big[:n, n:n + m] = B * h
    big[n:n + m, n + m:] = np.eye(m)
    E = linalg.expm(big)
    return E[:n, :n], E[:n, n:n + m], E[:n, n + m:]


def propagate(A, B, t, u_plus, u_minus, x0):
    """States at the sample times ``t`` (shape ``(n, N)``).

    A, B     system matrices, shapes (n, n) and (n, m)
    t        increasing sample times [s], shape (N,)
    u_plus   input just after each sample time, shape (m, N)
    u_minus  input just before each sample time, shape (m, N)
    x0       state at t[0] (before the input acts), shape (n,)
    """
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    t = np.asarray(t, float)
    n = A.shape[0]
    N = t.size
    x = np.empty((n, N))
    x[:, 0] = x0
    if N == 1:
        return x
    h = np.diff(t)
    # Intervals whose lengths agree to 1e-9 (linspace rounding) share their matrices.
    h_key = np.round(h / h.max() * 1e9)
    breaks = np.flatnonzero(np.diff(h_key)) + 1
    starts = np.concatenate(([0], breaks))
    stops = np.concatenate((breaks, [N - 1]))
    cache = {}
    modal = _ModalBasis(A)
    for a, b in zip(starts, stops):
        key = h_key[a]
        if key not in cache:
            cache[key] = foh_matrices(A, B, h[a])
        Phi, G1, G2 = cache[key]
        w = G1 @ u_plus[:, a:b] + G2 @ (u_minus[:, a + 1:b + 1] - u_plus[:, a:b])
        if b - a >= 16 and modal.usable:
            x[:, a + 1:b + 1] = modal.run(h[a], x[:, a], w)
        else:
            xk = x[:, a]
            for k in range(b - a):
                xk = Phi @ xk + w[:, k]
                x[:, a + 1 + k] = xk
    return x


class _ModalBasis:
    """Eigen-decomposition of A, used to run ``x[k+1] = Phi x[k] + w[k]`` fast.

    A real A has its complex eigenvalues in conjugate pairs whose modal
    responses are conjugate too: only one of each pair is run, and its
    contribution to the (real) state counted twice.
    """

    def __init__(self, A):
        self.lam, self.V = linalg.eig(A)
        cond = np.linalg.cond(self.V)
        self.usable = bool(np.isfinite(cond) and cond < _MAX_MODAL_CONDITION)
        if self.usable:
            self.Vinv = linalg.inv(self.V)
            scale = float(np.max(np.abs(self.lam))) if self.lam.size else 1.0
            upper = self.lam.imag > 1e-9 * scale
            real = np.abs(self.lam.imag) <= 1e-9 * scale
            if np.count_nonzero(upper) != np.count_nonzero(self.lam.imag < -1e-9 * scale):
                keep, weight = np.ones(self.lam.size, bool), np.ones(self.lam.size)
            else:
                keep = upper | real
                weight = np.where(upper, 2.0, 1.0)[keep]
            self.keep = keep
            self.Vw = self.V[:, keep] * weight
            self.Vinv_keep = self.Vinv[keep]

    def run(self, h, x0, w):
        lam = self.lam[self.keep]
        mu = np.exp(lam * h)
        y0 = self.Vinv_keep @ x0
        g = self.Vinv_keep @ w
        y = np.empty(g.shape, dtype=complex)
        for i, mu_i in enumerate(mu):
            # y[k+1] = mu y[k] + g[k], started from y0 through the filter state.
            y[i], _ = signal.lfilter([1.0], [1.0, -mu_i], g[i], zi=[mu_i * y0[i]])
        return (self.Vw @ y).real
