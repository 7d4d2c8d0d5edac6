"""Checks of the independent hub-beam FE reference (tests/hub_beam_fe.py) against closed forms.

Tolerances come from the measured mesh convergence (see hub_beam_fe's docstring): a bending mode
of wavenumber beta is off by ~7e-4 (beta h)^4 (allowed: 1e-3 (beta h)^4 + 1e-9), an axial or
torsion mode of wavenumber kappa by ~(kappa h)^2 / 24 (allowed: (kappa h)^2 / 12 + 1e-9).
Where the FE answer of linear bar elements is known exactly (uniform fixed-free and free-free
bars) it is checked to 1e-9.

Satellite (V4 data: L = 20 m, rho = 0.2 kg/m, EI = 5 N m^2, J33 = 130 kg m^2, m = 100 kg, A* = O),
closed form (hub determinant, see planar_hub), in-plane modes [rad/s]:
  rz free only:        0.0933659558, 0.2900950887, 0.7762879961  (beta L = 2.73300, 4.81743, 7.88055)
  x, y, rz free:       0.0934348350, 0.2910269897, 0.7772704244  (all six free: the same, twice)
  hub held:            0.0439501909, 0.2754311446, 0.7712151802  (cantilever; out-of-plane above)
FE, 40 elements: rz only 0.0933659562, 0.2900951266, 0.7762887956; x, y, rz 0.0934348355,
0.2910270278, 0.7772712249: relative errors 4.8e-9, 1.3e-7, 1.03e-6 (the mesh error of the
cantilever modes with about the same beta: the hub changes the mode, not the element error).
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from hub_beam_fe import hub_beam_frequencies

ALL = ["x", "y", "z", "rx", "ry", "rz"]
N = 40  # the default mesh

# a generic 3D beam with distinct families (bending in two planes, axial, torsion)
BEAM = dict(length=2.0, mass_per_length=3.0, EA=8000.0, EI2=50.0, EI3=80.0, GK=30.0,
            polar_inertia_per_length=0.02)
# the satellite appendage: EI2 = EI3; GK = G 2I with G = E/2.6, J1 = rho 2I/A (E = 1e10, A = 9.3e-5,
# I = 5e-10): torsion and axial modes are far above the bending ones
SAT = dict(length=20.0, mass_per_length=0.2, EA=9.3e5, EI2=5.0, EI3=5.0, GK=1e10 / 2.6 * 1e-9,
           polar_inertia_per_length=0.2 * 1e-9 / 9.3e-5)
SAT_HUB = dict(hub_mass=100.0, hub_inertia=np.diag([130.0, 130.0, 130.0]), root_position=[0, 0, 0])


# ---------------------------------------------------------------- closed forms (nondimensional b)
def roots(fun, count, start=1e-3, step=1e-2):
    """The first `count` roots b > start of fun(b), by sign change on a grid and brentq."""
    out, a, fa = [], start, fun(start)
    while len(out) < count:
        b = a + step
        fb = fun(b)
        if fa * fb < 0:
            out.append(brentq(fun, a, b, xtol=1e-15, rtol=1e-15))
        a, fa = b, fb
    return np.array(out)


def cantilever(b):
    return 1.0 + np.cos(b) * np.cosh(b)


def free_free(b):
    return 1.0 - np.cos(b) * np.cosh(b)


def pinned_free_det(b):  # sin b cosh b - cos b sinh b, divided by cosh b (no poles)
    return np.sin(b) - np.cos(b) * np.tanh(b)


def planar_hub(mu, j, r, y_free=True, rz_free=True):
    """Frequency function (in b = beta L) of a clamped beam on a planar hub: translation along a2
    (mass ratio mu = m / (rho L), if y_free), rotation about a3 (j = J / (rho L^3) about A*, if
    rz_free), root at r L along a1 from A*. Transverse displacement W = A ch + B sh + C cos + D sin
    (argument b x / L), hub translation Y and rotation Theta (Th = Theta L):
      W(0) = Y + r Th,  W'(0) L = Th,
      y:   m Y'' = -EI W'''(0)                         -> -mu b Y + (B - D) = 0
      rz:  J Theta'' = EI W''(0) - R EI W'''(0)        -> j b^2 Th + (A - C) - r b (B - D) = 0
      tip: W''(L) = W'''(L) = 0 (rows divided by cosh b).
    With y held and r = 0 (the satellite, rz only), Y = 0 and Th = b (B + D) leave the 4x4
      | 1   0        1   0      |
      | 1   j b^3   -1   j b^3  |  = 0     (J -> infinity: clamped-free; J -> 0: pinned-free)
      | ch  sh      -c  -s      |
      | sh  ch       s  -c      |
    The moment EI W''(0) is the beam's reaction on the hub: the beam exerts +EI w''(0) about a3 and
    the force -EI w'''(0) along a2 on the hub at O (a lagging beam, w'' < 0, brakes the hub)."""
    def det(b):
        ch, sh, c, s = 1.0, np.tanh(b), np.cos(b) / np.cosh(b), np.sin(b) / np.cosh(b)
        D = np.array([[1, 0, 1, 0, -1, -r],
                      [0, b, 0, b, 0, -1],
                      [0, 1, 0, -1, -mu * b, 0] if y_free else [0, 0, 0, 0, 1, 0],
                      [1, -r * b, -1, r * b, 0, j * b * b] if rz_free else [0, 0, 0, 0, 0, 1],
                      [ch, sh, -c, -s, 0, 0],
                      [sh, ch, s, -c, 0, 0]], dtype=float)
        return np.linalg.det(D)
    return det


def bar_with_end_mass(mu):
    """Axial/torsion mode function in b = kappa L of a bar free at L with a rigid end mass (ratio
    mu = m / (rho L) or J / (J1 L)) at x = 0: -m w^2 U(0) = EA U'(0) -> sin b + mu b cos b = 0."""
    return lambda b: np.sin(b) + mu * b * np.cos(b)


