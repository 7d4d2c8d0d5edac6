"""Compare saved runs (.npy from --npy, or reference .csv): max |difference| of each column vs the last file,
in % of that column's peak.
Usage: python validation/exudyn_models/compare_runs.py a.npy b.csv ... ref.npy"""
import sys
import numpy as np


def load(f):
    return np.loadtxt(f, delimiter=',', skiprows=1) if f.endswith('.csv') else np.load(f)


files = sys.argv[1:]
ref = load(files[-1])
names = ['tip_u1', 'tip_u2', 'tip_u3', 'tip_theta1']
print('reference', files[-1], 'peaks', ' '.join('%s %.6e' % (n, np.max(np.abs(ref[:, k + 1]))) for k, n in enumerate(names)))
for f in files[:-1]:
    d = load(f)
    n = min(len(d), len(ref))
    out = []
    for k, nm in enumerate(names):
        pk = np.max(np.abs(ref[:n, k + 1]))
        out.append('%s %.3e%%' % (nm, 100 * np.max(np.abs(d[:n, k + 1] - ref[:n, k + 1])) / pk if pk > 0 else 0))
    print('%-28s %s' % (f, '  '.join(out)))
