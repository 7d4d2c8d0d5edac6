"""The free base: conservation, impulse-momentum, rigid limit, frequencies, and the satellite against Exudyn.

Independent references: the closed-form rigid body, a finite-element hub-beam model written in
tests/hub_beam_fe.py (its own tests check it against closed forms), and the geometrically
nonlinear Exudyn models of validation/exudyn_models/satellite.py (validation/README.md).
"""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from flexbeam import Beam, ModalBasis
from flexbeam.solvers.coupled import CoupledSystem, rest_frequencies
from flexbeam.model.free_base import FreeBase
from flexbeam.model.model import Model
from flexbeam.frontend.scenario import load, parse
from flexbeam.simulation import simulate

from hub_beam_fe import hub_beam_frequencies

REFERENCE = Path(__file__).resolve().parents[1] / "validation" / "reference"
SATELLITE, _ = load("satellite")
# kg m^2: base, plus the rigid beam about A* (root at A*), plus its sections' rotatory inertia L (rho/A) I3
J_RIGID = 130.0 + 0.2 * 20.0**3 / 3.0 + 20.0 * 0.2 / 9.3e-5 * 5e-10


def run(raw):
    sc = parse(raw)
    return simulate(sc.model, sc.t_end, sc.output_step, sc.method, sc.settings)


def satellite(**motion):
    raw = copy.deepcopy(SATELLITE)
    raw["motion"].update(motion)
    return raw


def percent_of_peak(value, ref):
    return 100.0 * np.abs(value - ref).max() / np.abs(ref).max()


@pytest.fixture(scope="module")
def builtin_run():
    return run(SATELLITE)


def test_satellite_matches_exudyn(builtin_run):
    """validation.md V4, rotation about a3 only: within 1 % of peak (issue: 2 %); measured 0.5 %."""
    r = builtin_run
    ref = np.loadtxt(REFERENCE / "satellite_rz.csv", delimiter=",", skiprows=1)
    assert r.ok and np.allclose(r.t, ref[:, 0])
    assert percent_of_peak(r.base["omega"][:, 2], ref[:, 1]) < 1.0
    assert percent_of_peak(r.base["angle"][:, 2], ref[:, 2]) < 1.0
    assert percent_of_peak(r.tip[:, 1], ref[:, 4]) < 1.0
    # what is known of it: omega3 between -2.2e-3 and 3.7e-3 rad/s, the maximum near 68 s
    w = r.base["omega"][:, 2]
    assert w.max() == pytest.approx(3.69e-3, rel=0.01) and w.min() == pytest.approx(-2.18e-3, rel=0.01)
    assert r.t[np.argmax(w)] == pytest.approx(68.0, abs=1.0)


def test_rigid_result_and_impulse(builtin_run):
    """The rigid beam: omega = tau t / J up to 5 s, then 0.5 / J (impulse-momentum, exact when the pulse
    end is a step boundary); the flexible system's angular momentum is 0.5 N m s from then on."""
    r = builtin_run
    t, rigid = r.t, r.base["rigid_omega"][:, 2]
    expected = np.where(t < 5.0, 0.1 * t, 0.5) / J_RIGID
    np.testing.assert_allclose(rigid, expected, rtol=1e-12, atol=1e-15)
    H = r.base["angular_momentum"][t >= 5.0, 2]
    np.testing.assert_allclose(H, 0.5, rtol=1e-6)  # integration error of the flexible run, not the impulse


def test_translating_satellite_matches_exudyn():
    """Base free in x, y and rz with the root 2 m from A*: the base's mass-centre motion comes from the
    second-degree (foreshortening) terms, which the quadratic base equations keep."""
    r = run(satellite(free_dofs=["x", "y", "rz"], root_position=[2.0, 0.0, 0.0]))
    ref = np.loadtxt(REFERENCE / "satellite_xyrz_d2.csv", delimiter=",", skiprows=1)
    assert r.ok
    columns = {"omega3": r.base["omega"][:, 2], "base_angle": r.base["angle"][:, 2], "base_x": r.base["position"][:, 0],
               "base_y": r.base["position"][:, 1], "tip_u1": r.tip[:, 0], "tip_u2": r.tip[:, 1]}
    names = "t,omega3,base_angle,base_x,base_y,tip_u1,tip_u2".split(",")
    for name, value in columns.items():
        assert percent_of_peak(value, ref[:, names.index(name)]) < 2.0, name
    # no external force: the system's linear momentum stays zero; the angular momentum about the system
    # mass centre along n3 is the impulse 0.5 N m s after the pulse (the held z translation and rx, ry
    # rotations have no moment about n3 through G; about A* it would not be conserved)
    assert np.abs(r.base["linear_momentum"]).max() < 1e-5
    np.testing.assert_allclose(r.base["angular_momentum"][r.t >= 5.0, 2], 0.5, rtol=1e-5)


