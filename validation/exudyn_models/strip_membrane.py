"""Membrane-dominated strip (validation.md V2), planar, Exudyn ObjectANCFCable2D (geometrically nonlinear).

Independent reference for flexbeam (flexbeam is not used). A thin steel strip (L = 1 m, 1 mm x 20 mm,
E = 2e11 Pa, 7850 kg/m^3: rho A = 0.157 kg/m, EA = 4e6 N, EI = 1/3 N m^2) is clamped at BOTH ends to a
rigid base that translates along its axis a2 (normal to the strip, in the plane of bending) with the
smooth-ramp law y(t) = (D/T)[t - (T/2 pi) sin(2 pi t/T)] for t < T, D after (D = 0.8 m, T = 0.5 s;
channel3d_common.smooth_ramp). No gravity; simulate 2 s.

Model: the base is a rigid 2D node (x, y, phi) whose coordinates are prescribed by coordinate
constraints (x = 0, phi = 0, y = y(t) through a user-function offset), as in spinup_planar.py. The
cable (geometrically nonlinear Euler-Bernoulli ANCF: axial strain and curvature) is generated from
(0, 0) to (L, 0) and clamped to the base at both ends with the same GenericJoint as in
spinup_planar.py (in-plane x, y and rotation about z locked): at x = 0 to the base node, at x = L to
a MarkerBodyRigid on the base at local (L, 0). So at each end u1 = u2 = 0 and the slope direction is
held (u2' = 0); the length of the ANCF slope (the axial strain at the clamps) stays free. Because
u1(L) = 0 is held, the deflection stretches the strip and its membrane tension carries much of the
inertial load.

Usage (from /work/main):
  python validation/exudyn_models/strip_membrane.py --out strip_membrane.csv   # reference (defaults)
  options: --nel elements (multiple of 4), --h step s, --rho spectral radius, --tend s,
           --abstol, --reltol, --reduced (reduced-order axial integration), --npy file
  python validation/exudyn_models/strip_membrane.py --compare a.npy b.npy ... ref.npy   # % of peak
CSV: header t,mid_u1,mid_u2,quarter_u1,quarter_u2 at t = 0, 0.005, ..., 2 s (401 rows), %.9e.
mid_* and quarter_*: components along a1 (along the strip) and a2 of the displacement of the beam
axis point x = L/2 and x = L/4 relative to its undeformed position in the (translating) base frame,
i.e. (x - X, y - y_base(t)). These points are nodes of the mesh.

RESULTS: filled in below after the convergence study (see also validation/README.md).
"""
import argparse, os, sys, time
import numpy as np
import warnings
warnings.filterwarnings('ignore', category=DeprecationWarning)
import exudyn as exu
from exudyn.itemInterface import *
from exudyn.beams import GenerateStraightLineANCFCable2D

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reference_io import compare, summary  # noqa: E402
from channel3d_common import smooth_ramp  # noqa: E402  (the same smooth-ramp law)

HERE = os.path.dirname(os.path.abspath(__file__))
REFDIR = os.path.normpath(os.path.join(HERE, '..', 'reference'))

L, THICK, WIDTH, E, DENS = 1.0, 1e-3, 20e-3, 2.0e11, 7850.0
AREA, INERTIA = THICK * WIDTH, WIDTH * THICK**3 / 12.0
RHOA, EA, EI = DENS * AREA, E * AREA, E * INERTIA
D, T_RAMP, T_END, DT_OUT = 0.8, 0.5, 2.0, 0.005
A_MAX = 2 * np.pi * D / T_RAMP**2
W_BENDING = RHOA * A_MAX * L**4 / (384.0 * EI)  # static clamped-clamped midspan deflection, bending only
NEL_REF, H_REF = 192, 6.25e-6  # reference discretisation (see the convergence record above)
NAMES = ['mid_u1', 'mid_u2', 'quarter_u1', 'quarter_u2']


def base_y(t):
    return smooth_ramp(t, D, T_RAMP)


