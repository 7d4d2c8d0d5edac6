"""The nonlinear terms on a free base: the torsion-bending coupling (docs/derivation.md sections 9 and 13).

Compiled terms against their Python form (force to round-off, tangent against finite differences),
conservation with no load, and the channel beam of V3 on a base free in all six directions against
an independent Exudyn model (validation/exudyn_models/channel3d_free.py, validation/README.md).
"""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from flexbeam.frontend.scenario import load, parse
from flexbeam.simulation import free_system, simulate

REFERENCE = Path(__file__).resolve().parents[1] / "validation" / "reference"
CHANNEL, _ = load("channel3d")
SIX = ["x", "y", "z", "rx", "ry", "rz"]


def channel_free(motion: dict, simulation: dict, model: dict | None = None, modes: dict | None = None, e3: float = 0.0):
    """The channel beam of V3 (e2 = 0, e3 given, m) on a free base: 5 kg, inertia about A* as given or
    diag(1, 1.5, 2) kg m^2, root 0.3 m from A* along a1 (channel3d_free.py's base)."""
    raw = copy.deepcopy(CHANNEL)
    raw["beam"]["eccentricity"] = [0.0, e3]
    raw["model"] = {"torsion_bending": "second_order"} | (model or {})
    if modes:
        raw["modes"] = modes
    raw["motion"] = {"kind": "free", "base_mass": 5.0, "base_inertia": [[1.0, 0.0, 0.0], [0.0, 1.5, 0.0], [0.0, 0.0, 2.0]],
                     "root_position": [0.3, 0.0, 0.0], "free_dofs": SIX} | motion
    raw["simulation"] = {"output_step": 0.05} | simulation
    return parse(raw)


def run(sc):
    r = simulate(sc.model, sc.t_end, sc.output_step, sc.method, sc.settings)
    assert r.ok, r.status
    return r


def percent_of_peak(value, ref):
    return 100.0 * np.abs(value - ref).max() / np.abs(ref).max()


def test_compiled_coupling_on_a_free_base_is_the_python_form():
    """The free-base kernel's torsion-bending force is TorsionBending.force (round-off), its tangent the
    finite differences of that force, and the deformation rows of g carry it: g(coupled) - g(linear) = -f."""
    sc = channel_free({}, {"t_end": 1.0})
    system, _, keep = free_system(sc.model, np.zeros(sc.model.equations.size))
    assert system.coupling is not None
    n, nb = len(keep), system.base_size
    x = np.random.default_rng(1).normal(scale=0.05, size=n)
    f, K = system.kernel.elastic(x)
    expected = system.coupling.force(x)
    np.testing.assert_allclose(f, expected, rtol=0, atol=1e-13 * np.abs(expected).max())
    dx = 1e-6
    fd = np.column_stack([(system.kernel.elastic(x + dx * e)[0] - system.kernel.elastic(x - dx * e)[0]) / (2 * dx)
                          for e in np.eye(n)])
    np.testing.assert_allclose(K, fd, rtol=0, atol=1e-7 * np.abs(K).max())
    d, v = np.concatenate([np.zeros(nb), x]), np.full(nb + n, 0.01)
    loads = np.zeros(12)
    g = system.kernel.equations(loads, np.eye(3), d, v)[1]
    g0 = type(system)(system.eqs, system.momenta, system.base).kernel.equations(loads, np.eye(3), d, v)[1]
    np.testing.assert_allclose(g - g0, np.concatenate([np.zeros(nb), -expected]), rtol=0, atol=1e-12 * np.abs(g).max())


def drift(x):
    return np.abs(x - x[0]).max() / np.abs(x[0]).max()


SPIN = {"base_inertia": [[1.0, 0.1, 0.0], [0.1, 1.5, 0.0], [0.0, 0.0, 2.0]], "root_position": [0.3, 0.05, 0.0],
        "initial_angular_velocity": [0.05, -0.1, 0.3], "initial_velocity": [0.01, 0.0, 0.0],
        "initial_tip_displacement": [0.05, -0.04]}


