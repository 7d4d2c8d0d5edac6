"""Convergence as modes are added, both treatments of the free-end conditions, and the rigid limit."""
import numpy as np
import pytest

from conftest import build
from flexbeam import Settings, simulate

FINE = Settings(step=0.01)


def peak_tip_u2(**kw):
    r = simulate(build(**kw), 20.0, 0.05, settings=FINE)
    return r.tip[:, 1]


def test_tip_deflection_converges_with_lateral_modes():
    """Constrained force conditions: the change per added mode falls, towards the natural-condition limit."""
    hist = {n: peak_tip_u2(lateral=n, natural_conditions="constrained") for n in (2, 4, 8, 12)}
    limit = peak_tip_u2(lateral=12)
    peak = np.abs(limit).max()
    errors = [np.abs(hist[n] - limit).max() / peak for n in (2, 4, 8, 12)]
    assert all(b < a for a, b in zip(errors, errors[1:]))
    assert errors[-1] < 2e-3


def test_natural_conditions_converge_faster():
    limit = peak_tip_u2(lateral=12)
    peak = np.abs(limit).max()
    natural = np.abs(peak_tip_u2(lateral=3) - limit).max() / peak
    constrained = np.abs(peak_tip_u2(lateral=3, natural_conditions="constrained") - limit).max() / peak
    assert natural < constrained / 5


@pytest.mark.parametrize("factor", [1e2, 1e4])
def test_rigid_limit(factor):
    """A stiffer beam follows the base: the quasi-static lag scales as 1/E."""
    base = np.abs(peak_tip_u2()).max()
    stiff = build({"youngs_modulus": 7.0e10 * factor, "shear_modulus": 2.7e10 * factor})
    u2 = simulate(stiff, 20.0, 0.05).tip[:, 1]
    assert np.abs(u2).max() == pytest.approx(base / factor, rel=0.05)


def test_error_control_measures_the_twist_as_a_length():
    """A 3D motion whose twist is only the rotatory-inertia one (about 1e-5 rad): the unresolved
    torsion mode (470 rad/s) must not stall step doubling; the twist counts as the displacement it
    causes at the section's polar radius of gyration (3 cm here), against atol = 1e-6 m. The linear
    torsion-bending model: its twist is then only the rotatory-inertia one (the deflections, 40 % of
    the length, are far outside the model's range, where the second-order coupling twists by 0.08 rad)."""
    from flexbeam import ChainStep, Law, PrescribedMotion

    motion = PrescribedMotion((
        ChainStep(rotate=2, law=Law("sine", {"amplitude": 0.3, "omega": 2.0, "phase": 0.0})),
        ChainStep(translate=(1.0, 0.0, 0.0)),
        ChainStep(rotate=3, law=Law("constant_rate", {"rate": 1.0})),
    ))
    r = simulate(build(motion=motion, torsion_bending="linear"), 20.0, 0.05)
    assert r.ok, r.status
    assert np.abs(r.tip[:, 3]).max() < 1e-4
