"""The spin-up beam (validation.md V1) against what is published and against Exudyn (validation/README.md)."""
from pathlib import Path

import numpy as np
import pytest

from conftest import build, spin_motion
from flexbeam import simulate

REFERENCE = Path(__file__).resolve().parents[1] / "validation" / "reference"


def reference(name):
    return np.genfromtxt(REFERENCE / f"{name}.csv", delimiter=",", names=True)


def error_of_peak(result, ref, column, index):
    """Max over the history of |flexbeam - reference|, as a fraction of the reference's peak."""
    got = np.interp(ref["t"], result.t, result.tip[:, index])
    return np.abs(got - ref[column]).max() / np.abs(ref[column]).max()


def test_published_behaviour_of_the_spinup():
    r = simulate(build(), 20.0, 0.01)
    u1, u2 = r.tip[:, 0], r.tip[:, 1]
    i = np.argmin(u2)
    assert r.ok
    assert -0.41 < u2[i] < -0.39 and 6.5 < r.t[i] < 7.5  # lags about 0.40 m near t = 7 s
    assert abs(u2[r.t >= 15.0][0]) < 0.02  # back near zero at t = T ...
    assert np.abs(u2[r.t >= 15.0]).max() < 0.01  # ... then vibrates by millimetres
    assert -0.012 < u1.min() < -0.005  # a shortening of millimetres while the tip lags
    # at full speed the centrifugal stretch of a rod, rho Omega^2 L^3 / (3 EA), is what is left
    stretch = 1.2 * 4.0**2 * 10.0**3 / (3 * 7.0e10 * 4.0e-4)
    assert u1[-1] == pytest.approx(stretch, rel=0.05)
    assert np.abs(r.tip[:, 2:]).max() < 1e-12  # planar: no out-of-plane bending, no twist


@pytest.mark.parametrize("name, rate", [("spinup_os4", 4.0), ("spinup_os10", 10.0)])
def test_spinup_matches_exudyn_ancf(name, rate):
    """Within 2 % of peak over the whole history (the issue's bar); measured 0.2-0.3 %."""
    ref = reference(name)
    r = simulate(build(motion=spin_motion(rate)), 20.0, 0.05)
    assert error_of_peak(r, ref, "tip_u2", 1) < 0.02
    assert error_of_peak(r, ref, "tip_u1", 0) < 0.02


def test_coriolis_coupling_with_soft_axial_stiffness():
    """EA / 100 makes the stretch-bending Coriolis coupling matter (planar-check.md pitfall 3); measured
    0.22 % (u2), 0.14 % (u1) of peak. EA is lowered through the area, with the rotatory inertia off as in
    the reference's cable (rho / A would otherwise raise it 100 times)."""
    ref = reference("spinup_os4_ea100")
    r = simulate(build({"area": 4.0e-6, "rotatory_inertia": False}, axial=6), 20.0, 0.05)
    assert error_of_peak(r, ref, "tip_u2", 1) < 0.02 and error_of_peak(r, ref, "tip_u1", 0) < 0.02