def test_coupling_on_a_free_base_conserves():
    """No load, all six free, the spinning channel beam with its offset e3 = 0.0185 m, bent at the start
    (tip twist up to 0.1 rad): energy (with V3 + V4), angular momentum about the system mass centre
    and linear momentum are invariants of the equations, so they drift only by the time discretisation,
    falling with h (rho_inf = 1). Measured: 5.3e-6, 5.3e-6, 4.2e-6 at h = 4 ms; 4.7e-7, 3.6e-7, 3.7e-7 at 2 ms.
    Without V3 + V4 in the energy the drift is 4.7e-5 at 2 ms, 100 times more: the coupling's work."""
    drifts = []
    for h in (0.004, 0.002):
        sc = channel_free(SPIN, {"t_end": 20.0, "step": h, "rho_inf": 1.0}, e3=0.0185)
        r = run(sc)
        assert r.stats["torsion_bending_active"] and np.abs(r.tip[:, 3]).max() > 0.05
        E, H, P = r.base["energy"], r.base["angular_momentum"], r.base["linear_momentum"]
        drifts.append([drift(E), drift(H), drift(P)])
    for coarse, fine in zip(*drifts):
        assert coarse < 1e-5 and fine < 0.25 * coarse
    assert drift(E - sc.model.torsion_bending.energy(r.q)) > 20 * drifts[1][0]


SATELLITE, _ = load("satellite")


def satellite_nsd(motion: dict | None = None, simulation: dict | None = None, axial: int = 8):
    """The satellite (V4) in the NSD formulation; 8 axial modes (with 2 or 4 the u1 modes cannot follow
    the foreshortening: the spurious axial strain locks the bending and the run diverges or is 20 % off)."""
    raw = copy.deepcopy(SATELLITE)
    raw["model"] = {"formulation": "nsd"}
    raw["modes"]["axial"] = axial
    raw["motion"].update(motion or {})
    raw["simulation"].update(simulation or {})
    return parse(raw)


