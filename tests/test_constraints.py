"""Constraint handling: elimination is exact, Baumgarte agrees with it and keeps the drift small."""
import numpy as np

from conftest import build
from flexbeam import Settings, simulate


def test_elimination_satisfies_constraints_to_round_off():
    for natural in ("natural", "constrained"):
        r = simulate(build(natural_conditions=natural), 20.0, 0.05)
        assert r.constraint_residual.max() < 1e-12


def test_cantilever_has_the_12_constraints_of_the_seed():
    assert len(build(natural_conditions="constrained").constraints.names) == 12
    assert len(build().constraints.names) == 6


def test_baumgarte_agrees_with_elimination():
    settings = Settings(step=0.01)
    exact = simulate(build(natural_conditions="constrained"), 20.0, 0.05, settings=settings)
    for method in ("generalized_alpha",):
        stab = simulate(build(natural_conditions="constrained", constraint_method="baumgarte"), 20.0, 0.05,
                        method=method, settings=settings)
        peak = np.abs(exact.tip).max(axis=0)
        assert np.abs(stab.tip[:, :2] - exact.tip[:, :2]).max(axis=0).max() < 1e-6 * peak[:2].max() * 1e3
        assert stab.constraint_residual.max() < 1e-6


def test_scipy_methods_agree_with_generalized_alpha():
    ref = simulate(build(lateral=3, torsion=0), 20.0, 0.1, settings=Settings(step=0.005))
    r = simulate(build(lateral=3, torsion=0), 20.0, 0.1, method="Radau", settings=Settings(rtol=1e-8, atol=1e-10))
    assert r.ok
    assert np.abs(r.tip[:, 1] - ref.tip[:, 1]).max() < 2e-3 * np.abs(ref.tip[:, 1]).max()
