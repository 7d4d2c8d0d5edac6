"""Generalized-alpha for the free base and beam: Mz(y) z = g(y, y', t), nonlinear (docs/derivation.md 9.5).

The Arnold-Bruls form of generalized-alpha: the equations hold at t_{n+1} with the true
accelerations z_{n+1}; the algorithmic accelerations a obey

    (1 - am) a_{n+1} + am a_n = (1 - af) z_{n+1} + af z_n
    delta = h v_n + h^2 [(1/2 - beta) a_n + beta a_{n+1}],   y_{n+1} = y_n + delta
    v_{n+1} = v_n + h [(1 - gamma) a_n + gamma a_{n+1}]

and the attitude moves by the rotation part of delta as a rotation vector in A,
R_{n+1} = R_n exp(skew(delta_rot)) (the Lie-group form; for one free rotation it is the angle).
z_{n+1} is found by Newton's method with the iteration matrix Mz + gamma' h C + beta' h^2 K,
gamma' = gamma (1 - af)/(1 - am), beta' likewise (C, K: the deformation block's damping and
stiffness at the current motion and the gyroscopic derivative of omega x (I omega + h)), factored
once per step: a modified Newton method (docs/derivation.md section 9), the residual exact. The loop is compiled (flexbeam._coupled_kernel). A load that jumps (a pulse)
is evaluated at the left limit at the end of a step that ends on its breakpoint, and the run
restarts there with the accelerations recomputed from the equations: the impulse is then exact.
"""
from __future__ import annotations

import numpy as np

from .coupled import CoupledSystem
from .free_base import rotation_from_vector
from .integrators import Settings, Solution, _alpha_parameters, _interpolate, step_doubling

NEWTON_TOL = 1e-10  # relative change of z (or error left at the observed contraction rate) that ends the iteration
NEWTON_MAX = 25


def _run(system: CoupledSystem, kernel, grid, d0, v0, R0, rho_inf: float):
    """Fixed-grid run by the compiled loop; returns (d, v, steps done, message, attitudes R at the nodes)."""
    am, af, gamma, beta = _alpha_parameters(rho_inf)
    nn, n = len(grid), system.size
    d, v, Rs = np.zeros((nn, n)), np.zeros((nn, n)), np.zeros((nn, 3, 3))
    d[0], v[0], Rs[0] = d0, v0, R0
    restart = np.isin(grid, system.base.breakpoints).astype(np.int8)
    done, code = kernel.march(np.diff(grid), system.load_table(grid, left=True), system.load_table(grid, left=False),
                              restart, am, af, gamma, beta, NEWTON_TOL, NEWTON_MAX, d, v, Rs, np.zeros(n), np.zeros(n), True)
    if code:
        why = "non-finite state" if code == 1 else f"Newton iteration did not converge in {NEWTON_MAX} iterations"
        return d[: done + 1], v[: done + 1], done, f"{why} in the step from t = {grid[done]:.6g} s", Rs[: done + 1]
    return d, v, done, "", Rs


def _attitude_at(system: CoupledSystem, grid, d, Rs, t, d_out):
    """R at the output times: the node attitude turned by the interpolated rotation increment."""
    nr = len(system.rot)
    last = len(d) - 1
    i = np.clip(np.searchsorted(grid[: last + 1], t, side="right") - 1, 0, max(last - 1, 0))
    phi = np.zeros((len(t), 3))
    phi[:, system.rot] = d_out[:, :nr] - d[i, :nr]
    return Rs[i] @ rotation_from_vector(phi)


def coupled_alpha(system: CoupledSystem, t_out: np.ndarray, d0, v0, R0, settings: Settings) -> Solution:
    """Generalized-alpha with step doubling for the free base; Solution.attitude holds R at the outputs."""
    breakpoints = system.base.breakpoints
    kernel = system.kernel

    def run(grid):
        return _run(system, kernel, grid, d0, v0, R0, settings.rho_inf)

    def finish(grid, d, v, Rs, status, message, steps, evaluations, h, err):
        t, di, vi = _interpolate(grid, d, v, t_out)
        return Solution(t, di, vi, status, message, steps, evaluations, h, err, _attitude_at(system, grid, d, Rs, t, di))

    return step_doubling(run, t_out, breakpoints, settings, finish)
