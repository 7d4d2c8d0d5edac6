"""The tip body (the seed's figure 12) against closed forms and limits.

- non-rotating cantilever with a tip point mass: the frequency equation of validation.md V5,
  1 + cos(bL) cosh(bL) + mu bL [cos(bL) sinh(bL) - sin(bL) cosh(bL)] = 0, mu = m_t / (rho L);
- with the body's rotary inertia J about the tip too: W = A (cosh - cos) + B (sinh - sin) with
  EI W'''(L) = -m_t w^2 W(L) and EI W''(L) = J w^2 W'(L) (solved here as a 2 x 2 determinant);
- as the tip mass goes to zero the free-tip spin-up is recovered (the difference falls with m_t);
- a tip mass in the spin-up scenario file runs and slows the beam's response.
"""
from __future__ import annotations

import copy

import numpy as np
import pytest
from scipy.optimize import brentq

from flexbeam import Beam, ModalBasis, Model, PrescribedMotion
from flexbeam.frontend.scenario import load, parse
from flexbeam.simulation import simulate
from flexbeam.terms.tip_body import TipBody

L, RHO, EI = 2.0, 3.0, 300.0
BEAM = Beam(length=L, mass_per_length=RHO, area=1e-3, youngs_modulus=1e9, I2=3e-7, I3=3e-7,
            torsion_constant=1e-7, shear_modulus=4e8, rotatory_inertia=False)


def roots(f, count=3):
    grid = np.linspace(0.2, 14.0, 4000)
    v = f(grid)
    return np.array([brentq(f, grid[i], grid[i + 1]) for i in np.flatnonzero(np.sign(v[1:]) != np.sign(v[:-1]))][:count])


def frequencies(body):
    w = Model.build(BEAM, ModalBasis(L, 2, 8, 1), PrescribedMotion(()), tip_body=body).frequencies
    return w


def nearest(w, targets):
    return np.array([w[np.argmin(np.abs(w - t))] for t in targets])


@pytest.mark.parametrize("mu", [0.2, 1.0, 5.0])
def test_tip_point_mass_frequency_equation(mu):
    b = roots(lambda b: 1 + np.cos(b) * np.cosh(b) + mu * b * (np.cos(b) * np.sinh(b) - np.sin(b) * np.cosh(b)))
    exact = b**2 * np.sqrt(EI / (RHO * L**4))
    np.testing.assert_allclose(nearest(frequencies(TipBody(mu * RHO * L)), exact), exact, rtol=1e-5)


def test_tip_mass_with_rotary_inertia():
    m_t, J = 2.0 * RHO * L, 0.5  # kg, kg m^2 (about a3: bending in the a1-a2 plane)

    def det(b):
        beta = b / L
        w2 = beta**4 * EI / RHO
        ch, c, sh, s = np.cosh(b), np.cos(b), np.sinh(b), np.sin(b)
        # W = A (ch - c) + B (sh - s) at x = L, and its derivatives (per beta^k)
        W, W1, W2, W3 = (ch - c, sh - s), (sh + s, ch - c), (ch + c, sh + s), (sh - s, ch + c)
        rows = [[EI * beta**3 * W3[k] + m_t * w2 * W[k] for k in range(2)],
                [EI * beta**2 * W2[k] - J * w2 * beta * W1[k] for k in range(2)]]
        return rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0]

    exact = roots(det) ** 2 * np.sqrt(EI / (RHO * L**4))
    got = nearest(frequencies(TipBody(m_t, inertia=(0.0, 0.0, J))), exact)
    np.testing.assert_allclose(got, exact, rtol=1e-4)
    assert got[0] < nearest(frequencies(TipBody(m_t)), exact[:1])[0]  # the rotary inertia lowers them


def test_vanishing_tip_mass_recovers_the_free_tip():
    raw, _ = load("spinup")
    free = simulate(*(lambda sc: (sc.model, sc.t_end, sc.output_step))(parse(raw)))
    diffs = []
    for m_t in (0.12, 0.012):  # 1 % and 0.1 % of the beam's mass
        variant = copy.deepcopy(raw)
        variant["tip_body"] = {"mass": m_t, "offset": [0.05, 0.0, 0.0]}
        sc = parse(variant)
        r = simulate(sc.model, sc.t_end, sc.output_step, sc.method, sc.settings)
        assert r.ok
        diffs.append(np.abs(r.tip[:, 1] - free.tip[:, 1]).max())
    assert diffs[0] > 0 and 5.0 < diffs[0] / diffs[1] < 20.0  # falls with m_t (10 for linear)
