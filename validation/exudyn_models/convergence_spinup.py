"""Convergence study for the planar spin-up references (elements, step, spectral radius, Newton tol).
Usage: python validation/exudyn_models/convergence_spinup.py --Os 4 [--EA 2.8e7]
Prints the max difference of each output column relative to the finest run, in % of its peak."""
import argparse, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np
import spinup_planar as sp

ap = argparse.ArgumentParser()
ap.add_argument('--Os', type=float, default=4.0)
ap.add_argument('--EA', type=float, default=sp.EA0)
ap.add_argument('--ref', default='', help='run used as reference (default: last run)')
ap.add_argument('--runs', default='16:1e-3:0.9,32:1e-3:0.9,16:5e-4:0.9,32:2.5e-4:0.9,64:2.5e-4:0.9,32:2.5e-4:0.8')
a = ap.parse_args()
res = {}
for r in a.runs.split(','):
    nel, h, rho = r.split(':')
    try:
        d, wall, _, ok = sp.run(a.Os, a.EA, int(nel), float(h), float(rho))
    except Exception as e:
        print('%-18s FAILED: %s' % (r, e), flush=True)
        continue
    res[r] = (d, wall)
    print('%-18s ok=%s wall=%6.1f s  peaks u1 %.6e u2 %.6e' % (r, ok, wall, np.max(np.abs(d[:, 1])), np.max(np.abs(d[:, 2]))), flush=True)
keys = list(res)
fine = keys[-1] if a.ref == '' else a.ref
ref = res[fine][0]
print('differences relative to', fine, '(% of peak of each column)')
for k in keys:
    d = res[k][0]
    diffs = [100 * np.max(np.abs(d[:, c] - ref[:, c])) / np.max(np.abs(ref[:, c])) for c in (1, 2)]
    print('%-18s u1 %.3e %%  u2 %.3e %%' % (k, diffs[0], diffs[1]))