SPINNING = dict(free_dofs=["x", "y", "z", "rx", "ry", "rz"], root_position=[0.5, 0.2, -0.1],
                base_inertia=[[100.0, 5.0, -3.0], [5.0, 80.0, 2.0], [-3.0, 2.0, 130.0]],
                initial_angular_velocity=[0.01, -0.02, 0.05], initial_velocity=[0.1, 0.0, -0.05],
                initial_tip_displacement=[0.5, -0.25], torques=[])


def spinning(equations, step):
    raw = satellite(**SPINNING, base_equations=equations)
    raw["beam"]["eccentricity"] = [0.01, -0.02]
    raw["simulation"].update(t_end=60.0, step=step)
    r = run(raw)
    assert r.ok
    E, H, P = r.base["energy"], r.base["angular_momentum"], r.base["linear_momentum"]
    drift = lambda x: np.abs(x - x[0]).max() / np.abs(x[0]).max()  # noqa: E731
    return r, drift(E), drift(H), drift(P)


def test_quadratic_base_equations_conserve():
    """No load, all six degrees of freedom free, a spinning eccentric beam: with base_equations =
    "quadratic" the equations are Lagrange's for T2 + V, so energy, angular momentum about the system
    mass centre and linear momentum are invariants of the equations; what drifts is the time
    discretisation alone: small, and falling as the step is refined."""
    drifts = [spinning("quadratic", h)[1:] for h in (0.05, 0.025)]
    for coarse, fine in zip(*drifts):
        assert coarse < 1e-6 and fine < 0.6 * coarse


def test_linear_base_equations_drift_at_the_linearisation_order():
    """With the seed's base equations (first degree in q), the second-degree invariants drift by
    O(deflection / L): a property of the model, not of the step (it does not fall with h)."""
    r, *coarse = spinning("linear", 0.05)
    _, *fine = spinning("linear", 0.025)
    bound = np.linalg.norm(r.tip[:, :3], axis=1).max() / 20.0
    for c, f in zip(coarse, fine):
        assert c < bound and abs(c - f) < 0.05 * c


def test_rigid_limit():
    """A stiffer beam follows the rigid solution: the base angle's difference falls as 1 / E (a static
    deflection), its rate's as 1 / sqrt(E) (the velocity kick of the torque steps excites the first
    flexible mode, whose frequency grows as sqrt(E)). Measured ratios for E x 10: 10.0 and 2.6."""
    angle, rate = [], []
    for factor in (1e2, 1e3):
        raw = copy.deepcopy(SATELLITE)
        raw["beam"]["youngs_modulus"] *= factor
        raw["simulation"]["t_end"] = 40.0
        r = run(raw)
        t, rigid = r.t, r.base["rigid_omega"][:, 2]
        theta = np.where(t < 5.0, 0.05 * t**2, 1.25 + 0.5 * (t - 5.0)) / J_RIGID  # tau t^2 / 2J, then 0.5 (t - 2.5) / J
        angle.append(np.abs(r.base["angle"][:, 2] - theta).max() / theta.max())
        rate.append(np.abs(r.base["omega"][:, 2] - rigid).max() / rigid.max())
    assert angle[0] < 0.05 and 8.0 < angle[0] / angle[1] < 12.0
    assert 2.0 < rate[0] / rate[1] < 4.0


@pytest.mark.parametrize("dofs, root", [(("rz",), (0.0, 0.0, 0.0)), (("x", "y", "rz"), (2.0, 0.0, 0.0)),
                                        (("x", "y", "z", "rx", "ry", "rz"), (0.5, 0.2, -0.1))])