def run(nel=NEL_REF, h=H_REF, rho=0.9, tEnd=T_END, absTol=5e-6, relTol=1e-8, reduced=False, verbose=False):
    assert nel % 4 == 0, 'nel must be a multiple of 4 (x = L/4 and L/2 are nodes)'
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()

    # prescribed rigid base node (x, y, phi): x = 0, phi = 0, y = y(t)
    nBase = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0, 0, 0], initialVelocities=[0, 0, 0]))
    oBase = mbs.AddObject(ObjectRigidBody2D(nodeNumber=nBase, mass=1.0, inertia=1.0))
    nGround = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
    mGroundC = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nGround, coordinate=0))

    def uf_y(mbs, t, itemNumber, lOffset):
        return base_y(t)

    for k in range(3):
        mC = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nBase, coordinate=k))
        if k == 1:
            mbs.AddObject(CoordinateConstraint(markerNumbers=[mGroundC, mC], offsetUserFunction=uf_y))
        else:
            mbs.AddObject(CoordinateConstraint(markerNumbers=[mGroundC, mC], offset=0.))

    cable = ObjectANCFCable2D(massPerLength=RHOA, bendingStiffness=EI, axialStiffness=EA,
                              useReducedOrderIntegration=int(reduced))
    [cNodes, cObjects, _, _, _] = GenerateStraightLineANCFCable2D(
        mbs, [0, 0, 0], [L, 0, 0], nel, cable, fixedConstraintsNode0=[0, 0, 0, 0])

    # clamp both ends to the base (x, y and rotation about z locked; slope length free)
    le = L / nel
    mBase0 = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nBase))
    mBaseL = mbs.AddMarker(MarkerBodyRigid(bodyNumber=oBase, localPosition=[L, 0, 0]))
    mRoot = mbs.AddMarker(MarkerBodyRigid(bodyNumber=cObjects[0], localPosition=[0, 0, 0]))
    mEnd = mbs.AddMarker(MarkerBodyRigid(bodyNumber=cObjects[-1], localPosition=[le, 0, 0]))
    mbs.AddObject(GenericJoint(markerNumbers=[mBase0, mRoot], constrainedAxes=[1, 1, 0, 0, 0, 1]))
    mbs.AddObject(GenericJoint(markerNumbers=[mBaseL, mEnd], constrainedAxes=[1, 1, 0, 0, 0, 1]))

    OV = exu.OutputVariableType
    iq, im = nel // 4, nel // 2
    sQ = mbs.AddSensor(SensorNode(nodeNumber=cNodes[iq], storeInternal=True, outputVariableType=OV.Position))
    sM = mbs.AddSensor(SensorNode(nodeNumber=cNodes[im], storeInternal=True, outputVariableType=OV.Position))
    sBase = mbs.AddSensor(SensorNode(nodeNumber=nBase, storeInternal=True, outputVariableType=OV.Coordinates))
    mbs.Assemble()

    ss = exu.SimulationSettings()
    ss.timeIntegration.numberOfSteps = int(round(tEnd / h))
    ss.timeIntegration.endTime = tEnd
    ss.timeIntegration.generalizedAlpha.spectralRadius = rho
    ss.timeIntegration.newton.useModifiedNewton = False
    ss.timeIntegration.verboseMode = int(verbose)
    ss.timeIntegration.adaptiveStep = False  # fail loudly instead of silently shrinking the step
    ss.timeIntegration.newton.relativeTolerance = relTol
    ss.timeIntegration.newton.absoluteTolerance = absTol
    ss.linearSolverType = exu.LinearSolverType.EigenSparse
    ss.solution.sensors.writePeriod = DT_OUT
    ss.solution.file.write = False
    ss.solution.sensors.active = True
    ss.show.statistics = False

    t0 = time.time()
    ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    wall = time.time() - t0
    Q = mbs.GetSensorStoredData(sQ)
    M = mbs.GetSensorStoredData(sM)
    B = mbs.GetSensorStoredData(sBase)
    t = M[:, 0]
    yb = np.array([base_y(ti) for ti in t])
    data = np.column_stack([t, M[:, 1] - 0.5 * L, M[:, 2] - yb, Q[:, 1] - 0.25 * L, Q[:, 2] - yb])
    err_base = max(np.max(np.abs(B[:, 2] - yb)), np.max(np.abs(B[:, 1])), np.max(np.abs(B[:, 3])))
    # keep one row per output time (sensors may write t = 0 and t_end twice)
    tgrid = np.round(data[:, 0] / DT_OUT).astype(int)
    _, idx = np.unique(tgrid, return_index=True)
    return data[idx], wall, err_base, ok


def write_csv(data, name):
    os.makedirs(REFDIR, exist_ok=True)
    path = os.path.join(REFDIR, name)
    np.savetxt(path, data, delimiter=',', fmt='%.9e', header='t,' + ','.join(NAMES), comments='')
    return path


if __name__ == '__main__':
    ap = argparse.ArgumentParser()
    ap.add_argument('--nel', type=int, default=NEL_REF)
    ap.add_argument('--h', type=float, default=H_REF)
    ap.add_argument('--rho', type=float, default=0.9)
    ap.add_argument('--tend', type=float, default=T_END)
    ap.add_argument('--abstol', type=float, default=5e-6)
    ap.add_argument('--reltol', type=float, default=1e-8)
    ap.add_argument('--reduced', action='store_true', help='reduced-order integration of the axial strain')
    ap.add_argument('--verbose', action='store_true')
    ap.add_argument('--out', default='')
    ap.add_argument('--npy', default='')
    ap.add_argument('--compare', nargs='+')
    a = ap.parse_args()
    if a.compare:
        compare(a.compare, NAMES)
        sys.exit(0)
    data, wall, err_base, ok = run(a.nel, a.h, a.rho, a.tend, a.abstol, a.reltol, a.reduced, a.verbose)
    print('success', ok, 'wall %.1f s, nel %d, h %g, rho %g, abstol %g%s, base motion error %.2e'
          % (wall, a.nel, a.h, a.rho, a.abstol, ', reduced' if a.reduced else '', err_base))
    print(summary(data, NAMES, tdigits=3))
    print('static bending-only midspan deflection q L^4/(384 EI) = %.6e m (q = rho A a_max = %.6e N/m)'
          % (W_BENDING, RHOA * A_MAX))
    if a.out:
        print('wrote', write_csv(data, a.out))
    if a.npy:
        np.save(a.npy, data)
