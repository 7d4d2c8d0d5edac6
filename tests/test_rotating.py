"""Centrifugal stiffening and softening: rotating cantilever frequencies against published values (validation.md V6)."""
import numpy as np
import pytest

from conftest import SPINUP_BEAM, build
from flexbeam.terms.equations import motion_features

rho, L, EI = SPINUP_BEAM["mass_per_length"], SPINUP_BEAM["length"], SPINUP_BEAM["youngs_modulus"] * SPINUP_BEAM["I3"]
SCALE = np.sqrt(rho * L**4 / EI)  # s: lambda = Omega * SCALE

# Hodges & Rutkowski (1981), Wright et al. (1982): flapwise modes 1 and 2
FLAP = {2: (4.1373, 22.6149), 4: (5.5850, 24.2733), 6: (7.3604, 26.8091), 8: (9.2568, 29.9954),
        10: (11.2023, 33.6404), 12: (13.1702, 37.6031)}
LEAD_LAG = {2: 3.6218, 4: 3.8977, 6: 4.2632, 10: 5.0490}


def spinning_frequencies(model, omega3, fields):
    """Frequencies (rad/s) of the coordinates of `fields` for a steady spin omega3 about a3, gyroscopic terms included."""
    eqs = model.equations
    Z = model.transform
    cols = np.flatnonzero(np.abs(Z[np.r_[tuple(model.basis.slices[f] for f in fields)]]).sum(axis=0) > 0)
    w = np.array([[0.0, 0.0, omega3]])
    C, K, _ = eqs.coefficients(w, motion_features(w, np.zeros((1, 3)), np.zeros((1, 3))))
    M, C, K = (A[np.ix_(cols, cols)] for A in (eqs.mass, C[0], K[0]))
    n = len(cols)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    return np.sort(np.abs(lam.imag[lam.imag > 0]))


@pytest.mark.parametrize("lam", sorted(FLAP))
def test_flapwise_frequencies_stiffen(lam):
    model = build({"rotatory_inertia": False}, lateral=8, torsion=0)
    got = spinning_frequencies(model, lam / SCALE, ["u3"])[:2] * SCALE
    assert np.allclose(got, FLAP[lam], rtol=5e-4)


@pytest.mark.parametrize("lam", sorted(LEAD_LAG))
def test_lead_lag_frequency_softens(lam):
    """In-plane: stiffening minus the -rho A Omega^2 softening; Coriolis coupling to the (stiff) stretch included."""
    model = build({"rotatory_inertia": False}, lateral=8, torsion=0)
    got = spinning_frequencies(model, lam / SCALE, ["s", "u2"])[0] * SCALE
    assert got == pytest.approx(LEAD_LAG[lam], rel=1e-3)