def test_rest_frequencies_match_finite_elements(dofs, root):
    """Unsupported (or partly supported) base plus beam, linearised about rest, against the FE model:
    the 8 lowest flexible frequencies within 3e-4 with 8 lateral modes (measured 1e-6 to 2e-4)."""
    beam = Beam(length=20.0, mass_per_length=0.2, area=9.3e-5, youngs_modulus=1e10, I2=4e-10, I3=5e-10,
                torsion_constant=1.2e-9, shear_modulus=5e9, eccentricity=(0.0, 0.0), rotatory_inertia=False)
    J = np.array([[100.0, 5.0, -3.0], [5.0, 80.0, 2.0], [-3.0, 2.0, 130.0]])
    fe = hub_beam_frequencies(20.0, 0.2, 1e10 * 9.3e-5, 1e10 * 4e-10, 1e10 * 5e-10, 5e9 * 1.2e-9,
                              0.2 / 9.3e-5 * 9e-10, 100.0, J, np.array(root), dofs, n_elements=60, count=8)
    base = FreeBase(100.0, J, np.array(root), dofs)
    model = Model.build(beam, ModalBasis(20.0, 3, 8, 3), base)
    w = rest_frequencies(CoupledSystem(model.equations, model.momenta.map(model.transform), base))
    rigid = w[w < 1e-6]
    assert len(rigid) == len(dofs)  # one rigid-body mode per free degree of freedom
    np.testing.assert_allclose(w[len(dofs):][:8], fe, rtol=3e-4)


def test_initial_deflection():
    """A free vibration from a tip displacement and from a mode: the beam starts there, at rest, and
    with no load the energy stays constant and the angular momentum about the free axis a3 = n3 zero
    (its other components are not conserved: the held rotations rx, ry take reaction torques).
    rho_inf = 1: without numerical damping (the default 0.8 removes 1.5e-4 of the energy here, that
    of the higher modes the static shape contains and the step does not resolve)."""
    for motion in (dict(initial_tip_displacement=[0.4, -0.2]), dict(initial_mode_amplitudes=[0.0, 0.0, 0.3])):
        raw = satellite(torques=[], **motion)
        raw["simulation"].update(t_end=50.0, rho_inf=1.0)
        r = run(raw)
        expected = [0.4, -0.2] if "initial_tip_displacement" in motion else None
        if expected:
            np.testing.assert_allclose(r.tip[0, 1:3], expected, rtol=1e-12)
        else:
            assert np.abs(r.tip[0, :3]).max() == pytest.approx(0.3, rel=1e-12)
        scale = np.sqrt(2.0 * r.base["energy"][0] * J_RIGID)  # N m s: the momentum of that energy as a rigid spin
        assert np.abs(r.base["angular_momentum"][:, 2]).max() < 2e-6 * scale  # measured 5e-7: integration error
        assert np.ptp(r.base["energy"]) < 1e-6 * r.base["energy"][0]


def test_force_and_torque_pulses_on_a_free_base():
    """All six free, a spinning start, an inertial force through A* and an inertial torque, both pulses:
    whatever the beam does, the system mass centre G moves as (F / m) t^2 / 2 + v_G0 t (Newton), and the
    angular momentum about G changes by the torque impulse plus the moment impulse of the force about G,
    int (r_A* - r_G) x F dt, and stays constant once both have ended."""
    force = dict(axis=1, frame="inertial", law="pulse", value=2.0, start=1.0, end=4.0)
    torque = dict(axis=2, frame="inertial", law="pulse", value=0.3, start=0.0, end=3.0)
    raw = satellite(**{**SPINNING, "torques": [torque], "forces": [force]})
    raw["simulation"].update(t_end=10.0, step=0.01, output_step=0.01)
    sc = parse(raw)
    r = simulate(sc.model, sc.t_end, sc.output_step, sc.method, sc.settings)
    assert r.ok
    m = sc.model.momenta
    offset = np.einsum("tij,tj->ti", r.base["attitude"], m.first_moment(r.q)[0]) / m.mass  # r_G - r_A*, N
    G = r.base["position"] + offset
    t = r.t
    vG0 = r.base["linear_momentum"][0] / m.mass
    pulse = np.clip(t - 1.0, 0.0, 3.0)  # time under the force
    expected_x = G[0, 0] + vG0[0] * t + 2.0 / m.mass * np.where(t < 4.0, pulse**2 / 2, 4.5 + 3.0 * (t - 4.0))
    np.testing.assert_allclose(G[:, 0], expected_x, atol=1e-6 * np.abs(expected_x).max())
    np.testing.assert_allclose(G[:, 1:], G[0, 1:] + vG0[1:] * t[:, None], atol=1e-6 * np.abs(G).max())
    H = r.base["angular_momentum"]
    on = (t >= 1.0) & (t <= 4.0)
    moment = np.cross(-offset[on], [2.0, 0.0, 0.0])
    impulse = np.array([0.0, 0.9, 0.0]) + np.trapezoid(moment, t[on], axis=0)
    after = t >= 4.0
    np.testing.assert_allclose(H[after], np.broadcast_to(H[0] + impulse, H[after].shape), atol=1e-5 * np.abs(H).max())


