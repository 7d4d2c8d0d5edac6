"""simulate(model, ...) -> Result: integrate a model and recover the modal coordinates."""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from .equations import motion_features
from .integrators import METHODS, Settings
from .model import Model


@dataclass
class Result:
    """A run's history and diagnostics.

    t: (nt,) s; q, q_dot: (nt, nu) modal coordinates and rates; tip: (nt, 4) tip u1, u2, u3 (m)
    and theta1 (rad); constraint_residual: (nt,) max-norm of A q; status: "completed" or a sentence
    saying where and why the run stopped; stats: solver statistics.
    """

    t: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    tip: np.ndarray
    constraint_residual: np.ndarray
    status: str
    stats: dict

    @property
    def ok(self) -> bool:
        return self.status == "completed"


def output_times(t_end: float, output_step: float) -> np.ndarray:
    """0, output_step, ..., t_end (t_end included even when not a multiple of the step)."""
    n = int(np.floor(t_end / output_step + 1e-9))
    t = output_step * np.arange(n + 1)
    return t if abs(t[-1] - t_end) <= 1e-9 * t_end else np.append(t, t_end)


def initial_step(model: Model, t_end: float) -> float:
    """First step tried by step doubling (s): 1/16 of the period of the lowest flexible mode, at most t_end/100."""
    w = model.frequencies
    w = w[w > 1e-9 * w.max()] if w.size else w
    period = 2 * np.pi / w[0] if len(w) else t_end
    return min(period / 16.0, t_end / 100.0)


def simulate(model: Model, t_end: float, output_step: float, method: str = "generalized_alpha",
             settings: Settings | None = None) -> Result:
    """Integrate the model from rest (q = q' = 0) over [0, t_end] s, output every output_step s."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    settings = settings or Settings()
    if settings.initial_step is None:
        settings = replace(settings, initial_step=initial_step(model, t_end))
    t_out = output_times(t_end, output_step)
    start = time.perf_counter()
    kin = model.motion.kinematics(np.linspace(0.0, t_end, 1025))  # samples of the motion for `excited`
    zero = np.zeros(model.equations.size)
    keep = model.equations.excited(kin.omega, motion_features(kin.omega, kin.omega_dot, kin.acc_O), zero)
    eqs, Z = model.equations.select(keep), model.transform[:, keep]
    if settings.observe is None:  # the twist is measured by the displacement it causes at the polar radius of gyration
        b = model.beam
        scale = np.array([1.0, 1.0, 1.0, np.sqrt((b.I2 + b.I3) / b.area + b.eccentricity[0] ** 2 + b.eccentricity[1] ** 2)])
        settings = replace(settings, observe=lambda eta: model.tip.deformation(eta @ Z.T) * scale)
    sol = METHODS[method](eqs, model.motion, t_out, zero[keep], zero[keep], settings)
    wall = time.perf_counter() - start
    q, q_dot = sol.d @ Z.T, sol.v @ Z.T
    tip = model.tip.deformation(q)
    status = "completed" if sol.status == 0 else f"stopped at t = {sol.t[-1]:.6g} s: {sol.message}"
    invalid = ~np.isfinite(tip).all(axis=1) | (np.linalg.norm(tip[:, :3], axis=1) > model.beam.length)
    if invalid.any():
        last = int(np.argmax(invalid))
        status = (f"stopped at t = {sol.t[max(last - 1, 0)]:.6g} s: the tip displacement exceeds the beam length at "
                  f"t = {sol.t[last]:.6g} s, far outside the small-deformation model (an unstable or divergent response)")
        sol.t, q, q_dot, tip = sol.t[:last], q[:last], q_dot[:last], tip[:last]
    stats = {
        "method": method,
        "message": sol.message,
        "steps": sol.steps,
        "rhs_evaluations": sol.rhs_evaluations,
        "step": sol.step,
        "error_estimate": sol.error_estimate,
        "coordinates": model.basis.size,
        "independent_coordinates": model.basis.size - len(model.constraints.names),
        "integrated_coordinates": len(keep),
        "wall_time_integration": wall,
    }
    return Result(sol.t, q, q_dot, tip, model.constraints.residual(q), status, stats)
