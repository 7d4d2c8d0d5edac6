"""Shared builders for the tests: the beams of validation.md, by name."""
from __future__ import annotations

import pytest

from flexbeam import Beam, ChainStep, Law, Model, ModalBasis, PrescribedMotion

SPINUP_BEAM = dict(length=10.0, mass_per_length=1.2, area=4.0e-4, youngs_modulus=7.0e10, I2=2.0e-7, I3=2.0e-7,
                   torsion_constant=4.0e-7, shear_modulus=2.7e10)


def spin_motion(final_rate: float = 4.0, ramp_time: float = 15.0, hub_radius: float = 0.0) -> PrescribedMotion:
    chain = [ChainStep(rotate=3, law=Law("spinup", {"final_rate": final_rate, "ramp_time": ramp_time}))]
    if hub_radius:
        chain.append(ChainStep(translate=(hub_radius, 0.0, 0.0)))
    return PrescribedMotion(tuple(chain))


def at_rest() -> PrescribedMotion:
    return PrescribedMotion((ChainStep(rotate=3, law=Law("constant", {"value": 0.0})),))


def build(beam_kw=None, axial=3, lateral=5, torsion=3, motion=None, **kw) -> Model:
    beam = Beam(**{**SPINUP_BEAM, **(beam_kw or {})})
    return Model.build(beam, ModalBasis(beam.length, axial, lateral, torsion), motion or spin_motion(), **kw)


@pytest.fixture
def spinup_model():
    return build()