def test_rotation_vector_round_trip():
    """The attitude output (rotation vector) against Rodrigues' formula, near 0 and near a half turn too."""
    from flexbeam.model.free_base import rotation_from_vector, rotation_vector

    rng = np.random.default_rng(0)
    for angle in np.concatenate([rng.uniform(0, np.pi, 50), np.pi - np.logspace(-12, -2, 20), np.logspace(-12, -2, 20)]):
        axis = rng.normal(size=3)
        phi = angle * axis / np.linalg.norm(axis)
        R = rotation_from_vector(phi)
        if angle < np.pi - 1e-7:  # at a half turn, phi and -phi are the same rotation
            np.testing.assert_allclose(rotation_vector(R), phi, atol=1e-12)
        np.testing.assert_allclose(rotation_from_vector(rotation_vector(R)), R, atol=1e-14)


def test_heavy_base_follows_the_prescribed_spinup():
    """A free base with an inertia 1e6 times the beam's, driven by the torque J Omega'(t) of the spin-up
    law, turns as the prescribed spin-up (to ~1e-6), so the beam must respond as on the prescribed base:
    the free-base equations contain the prescribed-motion ones. Measured: omega 9e-6 of its final value,
    tip u2 0.16 % and u1 0.10 % of peak (the time errors of the two integrators at rtol = 0.01)."""
    raw, _ = load("spinup")
    prescribed = run(raw)
    J = 4.0e8  # kg m^2
    Os, T = 4.0, 15.0
    times = np.linspace(0.0, 20.0, 401)
    rate_dot = np.where(times < T, Os / T * (1.0 - np.cos(2 * np.pi * times / T)), 0.0)
    J_total = J + 1.2 * 10.0**3 / 3.0
    free = copy.deepcopy(raw)
    free["motion"] = {"kind": "free", "base_mass": 1.0, "base_inertia": [[J, 0, 0], [0, J, 0], [0, 0, J]],
                      "free_dofs": ["rz"],
                      "torques": [{"axis": 3, "law": "table", "times": times.tolist(), "values": (J_total * rate_dot).tolist()}]}
    r = run(free)
    assert r.ok
    omega_prescribed = np.where(prescribed.t < T, Os / T * (prescribed.t - T / (2 * np.pi) * np.sin(2 * np.pi * prescribed.t / T)), Os)
    np.testing.assert_allclose(r.base["omega"][:, 2], omega_prescribed, atol=1e-4 * Os)
    assert percent_of_peak(r.tip[:, 1], prescribed.tip[:, 1]) < 0.5
    assert percent_of_peak(r.tip[:, 0], prescribed.tip[:, 0]) < 0.5


