# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled step loop of generalized-alpha for M a + C(t) v + K(t) d = f(t) (docs/derivation.md section 7).

For each distinct motion state g (steps of a constant-rate or resting stretch share one) the
coefficients are contracted from the precomputed stacks, C = D0 + sum_k omega_gk C_k,
K = K0 + sum_m c_gm K_m, f = sum_m c_gm f_m, and S = (1 - am) M + (1 - af) gamma h C
+ (1 - af) beta h^2 K is LU-factored by LAPACK (dgetrf). Then every step solves (dgetrs)

    S a_{n+1} = f - K [d + (1 - af)(h v + h^2 (1/2 - beta) a)] - C [v + (1 - af) h (1 - gamma) a] - am M a

and updates d_{n+1} = d + h v + h^2 [(1/2 - beta) a + beta a_{n+1}], v_{n+1} = v + h [(1 - gamma) a + gamma a_{n+1}].

With the second-order torsion-bending coupling (docs/derivation.md section 13) the equation gains
the force f3(x_w) of the displacement x_w = x + (1 - af) beta h^2 a_{n+1} at which K acts, where
x = d + (1 - af)(h v + h^2 (1/2 - beta) a); per step a chord (modified Newton) iteration on
a_{n+1}, from the last acceleration extrapolated, with the matrix S + (1 - af) beta h^2 K3(x_w)
kept over the steps and formed and factored again only when an iteration contracts the change
of a_{n+1} by less than a factor 10; converged when the change, or the error it leaves at the
observed contraction rate, is within the tolerance. f3 and K3 are contractions of W (nt, nl, nl)
and Q4 with the family vectors t = At x_w, b = Ab x_w, c = Ac x_w and their pair products
(flexbeam.torsion_bending; compiled in _torsion_bending.pxd).
BLAS and LAPACK come from SciPy (scipy.linalg.cython_blas, cython_lapack).
"""
from libc.math cimport isfinite
from libc.string cimport memcpy
from scipy.linalg.cython_blas cimport daxpy
from scipy.linalg.cython_lapack cimport dgetrf, dgetrs

from ._torsion_bending cimport coupling, coupling_tangent

import numpy as np


def march(const double[:, ::1] M, const double[:, ::1] D0, const double[:, :, ::1] Cs, const double[:, ::1] K0,
          const double[:, :, ::1] Ks, const double[:, ::1] Fs, const double[:, ::1] omega, const double[:, ::1] feat,
          const long[::1] group, const double[::1] h, double am, double af, double gamma, double beta,
          double[:, ::1] out, const double[:, :, ::1] W, const double[:, ::1] Q4, const double[:, ::1] At,
          const double[:, ::1] Ab, const double[:, ::1] Ac, double newton_tol, int newton_max):
    """Advance the state out[0] to out[1], ..., out[len(h)].

    M, D0, K0: (n, n); Cs: (3, n, n); Ks: (m, n, n); Fs: (m, n) (MotionEquations). omega: (U, 3),
    feat: (U, m): the motion of U distinct steps, step k using row group[k]. out: rows (d, v, a),
    length 3n. W, Q4, At, Ab, Ac: the torsion-bending coupling (W of shape (0, 0, 0) for none); Newton
    ends when max |change of a| <= newton_tol max |a|, within newton_max iterations.
    Returns the number of steps done: fewer than len(h) when the state became non-finite (the
    first non-finite row is then the last one written); -(k + 1) when Newton's method did not
    converge in step k (out[k] is then the last row computed).
    """
    cdef int n = M.shape[0], nn = n * n, nf = Ks.shape[0], info = 0, one = 1
    cdef Py_ssize_t k, i, j, m, g, last = -1
    cdef double hk, last_h = -1.0, c1, c2, c3, c4, c5, a_new, w
    cdef double[:, ::1] C = np.empty((n, n)), K = np.empty((n, n))
    cdef double[::1, :] S = np.empty((n, n), order="F"), S0 = np.empty((n, n), order="F"), J = np.empty((n, n), order="F")
    cdef int[::1] pivots = np.empty(n, dtype=np.intc)
    cdef double[::1] f = np.empty(n), r = np.empty(n), x = np.empty(n), y = np.empty(n), z = np.empty(n)
    cdef char trans_n = b"N"
    cdef bint coupled = W.shape[0] > 0
    cdef Py_ssize_t nt = W.shape[0], nl = W.shape[1], it
    cdef double[::1] t3 = np.empty(nt), b3 = np.empty(nl), c3v = np.empty(nl), ft = np.empty(nt), fb = np.empty(nl)
    cdef double[::1] fc = np.empty(nl), f3 = np.empty(n), xw = np.empty(n), acc = np.empty(n), res = np.empty(n)
    cdef double[::1] mt = np.empty(Q4.shape[0]), gt = np.empty(Q4.shape[0]), d4 = np.empty(Q4.shape[1]), gl = np.empty(Q4.shape[1])
    cdef double[:, ::1] Xtt = np.empty((nt, nt)), Xll = np.empty((nl, nl)), Xtb = np.empty((nt, nl))
    cdef double[:, ::1] Xtc = np.empty((nt, nl)), Xbc = np.empty((nl, nl)), G = np.empty((max(nt, nl), n))
    cdef double change, size, last_change
    cdef bint refactor = True
    for k in range(h.shape[0]):
        g, hk = group[k], h[k]
        if g != last or hk != last_h:
            if g != last:
                memcpy(&C[0, 0], &D0[0, 0], nn * sizeof(double))
                memcpy(&K[0, 0], &K0[0, 0], nn * sizeof(double))
                for i in range(n):
                    f[i] = 0.0
                for m in range(3):
                    w = omega[g, m]
                    if w != 0.0:
                        daxpy(&nn, &w, &Cs[m, 0, 0], &one, &C[0, 0], &one)
                for m in range(nf):
                    w = feat[g, m]
                    if w != 0.0:
                        daxpy(&nn, &w, &Ks[m, 0, 0], &one, &K[0, 0], &one)
                        daxpy(&n, &w, &Fs[m, 0], &one, &f[0], &one)
            c1, c2, c3 = 1.0 - am, (1.0 - af) * gamma * hk, (1.0 - af) * beta * hk * hk
            for i in range(n):
                for j in range(n):
                    S[i, j] = c1 * M[i, j] + c2 * C[i, j] + c3 * K[i, j]
            if coupled:  # kept unfactored: the Newton matrix adds K3 to it
                memcpy(&S0[0, 0], &S[0, 0], nn * sizeof(double))
            else:
                dgetrf(&n, &n, &S[0, 0], &n, &pivots[0], &info)
            last, last_h = g, hk
        c4, c5 = (1.0 - af) * hk, (1.0 - af) * hk * hk * (0.5 - beta)
        for j in range(n):
            x[j] = out[k, j] + c4 * out[k, n + j] + c5 * out[k, 2 * n + j]
            y[j] = out[k, n + j] + c4 * (1.0 - gamma) * out[k, 2 * n + j]
            z[j] = am * out[k, 2 * n + j]
            r[j] = f[j]
        for i in range(n):  # r -= K x + C y + M z (one pass: BLAS calls cost more than this at these sizes)
            w = 0.0
            for j in range(n):
                w = w + K[i, j] * x[j] + C[i, j] * y[j] + M[i, j] * z[j]
            r[i] = r[i] - w
        if coupled:
            for j in range(n):  # first iterate: the last acceleration, extrapolated linearly
                acc[j] = out[k, 2 * n + j]
                if k > 0:
                    acc[j] = acc[j] + hk / h[k - 1] * (acc[j] - out[k - 1, 2 * n + j])
            last_change = -1.0
            for it in range(newton_max):
                for j in range(n):
                    xw[j] = x[j] + c3 * acc[j]
                coupling(W, Q4, At, Ab, Ac, xw, t3, b3, c3v, mt, d4, gt, gl, ft, fb, fc, f3)
                for i in range(n):  # residual S a + f3(x_w) - r
                    w = f3[i] - r[i]
                    for j in range(n):
                        w = w + S0[i, j] * acc[j]
                    res[i] = w
                if refactor:  # J = S + c3 K3(x_w)
                    memcpy(&J[0, 0], &S0[0, 0], nn * sizeof(double))
                    coupling_tangent(W, Q4, At, Ab, Ac, t3, b3, c3v, gt, gl, c3, Xtt, Xll, Xtb, Xtc, Xbc, G, &J[0, 0], n)
                    dgetrf(&n, &n, &J[0, 0], &n, &pivots[0], &info)
                    refactor = False
                dgetrs(&trans_n, &n, &one, &J[0, 0], &n, &pivots[0], &res[0], &n, &info)
                change, size = 0.0, 0.0
                for j in range(n):
                    acc[j] = acc[j] - res[j]
                    if res[j] > change or -res[j] > change:
                        change = res[j] if res[j] > 0 else -res[j]
                    if acc[j] > size or -acc[j] > size:
                        size = acc[j] if acc[j] > 0 else -acc[j]
                if not isfinite(change):
                    break
                # converged when the change, or the error it leaves with the observed contraction
                # rate rho (rho / (1 - rho) times the change), is within the tolerance
                if change <= newton_tol * size or (0.0 <= last_change and change < 0.5 * last_change
                                                    and change * change <= newton_tol * size * (last_change - change)):
                    break
                if last_change >= 0.0 and change > 0.1 * last_change:
                    refactor = True  # the chord contracts slowly: a new tangent
                last_change = change
            else:
                return -(k + 1)
            for j in range(n):
                r[j] = acc[j]
        else:
            dgetrs(&trans_n, &n, &one, &S[0, 0], &n, &pivots[0], &r[0], &n, &info)
        for i in range(n):
            a_new = r[i]
            out[k + 1, i] = (out[k, i] + hk * out[k, n + i]
                                     + hk * hk * ((0.5 - beta) * out[k, 2 * n + i] + beta * a_new))
            out[k + 1, n + i] = out[k, n + i] + hk * ((1.0 - gamma) * out[k, 2 * n + i] + gamma * a_new)
            out[k + 1, 2 * n + i] = a_new
            if not (isfinite(a_new) and isfinite(out[k + 1, i])):
                return k + 1
    return h.shape[0]
