"""Equations of motion of the free base and the beam together (docs/derivation.md section 9).

Unknown accelerations z = (omega_dot of the free rotations, A components; a* of the free
translations, N components; eta''). At a state they satisfy

    Mz(state) z = g(state, t)

with the beam rows the deformation equations of section 5 (linear in eta, with the base motion
(omega, omega_dot, a_O) now unknown) and the base rows the momentum balances (eq. 9.7-9.8).
`CoupledSystem.assemble` forms Mz and g from the precomputed stacks and tensors: a few dense
array operations, no loop over modes or quadrature points.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .equations import SYMMETRIC_PAIRS, MotionEquations, skew
from .free_base import FreeBase
from .momenta import Momenta

_PAIR_I, _PAIR_J = (np.array(ix) for ix in zip(*SYMMETRIC_PAIRS))


@dataclass(frozen=True)
class Assembly:
    """Mz (n, n), g (n,), and the tangent damping and stiffness used in the Newton iteration matrix."""

    mass: np.ndarray
    rhs: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray


@dataclass(frozen=True)
class CoupledSystem:
    """Base plus beam: equations of the integration coordinates y = (base rotations, A* position, eta).

    eqs: the deformation equations in eta; momenta: the tensors of eqs. 9.2-9.3 in eta;
    base: the free base. The base rotation coordinates are the components of the accumulated
    rotation increments (rad): the attitude R is carried alongside (R_{n+1} = R_n exp(skew(delta))).
    """

    eqs: MotionEquations
    momenta: Momenta
    base: FreeBase

    @property
    def rot(self) -> np.ndarray:
        return self.base.rotation_axes

    @property
    def trans(self) -> np.ndarray:
        return self.base.translation_axes

    @property
    def base_size(self) -> int:
        return len(self.rot) + len(self.trans)

    @property
    def size(self) -> int:
        return self.base_size + self.eqs.size

    def base_vectors(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(omega in A components, velocity of A* in N components) from the speeds v."""
        nr, nt = len(self.rot), len(self.trans)
        omega, vel = np.zeros(3), np.zeros(3)
        omega[self.rot] = v[:nr]
        vel[self.trans] = v[nr : nr + nt]
        return omega, vel

    def assemble(self, t: float, R: np.ndarray, d: np.ndarray, v: np.ndarray, z: np.ndarray) -> Assembly:
        """Mz, g and tangents at time t (s) for attitude R (columns a1..a3 in N), coordinates d, speeds v.

        z, the current estimate of the accelerations, enters only the tangent stiffness.
        """
        e, m = self.eqs, self.momenta
        nb, n = self.base_size, e.size
        nr = len(self.rot)
        omega, _ = self.base_vectors(v)
        wd, acc = np.zeros(3), np.zeros(3)
        wd[self.rot] = z[:nr]
        acc[self.trans] = z[nr:nb]
        eta, eta_d = d[nb:], v[nb:]
        rho_O = self.base.root_position
        force, torque = self.base.loads_at(t, R)

        # deformation rows (eq. 9.9): M eta'' + sum_m c_m (K_m eta - f_m) + C(omega) eta' + K0 eta = 0,
        # c = (omega_dot, pairs of omega, a_O), a_O = R^T a* + omega_dot x rho_O + omega x omega x rho_O
        G = e.stiffness @ eta - e.forcing  # (12, n)
        pairs = omega[_PAIR_I] * omega[_PAIR_J]
        Om = np.outer(omega, omega)
        centripetal = Om @ rho_O - np.trace(Om) * rho_O
        C = e.damping0 + np.tensordot(omega, e.damping, 1)
        g_q = -(C @ eta_d + e.stiffness0 @ eta + pairs @ G[3:9] + centripetal @ G[9:12])
        A_w = G[0:3].T - G[9:12].T @ skew(rho_O)  # coefficient of omega_dot
        A_a = G[9:12].T @ R.T  # coefficient of a* (N components)

        # base rows (eq. 9.7, 9.8)
        S, dS = m.first_moment(eta)
        Iq = m.inertia(eta)
        Hc = m.rate_coupling(eta)
        h = Hc @ eta_d
        S_dot = dS @ eta_d
        I_dot = np.tensordot(eta_d, m.I1 + np.tensordot(eta, m.I2, 1), 1)
        quad_h = np.einsum("i,aij,j->a", eta_d, m.h2, eta_d)
        quad_S = np.einsum("i,aij,j->a", eta_d, m.S2, eta_d)
        Hw = Iq @ omega + h
        g_rot = torque - (I_dot @ omega + np.cross(omega, Hw) + quad_h)
        g_tr = force - R @ (quad_S + 2.0 * np.cross(omega, S_dot) + np.cross(omega, np.cross(omega, S)))
        skS = skew(S)

        full = np.zeros((6 + n, 6 + n))
        full[0:3, 0:3], full[0:3, 3:6], full[0:3, 6:] = Iq, skS @ R.T, Hc
        full[3:6, 0:3], full[3:6, 3:6], full[3:6, 6:] = -R @ skS, m.mass * np.eye(3), R @ dS
        full[6:, 0:3], full[6:, 3:6], full[6:, 6:] = A_w, A_a, e.mass
        rhs = np.concatenate([g_rot, g_tr, g_q])

        # tangents: the deformation block of section 5 at the current motion, and the gyroscopic
        # derivative of omega x H for the base rotation
        a_O = R.T @ acc + np.cross(wd, rho_O) + centripetal
        c = np.concatenate([wd, pairs, a_O])
        damp = np.zeros_like(full)
        stiff = np.zeros_like(full)
        damp[6:, 6:] = C
        damp[0:3, 0:3] = I_dot + skew(omega) @ Iq - skew(Hw)
        stiff[6:, 6:] = e.stiffness0 + np.tensordot(c, e.stiffness, 1)
        keep = np.concatenate([self.rot, 3 + self.trans, 6 + np.arange(n)])
        sub = np.ix_(keep, keep)
        return Assembly(full[sub], rhs[keep], damp[sub], stiff[sub])


