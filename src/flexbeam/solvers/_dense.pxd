# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
"""Dense LU factorisation with partial pivoting, for the small systems of the step loops (n <= a few hundred).

Written out so that a run needs no SciPy import (scipy.linalg.cython_lapack pulls in scipy.linalg,
0.2-0.25 s of start-up). Matrices are row-major (C order) n x n. Doolittle elimination by rows:
P A = L U with L unit lower triangular, both stored over A; piv[k] is the row exchanged with row k
at step k (as LAPACK's dgetrf, 0-based).
"""
from libc.math cimport fabs


cdef inline int lu_factor(double* A, int n, int* piv) noexcept nogil:
    """Factor A (row-major n x n) in place; returns 0, or k + 1 when the pivot of column k is zero."""
    cdef int i, j, k, p
    cdef double big, x, f
    cdef double* rk
    cdef double* ri
    for k in range(n):
        p, big = k, fabs(A[k * n + k])
        for i in range(k + 1, n):
            x = fabs(A[i * n + k])
            if x > big:
                p, big = i, x
        piv[k] = p
        if big == 0.0:
            return k + 1
        if p != k:
            for j in range(n):
                x = A[k * n + j]
                A[k * n + j] = A[p * n + j]
                A[p * n + j] = x
        rk = A + k * n
        f = 1.0 / rk[k]
        for i in range(k + 1, n):
            ri = A + i * n
            x = ri[k] * f
            ri[k] = x
            if x != 0.0:
                for j in range(k + 1, n):
                    ri[j] -= x * rk[j]
    return 0


cdef inline void lu_solve(const double* A, int n, const int* piv, double* b) noexcept nogil:
    """b <- A^-1 b with the factors of `lu_factor` (forward then back substitution)."""
    cdef int i, j
    cdef double x
    for i in range(n):
        j = piv[i]
        if j != i:
            x = b[i]
            b[i] = b[j]
            b[j] = x
    for i in range(1, n):
        x = b[i]
        for j in range(i):
            x -= A[i * n + j] * b[j]
        b[i] = x
    for i in range(n - 1, -1, -1):
        x = b[i]
        for j in range(i + 1, n):
            x -= A[i * n + j] * b[j]
        b[i] = x / A[i * n + i]


cdef inline void lu_solve_transposed(const double* A, int n, const int* piv, double* b) noexcept nogil:
    """b <- A^-T b with the factors of `lu_factor` of A (row-major): A^T = U^T L^T P, so U^T, then
    L^T, then the row exchanges in reverse order. Every inner loop runs along a row of the factors
    (contiguous, vectorisable): the solve with a matrix stored by columns."""
    cdef int i, j
    cdef double x
    cdef const double* row
    for i in range(n):
        row = A + i * n
        x = b[i] / row[i]
        b[i] = x
        for j in range(i + 1, n):
            b[j] -= row[j] * x
    for i in range(n - 1, 0, -1):
        row = A + i * n
        x = b[i]
        for j in range(i):
            b[j] -= row[j] * x
    for i in range(n - 1, -1, -1):
        j = piv[i]
        if j != i:
            x = b[i]
            b[i] = b[j]
            b[j] = x
