"""Reference spinup_os10.csv: planar spin-up beam, Os = 10.0 rad/s, EA = 2.8e7 N (see spinup_planar.py, README.md)."""
import os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import spinup_planar as sp

NEL, H, RHO = 16, 5e-4, 0.9   # converged settings (see ../README.md)

if __name__ == '__main__':
    data, wall, err_hub, ok = sp.run(Os=10.0, EA=2.8e7, nel=NEL, h=H, rho=RHO)
    print('success', ok, 'wall %.1f s' % wall)
    print(sp.summary(data))
    print('wrote', sp.write_csv(data, 'spinup_os10.csv'))
