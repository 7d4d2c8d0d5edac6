"""Reference channel3d_e3.csv: channel3d with centroid offset e3 = 0.0185 m, rigid-segment chain model
(see channel3d_segments.py and ../README.md).
  python validation/exudyn_models/channel3d_e3.py         # -> validation/reference/channel3d_e3.csv
  python validation/exudyn_models/channel3d_e3.py --iso   # I3 = I2 -> validation/reference/channel3d_e3_iso.csv"""
import argparse, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import channel3d_segments as cs
from channel3d_common import summary, write_csv, add_section_args, I3_from_args, ref_name, I2

N, H = 160, 1e-3   # converged settings (see ../README.md); full Newton, absTol 3e-5, relTol 3e-7

if __name__ == '__main__':
    ap = argparse.ArgumentParser()
    add_section_args(ap)
    I3 = I3_from_args(ap.parse_args())
    print('I2 = %g, I3 = %g m^4' % (I2, I3))
    data, wall, ok = cs.run(N=N, e3=0.0185, h=H, fullNewton=True, abstol=3e-5, reltol=3e-7, I3=I3)
    print('success', ok, 'wall %.1f s' % wall)
    print(summary(data))
    p = os.path.join(cs.REFDIR, ref_name('channel3d_e3', I3))
    write_csv(data, p)
    print('wrote', p)