def bend(b, EI, rho, L, n=N):
    """(frequency rad/s, rtol) of bending modes with b = beta L."""
    b = np.asarray(b)
    return [(bi**2 * np.sqrt(EI / (rho * L**4)), 1e-3 * (bi / n)**4 + 1e-9) for bi in b]


def bar(b, stiff, inertia, L, n=N):
    b = np.asarray(b)
    return [(bi / L * np.sqrt(stiff / inertia), (bi / n)**2 / 12 + 1e-9) for bi in b]


def bar_fe(theta, stiff, inertia, L, n=N):
    """Exact eigenfrequencies of n linear bar elements (consistent mass), wave number theta per
    element: omega^2 = 6 stiff / (inertia h^2) (1 - cos theta) / (2 + cos theta)."""
    h = L / n
    return [(np.sqrt(6 * stiff / (inertia * h * h) * (1 - np.cos(t)) / (2 + np.cos(t))), 1e-9)
            for t in np.asarray(theta)]


def check(computed, expected):
    """Sort the expected (frequency, rtol) list, compare each computed lowest frequency with its
    own tolerance; return the relative errors."""
    expected = sorted(expected)[:len(computed)]
    assert len(expected) == len(computed)
    err = np.array([w / we - 1 for w, (we, _) in zip(computed, expected)])
    for e, w, (we, tol) in zip(err, computed, expected):
        assert abs(e) <= tol, (w, we, e, tol)
    return err


def cantilever_modes(beam, n=N, fe_bars=True, nb=6, na=4):
    L, rho = beam["length"], beam["mass_per_length"]
    b = roots(cantilever, nb)
    k = np.arange(1, na + 1)
    if fe_bars:
        th = (2 * k - 1) * np.pi / (2 * n)
        axial = bar_fe(th, beam["EA"], rho, L, n) + bar_fe(th, beam["GK"], beam["polar_inertia_per_length"], L, n)
    else:
        bk = (2 * k - 1) * np.pi / 2
        axial = bar(bk, beam["EA"], rho, L, n) + bar(bk, beam["GK"], beam["polar_inertia_per_length"], L, n)
    return bend(b, beam["EI2"], rho, L, n) + bend(b, beam["EI3"], rho, L, n) + axial


# ---------------------------------------------------------------- (a) hub held, root clamped
def test_closed_form_roots_match_the_textbook_values():
    assert np.allclose(roots(cantilever, 3), [1.87510, 4.69409, 7.85476], atol=6e-6)
    assert np.allclose(roots(free_free, 2, start=1.0), [4.73004, 7.85320], atol=6e-6)
    assert np.allclose(roots(pinned_free_det, 3, start=1.0), [3.92660, 7.06858, 10.21018], atol=6e-6)
    # the hub equation interpolates: J -> infinity clamped, J -> 0 pinned-free
    assert np.allclose(roots(planar_hub(0, 1e9, 0, y_free=False), 3), roots(cantilever, 3), rtol=1e-7)
    assert np.allclose(roots(planar_hub(0, 0.0, 0, y_free=False), 3), roots(pinned_free_det, 3, start=1.0),
                       rtol=1e-9)


@pytest.mark.parametrize("root_position", [[0, 0, 0], [0.3, -0.2, 0.1]])
def test_cantilever_with_hub_held(root_position):
    """All hub dofs held (hub data irrelevant): both bending planes, axial and torsion. Bending to
    the mesh tolerance (max 1.1e-6 on the 3rd mode), axial/torsion to 1e-9 of the exact linear
    FE values, and to their n^-2 tolerance of the continuum values."""
    w = hub_beam_frequencies(**BEAM, hub_mass=5.0, hub_inertia=np.eye(3), root_position=root_position,
                             free_dofs=[], count=12)
    check(w, cantilever_modes(BEAM))
    check(w, cantilever_modes(BEAM, fe_bars=False))


