"""Base-motion laws and chain kinematics against finite differences of the composed positions."""
import numpy as np
import pytest

from flexbeam.model.motion import ChainStep, Law, PrescribedMotion

LAWS = [
    Law("constant", {"value": 0.3}),
    Law("constant_rate", {"rate": 0.7}),
    Law("smooth_ramp", {"final": 0.8, "ramp_time": 1.5}),
    Law("spinup", {"final_rate": 2.0, "ramp_time": 1.5}),
    Law("sine", {"amplitude": 0.4, "omega": 3.0, "phase": 0.2}),
    Law("table", {"times": [0.0, 1.0, 2.0, 3.0, 4.0], "values": [0.0, 0.3, -0.1, 0.5, 0.2]}),
]


@pytest.mark.parametrize("law", LAWS, ids=lambda l: l.kind)
def test_law_derivatives(law):
    t = np.linspace(0.1, 2.9, 29)
    h = 1e-5
    f, fd, fdd = law.evaluate(t)
    fp, fm = law.evaluate(t + h)[0], law.evaluate(t - h)[0]
    assert np.allclose(fd, (fp - fm) / (2 * h), atol=1e-6)
    assert np.allclose(fdd, (fp - 2 * f + fm) / h**2, atol=2e-4)


def test_spinup_law_matches_validation_formulas():
    law = Law("spinup", {"final_rate": 4.0, "ramp_time": 15.0})
    t = np.array([3.0, 15.0, 18.0])
    T = 15.0
    angle = np.where(t < T, 4.0 / T * (t**2 / 2 + (T / (2 * np.pi)) ** 2 * (np.cos(2 * np.pi * t / T) - 1)), 4.0 * (t - T / 2))
    assert np.allclose(law.evaluate(t)[0], angle)


def test_chain_kinematics_against_finite_differences():
    motion = PrescribedMotion((
        ChainStep(rotate=3, law=LAWS[2]),
        ChainStep(translate=(2.0, 0.5, 0.0)),
        ChainStep(rotate=2, law=LAWS[4]),
        ChainStep(translate_axis=1, law=LAWS[3]),
        ChainStep(rotate=1, law=LAWS[1]),
    ))
    t = np.linspace(0.2, 2.8, 14)
    h = 1e-4
    k, kp, km = (motion.kinematics(t + d) for d in (0.0, h, -h))
    # velocity and acceleration of O (N components) from positions
    vel = (kp.position - km.position) / (2 * h)
    acc = (kp.position - 2 * k.position + km.position) / h**2
    to_A = lambda v: np.einsum("tji,tj->ti", k.rotation, v)  # noqa: E731
    assert np.allclose(k.vel_O, to_A(vel), atol=1e-6)
    assert np.allclose(k.acc_O, to_A(acc), atol=1e-4)
    # angular velocity from the rotation matrices: skew(omega_A) = R^T dR/dt
    dR = (kp.rotation - km.rotation) / (2 * h)
    W = np.einsum("tji,tjk->tik", k.rotation, dR)
    assert np.allclose(k.omega, np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1), atol=1e-7)
    wd = (motion.kinematics(t + h).omega - motion.kinematics(t - h).omega) / (2 * h)
    assert np.allclose(k.omega_dot, wd, atol=1e-6)  # A-frame and N-frame derivatives of omega agree
