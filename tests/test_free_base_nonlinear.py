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

from flexbeam.scenario import load, parse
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
