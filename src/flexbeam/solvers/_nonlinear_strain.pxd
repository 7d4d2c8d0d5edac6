# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""The NSD axial force and tangent, compiled (flexbeam.nonlinear_strain is their readable form).

At the quadrature points k (rows of A1, D2, D3: the slopes u1', u2', u3' per unit of the n
coordinates; wEA_k = w_k EA, N), the strain is eps_k = A1_k x + 1/2 (s2_k^2 + s3_k^2) with
s2_k = D2_k x, s3_k = D3_k x. `strain_force` adds f_nsd = dV_axial/dx - K_axial x to a force,
leaving s2, s3, eps in its work arrays; `strain_tangent` then adds d f_nsd / dx of that same state
to an n x n matrix (symmetric: stored by rows or by columns alike). Used by both step loops
(_prescribed_kernel, _coupled_kernel); tests hold each to NonlinearStrain.
"""


cdef inline void strain_force(const double[:, ::1] A1, const double[:, ::1] D2, const double[:, ::1] D3,
                              const double[::1] wEA, const double* x, double[::1] s2, double[::1] s3,
                              double[::1] eps, double* force, int n) noexcept nogil:
    """force (n) += f_nsd(x) = A1^T (w (eps - A1 x)) + D2^T (w eps s2) + D3^T (w eps s3) (N per unit of x)."""
    cdef Py_ssize_t i, k
    cdef double a, b, l, e, w
    cdef const double* A1k
    cdef const double* D2k
    cdef const double* D3k
    for k in range(A1.shape[0]):
        A1k, D2k, D3k = &A1[k, 0], &D2[k, 0], &D3[k, 0]
        l = a = b = 0.0
        for i in range(n):
            l += A1k[i] * x[i]
            a += D2k[i] * x[i]
            b += D3k[i] * x[i]
        e = l + 0.5 * (a * a + b * b)
        s2[k], s3[k], eps[k] = a, b, e
        w = wEA[k]
        l, a, b = w * (e - l), w * e * a, w * e * b
        for i in range(n):
            force[i] += l * A1k[i] + a * D2k[i] + b * D3k[i]


cdef inline void strain_tangent(const double[:, ::1] A1, const double[:, ::1] D2, const double[:, ::1] D3,
                                const double[::1] wEA, const double[::1] s2, const double[::1] s3,
                                const double[::1] eps, double[:, ::1] H, double* T, int n) noexcept nogil:
    """T (n x n) += d f_nsd / dx at the state `strain_force` last evaluated: sum_k w_k [A1_k h_k^T + h_k A1_k^T
    + h_k h_k^T + eps_k (D2_k D2_k^T + D3_k D3_k^T)], h_k = s2_k D2_k + s3_k D3_k (H (nx, n): work)."""
    cdef Py_ssize_t i, j, k
    cdef double w, we, a, hi
    cdef double* h
    cdef const double* A1k
    cdef const double* D2k
    cdef const double* D3k
    for k in range(A1.shape[0]):
        A1k, D2k, D3k, h = &A1[k, 0], &D2[k, 0], &D3[k, 0], &H[k, 0]
        for i in range(n):
            h[i] = s2[k] * D2k[i] + s3[k] * D3k[i]
        w = wEA[k]
        we = w * eps[k]
        for i in range(n):
            a, hi = w * A1k[i], w * h[i]
            for j in range(n):
                T[i * n + j] += a * h[j] + hi * (A1k[j] + h[j]) + we * (D2k[i] * D2k[j] + D3k[i] * D3k[j])