def excited_coordinates(eqs: MotionEquations, momenta: Momenta, base: FreeBase, initial: np.ndarray) -> np.ndarray:
    """Indices of the deformation coordinates that can move with this free base.

    The motion features that can be non-zero follow from the free degrees of freedom; coordinates
    coupled to nothing forced, to no base equation and to no initially displaced coordinate stay
    exactly zero (e.g. out-of-plane bending and twist of a symmetric beam on a base turning about
    a3) and are dropped, as for prescribed motion (`MotionEquations.excited`).
    """
    rot, trans = base.rotation_axes, base.translation_axes
    rng = np.random.default_rng(0)
    w = np.zeros(3)
    w[rot] = rng.uniform(0.5, 1.5, len(rot))
    wd = np.zeros(3)
    wd[rot] = rng.uniform(0.5, 1.5, len(rot))
    a_O = np.cross(wd, base.root_position) + np.cross(w, np.cross(w, base.root_position))
    if len(trans):
        reach = np.zeros(3, bool)
        reach[trans] = True
        if len(rot) == 3 or (len(rot) == 1 and (reach.sum() > 1 or not reach[rot[0]])):
            reach[:] = True  # a base turning about r carries the inertial directions normal to r around
        a_O = a_O + reach * rng.uniform(0.5, 1.5, 3)
    pairs = w[_PAIR_I] * w[_PAIR_J]
    features = np.concatenate([wd, pairs, a_O])[None]
    driven = np.zeros(eqs.size, bool)
    rows = rot if len(rot) else np.zeros(0, int)
    if len(rot):
        driven |= np.any(momenta.h1[rows] != 0, axis=0)
        driven |= np.any(momenta.I1[:, rows][:, :, rows] != 0, axis=(1, 2))
    if len(trans):
        driven |= np.any(momenta.S1 != 0, axis=0)
    return eqs.excited(w[None], features, (initial != 0) | driven)


def rest_frequencies(system: CoupledSystem) -> np.ndarray:
    """Natural frequencies (rad/s, ascending) of base plus beam linearised about rest, rigid-body modes included as 0.

    From the mass matrix Mz at rest and the elastic stiffness of the deformation coordinates (the
    base coordinates have none): the vibration of the unsupported (or partly supported) system.
    """
    from scipy.linalg import eig

    n, nb = system.size, system.base_size
    asm = system.assemble(0.0, np.eye(3), np.zeros(n), np.zeros(n), np.zeros(n))
    K = np.zeros((n, n))
    K[nb:, nb:] = system.eqs.stiffness0
    w2 = eig(K, asm.mass, right=False)
    return np.sort(np.sqrt(np.clip(w2.real, 0.0, None)))
