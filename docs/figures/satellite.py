"""Figure of the satellite (validation.md V4): base angular velocity, flexible beside rigid, and tip deflection.

Runs the built-in `satellite` scenario and plots omega3 and rigid_omega3 with the Exudyn reference
(validation/reference/satellite_rz.csv), as in the seed's figures 8 and 10 (matplotlib, a
dependency of flexbeam).

    python docs/figures/satellite.py            # writes docs/figures/satellite.png
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from flexbeam.frontend.scenario import load, parse  # noqa: E402
from flexbeam.simulation import simulate  # noqa: E402

HERE = Path(__file__).resolve().parent
REF = HERE.parents[1] / "validation" / "reference" / "satellite_rz.csv"


def main():
    sc = parse(*load("satellite"))
    r = simulate(sc.model, sc.t_end, sc.output_step, sc.method, sc.settings)
    ref = np.loadtxt(REF, delimiter=",", skiprows=1)
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a.plot(r.t, 1e3 * r.base["omega"][:, 2], label="flexbeam, flexible beam")
    a.plot(ref[:, 0], 1e3 * ref[:, 1], "k:", label="Exudyn ANCF (independent)")
    a.plot(r.t, 1e3 * r.base["rigid_omega"][:, 2], "--", label="rigid beam")
    a.set_ylabel("base angular velocity omega3 (1e-3 rad/s)")
    a.legend()
    b.plot(r.t, r.tip[:, 1], label="flexbeam")
    b.plot(ref[:, 0], ref[:, 4], "k:", label="Exudyn ANCF")
    b.set_ylabel("tip deflection u2 (m)")
    b.set_xlabel("t (s)")
    b.legend()
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.suptitle("Satellite: 0.1 N m torque on the base for 5 s (validation.md V4)")
    fig.tight_layout()
    fig.savefig(HERE / "satellite.png", dpi=110)


if __name__ == "__main__":
    main()
