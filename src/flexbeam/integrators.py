"""Time integrators for M d'' + C(t) d' + K(t) d = f(t) (docs/derivation.md section 7).

A registry of methods (`METHODS`) with one contract:

    method(eqs, motion, t_out, d0, v0, settings) -> Solution

* "generalized_alpha" (default, implicit, fixed step): Chung-Hulbert generalized-alpha. Because
  the system is linear, each step is an affine map z_{n+1} = T_n z_n + b_n of z = (d, v, a); all
  T_n are built in batched dense solves and the step loop is one matrix-vector product. The step
  is chosen by step doubling until the estimated error of the observed outputs
  is within rtol * peak + atol (or fixed by `step`); the estimate is the change of the outputs
  between the last two step sizes.
* "Radau", "BDF", "LSODA" (implicit) and "RK45", "DOP853" (explicit): SciPy's solve_ivp on the
  first-order form, with the analytic Jacobian for the implicit ones.

Failure is data: `Solution.status` is 0 on success and -1 when the integration stopped early;
the rows computed before the failure are kept and `message` says where and why.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicHermiteSpline

from .equations import MotionEquations, motion_features
from .motion import PrescribedMotion


@dataclass
class Solution:
    """Integrated coordinates at the output times.

    t: (nt,) s; d, v: (nt, n) coordinates and their rates; status 0 = success, -1 = stopped early;
    steps: accepted steps of the final run; rhs_evaluations: evaluations of C, K, f (all runs);
    step: fixed step used (s) or None; error_estimate: max estimated error / tolerance or None.
    """

    t: np.ndarray
    d: np.ndarray
    v: np.ndarray
    status: int
    message: str
    steps: int
    rhs_evaluations: int
    step: float | None = None
    error_estimate: float | None = None


@dataclass(frozen=True)
class Settings:
    """Numerical settings (see docs/scenarios.md).

    rtol: relative tolerance (fraction of the peak of each observed output);
    atol: absolute tolerance of the observed outputs (m or rad);
    step: fixed step of generalized_alpha (s), None = chosen by step doubling;
    rho_inf: spectral radius at infinity of generalized_alpha (0 <= rho_inf <= 1);
    initial_step: first step tried by step doubling (s);
    observe: maps coordinates (nt, n) to the observed outputs (nt, k) used for error control.
    """

    rtol: float = 1e-2
    atol: float = 1e-6
    step: float | None = None
    rho_inf: float = 0.8
    initial_step: float = 0.1
    max_halvings: int = 8
    observe: Callable[[np.ndarray], np.ndarray] | None = None


def _features(motion: PrescribedMotion, t: np.ndarray):
    kin = motion.kinematics(t)
    return kin.omega, motion_features(kin.omega, kin.omega_dot, kin.acc_O)


def step_grid(t_end: float, h: float, breakpoints: tuple[float, ...]) -> np.ndarray:
    """Times 0 = t_0 < ... < t_N = t_end with steps <= h that fall on every breakpoint inside."""
    edges = [0.0] + [b for b in breakpoints if 0.0 < b < t_end] + [t_end]
    pieces = []
    for a, b in zip(edges[:-1], edges[1:]):
        n = max(1, int(np.ceil((b - a) / h - 1e-9)))
        pieces.append(np.linspace(a, b, n + 1)[:-1])
    return np.concatenate(pieces + [[t_end]])


def _alpha_parameters(rho_inf: float):
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    return am, af, gamma, beta


def _alpha_run(eqs: MotionEquations, motion: PrescribedMotion, grid: np.ndarray, d0, v0, rho_inf: float, chunk: int = 256):
    """Generalized-alpha on the given grid; returns (d, v, steps_done, message)."""
    n = eqs.size
    M = eqs.mass
    am, af, gamma, beta = _alpha_parameters(rho_inf)
    h = np.diff(grid)
    t_mid = grid[:-1] + (1.0 - af) * h
    om0, c0 = _features(motion, grid[:1])
    C0, K0, f0 = eqs.coefficients(om0, c0)
    a0 = np.linalg.solve(M, f0[0] - C0[0] @ v0 - K0[0] @ d0)
    z = np.concatenate([d0, v0, a0])
    out = np.empty((len(grid), 3 * n))
    out[0] = z
    for start in range(0, len(h), chunk):
        sl = slice(start, min(start + chunk, len(h)))
        hs = h[sl][:, None, None]
        om, c = _features(motion, t_mid[sl])
        C, K, f = eqs.coefficients(om, c)
        # steps with the same motion state and step (constant-rate or resting stretches) share one solve
        key = np.concatenate([hs[:, :, 0], om, c], axis=1)
        _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
        u = first
        hu = hs[u]
        S = (1 - am) * M + (1 - af) * gamma * hu * C[u] + (1 - af) * beta * hu**2 * K[u]
        P = np.concatenate(
            [K[u], C[u] + (1 - af) * hu * K[u], am * M + (1 - af) * hu * (1 - gamma) * C[u] + (1 - af) * hu**2 * (0.5 - beta) * K[u]],
            axis=2,
        )
        Q = (np.linalg.inv(S) @ P)[inverse.ravel()]
        g = np.linalg.solve(S, f[u][:, :, None])[inverse.ravel(), :, 0]
        # z_{n+1} = T z_n + b, T = [[I, hI, h^2(1/2-beta)I], [0, I, h(1-gamma)I], [0, 0, 0]] - [h^2 beta; h gamma; 1] Q
        T = np.empty((len(hs), 3 * n, 3 * n))
        np.multiply(-beta * hs**2, Q, out=T[:, :n])
        np.multiply(-gamma * hs, Q, out=T[:, n : 2 * n])
        np.negative(Q, out=T[:, 2 * n :])
        diag = np.arange(n)
        T[:, diag, diag] += 1.0
        T[:, diag, n + diag] += hs[:, :, 0]
        T[:, diag, 2 * n + diag] += (0.5 - beta) * hs[:, :, 0] ** 2
        T[:, n + diag, n + diag] += 1.0
        T[:, n + diag, 2 * n + diag] += (1 - gamma) * hs[:, :, 0]
        b = np.concatenate([beta * hs[:, :, 0] ** 2 * g, gamma * hs[:, :, 0] * g, g], axis=1)
        for k in range(len(hs)):
            z = T[k] @ z + b[k]
            out[start + k + 1] = z
        if not np.all(np.isfinite(out[sl.stop])):
            bad = start + int(np.argmax(~np.all(np.isfinite(out[start + 1 : sl.stop + 1]), axis=1)))
            return out[: bad + 1, :n], out[: bad + 1, n : 2 * n], bad, f"non-finite state after t = {grid[bad]:.6g} s"
    return out[:, :n], out[:, n : 2 * n], len(h), ""


def _interpolate(grid, d, v, t_out):
    keep = t_out <= grid[len(d) - 1] + 1e-12
    if len(d) < 2:
        return t_out[:1], d[:1], v[:1]
    spline = CubicHermiteSpline(grid[: len(d)], d, v, axis=0)
    t = t_out[keep]
    return t, spline(t), spline(t, 1)


def generalized_alpha(eqs: MotionEquations, motion: PrescribedMotion, t_out: np.ndarray, d0, v0, settings: Settings) -> Solution:
    """Generalized-alpha with step doubling (or a fixed step); output by cubic Hermite interpolation."""
    t_end = float(t_out[-1])
    observe = settings.observe or (lambda d: d)
    evaluations = 0
    h = settings.step or min(settings.initial_step, t_end)
    previous = None
    for halving in range(settings.max_halvings + 1):
        grid = step_grid(t_end, h, motion.breakpoints)
        d, v, steps, message = _alpha_run(eqs, motion, grid, d0, v0, settings.rho_inf)
        evaluations += steps + 1
        t, di, vi = _interpolate(grid, d, v, t_out)
        if message:
            return Solution(t, di, vi, -1, f"generalized_alpha with step {h:.4g} s: {message}", steps, evaluations, h)
        if settings.step:
            return Solution(t, di, vi, 0, "fixed step", steps, evaluations, h)
        y = observe(di)
        if previous is not None:
            tol = settings.rtol * np.abs(y).max(axis=0) + settings.atol
            # The change from h to h/2 bounds the error of the h/2 solution when the error falls at
            # least as fast as h (it is 3 times the error for an asymptotic h^2): conservative.
            err = float((np.abs(y - previous).max(axis=0) / tol).max())
            if err <= 1.0:
                return Solution(t, di, vi, 0, "converged by step doubling", steps, evaluations, h, err)
        previous = y
        h = h / 2.0
    return Solution(
        t, di, vi, -1, f"step doubling did not reach the tolerance (estimate {err:.3g} x tol at step {2 * h:.4g} s)",
        steps, evaluations, 2 * h, err,
    )


def _scipy_method(name: str):
    def method(eqs: MotionEquations, motion: PrescribedMotion, t_out: np.ndarray, d0, v0, settings: Settings) -> Solution:
        n = eqs.size
        Minv = np.linalg.inv(eqs.mass)

        def parts(t):
            om, c = _features(motion, np.array([t]))
            C, K, f = eqs.coefficients(om, c)
            return Minv @ C[0], Minv @ K[0], Minv @ f[0]

        def rhs(t, y):
            C, K, f = parts(t)
            return np.concatenate([y[n:], f - C @ y[n:] - K @ y[:n]])

        def jac(t, y):
            C, K, _ = parts(t)
            return np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])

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
        steps = len(res.t)
        return Solution(res.t[: len(y)], y[:, :n], y[:, n:], status, message, steps, res.nfev)

    method.__name__ = name
    method.__doc__ = f"SciPy solve_ivp method {name} on the first-order form (rtol, atol from settings)."
    return method


METHODS = {"generalized_alpha": generalized_alpha}
METHODS.update({name: _scipy_method(name) for name in ("Radau", "BDF", "LSODA", "RK45", "DOP853")})
