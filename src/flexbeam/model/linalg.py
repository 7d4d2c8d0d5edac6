"""Dense linear algebra of the model build, on NumPy alone (scipy.linalg costs 0.2 s of start-up).

The forms of scipy.linalg.eigh(K, M) and scipy.linalg.null_space(A) that the build uses; they
agree with SciPy's to round-off (tests/test_linalg.py).
"""
from __future__ import annotations

import numpy as np


def eigh(K: np.ndarray, M: np.ndarray, eigvals_only: bool = False):
    """The generalized symmetric eigenproblem K phi = w2 M phi, M positive definite.

    Returns w2 (ascending) and, unless eigvals_only, phi (columns) with phi^T M phi = I, as
    scipy.linalg.eigh(K, M). By the Cholesky factor M = L L^T: the standard problem of
    L^-1 K L^-T, whose eigenvectors y give phi = L^-T y. Raises numpy.linalg.LinAlgError when M
    is not positive definite.
    """
    L = np.linalg.cholesky(M)
    B = np.linalg.solve(L, np.linalg.solve(L, K).T)  # L^-1 K L^-T (K symmetric)
    B = 0.5 * (B + B.T)
    if eigvals_only:
        return np.linalg.eigvalsh(B)
    w2, y = np.linalg.eigh(B)
    return w2, np.linalg.solve(L.T, y)


def null_space(A: np.ndarray) -> np.ndarray:
    """An orthonormal basis (columns) of the null space of A (m, n), as scipy.linalg.null_space(A).

    The rank is the number of singular values above max(m, n) * eps * the largest one.
    """
    _, s, vh = np.linalg.svd(A, full_matrices=True)
    rank = int(np.sum(s > max(A.shape) * np.finfo(float).eps * np.amax(s, initial=0.0)))
    return vh[rank:].conj().T
