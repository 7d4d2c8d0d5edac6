"""The whole product of the model's options: every cell runs with each of its terms in effect, or is
refused where the model is built (flexbeam.model.options; docs/scenarios.md, "Combinations").

{prescribed, free base} x {aigc, igc, nsd, linear} x {tip free, pinned, clamped} x every subset of
{tip body, beam loads, gravity, damping, torsion-bending coupling}: 768 cells. A cell that runs must
differ from each cell with one of its terms taken away (a term ignored would leave them equal).
"""
import itertools

import numpy as np
import pytest

from flexbeam import Beam, BaseLoad, ChainStep, FreeBase, Law, ModalBasis, Model, PrescribedMotion, Settings, simulate
from flexbeam.terms.beam_loads import BeamLoad
from flexbeam.terms.damping import Damping
from flexbeam.model.options import ModelError
from flexbeam.terms.tip_body import TipBody

TERMS = ("tip_body", "beam_loads", "gravity", "damping", "torsion_bending")
# I3 = 4 I2: the torsion-bending coupling's E (I3 - I2) terms are non-zero
BEAM = Beam(length=2.0, mass_per_length=0.5, area=1e-4, youngs_modulus=7e10, I2=1e-9, I3=4e-9,
            torsion_constant=1e-9, shear_modulus=2.7e10)
BASIS = ModalBasis(BEAM.length, axial=1, lateral=3, torsion=1)
GRAVITY = (0.0, 0.0, -9.81)  # along a3: bends the beam out of the plane of the spin
SPIN = Law("spinup", {"final_rate": 2.0, "ramp_time": 1.0})
NOD = Law("sine", {"amplitude": 0.05, "omega": 3.0, "phase": 0.0})  # rad: a 3D motion moves u2, u3 and the twist


def _cell(free: bool, terms: frozenset):
    # a distributed force (N/m): a force at a held tip would go into the support and do nothing
    loads = (BeamLoad("distributed_force", 3, "base", Law("constant", {"value": 0.05})),) if "beam_loads" in terms else ()
    gravity = GRAVITY if "gravity" in terms else (0.0, 0.0, 0.0)
    if free:  # the rotations are free, A* is held: gravity bends the beam (a free fall would not); torques about
        # a3 and a2 move u2, u3 and so the twist
        pulse = lambda value: Law("pulse", {"value": value, "start": 0.0, "end": 0.1})  # noqa: E731
        return FreeBase(mass=5.0, inertia=np.diag([1.0, 1.0, 2.0]), free_dofs=("rx", "ry", "rz"),
                        loads=(BaseLoad("torque", 3, "base", pulse(1.0)), BaseLoad("torque", 2, "base", pulse(0.5))),
                        gravity=gravity, beam_loads=loads)
    return PrescribedMotion((ChainStep(rotate=3, law=SPIN), ChainStep(rotate=2, law=NOD)), gravity, loads)


def _build(free, formulation, tip, terms):
    return Model.build(BEAM, BASIS, _cell(free, terms), formulation=formulation, tip=tip,
                       torsion_bending="second_order" if "torsion_bending" in terms else "linear",
                       tip_body=TipBody(0.2, (0.0, 0.0, 0.0), (1e-4, 1e-4, 1e-4)) if "tip_body" in terms else None,
                       damping=Damping(modal_ratio=0.02) if "damping" in terms else None)


SUBSETS = [frozenset(c) for k in range(len(TERMS) + 1) for c in itertools.combinations(TERMS, k)]


@pytest.mark.parametrize("free", [False, True], ids=["prescribed", "free"])
@pytest.mark.parametrize("formulation", ["aigc", "igc", "nsd", "linear"])
@pytest.mark.parametrize("tip", ["free", "pinned", "clamped"])
def test_every_cell_runs_with_its_terms_or_is_refused(free, formulation, tip):
    outputs, refused = {}, {}
    for terms in SUBSETS:
        try:
            model = _build(free, formulation, tip, terms)
        except ModelError as exc:
            refused[terms] = exc.problems
            continue
        r = simulate(model, 0.2, 0.05, settings=Settings(step=0.005))
        assert r.ok, (terms, r.status)
        outputs[terms] = np.column_stack([r.tip, r.q] + ([r.base["omega"]] if free else []))
    for terms, problems in refused.items():  # a refusal names its reason, and holds for every superset
        assert problems and all(isinstance(p, str) and p for p in problems)
        assert all(t in refused for t in SUBSETS if terms <= t)
    for terms, out in outputs.items():
        for term in terms:
            less = terms - {term}
            if less in outputs:
                change = np.abs(out - outputs[less]).max() / np.abs(out).max()
                assert change > 1e-9, f"{sorted(terms)}: {term} has no effect"


def test_what_is_refused():
    """The refusals are the documented ones (docs/scenarios.md), for the API as for a scenario file."""
    none = frozenset()
    with pytest.raises(ModelError, match="a free base with a tip held to the base .* by elimination"):
        Model.build(BEAM, BASIS, _cell(True, none), tip="clamped", constraint_method="baumgarte")
    with pytest.raises(ModelError, match="model.formulation = 'linear' has linear kinematics"):
        _build(False, "linear", "free", frozenset({"torsion_bending"}))
    with pytest.raises(ModelError, match="tip_body needs ends.tip = 'free'"):
        _build(False, "aigc", "pinned", frozenset({"tip_body"}))
    with pytest.raises(ModelError, match="ends.tip must be one of"):
        Model.build(BEAM, BASIS, _cell(False, none), tip="welded")
    with pytest.raises(TypeError):
        Model.build(BEAM, BASIS, _cell(False, none), torsion="second_order")  # not an option: no silent default
