"""Writers of a run's outputs: results.csv (history) and run.json (scenario, solver, status).

Each file is written to a temporary name in the output folder and renamed into place, so a file
that exists is complete.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .simulation import Result

RESULT_COLUMNS = ("t", "tip_u1", "tip_u2", "tip_u3", "tip_theta1", "constraint_residual")


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def results_table(result: Result) -> tuple[tuple[str, ...], np.ndarray]:
    """Column names and values (nt, ncol) of results.csv: t (s); tip_u1..3 (m); tip_theta1 (rad); residual."""
    data = np.column_stack([result.t, result.tip, result.constraint_residual])
    return RESULT_COLUMNS, data


def run_record(scenario, result: Result, version: str, wall_time: float) -> dict:
    """The content of run.json: the scenario as understood, status, solver statistics, diagnostics."""
    model, n = scenario.model, len(result.t)
    twist = model.second_order_twist(result.q)
    return {
        "flexbeam_version": version,
        "scenario_source": scenario.label,
        "scenario": scenario.understood,
        "status": result.status,
        "solver": result.stats,
        "diagnostics": {
            "max_constraint_residual": float(result.constraint_residual.max()) if n else None,
            "natural_frequencies_rad_s": [float(w) for w in model.frequencies[:6]],
            "max_tip_displacement_over_length": float(np.linalg.norm(result.tip[:, :3], axis=1).max() / model.beam.length) if n else None,
            "max_tip_theta1_rad": float(np.abs(result.tip[:, 3]).max()) if n else None,
            "neglected_second_order_twist_rad": float(np.abs(twist).max()) if twist is not None and n else None,
        },
        "wall_time": wall_time,
        "units": "SI: t s; tip_u1, tip_u2, tip_u3 m (base frame a1, a2, a3); tip_theta1 rad",
    }


def write_results(folder: Path, result: Result, run_info: dict) -> None:
    """Write folder/results.csv and folder/run.json."""
    folder.mkdir(parents=True, exist_ok=True)
    names, data = results_table(result)
    lines = [",".join(names)] + [",".join(f"{v:.10g}" for v in row) for row in data]
    _atomic_write(folder / "results.csv", "\n".join(lines) + "\n")
    _atomic_write(folder / "run.json", json.dumps(run_info, indent=2, default=float) + "\n")
