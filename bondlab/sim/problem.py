"""A scene turned into the discrete 1D system: residual and analytic banded Jacobian.

Mixed form of the thesis model (eq. II.7) on an infinitely wide plate, with three unknowns
per node — the plate altitude ``u``, its curvature ``w = u_xx`` (the thesis's P, eq. II.15)
and the air overpressure ``v``::

    w − u_xx = 0                                  (definition of the curvature)
    D w_xx − v − G − Matt(g) = 0                  (plate, eq. II.7; G eq. II.4; Matt eq. II.6)
    (m v_x)_x − 12 η u_t = 0,  m = (g + p)³       (Reynolds lubrication, eq. II.7)

with ``g = u − s(x)`` the gap over the substrate profile ``s`` (flat, bow II.17, sinusoid
II.18, spacer IV.14) and ``p`` the cavity (trench) depth, where ``Matt = 0``. Every operator
is a three-point formula on a non-uniform grid, so the Jacobian is banded (5 sub- and 5
super-diagonals with the unknowns interleaved ``u0 w0 v0 u1 w1 v1 …``). The air flux
uses the face mobility ``(g_i³ + g_{i+1}³)/2`` (conservative finite volumes).

Boundary conditions (table II.1): start edge pivot (u = z0, w = 0) or clamped (u = z0,
u_x = s_x); far edge free (w = 0, zero shear), blade (u = z0 + tb, w = 0, chapter V.1),
pivot or clamped; each edge's air reservoir (v = 0) or watertight (zero flux).
"""

from __future__ import annotations

import math

import numpy as np

from bondlab.errors import InputError
from bondlab.laws import static_unbonded_length
from bondlab.masks import cavity_depth, cavity_shapes
from bondlab.params import Scene
from bondlab.sim.discrete import AdhesionWell
from bondlab.sim.fronts import gap_front
from bondlab.sim.grid import Grid1D
from bondlab.sim.linalg import BAND, banded_solve

__all__ = ["BondingProblem1D", "check_1d", "check_rigid_bottom",
           "substrate_profile"]


