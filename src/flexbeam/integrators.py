"""Time integrators for the deformation equations in prescribed motion (docs/derivation.md sections 7, 10.3, 13):

    M z + C(t) v + K(t) d + f_tb(d) + f_nsd(d) + G(d)^T lam = f(t),   Phi(d) = 0,

z = d'', v = d' (coordinates in m or rad, per unit of the modal functions), with the torsion-bending
force f_tb, the NSD axial force f_nsd and the nonlinear constraints Phi of a held tip (multipliers
lam, N) where the model has them. A registry of methods (`METHODS`) with one contract:

    method(eqs, motion, t_out, d0, v0, settings, coupling) -> Solution

* "generalized_alpha" (default, implicit, fixed step; the only one with nonlinear constraints or the
  NSD strain): Arnold-Bruls generalized-alpha, the equations at t_{n+1}. The motion of all steps is
  sampled at once, and one compiled loop (`_prescribed_kernel.Stepper`) forms, factors and solves
  each step: one solve per step without nonlinear terms (the factorisation shared by the steps of
  one step size and motion state), a chord Newton iteration on (z, lam) with them, stopped at
  max |change of z| <= PRESCRIBED_TOL max |z|. The step is chosen by step doubling until the
  estimated error of the observed outputs is within rtol * peak + atol (or fixed by `step`); the
  estimate is the change of the outputs between the last two step sizes.
* "Radau", "BDF", "LSODA" (implicit) and "RK45", "DOP853" (explicit): SciPy's solve_ivp on the
  first-order form, with the analytic Jacobian for the implicit ones (the torsion-bending coupling
  included; not the nonlinear constraints or the NSD strain).

Failure is data: `Solution.status` is 0 on success and -1 when the integration stopped early;
the rows computed before the failure are kept and `message` says where and why.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ._prescribed_kernel import Stepper
from .constraints import NonlinearConstraints
from .equations import MotionEquations
from .motion import PrescribedMotion
from .nonlinear_strain import NonlinearStrain
from .torsion_bending import TorsionBending


@dataclass
class Solution:
    """Integrated coordinates at the output times.

    t: (nt,) s; d, v: (nt, n) coordinates and their rates; status 0 = success, -1 = stopped early;
    steps: steps of the final run (None for SciPy's methods, which do not report it);
    rhs_evaluations: evaluations of C, K, f (all runs);
    step: fixed step used (s) or None; error_estimate: max estimated error / tolerance or None;
    attitude: (nt, 3, 3) base attitude (columns a1, a2, a3 in N) for a free base, else None.
    """

    t: np.ndarray
    d: np.ndarray
    v: np.ndarray
    status: int
    message: str
    steps: int | None
    rhs_evaluations: int
    step: float | None = None
    error_estimate: float | None = None
    attitude: np.ndarray | None = None


@dataclass(frozen=True)
class Settings:
    """Numerical settings (see docs/scenarios.md).

    rtol: relative tolerance (fraction of the peak of each observed output);
    atol: absolute tolerance of the observed outputs (m: `simulate` observes the tip displacements
        and the tip twist times the section's polar radius of gyration); the SciPy methods take
        rtol and atol as solve_ivp does (local error of each coordinate and rate);
    step: fixed step of generalized_alpha (s), None = chosen by step doubling;
    rho_inf: spectral radius at infinity of generalized_alpha (0 <= rho_inf <= 1);
    initial_step: first step tried by step doubling (s); None = chosen by `simulate` from the model;
    observe: maps coordinates (nt, n) to the observed outputs (nt, k) used for error control;
    confirm: accept only after two successive estimates within the tolerance (set for nonlinear
        problems, whose frequencies grow with the amplitude: two too-long steps can damp the same
        oscillation out and agree).
    """

    rtol: float = 1e-2
    atol: float = 1e-6
    step: float | None = None
    rho_inf: float = 0.8
    initial_step: float | None = None
    max_halvings: int = 8
    observe: Callable[[np.ndarray], np.ndarray] | None = None
    confirm: bool = False


def step_grid(t_end: float, h: float, breakpoints: tuple[float, ...], refine: int = 1) -> np.ndarray:
    """Times 0 = t_0 < ... < t_N = t_end with steps <= h / refine that fall on every breakpoint inside.

    Each segment between breakpoints gets refine * ceil(length / h) equal steps, so the grid of
    refine = 2 contains the grid of refine = 1 (its even nodes).
    """
    edges = [0.0] + [b for b in breakpoints if 0.0 < b < t_end] + [t_end]
    pieces = []
    for a, b in zip(edges[:-1], edges[1:]):
        n = refine * max(1, int(np.ceil((b - a) / h - 1e-9)))
        pieces.append(np.linspace(a, b, n + 1)[:-1])
    return np.concatenate(pieces + [[t_end]])


def _alpha_parameters(rho_inf: float):
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    return am, af, gamma, beta


PRESCRIBED_TOL = 1e-10  # the chord iteration's stopping rule: max |change of z| <= tol max |z| (Stepper)
PRESCRIBED_MAX = 30


def prescribed_stepper(eqs: MotionEquations, rho_inf: float, constraint: NonlinearConstraints | None = None,
                       strain: NonlinearStrain | None = None, coupling: TorsionBending | None = None,
                       baumgarte: tuple[float, float] | None = None) -> Stepper:
    """The compiled Arnold-Bruls step loop (`_prescribed_kernel.Stepper`) of these equations and terms,
    all in the integration coordinates; baumgarte: (alpha, beta) in 1/s for Baumgarte's constraint
    row, None for the index-3 row."""
    n = eqs.size
    c, P = (np.zeros((0, n)), np.zeros((0, n, n))) if constraint is None else (constraint.c, constraint.P)
    nsd = (np.zeros((0, n)),) * 3 + (np.zeros(0),) if strain is None else (strain.A1, strain.D2, strain.D3, strain.wEA)
    tb = ((np.zeros((0, 0, 0)),) + (np.zeros((0, 0)),) * 4 if coupling is None
          else (coupling.W, coupling.Q, coupling.At, coupling.Ab, coupling.Ac))
    return Stepper(eqs.mass, eqs.damping0, eqs.damping, eqs.stiffness0, eqs.stiffness, eqs.forcing, c, P, *nsd, *tb,
                   *_alpha_parameters(rho_inf), baumgarte, PRESCRIBED_TOL, PRESCRIBED_MAX)


def step_motion(motion: PrescribedMotion, grid: np.ndarray) -> dict:
    """The motion arguments of `Stepper.march` for the steps of the grid (s): h (N,); omega (N, 3),
    feat (N, nf) at every step's end t_{n+1}, sampled at once (left limits where a law has a
    breakpoint); restart (N,): the row of omega_r, feat_r (the right limits) for a step from an
    interior breakpoint, -1 elsewhere. Slices of h, omega, feat and restart march parts of the grid."""
    jumps = np.isin(grid, motion.breakpoints)
    omega, feat = motion.features(np.where(jumps, np.nextafter(grid, -np.inf), grid)[1:])
    nodes = np.flatnonzero(jumps[1:-1]) + 1
    restart = np.full(len(grid) - 1, -1, dtype=np.int_)
    restart[nodes] = np.arange(len(nodes))
    omega_r, feat_r = motion.features(grid[nodes]) if len(nodes) else (np.zeros((0, 3)), np.zeros((0, feat.shape[1])))
    c = np.ascontiguousarray
    return dict(h=np.diff(grid), omega=c(omega), feat=c(feat), restart=restart, omega_r=c(omega_r), feat_r=c(feat_r))


def initial_state(stepper: Stepper, motion: PrescribedMotion, t0: float, d0, v0) -> np.ndarray:
    """The state (d, v, a, z, lam) of `Stepper.march` at t0 (s) from d0, v0: z and lam from the
    equations at t0 (right limits), a = z."""
    d0, v0 = np.ascontiguousarray(d0, float), np.ascontiguousarray(v0, float)
    omega0, feat0 = motion.features(np.array([t0]))
    z0, lam0 = stepper.accelerations(*map(np.ascontiguousarray, (omega0[0], feat0[0])), d0, v0)
    return np.concatenate([d0, v0, z0, z0, lam0])


def _prescribed_run(stepper: Stepper, motion: PrescribedMotion, grid: np.ndarray, d0, v0):
    """Fixed-grid run of the compiled loop from the state (d0, v0) at grid[0]; returns (d, v, steps done,
    message, multipliers at the nodes). At a breakpoint inside the grid the run restarts from the
    right-limit equations."""
    n, m = stepper.n, stepper.m
    stepper.reset()
    state = initial_state(stepper, motion, grid[0], d0, v0)
    d, v, lam = np.empty((len(grid), n)), np.empty((len(grid), n)), np.empty((len(grid), m))
    done, code = stepper.march(**step_motion(motion, grid), state=state, d_out=d, v_out=v, lam_out=lam)
    if code:
        why = "non-finite state after" if code == 1 else "Newton iteration did not converge in the step from"
        return d[: done + 1], v[: done + 1], done, f"{why} t = {grid[done]:.6g} s", lam[: done + 1]
    return d, v, done, "", lam


def _interpolate(grid, d, v, t_out):
    """d and v at the output times by cubic Hermite interpolation of (d, v) at the grid nodes.

    Written out rather than taken from scipy.interpolate, whose import alone costs 0.4 s of the
    start-up of every run. Interpolation error O(h^4) in d, O(h^3) in v.
    """
    last = len(d) - 1
    t = t_out[t_out <= grid[last] + 1e-12]
    if last < 1:
        return t_out[:1], d[:1], v[:1]
    i = np.clip(np.searchsorted(grid[: last + 1], t, side="right") - 1, 0, last - 1)
    h = (grid[i + 1] - grid[i])[:, None]
    s = (t - grid[i])[:, None] / h
    d0, d1, v0, v1 = d[i], d[i + 1], v[i] * h, v[i + 1] * h
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    value = h00 * d0 + h10 * v0 + h01 * d1 + h11 * v1
    slope = ((6 * s**2 - 6 * s) * (d0 - d1) + (3 * s**2 - 4 * s + 1) * v0 + (3 * s**2 - 2 * s) * v1) / h
    return t, value, slope


def step_doubling(run: Callable, t_out: np.ndarray, breakpoints, settings: Settings,
                  finish: Callable | None = None) -> Solution:
    """Run on grids of step h0, h0/2, ... until the observed outputs change by less than the tolerance.

    run(grid) -> (d, v, steps, message, nodes): a fixed-step run on the grid (message non-empty when
    it stopped early, d and v then hold the nodes reached); finish(grid, d, v, nodes, status, message,
    steps, evaluations, h, err) -> Solution (default: d and v at t_out by `_interpolate`). Step doubling compares the observed outputs of
    successive runs at the nodes of the coarser grid, which the finer grid contains. A run that
    stops early is retried with the next smaller step while that gets further (by 1 % of t_end);
    otherwise its failure is reported.
    """
    if finish is None:
        def finish(grid, d, v, nodes, status, message, steps, evaluations, h, err):
            return Solution(*_interpolate(grid, d, v, t_out), status, message, steps, evaluations, h, err)

    t_end = float(t_out[-1])
    observe = settings.observe or (lambda d: d)
    h0 = settings.step or min(settings.initial_step or t_end / 100.0, t_end)
    evaluations, previous, err, stopped = 0, None, None, -np.inf
    for halving in range(settings.max_halvings + 1 if settings.step is None else 1):
        grid = step_grid(t_end, h0, breakpoints, refine=2**halving)
        d, v, steps, message, nodes = run(grid)
        evaluations += steps + 1
        h = h0 / 2**halving
        if message:
            reached = grid[len(d) - 1]
            # a step too long for the Newton iteration or for stability stops early: refine and retry,
            # unless the finer step got no further (then the response itself diverges)
            if settings.step is None and halving < settings.max_halvings and reached > stopped + 0.01 * t_end:
                previous, stopped = None, reached
                continue
            return finish(grid, d, v, nodes, -1, f"generalized_alpha with step {h:.4g} s: {message}", steps, evaluations, h, err)
        if settings.step:
            return finish(grid, d, v, nodes, 0, "fixed step", steps, evaluations, h, None)
        y = observe(d)
        if previous is not None:
            tol = settings.rtol * np.abs(y).max(axis=0) + settings.atol
            # The change from h to h/2 bounds the error of the h/2 solution when the error falls at
            # least as fast as h (it is 3 times the error for an asymptotic h^2): conservative.
            last_err, err = err, float((np.abs(y[::2] - previous).max(axis=0) / tol).max())
            if err <= 1.0 and (not settings.confirm or (last_err is not None and last_err <= 1.0)):
                return finish(grid, d, v, nodes, 0, "converged by step doubling", steps, evaluations, h, err)
        previous = y
    return finish(grid, d, v, nodes, -1, f"step doubling did not reach the tolerance (estimate {err:.3g} x tol at step {h:.4g} s)",
                  steps, evaluations, h, err)


def generalized_alpha(eqs: MotionEquations, motion: PrescribedMotion, t_out: np.ndarray, d0, v0, settings: Settings,
                      coupling: TorsionBending | None = None, constraint: NonlinearConstraints | None = None,
                      strain: NonlinearStrain | None = None, baumgarte: tuple[float, float] | None = None) -> Solution:
    """Arnold-Bruls generalized-alpha (the compiled `_prescribed_kernel.Stepper`) with step doubling or
    a fixed step; output by cubic Hermite interpolation.

    eqs: the deformation equations; d0, v0 (n,): the state at t = 0 (m, m/s per coordinate); the
    terms (torsion-bending coupling, nonlinear constraints, NSD strain; baumgarte: (alpha, beta) in 1/s
    for Baumgarte's constraint row, else the index-3 row) in the same coordinates, None when absent.
    """
    stepper = prescribed_stepper(eqs, settings.rho_inf, constraint, strain, coupling, baumgarte)

    def run(grid):
        return _prescribed_run(stepper, motion, grid, d0, v0)

    return step_doubling(run, t_out, motion.breakpoints, settings)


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
