# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""The second-order torsion-bending force and tangent, compiled (flexbeam.torsion_bending is their readable form).

`coupling` evaluates f = dV/dq at x from the tensors W, Q4 and the family rows At, Ab, Ac, leaving
the family vectors and the V4 gradients in its work arrays; `coupling_tangent` then adds
scale d2V/dq2 of that same state to an n x n matrix (the blocks of docs/derivation.md section 13;
every addition is symmetric, so the matrix may be stored by rows or by columns).
tests/test_prescribed_kernel.py holds them to torsion_bending.TorsionBending term by term.
"""

cdef inline void coupling(const double[:, :, ::1] W, const double[:, ::1] Q4, const double[:, ::1] At,
                    const double[:, ::1] Ab, const double[:, ::1] Ac, const double[::1] x, double[::1] t,
                    double[::1] b, double[::1] c, double[::1] mt, double[::1] d, double[::1] gt, double[::1] gl,
                    double[::1] ft, double[::1] fb, double[::1] fc, double[::1] force) noexcept nogil:
    """force = dV/dq at x (flexbeam.torsion_bending): the family vectors t, b, c of x; for V4 the pair
    products mt = t_i t_j and d = c_i c_j - b_i b_j (i <= j, numpy.triu_indices order) and
    gt = Q4 d, gl = Q4^T mt; the family gradients ft, fb, fc; then force = At^T ft + Ab^T fb + Ac^T fc."""
    cdef Py_ssize_t i, j, k, p, r, n = x.shape[0], nt = W.shape[0], nl = W.shape[1]
    cdef Py_ssize_t npt = Q4.shape[0], npl = Q4.shape[1]
    cdef double w, tb
    for i in range(nt):
        w = 0.0
        for j in range(n):
            w = w + At[i, j] * x[j]
        t[i], ft[i] = w, 0.0
    for i in range(nl):
        w = tb = 0.0
        for j in range(n):
            w = w + Ab[i, j] * x[j]
            tb = tb + Ac[i, j] * x[j]
        b[i], c[i], fb[i], fc[i] = w, tb, 0.0, 0.0
    for i in range(nt):  # V3 = W:(t, b, c)
        for j in range(nl):
            tb = t[i] * b[j]
            w = 0.0
            for k in range(nl):
                w = w + W[i, j, k] * c[k]
                fc[k] = fc[k] + W[i, j, k] * tb
            ft[i] = ft[i] + w * b[j]
            fb[j] = fb[j] + w * t[i]
    p = 0  # V4 = mt . Q4 d
    for i in range(nt):
        for j in range(i, nt):
            mt[p] = t[i] * t[j]
            p += 1
    r = 0
    for i in range(nl):
        for j in range(i, nl):
            d[r], gl[r] = c[i] * c[j] - b[i] * b[j], 0.0
            r += 1
    for p in range(npt):
        w = 0.0
        for r in range(npl):
            w = w + Q4[p, r] * d[r]
            gl[r] = gl[r] + Q4[p, r] * mt[p]
        gt[p] = w
    p = 0
    for i in range(nt):
        for j in range(i, nt):
            ft[i] = ft[i] + gt[p] * t[j]
            ft[j] = ft[j] + gt[p] * t[i]
            p += 1
    r = 0
    for i in range(nl):
        for j in range(i, nl):
            fb[i] = fb[i] - gl[r] * b[j]  # one statement per entry: i = j adds twice
            fb[j] = fb[j] - gl[r] * b[i]
            fc[i] = fc[i] + gl[r] * c[j]
            fc[j] = fc[j] + gl[r] * c[i]
            r += 1
    for j in range(n):
        w = 0.0
        for i in range(nt):
            w = w + At[i, j] * ft[i]
        for i in range(nl):
            w = w + Ab[i, j] * fb[i] + Ac[i, j] * fc[i]
        force[j] = w


cdef inline void _add_pair(const double[:, ::1] P, const double[:, ::1] X, const double[:, ::1] Q, double scale,
                    double[:, ::1] G, double* J, int n) noexcept nogil:
    """J (n x n) += scale (P^T X Q + Q^T X^T P), with G (len(X), n) as work space."""
    cdef Py_ssize_t i, j, k, p = X.shape[0], r = X.shape[1]
    cdef double w
    for i in range(p):
        for j in range(n):
            w = 0.0
            for k in range(r):
                w = w + X[i, k] * Q[k, j]
            G[i, j] = w
    for i in range(n):
        for j in range(n):
            w = 0.0
            for k in range(p):
                w = w + P[k, i] * G[k, j]
            J[i * n + j] += scale * w
            J[j * n + i] += scale * w


cdef inline void coupling_tangent(const double[:, :, ::1] W, const double[:, ::1] Q4, const double[:, ::1] At,
                            const double[:, ::1] Ab, const double[:, ::1] Ac, const double[::1] t,
                            const double[::1] b, const double[::1] c, const double[::1] gt, const double[::1] gl,
                            double scale, double[:, ::1] Xtt, double[:, ::1] Xll, double[:, ::1] Xtb,
                            double[:, ::1] Xtc, double[:, ::1] Xbc, double[:, ::1] G, double* J, int n) noexcept nogil:
    """J (n x n) += scale d2V/dq2 from the family blocks (flexbeam.torsion_bending) of the state that
    `coupling` last evaluated (t, b, c, gt, gl)."""
    cdef Py_ssize_t i, j, k, l, m, p, r, nt = W.shape[0], nl = W.shape[1]
    cdef double w
    Xtt[:, :] = 0.0
    Xll[:, :] = 0.0
    Xtb[:, :] = 0.0
    Xtc[:, :] = 0.0
    Xbc[:, :] = 0.0
    for i in range(nt):  # V3
        for j in range(nl):
            for k in range(nl):
                w = W[i, j, k]
                Xtb[i, j] = Xtb[i, j] + w * c[k]
                Xtc[i, k] = Xtc[i, k] + w * b[j]
                Xbc[j, k] = Xbc[j, k] + w * t[i]
    p = 0  # V4: the second derivatives of the pair products, and Jt^T Q4 (-Jb), Jt^T Q4 Jc
    for i in range(nt):
        for j in range(i, nt):
            Xtt[i, j] = Xtt[i, j] + gt[p]  # one statement per entry: i = j adds twice
            Xtt[j, i] = Xtt[j, i] + gt[p]
            r = 0
            for l in range(nl):
                for m in range(l, nl):
                    w = Q4[p, r]
                    Xtb[i, l] = Xtb[i, l] - w * t[j] * b[m]
                    Xtb[i, m] = Xtb[i, m] - w * t[j] * b[l]
                    Xtb[j, l] = Xtb[j, l] - w * t[i] * b[m]
                    Xtb[j, m] = Xtb[j, m] - w * t[i] * b[l]
                    Xtc[i, l] = Xtc[i, l] + w * t[j] * c[m]
                    Xtc[i, m] = Xtc[i, m] + w * t[j] * c[l]
                    Xtc[j, l] = Xtc[j, l] + w * t[i] * c[m]
                    Xtc[j, m] = Xtc[j, m] + w * t[i] * c[l]
                    r += 1
            p += 1
    r = 0
    for l in range(nl):
        for m in range(l, nl):
            Xll[l, m] = Xll[l, m] + gl[r]
            Xll[m, l] = Xll[m, l] + gl[r]
            r += 1
    _add_pair(At, Xtb, Ab, scale, G, J, n)
    _add_pair(At, Xtc, Ac, scale, G, J, n)
    _add_pair(Ab, Xbc, Ac, scale, G, J, n)
    _add_pair(At, Xtt, At, 0.5 * scale, G, J, n)  # symmetric blocks: _add_pair adds them twice
    _add_pair(Ab, Xll, Ab, -0.5 * scale, G, J, n)
    _add_pair(Ac, Xll, Ac, 0.5 * scale, G, J, n)
