"""Structural damping: the free vibration of a cantilever decays at the rate the damping law gives.

A base translated 0.5 m along a2 in 1 s, then held: the cantilever (the spin-up beam, first
bending frequency w1 = 3.80 rad/s) rings down. The peaks of the tip deflection must fall as
exp(-zeta w1 t), with zeta the modal ratio, or a / (2 w1) + b w1 / 2 for Rayleigh damping (a
textbook property of the damped oscillator, independent of how the damping matrix is formed).
"""
from __future__ import annotations

import copy

import numpy as np
import pytest

from flexbeam.frontend.scenario import load, parse
from flexbeam.simulation import simulate

W1 = 1.87510**2 * np.sqrt(1.4e4 / (1.2 * 10.0**4))  # rad/s


def decay_rate(damping):
    raw, _ = load("spinup")
    raw = copy.deepcopy(raw)
    raw["motion"]["chain"] = [{"translate_axis": 2, "law": "smooth_ramp", "final": 0.5, "ramp_time": 1.0}]
    raw["damping"] = damping
    raw["simulation"].update(t_end=30.0, rtol=1e-3)
    sc = parse(raw)
    r = simulate(sc.model, sc.t_end, sc.output_step, sc.method, sc.settings)
    assert r.ok
    u, t = r.tip[:, 1], r.t
    peaks = np.flatnonzero((u[1:-1] > u[:-2]) & (u[1:-1] > u[2:]) & (t[1:-1] > 3.0)) + 1
    slope = np.polyfit(t[peaks], np.log(u[peaks]), 1)[0]
    return -slope


@pytest.mark.parametrize("damping, zeta", [
    ({"modal_ratio": 0.02}, 0.02),
    ({"mass_proportional": 0.1}, 0.1 / (2 * W1)),
    ({"stiffness_proportional": 0.004}, 0.004 * W1 / 2),
])
def test_free_vibration_decays_at_the_damping_ratio(damping, zeta):
    assert decay_rate(damping) == pytest.approx(zeta * W1, rel=0.03)


def test_no_damping_by_default():
    assert decay_rate({}) < 1e-3 * W1  # numerical damping of generalized-alpha on the resolved first mode


def test_modal_damping_with_the_igc_basis():
    """The modal ratio is the same whatever the basis (IGC's own modes are not orthonormal coordinates)."""
    raw, _ = load("spinup")
    raw = copy.deepcopy(raw)
    raw["model"] = {"formulation": "igc"}
    raw["damping"] = {"modal_ratio": 0.02}
    sc = parse(raw)
    eqs = sc.model.equations
    n = eqs.size
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(eqs.mass, eqs.stiffness0), -np.linalg.solve(eqs.mass, eqs.damping0)]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 1e-6]
    zeta = -lam.real / np.abs(lam)
    np.testing.assert_allclose(zeta, 0.02, rtol=1e-6)
