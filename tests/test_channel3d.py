"""The channel beam in 3D prescribed motion (validation.md V3) against independent Exudyn models.

References (validation/README.md): a geometrically exact 3D beam (e3 = 0) and a chain of rigid
segments with the mass offset from the spring axis (e3 = 0.0185 m), both converged.
"""
import tomllib
from pathlib import Path

import numpy as np
import pytest

from flexbeam import simulate
from flexbeam.scenario import builtin_text, parse

REFERENCE = Path(__file__).resolve().parents[1] / "validation" / "reference"
COLUMNS = ("tip_u1", "tip_u2", "tip_u3", "tip_theta1")


def channel(e3: float, **beam):
    raw = tomllib.loads(builtin_text("channel3d"))
    raw["beam"].update(eccentricity=[0.0, e3], **beam)
    sc = parse(raw)
    return sc.model, simulate(sc.model, sc.t_end, 0.05, settings=sc.settings)


def reference(name):
    path = REFERENCE / f"{name}.csv"
    if not path.exists():
        pytest.skip(f"{path.name} not generated (validation/exudyn_models)")
    return np.genfromtxt(path, delimiter=",", names=True)


def errors_of_peak(result, ref):
    """Max |flexbeam - reference| over the history per tip output, as a fraction of the reference's peak."""
    out = {}
    for i, c in enumerate(COLUMNS):
        got = np.interp(ref["t"], result.t, result.tip[:, i])
        out[c] = np.abs(got - ref[c]).max() / np.abs(ref[c]).max()
    return out


def test_symmetric_section_twists_only_by_its_rotatory_inertia():
    """e = 0: the linear twist is driven only by the section's inertia torque T0 = J1 omega_dot_1
    + (J3 - J2) omega_2 omega_3, uniform along the beam; the torsion mode (about 28 rad/s) is fast
    against the motion, so the twist is the static one of a distributed torque -T0:
    theta1(L) = -T0 L^2 / (2 G K'). The estimate leaves out the (linear) coupling of the twist with the
    bending slopes through the rotatory inertia (K_Gamma and gyroscopic terms): measured 11 % of peak."""
    model, r = channel(0.0)
    beam, kin = model.beam, model.motion.kinematics(r.t)
    J = np.array(beam.section_inertia)
    T0 = J[0] * kin.omega_dot[:, 0] + (J[2] - J[1]) * kin.omega[:, 1] * kin.omega[:, 2]
    static = -T0 * beam.length**2 / (2 * beam.torsional_stiffness)
    assert np.abs(r.tip[:, 3] - static).max() < 0.15 * np.abs(static).max()
    assert np.corrcoef(r.tip[:, 3], static)[0, 1] > 0.99


def test_bending_matches_geometrically_exact_beam():
    """e3 = 0: in-plane bending and axial displacement within the 2 % bar (measured 0.6 % and 1.8 %)."""
    _, r = channel(0.0)
    err = errors_of_peak(r, reference("channel3d_e0"))
    assert err["tip_u2"] < 0.02 and err["tip_u1"] < 0.02


def test_reference_twist_is_the_second_order_bending_torsion_coupling():
    """The geometrically exact beam twists although e = 0: E (I2 - I3) u2'' u3'' is a torque per length of
    second degree in the deflection, outside every model linear in q. Its static effect computed from
    flexbeam's own bending history, theta1(L) = int_0^L T(x) / (G K') dx with T(x) = int_x^L E (I2 - I3) u2'' u3'',
    = E (I2 - I3) / (G K') int_0^L x u2'' u3'' dx (the run.json diagnostic neglected_second_order_twist_rad),
    must reproduce the reference's twist (measured: within 6 % of its peak, correlation 0.9998)."""
    model, r = channel(0.0)
    ref = reference("channel3d_e0")
    estimate = model.second_order_twist(r.q)
    got = np.interp(ref["t"], r.t, estimate)
    assert np.abs(got - ref["tip_theta1"]).max() < 0.1 * np.abs(ref["tip_theta1"]).max()


def test_eccentric_channel_against_rigid_segment_chain():
    """e3 = 0.0185 m: the twist-bending coupling of the eccentricity. flexbeam's (linear) twist plus the
    second-order twist of the previous test reproduces the segment chain's twist within 5 % of its peak
    (measured 1.9 %; flexbeam's linear twist alone is 17.7 % off), and u2 is within the 2 % bar."""
    model, r = channel(0.0185)
    ref = reference("channel3d_e3")
    err = errors_of_peak(r, ref)
    assert err["tip_u2"] < 0.02
    total = np.interp(ref["t"], r.t, r.tip[:, 3] + model.second_order_twist(r.q))
    assert np.abs(total - ref["tip_theta1"]).max() < 0.05 * np.abs(ref["tip_theta1"]).max()


@pytest.mark.parametrize("e3, name", [(0.0, "channel3d_e0_iso"), (0.0185, "channel3d_e3_iso")])
def test_channel_with_equal_area_moments(e3, name):
    """I3 = I2: the second-order coupling E (I2 - I3) u2'' u3'' vanishes, and the linear model must agree
    with the nonlinear references on everything, the eccentric twist included (measured: u 0.2-0.4 %,
    theta1 1.1 % of peak). With e3 = 0 what twist remains in the reference (2e-4 rad) is of higher order
    and 0.2 % of the eccentric case's twist."""
    model, r = channel(e3, I3=4.8746e-9)
    ref = reference(name)
    err = errors_of_peak(r, ref)
    assert max(err["tip_u1"], err["tip_u2"], err["tip_u3"]) < 0.02
    if e3:
        assert err["tip_theta1"] < 0.02
    else:
        assert np.abs(ref["tip_theta1"]).max() < 1e-3 and np.abs(r.tip[:, 3]).max() < 1e-3
