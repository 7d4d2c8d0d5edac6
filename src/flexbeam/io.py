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


def write_results(folder: Path, result: Result, run_info: dict) -> None:
    """Write folder/results.csv and folder/run.json."""
    folder.mkdir(parents=True, exist_ok=True)
    names, data = results_table(result)
    lines = [",".join(names)] + [",".join(f"{v:.10g}" for v in row) for row in data]
    _atomic_write(folder / "results.csv", "\n".join(lines) + "\n")
    _atomic_write(folder / "run.json", json.dumps(run_info, indent=2, default=float) + "\n")
