"""Non-rotating natural frequencies against closed forms (independent-checks.md)."""
import numpy as np
import pytest

from conftest import SPINUP_BEAM, build

rho, L, E, I = SPINUP_BEAM["mass_per_length"], SPINUP_BEAM["length"], SPINUP_BEAM["youngs_modulus"], SPINUP_BEAM["I3"]
EA = E * SPINUP_BEAM["area"]
GK = SPINUP_BEAM["shear_modulus"] * SPINUP_BEAM["torsion_constant"]
Ip = rho / SPINUP_BEAM["area"] * (2 * I)  # polar rotatory inertia per length, kg m


def family_frequencies(model, field):
    """Frequencies of the modes whose energy lies in one field (the families decouple at rest with e = 0)."""
    from scipy.linalg import eigh
    from flexbeam.terms.constraints import null_space_basis

    Z = null_space_basis(model.basis, model.constraints)
    sl = model.basis.slices[field]
    cols = np.flatnonzero(np.abs(Z[sl]).sum(axis=0) > 0)
    Zf = Z[:, cols]
    w2 = eigh(Zf.T @ model.integrals.stiffness @ Zf, Zf.T @ model.integrals.mass @ Zf, eigvals_only=True)
    return np.sqrt(np.abs(w2))


# Natural free-end conditions converge much faster than constrained ones (planar-check.md): the
# tolerances are what 10 modes reach for each, and the constrained error must fall with more modes.
@pytest.mark.parametrize("natural, rtol", [("natural", 1e-4), ("constrained", 5e-3)])
def test_cantilever_bending(natural, rtol):
    beta_L = np.array([1.87510, 4.69409, 7.85476, 10.99554])
    exact = beta_L**2 * np.sqrt(E * I / (rho * L**4))
    errors = []
    for lateral in (10, 20):
        got = family_frequencies(build({"rotatory_inertia": False}, lateral=lateral, natural_conditions=natural), "u2")[:4]
        errors.append(np.abs(got / exact - 1).max())
    assert errors[0] < rtol and errors[1] < errors[0] + 1e-6


def test_pinned_free_bending():
    # pinned-free: a rigid rotation (0) and tan(bL) = tanh(bL): 3.92660, 7.06858
    model = build({"rotatory_inertia": False}, lateral=10, root="pinned")
    got = family_frequencies(model, "u2")[:3]
    assert got[0] < 1e-6 * got[1]
    assert np.allclose(got[1:], np.array([3.92660, 7.06858]) ** 2 * np.sqrt(E * I / (rho * L**4)), rtol=2e-4)


def test_rotatory_inertia_lowers_bending_frequencies_slightly():
    """Rayleigh beam: the relative drop of mode n is about (n pi r/L)^2 / 2 with r^2 = I/A; slender here."""
    on = family_frequencies(build(lateral=10), "u2")[:3]
    off = family_frequencies(build({"rotatory_inertia": False}, lateral=10), "u2")[:3]
    r2 = I / SPINUP_BEAM["area"]
    drop = 1 - on / off
    assert np.all(drop > 0) and np.allclose(drop, 0.5 * r2 * (np.array([1.87510, 4.69409, 7.85476]) / L) ** 2, rtol=0.5)


@pytest.mark.parametrize("natural, rtol", [("natural", 1e-3), ("constrained", 4e-3)])
def test_fixed_free_rod_axial_and_torsion(natural, rtol):
    model = build(axial=8, torsion=8, natural_conditions=natural)
    k = np.arange(1, 4)
    axial = (2 * k - 1) * np.pi / (2 * L) * np.sqrt(EA / rho)
    torsion = (2 * k - 1) * np.pi / (2 * L) * np.sqrt(GK / Ip)
    assert np.allclose(family_frequencies(model, "s")[:3], axial, rtol=rtol)
    assert np.allclose(family_frequencies(model, "theta1")[:3], torsion, rtol=rtol)
