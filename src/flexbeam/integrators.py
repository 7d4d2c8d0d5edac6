"""Time integrators for M d'' + C(t) d' + K(t) d = f(t) (docs/derivation.md section 7).

A registry of methods (`METHODS`) with one contract:

    method(eqs, motion, t_out, d0, v0, settings) -> Solution

* "generalized_alpha" (default, implicit, fixed step): Chung-Hulbert generalized-alpha. The
  system is linear: the motion of all steps is sampled at once, and a compiled loop
  (`_alpha_kernel.march`, BLAS and LAPACK through SciPy) forms, factors and solves each step. The step
  is chosen by step doubling until the estimated error of the observed outputs is within
  rtol * peak + atol (or fixed by `step`); the estimate is the change of the outputs between the
  last two step sizes.
* "Radau", "BDF", "LSODA" (implicit) and "RK45", "DOP853" (explicit): SciPy's solve_ivp on the
  first-order form, with the analytic Jacobian for the implicit ones.

Failure is data: `Solution.status` is 0 on success and -1 when the integration stopped early;
the rows computed before the failure are kept and `message` says where and why.
"""
from __future__ import annotations

import numpy as np

from ._alpha_kernel import march
from .equations import MotionEquations
from .motion import PrescribedMotion
from .step_control import Segment, Settings, Solution, alpha_parameters, step_doubling
from .torsion_bending import TorsionBending


def _distinct(h: np.ndarray, omega: np.ndarray, features: np.ndarray):
    """Indices of the distinct (step, motion state) rows and, per row, the index of its distinct row.

    Consecutive steps with the same step size and motion state (constant-rate or resting stretches)
    share their coefficients and the factorisation of their iteration matrix.
    """
    key = np.column_stack([h, omega, features])
    new = np.r_[True, np.any(key[1:] != key[:-1], axis=1)]
    return np.flatnonzero(new), (np.cumsum(new) - 1).astype(np.int_)


NEWTON_TOL = 1e-6  # relative change of the accelerations that ends the Newton iteration (coupled runs)
NEWTON_MAX = 25
NO_COUPLING = (np.zeros((0, 0, 0)),) + (np.zeros((0, 0)),) * 4


def _alpha_march(eqs: MotionEquations, motion: PrescribedMotion, nodes: np.ndarray, start, rho_inf: float,
                 coupling: TorsionBending | None = None) -> Segment:
    """Generalized-alpha over the nodes from `start` (the row (d, v, a) at nodes[0], 3n numbers).

    The motion at t_n + (1 - alpha_f) h of every step is sampled at once; the compiled loop
    `_alpha_kernel.march` then forms each distinct step's coefficients and takes the steps, with a
    Newton iteration per step when the torsion-bending coupling is on.
    """
    n = eqs.size
    am, af, gamma, beta = alpha_parameters(rho_inf)
    h = np.diff(nodes)
    omega, features = motion.features(nodes[:-1] + (1.0 - af) * h)
    out = np.empty((len(nodes), 3 * n))
    out[0] = start
    first, group = _distinct(h, omega, features)
    arrays = (eqs.mass, eqs.damping0, eqs.damping, eqs.stiffness0, eqs.stiffness, eqs.forcing, omega[first], features[first])
    terms = NO_COUPLING if coupling is None else (coupling.W, coupling.Q, coupling.At, coupling.Ab, coupling.Ac)
    done = march(*map(np.ascontiguousarray, arrays), group, h, am, af, gamma, beta, out,
                 *map(np.ascontiguousarray, terms), NEWTON_TOL, NEWTON_MAX)
    message = ""
    if done < 0:
        done = -done - 1
        message = f"Newton iteration did not converge in the step from t = {nodes[done]:.6g} s"
    elif done < len(h):
        done -= 1
        message = f"non-finite state after t = {nodes[done]:.6g} s"
    rows = out[: done + 1]
    return Segment(rows[:, :n], rows[:, n : 2 * n], out[done].copy(), message)


def _initial_row(eqs: MotionEquations, motion: PrescribedMotion, d0, v0, coupling: TorsionBending | None) -> np.ndarray:
    """(d0, v0, a0): the accelerations from the equations at t = 0."""
    C0, K0, f0 = eqs.coefficients(*motion.features(np.zeros(1)))
    f3 = 0.0 if coupling is None else coupling.force(d0)
    return np.concatenate([d0, v0, np.linalg.solve(eqs.mass, f0[0] - C0[0] @ v0 - K0[0] @ d0 - f3)])


def generalized_alpha(eqs: MotionEquations, motion: PrescribedMotion, t_out: np.ndarray, d0, v0, settings: Settings,
                      coupling: TorsionBending | None = None) -> Solution:
    """Generalized-alpha with step doubling (or a fixed step); outputs by cubic Hermite interpolation."""
    row0 = _initial_row(eqs, motion, d0, v0, coupling)

    def march_nodes(nodes, state):
        return _alpha_march(eqs, motion, nodes, row0 if state is None else state, settings.rho_inf, coupling)

    return step_doubling(march_nodes, t_out, motion.breakpoints, settings)


def _scipy_method(name: str):
    def method(eqs: MotionEquations, motion: PrescribedMotion, t_out: np.ndarray, d0, v0, settings: Settings,
               coupling: TorsionBending | None = None) -> Solution:
        n = eqs.size
        Minv = np.linalg.inv(eqs.mass)

        def parts(t):
            om, c = motion.features(np.array([t]))
            C, K, f = eqs.coefficients(om, c)
            return Minv @ C[0], Minv @ K[0], Minv @ f[0]

        def rhs(t, y):
            C, K, f = parts(t)
            a = f - C @ y[n:] - K @ y[:n]
            if coupling is not None:
                a -= Minv @ coupling.force(y[:n])
            return np.concatenate([y[n:], a])

        def jac(t, y):
            C, K, _ = parts(t)
            if coupling is not None:
                K = K + Minv @ coupling.force_and_tangent(y[:n])[1]
            return np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])

        from scipy.integrate import solve_ivp  # imported here: it costs 0.6 s of start-up to every run otherwise

        extra = {"jac": jac} if name in ("Radau", "BDF", "LSODA") else {}
        scale = settings.atol * np.ones(2 * n)
        res = solve_ivp(rhs, (0.0, float(t_out[-1])), np.concatenate([d0, v0]), method=name, t_eval=t_out,
                        rtol=settings.rtol, atol=scale, **extra)
        y = res.y.T
        finite = np.all(np.isfinite(y), axis=1)
        status, message = (0, res.message) if res.status == 0 else (-1, f"{name}: {res.message}")
        if not finite.all():
            last = int(np.argmax(~finite))
            y, status = y[:last], -1
            message = f"{name}: non-finite state after t = {res.t[last - 1] if last else 0.0:.6g} s"
        return Solution(res.t[: len(y)], y[:, :n], y[:, n:], status, message, None, res.nfev)

    method.__name__ = name
    method.__doc__ = f"SciPy solve_ivp method {name} on the first-order form (rtol, atol from settings)."
    return method


METHODS = {"generalized_alpha": generalized_alpha}
METHODS.update({name: _scipy_method(name) for name in ("Radau", "BDF", "LSODA", "RK45", "DOP853")})
