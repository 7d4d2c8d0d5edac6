"""Command line: `flexbeam run SCENARIO --out DIR`, `flexbeam scenarios`."""
from __future__ import annotations

import os

# Small dense problems: one BLAS thread is faster, and leaves the other cores to parallel sweeps.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import click  # noqa: E402

from . import __version__  # noqa: E402
from .io import run_record, write_results  # noqa: E402
from .scenario import ScenarioError, builtin_description, builtin_names, load, parse  # noqa: E402
from .simulation import simulate  # noqa: E402


@click.group()
@click.version_option(__version__, prog_name="flexbeam")
def main():
    """flexbeam: flexible beams on a moving base, by the AIGC method."""


@main.command()
@click.argument("scenario")
@click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Output folder (default: results/<scenario name>).")
def run(scenario: str, out: Path | None):
    """Run SCENARIO (a built-in name or a TOML file) and write results.csv and run.json.

    Built-in scenarios: see `flexbeam scenarios`.
    """
    start = time.perf_counter()
    try:
        raw, label = load(scenario)
        sc = parse(raw, label)
    except ScenarioError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(2)
    out = out or Path("results") / Path(scenario).stem
    result = simulate(sc.model, sc.t_end, sc.output_step, sc.method, sc.settings)
    info = run_record(sc, result, __version__, time.perf_counter() - start)
    write_results(out, result, info)
    if not result.ok:
        click.echo(f"error: {result.status}; {len(result.t)} rows written to {out}", err=True)
        sys.exit(1)
    steps = result.stats["steps"]
    click.echo(f"{label}: {result.status}, {len(result.t)} rows in {out / 'results.csv'} "
               f"({'' if steps is None else f'{steps} steps, '}{info['wall_time'] * 1e3:.0f} ms)")


run.help += "\n\n\b\n" + "\n".join(f"  {n}: {builtin_description(n)}" for n in builtin_names())


@main.command()
def scenarios():
    """List the built-in scenarios."""
    for name in builtin_names():
        click.echo(f"{name:12s} {builtin_description(name)}")
