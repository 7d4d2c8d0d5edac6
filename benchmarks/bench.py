"""Speed and accuracy of the built-in scenarios at their default settings.

Prints, for each built-in scenario: model build time, integration wall time (best of several
repeats), steps and right-hand-side evaluations at the default tolerance; the same for a run with
a 100 times tighter tolerance and the default's deviation from it in % of peak of each tip output;
a run with twice the tolerance (to show the speed at about 1 % accuracy); a run with twice the
modes of every family (the modal convergence of the scenario's choice); and, as a baseline
measured in the same run, SciPy's Radau at the default tolerance. Last, the wall time of the
whole `flexbeam run spinup` process, start-up included.

    python benchmarks/bench.py [--repeats 7]
"""
from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the CLI does

import argparse  # noqa: E402
import platform  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import replace  # noqa: E402

import numpy as np  # noqa: E402

from flexbeam import simulate  # noqa: E402
from flexbeam.scenario import builtin_names, load, parse  # noqa: E402

OUTPUTS = ("tip_u1", "tip_u2", "tip_u3", "tip_theta1")


def best_of(repeats, fn):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return min(times), result


def deviation(result, reference):
    """Max |result - reference| over the history, in % of the reference's peak, per tip output."""
    peak = np.abs(reference.tip).max(axis=0)
    got = np.stack([np.interp(reference.t, result.t, result.tip[:, i]) for i in range(4)], axis=1)
    dev = np.abs(got - reference.tip).max(axis=0) / np.where(peak > 1e-9, peak, np.inf) * 100
    return " ".join(f"{name[4:]}={d:.3f}%" for name, d in zip(OUTPUTS, dev) if np.isfinite(d) and peak[OUTPUTS.index(name)] > 1e-9)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    for name in builtin_names():
        raw, label = load(name)
        build_time, sc = best_of(3, lambda: parse(raw, label))
        run = lambda settings, method="generalized_alpha": simulate(sc.model, sc.t_end, sc.output_step, method, settings)  # noqa: E731
        wall, default = best_of(args.repeats, lambda: run(sc.settings))
        tight_settings = replace(sc.settings, rtol=sc.settings.rtol / 100)
        tight_wall, tight = best_of(1, lambda: run(tight_settings))
        loose_settings = replace(sc.settings, rtol=sc.settings.rtol * 2)
        loose_wall, loose = best_of(args.repeats, lambda: run(loose_settings))
        doubled = dict(raw, modes={k: 2 * v for k, v in sc.understood["modes"].items()})
        fine_modes = parse(doubled, label)
        modes_ref = simulate(fine_modes.model, sc.t_end, sc.output_step, "generalized_alpha", tight_settings)
        radau_wall, radau = best_of(1, lambda: run(sc.settings, "Radau"))
        print(f"\n{name} ({sc.t_end:g} s simulated, {default.stats['integrated_coordinates']} coordinates integrated "
              f"of {default.stats['coordinates']}), model build {build_time * 1e3:.1f} ms")
        print(f"  default  rtol={sc.settings.rtol:g}: {wall * 1e3:8.2f} ms, {default.stats['steps']} steps, "
              f"{default.stats['rhs_evaluations']} rhs evaluations, step {default.stats['step']:.4g} s, {default.status}")
        print(f"  tight    rtol={tight_settings.rtol:g}: {tight_wall * 1e3:8.2f} ms, {tight.stats['steps']} steps, "
              f"{tight.stats['rhs_evaluations']} rhs evaluations")
        print(f"  default vs tight: {deviation(default, tight)}")
        print(f"  loose    rtol={loose_settings.rtol:g}: {loose_wall * 1e3:8.2f} ms, {loose.stats['steps']} steps; "
              f"vs tight: {deviation(loose, tight)}")
        print(f"  modes {sc.understood['modes']} vs twice as many (tight runs): {deviation(tight, modes_ref)}")
        print(f"  baseline SciPy Radau rtol={sc.settings.rtol:g}: {radau_wall * 1e3:8.2f} ms, {radau.stats['rhs_evaluations']} rhs "
              f"evaluations; vs tight: {deviation(radau, tight)}")
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "flexbeam", "run", "spinup", "--out", tmp]
        proc_time, _ = best_of(3, lambda: subprocess.run(cmd, check=True, capture_output=True))
    print(f"\nwhole process `flexbeam run spinup` (start-up, run, files): {proc_time * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
