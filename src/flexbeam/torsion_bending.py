"""Second-order torsion-bending coupling: the cubic part of the bending and torsion strain energy
(docs/derivation.md section 13).

The section frame is reached by theta3 = u2', theta2 = -u3' and then the twist theta1 about the
section's own axis (eq. 2.3), so its curvatures in section axes are, to second degree,

    k1 = theta1' + u2'' u3',   k2 = -u3'' + theta1 u2'',   k3 = u2'' + theta1 u3'',

and V = 1/2 int (G K' k1^2 + E I2 k2^2 + E I3 k3^2) dx gains, beyond the quadratic V0 = 1/2 q^T K0 q,
the cubic and quartic terms

    V3 = int [ G K' theta1' u2'' u3' + E (I3 - I2) theta1 u2'' u3'' ] dx,
    V4 = 1/2 int E (I3 - I2) theta1^2 (u3''^2 - u2''^2) dx.

V3 is the torque per length E (I2 - I3) u2'' u3'' that bending in both planes puts on a section
with I2 != I3 (and its reaction, the bending axes turned by the twist); V4, second degree in the
twist, is the change of the torsional stiffness by the bending curvature (the section turned by
theta1 in a curved beam). Further terms (theta1^3 and beyond, (u2'' u3')^2) are left out.

With theta1 = Phi_t q, u2 = Phi_l q, u3 = Phi_l q over each family's shape functions (the two
lateral families have the same), and t = A_t q, b = A_b q, c = A_c q the family coordinates (the
rows of q that hold them; A Z in coordinates q = Z eta),

    V3 = sum_abc W_abc t_a b_b c_c,
    W_abc = int [ G K' phi_t,a' phi_l,b'' phi_l,c' + E (I3 - I2) phi_t,a phi_l,b'' phi_l,c'' ] dx,
    V4 = sum_k w4_k T_k^2 (C_k^2 - B_k^2),   T = P_t t, B = P_l b, C = P_l c at the Gauss points x_k,

with P_t = phi_t(x_k), P_l = phi_l''(x_k) and w4_k = 1/2 w_k E (I3 - I2). W is formed once by Gauss
quadrature. The force dV/dq and tangent d2V/dq2 are formed in the family coordinates, then
mapped by the A: f = A_t^T f_t + A_b^T f_b + A_c^T f_c and K = sum over family pairs (x, y) of
A_x^T K_xy A_y, with

    f_t = W:(b, c) + P_t^T [2 w4 T (C^2 - B^2)],  f_b = W:(t, c) - P_l^T [2 w4 T^2 B],
    f_c = W:(t, b) + P_l^T [2 w4 T^2 C],
    K_tt = P_t^T diag(2 w4 (C^2 - B^2)) P_t,  K_bb = -P_l^T diag(2 w4 T^2) P_l,  K_cc = P_l^T diag(2 w4 T^2) P_l,
    K_tb = W:c - P_t^T diag(4 w4 T B) P_l,  K_tc = W:b + P_t^T diag(4 w4 T C) P_l,  K_bc = W:t.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .beam import Beam
from .modes import ModalBasis, gauss_rule


@dataclass(frozen=True)
class TorsionBending:
    """W (nt, nl, nl) N m; Pt (nx, nt) 1, Pl (nx, nl) 1/m^2 at the Gauss points; w4 (nx,) N m^3;
    At (nt, n), Ab (nl, n), Ac (nl, n): the twist, u2 and u3 family coordinates as rows of the coordinates."""

    W: np.ndarray
    Pt: np.ndarray
    Pl: np.ndarray
    w4: np.ndarray
    At: np.ndarray
    Ab: np.ndarray
    Ac: np.ndarray

    @classmethod
    def build(cls, basis: ModalBasis, beam: Beam) -> "TorsionBending":
        rule = gauss_rule(basis.length, max(basis.axial, basis.lateral, basis.torsion) + 4)
        x, w = rule.points, rule.weights
        twist, lateral = basis.family("theta1"), basis.family("u2")
        t0, t1 = twist.evaluate(x), twist.evaluate(x, 1)
        l1, l2 = lateral.evaluate(x, 1), lateral.evaluate(x, 2)
        E_d = beam.youngs_modulus * (beam.I3 - beam.I2)
        W = (np.einsum("k,ka,kb,kc->abc", w * beam.torsional_stiffness, t1, l2, l1)
             + np.einsum("k,ka,kb,kc->abc", w * E_d, t0, l2, l2))
        # V4 is summed at the points of a rule with 8 points per segment: exact to 1e-11 for these
        # products of four modes (tests/test_torsion_bending.py), at half the points
        r4 = gauss_rule(basis.length, max(basis.axial, basis.lateral, basis.torsion) + 4, points_per_segment=8)
        rows = np.eye(basis.size)
        sl = basis.slices
        return cls(W, twist.evaluate(r4.points), lateral.evaluate(r4.points, 2), 0.5 * r4.weights * E_d,
                   rows[sl["theta1"]], rows[sl["u2"]], rows[sl["u3"]])

    def map(self, Z: np.ndarray) -> "TorsionBending":
        """In coordinates eta with q = Z eta."""
        return TorsionBending(self.W, self.Pt, self.Pl, self.w4, self.At @ Z, self.Ab @ Z, self.Ac @ Z)

    def select(self, keep: np.ndarray) -> "TorsionBending":
        """The terms of the coordinates `keep` only (the others being zero)."""
        return TorsionBending(self.W, self.Pt, self.Pl, self.w4, self.At[:, keep], self.Ab[:, keep], self.Ac[:, keep])

    def driven(self, reached: np.ndarray) -> np.ndarray:
        """(n,) non-zero on every coordinate of the three families when two of them are reached
        (boolean (n,)): every term is a product of a twist, a u2 and a u3 factor, so two moving
        families drive the third; with fewer, the coupling's forces vanish (zeros)."""
        families = [np.abs(A).sum(axis=0) for A in (self.At, self.Ab, self.Ac)]
        if sum(bool((f[reached] != 0).any()) for f in families) < 2:
            return np.zeros(len(reached))
        return sum(families)

    def energy(self, q: np.ndarray) -> np.ndarray:
        """V3 + V4 (J) per row of q (nt, n)."""
        t, b, c = q @ self.At.T, q @ self.Ab.T, q @ self.Ac.T
        T, B, C = t @ self.Pt.T, b @ self.Pl.T, c @ self.Pl.T
        return np.einsum("abc,ta,tb,tc->t", self.W, t, b, c) + (T**2 * (C**2 - B**2)) @ self.w4

    def force(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(f, its tangent): dV/dq (generalized force, N or N m) and d2V/dq2 at q (n,), V = V3 + V4."""
        At, Ab, Ac, Pt, Pl, w4 = self.At, self.Ab, self.Ac, self.Pt, self.Pl, self.w4
        t, b, c = At @ q, Ab @ q, Ac @ q
        T, B, C = Pt @ t, Pl @ b, Pl @ c
        Wc, Wb, Wt = self.W @ c, np.einsum("abc,b->ac", self.W, b), np.einsum("abc,a->bc", self.W, t)
        ft = Wc @ b + Pt.T @ (2 * w4 * T * (C**2 - B**2))
        fb = Wt @ c - Pl.T @ (2 * w4 * T**2 * B)
        fc = t @ Wb + Pl.T @ (2 * w4 * T**2 * C)
        Ktt = (Pt.T * (2 * w4 * (C**2 - B**2))) @ Pt
        Kll = (Pl.T * (2 * w4 * T**2)) @ Pl
        Ktb = Wc - (Pt.T * (4 * w4 * T * B)) @ Pl
        Ktc = Wb + (Pt.T * (4 * w4 * T * C)) @ Pl
        force = At.T @ ft + Ab.T @ fb + Ac.T @ fc
        cross = At.T @ Ktb @ Ab + At.T @ Ktc @ Ac + Ab.T @ Wt @ Ac
        tangent = cross + cross.T + At.T @ Ktt @ At - Ab.T @ Kll @ Ab + Ac.T @ Kll @ Ac
        return force, tangent