def test_mesh_convergence_of_the_cantilever():
    """Bending error ~7e-4 (beta h)^4: the 1st mode is within 1e-6 from 10 elements, the 2nd from
    25, the 3rd from 41; errors fall by 16 per halving of h."""
    beam = dict(BEAM, EA=1e6, GK=1e4)  # keep axial/torsion out of the lowest six
    ex = np.array([wi for wi, _ in bend(roots(cantilever, 3), beam["EI3"], beam["mass_per_length"], beam["length"])])
    err = {}
    for n in (10, 20, 25, 40, 41, 80):
        w = hub_beam_frequencies(**beam, hub_mass=0, hub_inertia=np.zeros((3, 3)), root_position=[0, 0, 0],
                                 free_dofs=[], n_elements=n, count=6)
        err[n] = w[[1, 3, 5]] / ex - 1  # the EI3 plane (EI2 < EI3 -> its modes come first)
    assert np.all(err[40] > 0)  # consistent mass: upper bounds
    assert err[10][0] < 1e-6 and err[25][1] < 1e-6 and err[41][2] < 1e-6
    assert err[40][2] > 1e-6  # 40 elements are just short for the 3rd mode
    assert np.allclose(err[20] / err[40], 16, rtol=0.02)
    assert np.all(err[80] < 7e-8)


# ---------------------------------------------------------------- (b) a huge free hub = clamped
def test_huge_free_hub_is_a_cantilever():
    """Hub mass and inertia 1e9 times the beam's (root offset, off-diagonal inertia): the hub's
    motion in each mode is ~1e-9 of the beam's, the frequency shift is of order m_beam/m_hub = 1e-9
    (measured 1e-9 against the held hub, same mesh), so <= 1e-8 against the held FE and the mesh
    tolerance against the closed forms."""
    mb = BEAM["mass_per_length"] * BEAM["length"]
    J = 1e9 * mb * BEAM["length"]**2 * np.array([[1.0, 0.1, 0.2], [0.1, 2.0, -0.3], [0.2, -0.3, 1.5]])
    r = [0.3, -0.2, 0.1]
    w = hub_beam_frequencies(**BEAM, hub_mass=1e9 * mb, hub_inertia=J, root_position=r, free_dofs=ALL, count=12)
    held = hub_beam_frequencies(**BEAM, hub_mass=0, hub_inertia=J, root_position=r, free_dofs=[], count=12)
    assert np.max(np.abs(w / held - 1)) < 1e-8
    check(w, cantilever_modes(BEAM))


# ---------------------------------------------------------------- (c) a massless hub = free-free
@pytest.mark.parametrize("hub_mass, root_position", [(0.0, [0, 0, 0]), (0.0, [0.4, 0.7, -0.5]), (1e-12, [0, 0, 0])])
def test_massless_free_hub_is_a_free_free_beam(hub_mass, root_position):
    """Hub with zero (or 1e-12 kg, kg m^2) mass and inertia, all six dofs free: the free-free beam
    (bending beta L = 4.73004, 7.85320, ...; bars k pi/L, checked against the exact linear FE).
    The root offset only re-parametrizes the root node (six rigid modes in both cases)."""
    L, rho = BEAM["length"], BEAM["mass_per_length"]
    w = hub_beam_frequencies(**BEAM, hub_mass=hub_mass, hub_inertia=hub_mass * np.eye(3),
                             root_position=root_position, free_dofs=ALL, count=12)
    b = roots(free_free, 6, start=1.0)
    th = np.arange(1, 5) * np.pi / N
    ex = (bend(b, BEAM["EI2"], rho, L) + bend(b, BEAM["EI3"], rho, L) + bar_fe(th, BEAM["EA"], rho, L)
          + bar_fe(th, BEAM["GK"], BEAM["polar_inertia_per_length"], L))
    check(w, ex)


# ---------------------------------------------------------------- pinned root
def test_pinned_root_on_a_held_hub_is_pinned_free():
    """root='pinned', hub held: bending pinned-free (beta L = 3.92660, 7.06858, 10.21018) in both
    planes, axial and torsion still fixed-free. The same in-plane frequencies follow from a
    clamped root on a hub free in rz only with zero inertia (J -> 0 limit of the hub equation)."""
    L, rho = BEAM["length"], BEAM["mass_per_length"]
    w = hub_beam_frequencies(**BEAM, hub_mass=1.0, hub_inertia=np.eye(3), root_position=[0.2, 0.1, 0],
                             free_dofs=[], root="pinned", count=12)
    b = roots(pinned_free_det, 6, start=1.0)
    k = np.arange(1, 5)
    bars = (bar_fe((2 * k - 1) * np.pi / (2 * N), BEAM["EA"], rho, L)
            + bar_fe((2 * k - 1) * np.pi / (2 * N), BEAM["GK"], BEAM["polar_inertia_per_length"], L))
    check(w, bend(b, BEAM["EI2"], rho, L) + bend(b, BEAM["EI3"], rho, L) + bars)
    w2 = hub_beam_frequencies(**BEAM, hub_mass=1.0, hub_inertia=np.diag([1.0, 1.0, 0.0]), root_position=[0, 0, 0],
                              free_dofs=["rz"], count=12)
    check(w2, bend(roots(cantilever, 6), BEAM["EI2"], rho, L) + bend(b, BEAM["EI3"], rho, L) + bars)