def substrate_profile(scene: Scene, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Altitude ``s(x)`` of the bottom wafer and its slope (docs/physics.md §3, "Variations").

    Returns
    -------
    s, s_x : ndarray
        ``flat``: 0; ``bow`` (II.17): b − b (x − R)² / R²; ``sinusoid`` (II.18):
        a sin(nπx/R − π); ``spacer`` (IV.14): b (3x² − 2x³/Rb)/Rb² up to the spacer at Rb,
        then b.
    """
    sub, R = scene.substrate, scene.plate.R
    x = np.asarray(x, dtype=float)
    if sub.shape == "bow":
        return sub.bow - sub.bow * (x - R) ** 2 / R**2, -2.0 * sub.bow * (x - R) / R**2
    if sub.shape == "sinusoid":
        k = sub.periods * math.pi / R
        return sub.amplitude * np.sin(k * x - math.pi), sub.amplitude * k * np.cos(k * x - math.pi)
    if sub.shape == "spacer":
        Rb, b = sub.spacer_length, sub.bow
        xc = np.minimum(x, Rb)
        s = b * (3.0 * xc**2 - 2.0 * xc**3 / Rb) / Rb**2
        ds = np.where(x < Rb, b * (6.0 * xc - 6.0 * xc**2 / Rb) / Rb**2, 0.0)
        return s, ds
    return np.zeros_like(x), np.zeros_like(x)


def check_1d(scene: Scene) -> None:
    """The 1D model holds full-width trenches only; refuse stripes and polygons.

    Raises
    ------
    InputError
        Naming the first cavity the 1D model cannot represent.
    """
    for i, cav in enumerate(scene.cavities):
        rects, polys = cavity_shapes(cav)
        if polys or any(not (np.isinf(y0) and np.isinf(y1)) for _, _, y0, y1 in rects):
            raise InputError(scene.source, f"cavity[{i}]", "only full-width trenches "
                             "(y0 = -inf, y1 = inf) in the 1D model; use the 2d model for "
                             "other cavities")


def check_rigid_bottom(scene: Scene, model: str) -> None:
    """Refuse a deformable bottom wafer where only the fixed one is modelled.

    Raises
    ------
    InputError
        ``substrate.deformable`` is true: the two-plate model is 1D and 2D time stepping.
    """
    if scene.substrate.deformable:
        raise InputError(scene.source, "substrate.deformable", f"false for the {model} "
                         "(the two-plate model is 1D or 2D time stepping: model 1d or "
                         "2d)", True)


class BondingProblem1D(AdhesionWell):
    """The discrete 1D bonding problem of a scene on a grid (a :class:`DiscreteProblem`).

    Parameters
    ----------
    scene : Scene
        The scene (its width is ignored: this is the infinitely wide plate).
    grid : Grid1D
        Nodes from the start edge (x = 0) to the far edge (x = 2R).
    static : bool
        True for the static blade equilibrium (far edge pivots at z0 + tb, u_t = 0).
    front_tol : float
        The front is the largest x where |g − z0| < front_tol (table II.2: 15 nm).
    """

    def __init__(self, scene: Scene, grid: Grid1D, static: bool = False,
                 front_tol: float = 15e-9):
        self.scene, self.grid, self.static = scene, grid, static
        self.front_tol = front_tol
        pl, ad = scene.plate, scene.adhesion
        self.D, self.G, self.eta = pl.D, scene.G, scene.fluid.eta
        self.Ea, self.z0, self.beta = ad.Ea, ad.z0, ad.beta
        self.tb = scene.blade.thickness
        x = grid.x
        self.n = self.nx = x.size
        self.ny = 1  # one row: the infinitely wide plate
        self.s, self.s_x = substrate_profile(scene, x)
        self.depth = cavity_depth(scene, x)
        self.adhesive = (self.depth == 0.0).astype(float)
        self.a, self.b, self.c = grid.second_derivative_weights()
        h = grid.h
        self.h0, self.he = h[0], h[-1]
        self.hm, self.hp = h[:-1], h[1:]
        self.q = 2.0 / (self.hm + self.hp)
        ed = scene.edges
        self.start = ed.start
        self.far = "blade" if static else ed.far
        self.start_fluid = ed.start_fluid
        self.far_fluid = "reservoir" if static else ed.far_fluid
        #: Curvature imposed on a free far edge (0: moment-free; the travelling-wave solver
        #: sets it to match an outer plate shape).
        self.far_curvature = 0.0

    # -- pieces of the model (the well, Matt, is :class:`AdhesionWell`'s) ----------------
    def air_gap(self, u: np.ndarray) -> np.ndarray:
        """Gap seen by the air: g + cavity depth."""
        return u - self.s + self.depth

    def initial_state(self) -> np.ndarray:
        """Initial plate at rest (w and v start at 0).

        ``parabolic`` (II.8, "retracting blade"): the stress-free plate pivots on the start
        edge and is opened by the blade, u = z0 + tb x²/(4R²) on a flat substrate. On a
        shaped substrate the stress-free plate is the straight line from the start edge
        that clears the substrate (slope = the steepest chord s(x) − s(0) over x, the
        tangent s_x(0) for a dome), plus the same opening: the front then has to bend the
        plate onto the substrate, which is what costs El (IV.16). With ``[initial] plate =
        "conformed"`` the plate follows the substrate instead, u = s + z0 + tb x²/(4R²)
        (the thesis's "profile subtracted from the altitude", II.3.3, read as the start):
        the bending cost of the dome is then stored in the start state. On a flat
        substrate both are the same plate.
        ``cubic`` (II.9): the equilibrium on a blade of thickness tb at the far edge, the
        plate following the substrate up to the contact point.
        """
        x, R, tb, z0 = self.grid.x, self.scene.plate.R, self.tb, self.z0
        y = np.zeros((self.n, 3))
        if self.scene.initial.profile == "cubic" or self.static:
            L = float(static_unbonded_length(tb, self.D, max(self.Ea, 1e-6)))
            L = min(L, 2.0 * R)
            sigma = (2.0 * R - x) / L
            opening = np.where(sigma < 1.0, 0.5 * tb * (2.0 - 3.0 * sigma + sigma**3), 0.0)
            y[:, 0] = self.s + z0 + opening
            return y.ravel()
        opening = z0 + tb * x**2 / (4.0 * R**2)
        if self.scene.initial.plate == "conformed":
            y[:, 0] = self.s + opening
            return y.ravel()
        slope = max(self.s_x[0], float(np.max((self.s[1:] - self.s[0]) / x[1:])))
        y[:, 0] = self.s[0] + slope * x + opening
        return y.ravel()

    # -- the discrete system -----------------------------------------------------------
    def residual(self, y: np.ndarray, udot: np.ndarray) -> np.ndarray:
        """Residual F(y, u_t) of every equation, shape (3n,)."""
        Y = y.reshape(self.n, 3)
        u, w, v = Y[:, 0], Y[:, 1], Y[:, 2]
        g = u - self.s
        ga = g + self.depth
        matt, _ = self.attraction(g)
        a, b, c = self.a[1:-1], self.b[1:-1], self.c[1:-1]
        F = np.empty((self.n, 3))
        F[1:-1, 1] = w[1:-1] - (a * u[:-2] + b * u[1:-1] + c * u[2:])
        F[1:-1, 2] = self.D * (a * w[:-2] + b * w[1:-1] + c * w[2:]) - v[1:-1] - self.G - matt[1:-1]
        m = ga**3
        mf = 0.5 * (m[:-1] + m[1:])  # face mobility
        flux = mf * np.diff(v) / self.grid.h
        F[1:-1, 0] = self.q * (flux[1:] - flux[:-1]) - 12.0 * self.eta * udot[1:-1]
        self._boundary_residual(F, u, w, v, g, matt, flux, udot)
        return F.ravel()

    def _boundary_residual(self, F, u, w, v, g, matt, flux, udot):
        z0, D = self.z0, self.D
        h0, he = self.h0, self.he
        # start edge (node 0)
        F[0, 0] = u[0] - (self.s[0] + z0)
        if self.start == "pivot":
            F[0, 1] = w[0]
        else:  # clamped: u_x = s_x
            F[0, 1] = w[0] - 2.0 * ((u[1] - u[0]) / h0 - self.s_x[0]) / h0
        F[0, 2] = v[0] if self.start_fluid == "reservoir" else 2.0 * flux[0] / h0
        # far edge (node e)
        far_fluid_udot = 0.0
        if self.far == "free":
            F[-1, 0] = -2.0 * D * (w[-1] - w[-2]) / he**2 - v[-1] - self.G - matt[-1]
            F[-1, 1] = w[-1] - self.far_curvature
            far_fluid_udot = udot[-1]
        else:
            lift = self.tb if self.far == "blade" else 0.0
            F[-1, 0] = u[-1] - (self.s[-1] + z0 + lift)
            if self.far == "clamped":
                F[-1, 1] = w[-1] - 2.0 * ((u[-2] - u[-1]) / he + self.s_x[-1]) / he
            else:
                F[-1, 1] = w[-1]
        if self.far_fluid == "reservoir":
            F[-1, 2] = v[-1]
        else:
            F[-1, 2] = -2.0 * flux[-1] / he - 12.0 * self.eta * far_fluid_udot

    def newton_update(self, y: np.ndarray, c_udot: float, F: np.ndarray,
                      first: bool = True) -> np.ndarray:
        """Newton correction −J⁻¹ F (full Newton: a new banded LU every iteration)."""
        return banded_solve(self.jacobian(y, c_udot), -F)

    def profile(self, y: np.ndarray):
        """(x, gap, pressure) along the beam."""
        Y = y.reshape(self.n, 3)
        return self.grid.x, Y[:, 0] - self.s, Y[:, 2]

    def leading_front(self, gap: np.ndarray) -> float:
        """The front (largest x with |g − z0| < tol), m."""
        return gap_front(self.grid.x, gap, self.z0, self.front_tol)

    def row_fronts(self, gap: np.ndarray) -> np.ndarray:
        """The front of the one row, m (as :meth:`BondingProblem2D.row_fronts`)."""
        return np.array([self.leading_front(gap)])

    def jacobian(self, y: np.ndarray, c_udot: float) -> np.ndarray:
        """∂F/∂y + c_udot · ∂F/∂u_t in row-band form ``J[k, off + 5] = ∂F_k/∂y_{k+off}``."""
        n = self.n
        Y = y.reshape(n, 3)
        u, v = Y[:, 0], Y[:, 2]
        g = u - self.s
        ga = g + self.depth
        _, dmatt = self.attraction(g)
        J = np.zeros((n, 3, 2 * BAND + 1))  # [node, row slot, offset + BAND]
        o = BAND
        a, b, c = self.a[1:-1], self.b[1:-1], self.c[1:-1]
        # definition rows (slot 1)
        J[1:-1, 1, o + 0] = 1.0
        J[1:-1, 1, o - 4] = -a
        J[1:-1, 1, o - 1] = -b
        J[1:-1, 1, o + 2] = -c
        # plate rows (slot 2)
        J[1:-1, 2, o - 4] = self.D * a
        J[1:-1, 2, o - 1] = self.D * b
        J[1:-1, 2, o + 2] = self.D * c
        J[1:-1, 2, o + 0] = -1.0
        J[1:-1, 2, o - 2] = -dmatt[1:-1]
        # Reynolds rows (slot 0)
        m = ga**3
        dm = 1.5 * ga**2  # d(face mobility)/d(u at one of its two nodes)
        mf = 0.5 * (m[:-1] + m[1:])
        h = self.grid.h
        grad = np.diff(v) / h
        q = self.q
        mp, mm = mf[1:], mf[:-1]
        hp, hm = self.hp, self.hm
        gp, gm = grad[1:], grad[:-1]
        J[1:-1, 0, o + 5] = q * mp / hp
        J[1:-1, 0, o + 2] = -q * (mp / hp + mm / hm)
        J[1:-1, 0, o - 1] = q * mm / hm
        J[1:-1, 0, o + 3] = q * gp * dm[2:]
        J[1:-1, 0, o + 0] = q * (gp - gm) * dm[1:-1] - 12.0 * self.eta * c_udot
        J[1:-1, 0, o - 3] = -q * gm * dm[:-2]
        self._boundary_jacobian(J, g, ga, dm, mf, grad, dmatt, c_udot)
        return J.reshape(3 * n, 2 * BAND + 1)

    def _boundary_jacobian(self, J, g, ga, dm, mf, grad, dmatt, c_udot):
        o, D, h0, he = BAND, self.D, self.h0, self.he
        J[0, 0, o] = 1.0
        J[0, 1, o] = 1.0
        if self.start == "clamped":
            J[0, 1, o + 2] = -2.0 / h0**2
            J[0, 1, o - 1] = 2.0 / h0**2
        if self.start_fluid == "reservoir":
            J[0, 2, o] = 1.0
        else:  # 2/h0 * mf0 (v1 - v0)/h0
            J[0, 2, o + 3] = 2.0 * mf[0] / h0**2
            J[0, 2, o + 0] = -2.0 * mf[0] / h0**2
            J[0, 2, o - 2] = 2.0 * grad[0] * dm[0] / h0
            J[0, 2, o + 1] = 2.0 * grad[0] * dm[1] / h0
        e = -1
        free = self.far == "free"
        if free:
            J[e, 0, o + 1] = -2.0 * D / he**2
            J[e, 0, o - 2] = 2.0 * D / he**2
            J[e, 0, o + 2] = -1.0
            J[e, 0, o + 0] = -dmatt[-1]
            J[e, 1, o] = 1.0
        else:
            J[e, 0, o] = 1.0
            J[e, 1, o] = 1.0
            if self.far == "clamped":
                J[e, 1, o - 4] = -2.0 / he**2  # d/du_{e-1}: row 3e+1, col 3e-3
                J[e, 1, o - 1] = 2.0 / he**2
        if self.far_fluid == "reservoir":
            J[e, 2, o] = 1.0
        else:  # -2/he * mf_last (v_e - v_{e-1})/he - 12 eta udot_e
            J[e, 2, o + 0] = -2.0 * mf[-1] / he**2
            J[e, 2, o - 3] = 2.0 * mf[-1] / he**2
            J[e, 2, o - 2] = -2.0 * grad[-1] * dm[-1] / he - (12.0 * self.eta * c_udot if free
                                                              else 0.0)
            J[e, 2, o - 5] = -2.0 * grad[-1] * dm[-2] / he
