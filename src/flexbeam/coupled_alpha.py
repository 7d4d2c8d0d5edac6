"""Generalized-alpha for the free base and beam: Mz(y) z = g(y, y', t), nonlinear (docs/derivation.md 9.5).

The Arnold-Bruls form of generalized-alpha: the equations hold at t_{n+1} with the true
accelerations z_{n+1}; the algorithmic accelerations a obey

    (1 - am) a_{n+1} + am a_n = (1 - af) z_{n+1} + af z_n
    delta = h v_n + h^2 [(1/2 - beta) a_n + beta a_{n+1}],   y_{n+1} = y_n + delta
    v_{n+1} = v_n + h [(1 - gamma) a_n + gamma a_{n+1}]

and the attitude moves by the rotation part of delta as a rotation vector in A,
R_{n+1} = R_n exp(skew(delta_rot)) (the Lie-group form; for one free rotation it is the angle).
z_{n+1} is found by Newton's method with the iteration matrix Mz + gamma' h C + beta' h^2 K
(C, K the tangents of `CoupledSystem.assemble`), factored once per step. A load that jumps (a pulse)
is evaluated at the left limit at the end of a step that ends on its breakpoint, and the run
restarts there with the accelerations recomputed from the equations: the impulse is then exact.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from .coupled import CoupledSystem
from .free_base import rotation_from_vector, rotation_vector
from .integrators import Settings, Solution, _alpha_parameters, _interpolate, step_doubling

NEWTON_TOL = 1e-10  # relative change of z that ends the iteration
NEWTON_MAX = 25


def _attitude(system: CoupledSystem, R: np.ndarray, delta_rot: np.ndarray) -> np.ndarray:
    phi = np.zeros(3)
    phi[system.rot] = delta_rot
    return R @ rotation_from_vector(phi)


def _accelerations(system, t, R, d, v, guess):
    """The true accelerations z solving Mz z = g at a state (Mz and g do not depend on z: one solve)."""
    asm = system.assemble(t, R, d, v, guess)
    return np.linalg.solve(asm.mass, asm.rhs)


def _run(system: CoupledSystem, grid, d0, v0, R0, breakpoints, rho_inf: float):
    """Fixed-grid run; returns (d, v, steps done, message, attitudes R at the nodes)."""
    am, af, gamma, beta = _alpha_parameters(rho_inf)
    ca = (1.0 - af) / (1.0 - am)
    nb, nr = system.base_size, len(system.rot)
    n = system.size
    d, v = np.empty((len(grid), n)), np.empty((len(grid), n))
    Rs = np.empty((len(grid), 3, 3))
    d[0], v[0], Rs[0] = d0, v0, R0
    z = _accelerations(system, grid[0], R0, d0, v0, np.zeros(n))
    a = z.copy()
    jumps = set(float(b) for b in breakpoints)
    for k in range(len(grid) - 1):
        t0, t1 = grid[k], grid[k + 1]
        h = t1 - t0
        if k > 0 and t0 in jumps:  # restart after a jump of the loads
            z = _accelerations(system, t0, Rs[k], d[k], v[k], z)
            a = z.copy()
        t_eval = np.nextafter(t1, -np.inf) if t1 in jumps else t1  # left limit at a jump
        base_d = d[k] + h * v[k] + h * h * (0.5 - beta) * a
        base_v = v[k] + h * (1.0 - gamma) * a
        a_const = (af * z - am * a) / (1.0 - am)
        z_new = z.copy()
        lu = None
        for _ in range(NEWTON_MAX):
            a_new = ca * z_new + a_const
            delta = base_d - d[k] + h * h * beta * a_new
            d1, v1 = d[k] + delta, base_v + h * gamma * a_new
            R1 = _attitude(system, Rs[k], delta[:nr])
            asm = system.assemble(t_eval, R1, d1, v1, z_new)
            r = asm.mass @ z_new - asm.rhs
            if lu is None:
                lu = lu_factor(asm.mass + gamma * h * ca * asm.damping + beta * h * h * ca * asm.stiffness)
            dz = lu_solve(lu, -r)
            z_new = z_new + dz
            if not np.all(np.isfinite(z_new)):
                return d[: k + 1], v[: k + 1], k, f"non-finite state after t = {t0:.6g} s", Rs[: k + 1]
            if np.abs(dz).max() <= NEWTON_TOL * (np.abs(z_new).max() + 1e-300):
                break
        else:
            return d[: k + 1], v[: k + 1], k, f"Newton iteration did not converge in the step from t = {t0:.6g} s", Rs[: k + 1]
        a_new = ca * z_new + a_const
        delta = base_d - d[k] + h * h * beta * a_new
        d[k + 1], v[k + 1] = d[k] + delta, base_v + h * gamma * a_new
        Rs[k + 1] = _attitude(system, Rs[k], delta[:nr])
        z, a = z_new, a_new
    return d, v, len(grid) - 1, "", Rs


def _attitude_at(system: CoupledSystem, grid, d, Rs, t, d_out):
    """R at the output times: the node attitude turned by the interpolated rotation increment."""
    nr = len(system.rot)
    last = len(d) - 1
    i = np.clip(np.searchsorted(grid[: last + 1], t, side="right") - 1, 0, max(last - 1, 0))
    return np.stack([_attitude(system, Rs[j], d_out[m, :nr] - d[j, :nr]) for m, j in enumerate(i)])


def coupled_alpha(system: CoupledSystem, t_out: np.ndarray, d0, v0, R0, settings: Settings) -> Solution:
    """Generalized-alpha with step doubling for the free base; Solution.attitude holds R at the outputs."""
    breakpoints = system.base.breakpoints

    def run(grid):
        return _run(system, grid, d0, v0, R0, breakpoints, settings.rho_inf)

    def finish(grid, d, v, Rs, status, message, steps, evaluations, h, err):
        t, di, vi = _interpolate(grid, d, v, t_out)
        return Solution(t, di, vi, status, message, steps, evaluations, h, err, _attitude_at(system, grid, d, Rs, t, di))

    return step_doubling(run, t_out, breakpoints, settings, finish)