def test_pinned_root_on_a_massless_free_hub_is_free_free():
    """root='pinned', all hub dofs free, hub massless except about a2, a3 (those two hub rotations
    are then decoupled rigid modes): 6 + 2 rigid modes are removed, the rest is free-free."""
    L, rho = BEAM["length"], BEAM["mass_per_length"]
    w = hub_beam_frequencies(**BEAM, hub_mass=0.0, hub_inertia=np.diag([0.0, 1.0, 1.0]), root_position=[0, 0, 0],
                             free_dofs=ALL, root="pinned", count=8)
    b = roots(free_free, 6, start=1.0)
    th = np.arange(1, 5) * np.pi / N
    ex = (bend(b, BEAM["EI2"], rho, L) + bend(b, BEAM["EI3"], rho, L) + bar_fe(th, BEAM["EA"], rho, L)
          + bar_fe(th, BEAM["GK"], BEAM["polar_inertia_per_length"], L))
    check(w, ex)


# ---------------------------------------------------------------- (d) the satellite: hub equation
def satellite_expected(free, r=0.0):
    """Closed-form modes of the satellite for hub dofs `free`, root at r L a1 from A*. The beam is
    isotropic and the hub inertia diagonal, so the a1-a3 plane obeys the same hub equation with
    (z, ry) as the a1-a2 plane with (y, rz) (mirror image), and x, rx act on the bars only."""
    L, rho, EI = SAT["length"], SAT["mass_per_length"], SAT["EI3"]
    mu, j = SAT_HUB["hub_mass"] / (rho * L), 130.0 / (rho * L**3)
    ex = []
    for t, rot in (("y", "rz"), ("z", "ry")):
        if t in free or rot in free:
            b = roots(planar_hub(mu, j, r, t in free, rot in free), 6, start=0.01)
        else:
            b = roots(cantilever, 6)
        ex += bend(b, EI, rho, L)
    for stiff, inertia, dof, hub in (("EA", "mass_per_length", "x", SAT_HUB["hub_mass"]),
                                     ("GK", "polar_inertia_per_length", "rx", 130.0)):
        f = bar_with_end_mass(hub / (SAT[inertia] * L)) if dof in free else (lambda b: np.cos(b))
        ex += bar(roots(f, 2, start=0.01, step=0.01), SAT[stiff], SAT[inertia], L)
    return ex


@pytest.mark.parametrize("free", [["rz"], ["x", "y", "rz"], ALL])
def test_satellite_against_the_hub_equation(free):
    """V4 satellite, root at A*: in-plane modes from the 4x4 (here 6x6 with Y, Theta) hub
    determinant, the rest cantilever or bar-with-end-mass (numbers in the module docstring)."""
    w = hub_beam_frequencies(**SAT, **SAT_HUB, free_dofs=free, count=10)
    check(w, satellite_expected(free))
    if free == ["rz"]:
        inplane = sorted(wi for wi, _ in satellite_expected(free)[:3])
        assert np.allclose(inplane, [0.0933659558, 0.2900950887, 0.7762879961], rtol=1e-9)
        assert np.allclose(w[[1, 3, 5]], inplane, rtol=1.1e-6)


def test_satellite_with_a_hub_radius():
    """Root 1.5 m out along a1 from A*, hub free in rz (and then also in x, y): exercises the
    rigid transfer u_O = u_A* + rot x r_O and the moment of the root shear about A*."""
    for free in (["rz"], ["x", "y", "rz"]):
        w = hub_beam_frequencies(**SAT, hub_mass=100.0, hub_inertia=SAT_HUB["hub_inertia"],
                                 root_position=[1.5, 0, 0], free_dofs=free, count=10)
        check(w, satellite_expected(free, r=1.5 / SAT["length"]))


def test_bad_arguments():
    with pytest.raises(ValueError):
        hub_beam_frequencies(**BEAM, **SAT_HUB, free_dofs=[], root="hinged")
    with pytest.raises(ValueError):
        hub_beam_frequencies(**BEAM, **SAT_HUB, free_dofs=["x", "x"])