def test_compiled_nsd_strain_on_a_free_base_is_the_python_form():
    """The free-base kernel's NSD force is NonlinearStrain.force (round-off), its tangent the finite
    differences of that force (the same compiled functions as the prescribed kernel's, _nonlinear_strain.pxd)."""
    sc = satellite_nsd({"free_dofs": SIX, "initial_angular_velocity": [0.01, -0.02, 0.05]})
    system, _, keep = free_system(sc.model, np.zeros(sc.model.equations.size))
    assert system.strain is not None and system.coupling is None
    n = len(keep)
    x = np.random.default_rng(2).normal(scale=0.05, size=n)
    f, K = system.kernel.elastic(x)
    expected = system.strain.force(x)
    # round-off of the stiff axial terms (EA = 9.3e5 N), which cancel to the force
    np.testing.assert_allclose(f, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    dx = 1e-5  # the force is cubic: the central difference's error is round-off
    fd = np.column_stack([(system.kernel.elastic(x + dx * e)[0] - system.kernel.elastic(x - dx * e)[0]) / (2 * dx)
                          for e in np.eye(n)])
    np.testing.assert_allclose(K, fd, rtol=0, atol=1e-7 * np.abs(K).max())


def test_nsd_on_a_free_base_conserves():
    """No load, all six free, the spinning satellite (tip deflection up to 1.2 m) in NSD: energy with
    NSD's quartic axial energy and both momenta drift by the time discretisation only, falling with h
    (rho_inf = 1). Measured: 4.0e-7, 3.1e-7, 7.1e-7 at h = 0.05 s; 9.1e-8, 7.6e-8, 1.8e-7 at 0.025 s.
    Without the quartic energy the energy's drift is of its own size."""
    from test_free_base import SPINNING

    drifts = []
    for h in (0.05, 0.025):
        sc = satellite_nsd({**SPINNING, "initial_tip_displacement": [0.0, 0.0]}, {"t_end": 60.0, "step": h, "rho_inf": 1.0})
        r = run(sc)
        E, H, P = r.base["energy"], r.base["angular_momentum"], r.base["linear_momentum"]
        drifts.append([drift(E), drift(H), drift(P)])
    for coarse, fine in zip(*drifts):
        assert coarse < 2e-6 and fine < 0.35 * coarse
    assert drift(E - sc.model.strain.energy(r.q)) > 1.0


def test_nsd_agrees_with_aigc_on_the_satellite():
    """Bending-dominated (V4): NSD (8 axial modes) against AIGC and against the Exudyn reference, within
    the accuracy NSD has in prescribed motion (README: 0.9-1 % of peak on the spin-up at 10 rad/s).
    Measured, % of peak: against AIGC omega3 2.0, base angle 0.27, tip u1 1.8, u2 1.75; against Exudyn
    omega3 1.9, u2 1.3 (AIGC 0.47, 0.46): the foreshortening carried by the stiff u1 modes."""
    ref = np.loadtxt(REFERENCE / "satellite_rz.csv", delimiter=",", skiprows=1)
    nsd, aigc = run(satellite_nsd()), run(parse(copy.deepcopy(SATELLITE)))
    assert percent_of_peak(nsd.base["omega"][:, 2], aigc.base["omega"][:, 2]) < 2.5
    assert percent_of_peak(nsd.base["angle"][:, 2], aigc.base["angle"][:, 2]) < 0.5
    assert percent_of_peak(nsd.tip[:, 0], aigc.tip[:, 0]) < 2.5
    assert percent_of_peak(nsd.tip[:, 1], aigc.tip[:, 1]) < 2.5
    assert percent_of_peak(nsd.base["omega"][:, 2], ref[:, 1]) < 2.5
    assert percent_of_peak(nsd.tip[:, 1], ref[:, 4]) < 2.0


TORQUES = {"torques": [{"axis": 3, "law": "pulse", "value": 2.0, "start": 0.0, "end": 4.0},
                       {"axis": 2, "law": "pulse", "value": 1.0, "start": 0.0, "end": 4.0}]}


@pytest.mark.parametrize("coupling", ["second_order", "linear"])
def test_channel_on_a_free_base_matches_exudyn(coupling):
    """The channel beam of V3 on a base free in all six directions, torques 2 N m about a3 and 1 N m about
    a2 for 4 s (validation/exudyn_models/channel3d_free.py: geometrically exact beam, 128 elements,
    h = 5e-4 s, its error estimated at 0.1 % of peak for u, 0.5 % for theta1). flexbeam with 2 axial, 8
    lateral, 6 torsion modes, h = 1 ms (within 0.1 % (u) and 1 % (theta1) of 3, 12, 9 modes and of
    h = 0.5 ms). Measured, % of peak, u1, u2, u3, theta1, omega1..3: with the coupling 0.95, 0.71, 0.88,
    2.3, 0.05, 0.84, 0.46; without it 9.9, 6.1, 9.8, 100 (twist 7e-5 against 0.08 rad), 0.82, 4.8, 2.7.
    The rest of the twist's difference is the model's: a second-order coupling at a twist of 0.08 rad
    with the beam near its lateral-torsional instability (section 13 leaves out theta1^3 terms)."""
    ref = np.loadtxt(REFERENCE / "channel3d_free.csv", delimiter=",", skiprows=1)
    sc = channel_free(TORQUES, {"t_end": 10.0, "step": 1e-3}, {"torsion_bending": coupling},
                      {"axial": 2, "lateral": 8, "torsion": 6})
    r = run(sc)
    assert np.allclose(r.t, ref[:, 0])
    out = np.column_stack([r.tip, r.base["omega"]])
    err = [percent_of_peak(out[:, k], ref[:, k + 1]) for k in range(7)]
    if coupling == "second_order":
        assert max(err[:3]) < 1.2 and err[3] < 3.0 and max(err[4:]) < 1.2, err
    else:  # the coupling matters: bending 6-10 % off, the twist missed
        assert min(err[:3]) > 5.0 and err[3] > 90.0, err
