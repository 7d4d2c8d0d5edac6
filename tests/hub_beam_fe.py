"""Independent linear finite-element reference: a rigid hub carrying a uniform 3D beam, at rest.

Used only by the tests. Written from first principles with NumPy/SciPy; flexbeam is not imported.

Model (SI units)
----------------
* Base frame axes a1, a2, a3. The hub is a rigid body of mass ``hub_mass`` [kg] and inertia
  ``hub_inertia`` [kg m^2, 3x3, about its mass centre A*, base axes]. Its six small displacements
  are the translations of A* along a1, a2, a3 ("x", "y", "z") and small rotations about
  a1, a2, a3 ("rx", "ry", "rz"). Hub dofs not named in ``free_dofs`` are held (eliminated).
* The beam root O is at ``root_position`` [m] from A*; the undeformed beam lies along +a1 from O,
  0 <= x <= ``length`` [m]. Uniform Euler-Bernoulli beam: EA [N], EI3 [N m^2] bending in the a1-a2
  plane (u2, rotation th3 = u2'), EI2 [N m^2] bending in the a1-a3 plane (u3, th2 = -u3'),
  GK [N m^2] torsion, mass per length rho [kg/m], polar inertia per length J1 [kg m] (the
  torsional inertia per length). No rotatory inertia of bending, no eccentricity, no shear.
* Standard 12-dof 3D frame elements, node dofs (u1, u2, u3, th1, th2, th3): cubic Hermite bending
  in both planes, linear axial and torsion, consistent mass (rho on u1, u2, u3; J1 on th1).
* root="clamped": the root node's six dofs follow the hub rigidly, u_O = u_A* + rot x r_O and
  th_O = rot. root="pinned": the root translations and twist th1 follow the hub, the two bending
  rotations th2, th3 at the root are independent coordinates (a frictionless two-axis hinge).
* The hub's rigid-body mass matrix diag(m, m, m, J) about A* is added on the hub dofs.

Rigid-body modes
----------------
They are not detected by a threshold. Their number and shapes are known exactly: one per free hub
dof (the hub moves, the beam follows rigidly) plus, for root="pinned", two swings of the beam
about the hinge. K R = 0 for that basis R. The eigenproblem is solved on the M-orthogonal
complement of R (a basis Z of the null space of R^T M), where K is positive definite, so no
zero or near-zero eigenvalue remains to be sorted out. For accuracy of the LOWEST modes when
EA/rho or GK/J1 is much larger than the bending scale, the inverse problem Mr v = mu Kr v
(mu = 1/omega^2) is solved: eigh's error is absolute in mu, i.e. relative to the largest mu =
the lowest frequency (measured: eigh(K, M) directly loses 1e-7 on the 1st satellite mode at 80
elements, this form keeps 2e-10). A guard checks that K R is at roundoff level and all mu > 0.

Mesh convergence (measured, see tests/test_hub_beam_fe.py)
---------------------------------------------------------
Bending (cubic Hermite, consistent mass) converges like n^-4: the relative frequency error of a
mode with wavenumber beta is close to 7e-4 (beta h)^4, h = length/n. 1e-6 needs beta h < 0.19,
i.e. n > 5.2 beta L: for a cantilever n = 10, 25, 41 elements for modes 1, 2, 3 (at the default
n = 40: 3.3e-9, 1.3e-7, 1.03e-6). Axial and torsion (linear elements) converge like n^-2: mode
k of a fixed-free bar is off by ((2k-1) pi / (2n))^2 / 24 (6.4e-5 for k = 1 at n = 40); 1e-6
would need n ~ 320. Roundoff floor: ~1e-10 relative up to n ~ 80, growing like n^4 beyond
(2e-8 at n = 320), so more than ~150 elements does not pay.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

HUB_DOFS = ("x", "y", "z", "rx", "ry", "rz")


def _skew(r):
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _element(l, EA, EI2, EI3, GK, rho, J1):
    """12x12 stiffness and consistent mass of a frame element of length l along a1."""
    K, M = np.zeros((12, 12)), np.zeros((12, 12))
    bar_k = np.array([[1.0, -1.0], [-1.0, 1.0]]) / l
    bar_m = np.array([[2.0, 1.0], [1.0, 2.0]]) * l / 6.0
    for idx, k, m in (([0, 6], EA, rho), ([3, 9], GK, J1)):  # axial u1, torsion th1
        K[np.ix_(idx, idx)] += k * bar_k
        M[np.ix_(idx, idx)] += m * bar_m
    kb = np.array([[12, 6 * l, -12, 6 * l], [6 * l, 4 * l * l, -6 * l, 2 * l * l],
                   [-12, -6 * l, 12, -6 * l], [6 * l, 2 * l * l, -6 * l, 4 * l * l]]) / l**3
    mb = np.array([[156, 22 * l, 54, -13 * l], [22 * l, 4 * l * l, 13 * l, -3 * l * l],
                   [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l * l, -22 * l, 4 * l * l]]) * l / 420.0
    # a1-a2 plane: (u2, th3 = u2'); a1-a3 plane: (u3, th2 = -u3') -> sign flip on the rotations
    for idx, EI, s in (([1, 5, 7, 11], EI3, 1.0), ([2, 4, 8, 10], EI2, -1.0)):
        S = np.diag([1.0, s, 1.0, s])
        K[np.ix_(idx, idx)] += EI * S @ kb @ S
        M[np.ix_(idx, idx)] += rho * S @ mb @ S
    return K, M


def _rigid_nodes(x, t, w, p0):
    """Beam node dofs (6 per node) of the rigid motion: translation t at A*, rotation w,
    node positions p0 + x a1 relative to A*."""
    u = np.zeros((len(x), 6))
    for i, xi in enumerate(x):
        u[i, :3] = t + np.cross(w, p0 + np.array([xi, 0.0, 0.0]))
        u[i, 3:] = w
    return u.ravel()


def hub_beam_frequencies(length, mass_per_length, EA, EI2, EI3, GK, polar_inertia_per_length,
                         hub_mass, hub_inertia, root_position, free_dofs, n_elements=40,
                         root="clamped", count=10):
    """The `count` lowest nonzero natural frequencies [rad/s], ascending, of the hub-beam system
    linearised about rest (see the module docstring for conventions and units)."""
    if root not in ("clamped", "pinned"):
        raise ValueError("root must be 'clamped' or 'pinned'")
    free = [HUB_DOFS.index(d) for d in free_dofs]
    if len(set(free)) != len(free):
        raise ValueError("repeated hub dof in free_dofs")
    n, rho, J1 = int(n_elements), float(mass_per_length), float(polar_inertia_per_length)
    r = np.asarray(root_position, dtype=float)
    x = np.linspace(0.0, length, n + 1)

    # beam on its own: 6 (n + 1) dofs
    nb = 6 * (n + 1)
    Kb, Mb = np.zeros((nb, nb)), np.zeros((nb, nb))
    ke, me = _element(length / n, EA, EI2, EI3, GK, rho, J1)
    for e in range(n):
        s = slice(6 * e, 6 * e + 12)
        Kb[s, s] += ke
        Mb[s, s] += me

    # generalized coordinates q = [free hub dofs | (pinned) root th2, th3 | nodes 1..n]
    nh, npin = len(free), (2 if root == "pinned" else 0)
    nq = nh + npin + 6 * n
    T = np.zeros((nb, nq))
    G = np.eye(6)
    G[:3, 3:] = -_skew(r)                      # u_O = u_A* + rot x r_O = u_A* - r_O x rot
    T[:6, :nh] = G[:, free]
    if npin:
        T[4:6, :] = 0.0
        T[4, nh], T[5, nh + 1] = 1.0, 1.0
    T[6:, nh + npin:] = np.eye(6 * n)
    K, M = T.T @ Kb @ T, T.T @ Mb @ T
    Mh = np.zeros((6, 6))
    Mh[:3, :3] = hub_mass * np.eye(3)
    Mh[3:, 3:] = np.asarray(hub_inertia, dtype=float)
    M[:nh, :nh] += Mh[np.ix_(free, free)]

    # exact rigid-body modes in q
    modes = []
    for j, k in enumerate(free):
        e = np.zeros(6)
        e[k] = 1.0
        q = np.zeros(nq)
        q[j] = 1.0
        ub = _rigid_nodes(x, e[:3], e[3:], r)
        if npin:
            q[nh:nh + 2] = ub[4:6]
        q[nh + npin:] = ub[6:]
        modes.append(q)
    for w in (np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]))[:npin]:  # swings about the hinge
        ub = _rigid_nodes(x, np.zeros(3), w, np.zeros(3))
        q = np.zeros(nq)
        q[nh:nh + npin] = ub[4:6]
        q[nh + npin:] = ub[6:]
        modes.append(q)

    if modes:
        R = np.array(modes).T
        if np.abs(K @ R).max() > 1e-10 * np.abs(K).max() * max(1.0, np.abs(R).max()):
            raise RuntimeError("rigid-body basis is not in the null space of K")
        Z = sla.null_space(R.T @ M)            # orthonormal basis of the M-orthogonal complement
        Kr, Mr = Z.T @ K @ Z, Z.T @ M @ Z
    else:
        Kr, Mr = K, M
    mu = sla.eigh(Mr, Kr, eigvals_only=True)   # mu = 1/omega^2, Kr positive definite
    if count > len(mu):
        raise ValueError(f"only {len(mu)} flexible modes in this model")
    mu = mu[::-1][:count]
    if not np.all(mu > 0.0):
        raise RuntimeError("non-positive eigenvalue: the model has an unexpected mechanism")
    return 1.0 / np.sqrt(mu)
