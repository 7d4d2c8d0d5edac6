"""Shared by the reference scripts: reading saved runs, peak summaries, comparisons in % of peak."""
import numpy as np

TIP_NAMES = ['tip_u1', 'tip_u2', 'tip_u3', 'tip_theta1']


def load(f):
    """A saved run: reference .csv (one header line) or .npy from --npy; column 0 is t."""
    return np.loadtxt(f, delimiter=',', skiprows=1) if f.endswith('.csv') else np.load(f)


def summary(data, names=TIP_NAMES, tdigits=2):
    """max |.| of each column with its time and value, and the extremes (times with tdigits decimals)."""
    out = []
    for k, n in enumerate(names):
        col = data[:, k + 1]
        i = int(np.argmax(np.abs(col)))
        j, m = int(np.argmax(col)), int(np.argmin(col))
        fmt = '%s: max|.|=%.6e at t=%.Nf (value %.6e); max %.6e at t=%.Nf, min %.6e at t=%.Nf'.replace('N', str(tdigits))
        out.append(fmt
                   % (n, abs(col[i]), data[i, 0], col[i], col[j], data[j, 0], col[m], data[m, 0]))
    return '\n'.join(out)


def compare(files, names=TIP_NAMES):
    """Print the max |difference| of each column of every file against the last one, in % of its peak."""
    ref = load(files[-1])
    print('reference', files[-1], 'peaks', ' '.join('%s %.6e' % (n, np.max(np.abs(ref[:, k + 1])))
                                                    for k, n in enumerate(names)))
    for f in files[:-1]:
        d = load(f)
        n = min(len(d), len(ref))
        out = []
        for k, nm in enumerate(names):
            pk = np.max(np.abs(ref[:n, k + 1]))
            out.append('%s %.3e%%' % (nm, 100 * np.max(np.abs(d[:n, k + 1] - ref[:n, k + 1])) / pk if pk > 0 else 0))
        print('%-32s %s' % (f, '  '.join(out)))