def test_beam_tip_force_on_a_free_base():
    """A tip force on the beam of a free base (all six free, spinning): Newton's laws for the whole
    system, independent of the deformation: the mass centre accelerates as F / m, and the angular
    momentum about it changes by int (r_tip - r_G) x F dt."""
    raw = satellite(**{**SPINNING, "torques": []})
    raw["beam_loads"] = [{"kind": "tip_force", "axis": 2, "frame": "inertial", "law": "pulse", "value": 1e-3,
                          "start": 1.0, "end": 4.0}]
    raw["simulation"].update(t_end=8.0, step=0.005, output_step=0.005)
    sc = parse(raw)
    r = simulate(sc.model, sc.t_end, sc.output_step, sc.method, sc.settings)
    assert r.ok
    m = sc.model.momenta
    R = r.base["attitude"]
    offset = np.einsum("tij,tj->ti", R, m.first_moment(r.q)[0]) / m.mass
    G = r.base["position"] + offset
    t = r.t
    vG0 = r.base["linear_momentum"][0] / m.mass
    pulse = np.clip(t - 1.0, 0.0, 3.0)
    expected_y = G[0, 1] + vG0[1] * t + 1e-3 / m.mass * np.where(t < 4.0, pulse**2 / 2, 4.5 + 3.0 * (t - 4.0))
    np.testing.assert_allclose(G[:, 1], expected_y, atol=1e-6 * np.abs(G).max())
    # the tip's position: A* + R (root + (L + u1, u2, u3) at the tip)
    tip = r.base["position"] + np.einsum("tij,tj->ti", R, np.array([0.5, 0.2, -0.1]) + np.array([20.0, 0.0, 0.0]) + r.tip[:, :3])
    on = (t >= 1.0) & (t <= 4.0)
    moment = np.cross(tip[on] - G[on], [0.0, 1e-3, 0.0])
    H = r.base["angular_momentum"]
    impulse = np.trapezoid(moment, t[on], axis=0)
    after = t >= 4.0
    np.testing.assert_allclose(H[after], np.broadcast_to(H[0] + impulse, H[after].shape), atol=2e-3 * np.abs(impulse).max())


TIP_BODY = {"mass": 5.0, "offset": [0.3, 0.2, -0.1], "inertia": [1.0, 2.0, 3.0]}
# the body about A* along a3 (root at A*): m_t ((L + c1)^2 + c2^2) + J3
J_BODY = 5.0 * ((20.0 + 0.3) ** 2 + 0.2**2) + 3.0


def with_tip_body(raw):
    raw = copy.deepcopy(raw)
    raw["tip_body"] = dict(TIP_BODY)
    return raw


def test_tip_body_on_a_free_base_rigid_limit():
    """The base with a rigid beam and the tip body: omega = tau t / J, J the closed-form inertia of
    base, beam and body about the axis (the body's zeroth-degree momenta); a stiffer beam follows the
    rigid angle with a difference falling as 1 / E (a static deflection; measured: 33 %, 3.3 %, 0.42 %
    of the peak angle for E x 1e2, 1e3, 1e4)."""
    J = J_RIGID + J_BODY
    angle = []
    for factor in (1e2, 1e3):
        raw = with_tip_body(SATELLITE)
        raw["simulation"]["t_end"] = 40.0
        raw["beam"]["youngs_modulus"] *= factor
        r = run(raw)
        t = r.t
        np.testing.assert_allclose(r.base["rigid_omega"][:, 2], np.where(t < 5.0, 0.1 * t, 0.5) / J, rtol=1e-12, atol=1e-15)
        theta = np.where(t < 5.0, 0.05 * t**2, 1.25 + 0.5 * (t - 5.0)) / J
        angle.append(np.abs(r.base["angle"][:, 2] - theta).max() / theta.max())
    assert angle[1] < 0.05 and 8.0 < angle[0] / angle[1] < 12.0


def test_tip_body_on_a_free_base_conserves():
    """No load, all six free, a spinning eccentric beam with an offset tip body: the beam equations
    carry the body through its modal integrals, the base equations through its momenta (two separate
    code paths); energy and both momenta are conserved to the time discretisation, falling with h
    (rho_inf = 1: no numerical dissipation; measured 5e-7, 5e-7, 3e-6 at h = 0.05 s, 4 times less at half)."""
    drifts = []
    for h in (0.05, 0.025):
        raw = with_tip_body(satellite(**SPINNING))
        raw["beam"]["eccentricity"] = [0.01, -0.02]
        raw["simulation"].update(t_end=60.0, step=h, rho_inf=1.0)
        r = run(raw)
        assert r.ok
        drift = lambda x: np.abs(x - x[0]).max() / np.abs(x[0]).max()  # noqa: E731
        drifts.append([drift(r.base["energy"]), drift(r.base["angular_momentum"]), drift(r.base["linear_momentum"])])
    for coarse, fine in zip(*drifts):
        assert coarse < 5e-6 and fine < 0.5 * coarse
