"""The immutable model: beam, modal basis, constraints and base motion, with every integral precomputed."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from .beam import Beam
from .constraints import Constraints, baumgarte, boundary_constraints, eliminate, null_space_basis
from .equations import MotionEquations
from .integrals import ModalIntegrals, build_integrals
from .modes import ModalBasis
from .motion import PrescribedMotion

CONSTRAINT_METHODS = ("elimination", "baumgarte")


@dataclass(frozen=True)
class Station:
    """Operators giving the deformation at x (m) from q: u1 = S q - 1/2 q^T P q, u2, u3, theta1."""

    x: float
    S: np.ndarray
    P: np.ndarray
    U2: np.ndarray
    U3: np.ndarray
    T: np.ndarray

    @classmethod
    def at(cls, basis: ModalBasis, x: float) -> "Station":
        row = lambda name: basis.field(name, x)[0]  # noqa: E731
        return cls(x, row("s"), basis.foreshortening(x), row("u2"), row("u3"), row("theta1"))

    def deformation(self, q: np.ndarray) -> np.ndarray:
        """(u1, u2, u3, theta1) at x for each row of q (nt, nu): shape (nt, 4), m and rad (eq. 2.4)."""
        u1 = q @ self.S - 0.5 * ((q @ self.P) * q).sum(axis=1)
        return np.stack([u1, q @ self.U2, q @ self.U3, q @ self.T], axis=1)


@dataclass(frozen=True)
class Model:
    """A beam on a base in prescribed motion, ready to integrate.

    equations: the second-order system in the integration coordinates eta; q = transform @ eta.
    frequencies: natural frequencies (rad/s) of the constrained beam with the base at rest,
        ascending (from the full modal equations with the constraints eliminated, whatever the
        constraint method).
    """

    beam: Beam
    basis: ModalBasis
    motion: PrescribedMotion
    constraints: Constraints
    integrals: ModalIntegrals
    equations: MotionEquations
    transform: np.ndarray
    tip: Station
    frequencies: np.ndarray

    @classmethod
    def build(
        cls,
        beam: Beam,
        basis: ModalBasis,
        motion: PrescribedMotion,
        root: str = "clamped",
        tip: str = "free",
        natural_conditions: str = "natural",
        constraint_method: str = "elimination",
        baumgarte_alpha: float = 10.0,
        baumgarte_beta: float = 10.0,
    ) -> "Model":
        integrals = build_integrals(basis, beam)
        full = MotionEquations.build(integrals)
        constraints = boundary_constraints(basis, root, tip, natural_conditions)
        Z = null_space_basis(basis, constraints)
        if constraint_method == "elimination":
            eqs, transform = eliminate(full, Z)
        else:
            eqs, transform = baumgarte(full, constraints, baumgarte_alpha, baumgarte_beta)
        w2 = eigh(Z.T @ integrals.stiffness @ Z, Z.T @ integrals.mass @ Z, eigvals_only=True)
        frequencies = np.sqrt(np.clip(w2, 0.0, None))
        return cls(beam, basis, motion, constraints, integrals, eqs, transform, Station.at(basis, beam.length), frequencies)

    def second_order_twist(self, q: np.ndarray) -> np.ndarray | None:
        """Static tip twist (rad) that the neglected torque E (I2 - I3) u2'' u3'' would cause, per row of q.

        A diagnostic of what the linear model leaves out (docs/derivation.md eq. 8.1): it is large for
        open sections with I2 != I3 bending in both planes. None without a twist family.
        """
        if "theta1" not in self.basis.slices:
            return None
        b = self.beam
        return b.youngs_modulus * (b.I2 - b.I3) / b.torsional_stiffness * ((q @ self.integrals.biaxial_bending) * q).sum(axis=1)

