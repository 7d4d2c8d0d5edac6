# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""The nonlinear constraints of a held tip, compiled (flexbeam.terms.constraints.NonlinearConstraints is
their readable form; docs/derivation.md eq. 10.3).

Phi_l(x) = c_l x - 1/2 x^T P_l x (m: u1(L) = 0), G = dPhi/dx = c - P x (m, n; m per unit of the
coordinates), P_l symmetric. The multipliers lam (N) enter the deformation rows as G^T lam, whose
tangent is -lam . P; the acceleration-level constraint is G z = v^T P v (Phi'' = 0). Used by both
step loops (_prescribed_kernel, _coupled_kernel); tests hold them to NonlinearConstraints.
"""


cdef inline void product(const double[:, :, ::1] P, int l, const double* x, double* out, int n) noexcept nogil:
    """out (n) = P_l x (P_l symmetric: summed by rows, vectorisable)."""
    cdef int i, j
    cdef const double* row
    for i in range(n):
        out[i] = 0.0
    for j in range(n):
        row = &P[l, j, 0]
        for i in range(n):
            out[i] += row[i] * x[j]


cdef inline void gradient(const double[:, ::1] c, const double[:, :, ::1] P, const double* x, double[:, ::1] G,
                          double* phi, double* px, int n) noexcept nogil:
    """G = G(x) = c - P x (m, n) and phi = Phi(x) (m,) m, at x (n); px (n) is work."""
    cdef int i, l
    cdef double w
    for l in range(c.shape[0]):
        product(P, l, x, px, n)
        w = 0.0
        for i in range(n):
            G[l, i] = c[l, i] - px[i]
            w += (c[l, i] - 0.5 * px[i]) * x[i]
        phi[l] = w


cdef inline double curvature(const double[:, :, ::1] P, int l, const double* v, double* px, int n) noexcept nogil:
    """v^T P_l v at the rates v (n): the right side of the acceleration-level constraint G_l z = v^T P_l v
    (Phi_l'' = G_l z - v^T P_l v = 0; m/s^2); px (n) is work."""
    cdef int i
    cdef double w = 0.0
    product(P, l, v, px, n)
    for i in range(n):
        w += v[i] * px[i]
    return w


cdef inline void tension(const double[:, :, ::1] P, const double* lam, double scale, double* T, int ld,
                         int n) noexcept nogil:
    """T[i ld + j] -= scale sum_l lam_l P_l[i, j] (i, j < n): the tangent of G^T lam (the stiffness of the
    axial force, N/m per unit of the coordinates, times scale) into the n x n block at T, rows ld apart
    (P symmetric: by rows or by columns alike)."""
    cdef int i, j, l
    cdef double w
    cdef const double* row
    for l in range(P.shape[0]):
        w = scale * lam[l]
        if w == 0.0:
            continue
        for i in range(n):
            row = &P[l, i, 0]
            for j in range(n):
                T[i * ld + j] -= w * row[j]


cdef inline void border(const double[:, ::1] G, double* A, int ld, int row0, int col0, int n) noexcept nogil:
    """The constraints' border of a bordered (KKT) matrix stored row-major, rows ld apart: column col0 + l
    holds G_l^T in the rows row0 .. row0 + n - 1 (the deformation equations), row col0 + l holds G_l in
    those columns (the constraint), and the rest of these rows and columns is zero."""
    cdef int i, l
    for l in range(G.shape[0]):
        for i in range(ld):
            A[(col0 + l) * ld + i] = 0.0
            A[i * ld + col0 + l] = 0.0
        for i in range(n):
            A[(row0 + i) * ld + col0 + l] = G[l, i]
            A[(col0 + l) * ld + row0 + i] = G[l, i]
