"""The two-plate model (1D): the top wafer bonding onto a deformable bottom wafer.

The gap u_top − u_bottom is the time-stepped unknown; the bottom plate feels −p, −Matt
and its own weight (docs/physics.md §3).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import SuperLU, splu, spsolve

from bondlab.errors import InputError, SolverError
from bondlab.params import Scene
from bondlab.sim.fronts import gap_front
from bondlab.sim.grid import Grid1D
from bondlab.sim.problem import BondingProblem1D

__all__ = ["CHUCK_SMOOTHING", "CHUCK_STIFFNESS", "BondingPair1D", "chuck_potential",
           "chuck_pressure", "chuck_pressure_slope"]

#: Contact stiffness of the chuck, Pa/m: 1 kPa (the air's pressure near a front) sinks
#: the wafer 0.1 µm; the foundation length (D_b / k)^(1/4) = 4.8 mm for the thesis wafer,
#: many cells, so the contact's edge is resolved. Stiffer is closer to a rigid chuck but
#: stiffer to integrate: on the flat thesis beam the front after 0.6 s is 13.28, 13.33,
#: 13.36, 13.41 mm at k = 1e10, 3e10, 1e11, 1e12 (1 % over two decades), and a 100 µm
#: dome pressed flat by the top wafer's weight fails (Newton's iterates cross the gap)
#: at k = 1e12.
CHUCK_STIFFNESS = 1e10
#: Width of the C¹ ramp at the chuck's surface, m: 100 × the Jacobian's step (1e-9 m),
#: so the finite differences see the ramp; the wafer's weight alone sinks it 18 nm.
CHUCK_SMOOTHING = 1e-7


def chuck_pressure(z: np.ndarray, k: float = CHUCK_STIFFNESS,
                   eps: float = CHUCK_SMOOTHING) -> np.ndarray:
    """Upward contact pressure on a wafer at altitude z over the chuck (z < 0: inside), Pa.

    0 above the chuck, k z²/(2ε) within ε under its surface, k (−z − ε/2) deeper (C¹).
    """
    d = np.maximum(-np.asarray(z, dtype=float), 0.0)
    with np.errstate(under="ignore"):  # depths of 1e-200 m are no contact
        return np.where(d < eps, k * d**2 / (2.0 * eps), k * (d - 0.5 * eps))


def chuck_pressure_slope(z: np.ndarray, k: float = CHUCK_STIFFNESS,
                         eps: float = CHUCK_SMOOTHING) -> np.ndarray:
    """−∂P/∂z of :func:`chuck_pressure` (≥ 0: the contact's stiffness at altitude z), Pa/m."""
    d = np.maximum(-np.asarray(z, dtype=float), 0.0)
    with np.errstate(under="ignore"):
        return np.where(d < eps, k * d / eps, k)


def chuck_potential(z: np.ndarray, k: float = CHUCK_STIFFNESS,
                    eps: float = CHUCK_SMOOTHING) -> np.ndarray:
    """Potential of :func:`chuck_pressure`, ∫_z^0 P dz', J m⁻² (for the energy audit)."""
    d = np.maximum(-np.asarray(z, dtype=float), 0.0)
    with np.errstate(under="ignore"):
        return np.where(d < eps, k * d**3 / (6.0 * eps),
                        k * (eps**2 / 6 + d**2 / 2 - eps * d / 2))


class BondingPair1D(BondingProblem1D):
    """Two plates: the top wafer bonding onto a deformable bottom wafer (1D).

    The bottom wafer (rigidity ``D_b`` from ``substrate.E``, ``substrate.thickness`` and
    the plate's ν; density the plate's) bends away from its natural shape s(x) by u_b;
    the gap is g = u_top − (s + u_b). Unknowns: the top group (g, w, v) on every node,
    then the bottom group (u_b, w_b, 0)::

        w − (g + s + u_b)_xx = 0,   D w_xx − v − G − Matt(g) = 0        (top, eq. II.7)
        w_b − u_b,xx = 0,           D_b w_b,xx + v + Matt(g) − G_b = 0  (bottom: −p, −Matt,
                                                                          its own weight)
        (m v_x)_x − 12 η g_t = 0,   m = (g + p)³                        (Reynolds)

    The top plate's edges and the air's are those of :class:`BondingProblem1D` (relative
    to the bottom wafer). The bottom wafer's support (``substrate.support``): ``clamped``
    at both ends (u_b = 0, u_b,x = 0); ``spacer``, clamped at both ends and held at
    u_b = H (``substrate.spacer_height``) at the node nearest ``substrate.spacer_x``
    (Fig. IV.31); ``free``, held with the top wafer at the start edge, where the pair's
    mid-plane keeps its slope, (u_top + u_b)_x = 0, and free elsewhere (no support under
    it: two identical free wafers are the symmetric pair, the opening shared between them);
    ``chuck``, lying on a flat rigid chuck at altitude 0, pressed on it at the start edge
    (where bonding is started; no moment there), free at the far edge, and pushed up
    where it would sink into the chuck by the contact pressure :func:`chuck_pressure`
    (a stiff one-sided foundation, :data:`CHUCK_STIFFNESS`), so it can lift off.
    The slot-0 unknowns are the time-differentiated ones: g for the top group, and u_b
    (algebraic: its rows carry no u_t) for the bottom one, whose "substrate" for the
    stepper's gap check is −1 m; the real gap's positivity is checked in the residual.
    The Jacobian is assembled by finite differences on a coloured stencil (every
    equation couples a node to its two neighbours), and solved by sparse LU.
    """

    def __init__(self, scene: Scene, grid: Grid1D, front_tol: float = 15e-9):
        super().__init__(scene, grid, static=False, front_tol=front_tol)
        sub, pl = scene.substrate, scene.plate
        nx = self.nx
        self.s_nat = self.s.copy()
        self.D_b = sub.E / (1.0 - pl.nu**2) * sub.thickness**3 / 12.0
        self.G_b = -pl.rho * scene.gravity.g * sub.thickness
        self.support = sub.support
        #: Contact stiffness of the chuck, Pa/m (bench/two_plates.py varies it).
        self.chuck_stiffness = CHUCK_STIFFNESS
        if self.support == "chuck" and scene.gravity.g <= 0.0:
            raise InputError(scene.source, "gravity.g", "> 0 for a bottom wafer lying on a "
                             "chuck (its weight holds it there)", scene.gravity.g)
        self.k_spacer = int(np.argmin(np.abs(grid.x - sub.spacer_x)))
        self.H = sub.spacer_height
        self.ny, self.symmetric, self.y = 2, False, np.zeros(2)  # two "rows" (remap)
        # the stepper's gap check and step scale: g on the top group, u_b + 1 m below
        self.s_state = np.concatenate([np.zeros(nx), np.full(nx, -1.0)])
        self._lu: SuperLU | None = None
        self._edge_mode = False

    #: While True, ``s`` is the bottom wafer's altitude (the top plate's own pieces);
    #: else the stepper's and trackers' view, against the slot-0 unknowns of both groups.
    _edge_mode = True

    @property
    def s(self):
        return self._s0 if self._edge_mode else self.s_state

    @s.setter
    def s(self, value):
        self._s0 = value

    def air_gap(self, g: np.ndarray) -> np.ndarray:
        """Gap seen by the air: g + cavity depth (g is an unknown here)."""
        return g + self.depth

    def split(self, y: np.ndarray):
        """(g, w, v, u_b, w_b) of a state."""
        Y = y.reshape(2, self.nx, 3)
        return Y[0, :, 0], Y[0, :, 1], Y[0, :, 2], Y[1, :, 0], Y[1, :, 1]

    def _bottom_start(self) -> np.ndarray:
        """The bottom wafer at rest on its support under its own weight (v = Matt = 0);
        a ``free`` one (pivoted at the start edge only) starts in its natural shape. On a
        chuck the contact makes it nonlinear: Newton until the update is below 1e-13 m.

        Raises
        ------
        SolverError
            The wafer does not come to rest on the chuck (no convergence in 100 steps).
        """
        if self.support == "free":
            return np.zeros(self.nx)  # the opening is shared in initial_state
        y = np.zeros(6 * self.nx)
        y[: 3 * self.nx].reshape(-1, 3)[:, 0] = 1.0  # far from the well: Matt = 0
        bot = np.arange(3 * self.nx, 6 * self.nx)
        steps = 100 if self.support == "chuck" else 2  # linear: one step, one check
        if self.support == "chuck":  # from just inside it: the contact has its stiffness
            y[3 * self.nx::3] = -2.0 * CHUCK_SMOOTHING - np.min(self.s_nat)
        for _ in range(steps):
            F = self.residual(y, np.zeros(self.nx * 2), check=False)
            J = self.jacobian(y, 0.0).tocsc()
            dy = spsolve(J[bot][:, bot], -F[bot])
            y[bot] += dy
            if self.support == "chuck" and np.max(np.abs(dy[::3])) < 1e-13:
                break
        else:
            if self.support == "chuck":
                raise SolverError("the bottom wafer does not come to rest on the chuck "
                                  "(Newton, 100 steps)", {"support": "chuck"})
        return y[3 * self.nx:].reshape(-1, 3)[:, 0].copy()

    def initial_state(self) -> np.ndarray:
        """The top wafer's initial plate (as :class:`BondingProblem1D`, over the bottom
        wafer's rest shape), the bottom wafer at rest on its support; w, v = 0."""
        ub = self._bottom_start()
        one = BondingProblem1D(self.scene, self.grid)
        one.s = self.s_nat + ub
        one.s_x = np.gradient(one.s, self.grid.x)
        u_top = one.initial_state().reshape(-1, 3)[:, 0]
        y = np.zeros((2, self.nx, 3))
        y[0, :, 0] = u_top - one.s
        y[1, :, 0] = ub
        if self.support == "free":  # the pair opens symmetrically about its mid-plane
            y[1, :, 0] = -0.5 * (y[0, :, 0] - self.z0)
        return y.ravel()

    def residual(self, y: np.ndarray, udot: np.ndarray, check: bool = True) -> np.ndarray:
        """Residual of both plates and the air, shape (6 nx,)."""
        g, w, v, ub, wb = self.split(y)
        nx = self.nx
        gdot = udot[:nx]
        if check and np.min(g) <= 0.0:
            return np.full(6 * nx, np.nan)  # a negative gap: the step is refused
        u = g + self.s_nat + ub
        a, b, c = self.a[1:-1], self.b[1:-1], self.c[1:-1]
        matt, _ = self.attraction(g)
        F = np.zeros((2, nx, 3))
        T = F[0]
        T[1:-1, 1] = w[1:-1] - (a * u[:-2] + b * u[1:-1] + c * u[2:])
        T[1:-1, 2] = self.D * (a * w[:-2] + b * w[1:-1] + c * w[2:]) - v[1:-1] - self.G \
            - matt[1:-1]
        m = self.air_gap(g) ** 3
        mf = 0.5 * (m[:-1] + m[1:])
        flux = mf * np.diff(v) / self.grid.h
        T[1:-1, 0] = self.q * (flux[1:] - flux[:-1]) - 12.0 * self.eta * gdot[1:-1]
        saved = self._s0
        self._s0, self._edge_mode = self.s_nat + ub, True  # the top's edges sit on it
        try:
            self._boundary_residual(T, u, w, v, g, matt, flux, gdot)
        finally:
            self._s0, self._edge_mode = saved, False
        Bm = F[1]
        Bm[1:-1, 1] = wb[1:-1] - (a * ub[:-2] + b * ub[1:-1] + c * ub[2:])
        Bm[1:-1, 2] = self.D_b * (a * wb[:-2] + b * wb[1:-1] + c * wb[2:]) + v[1:-1] \
            + matt[1:-1] - self.G_b
        Bm[:, 0], Bm[:, 2] = Bm[:, 2].copy(), y.reshape(2, nx, 3)[1, :, 2]  # slot 0: plate
        h0, he = self.h0, self.he
        if self.support == "chuck":  # pressed on it at the start edge, free at the far
            k = self.chuck_stiffness
            Bm[1:-1, 0] -= chuck_pressure(self.s_nat[1:-1] + ub[1:-1], k)  # one, on it
            Bm[0, 0] = self.s_nat[0] + ub[0]
            Bm[-1, 0] = -2.0 * self.D_b * (wb[-1] - wb[-2]) / he**2 + v[-1] + matt[-1] \
                - self.G_b - chuck_pressure(self.s_nat[-1] + ub[-1], k)
            Bm[0, 1], Bm[-1, 1] = wb[0], wb[-1]
        elif self.support == "free":  # held at the start edge by the pair's mid-plane
            Bm[0, 0] = ub[0]
            Bm[0, 1] = (u[1] - u[0] + ub[1] - ub[0]) / h0  # (u_top + u_b)_x = 0
            Bm[-1, 0] = -2.0 * self.D_b * (wb[-1] - wb[-2]) / he**2 + v[-1] + matt[-1] \
                - self.G_b
            Bm[-1, 1] = wb[-1]
        else:  # clamped at both ends (and the spacer)
            Bm[0, 0], Bm[-1, 0] = ub[0], ub[-1]
            Bm[0, 1] = wb[0] - 2.0 * (ub[1] - ub[0]) / h0**2
            Bm[-1, 1] = wb[-1] - 2.0 * (ub[-2] - ub[-1]) / he**2
            if self.support == "spacer":
                Bm[self.k_spacer, 0] = ub[self.k_spacer] - self.H
        return F.ravel()

    def jacobian(self, y: np.ndarray, c_udot: float) -> sp.csr_matrix:
        """∂F/∂y + c_udot ∂F/∂u_t by coloured finite differences (sparse)."""
        nx = self.nx
        N = 6 * nx
        udot0 = np.zeros(2 * nx)
        F0 = self.residual(y, udot0, check=False)
        node = (np.arange(N) // 3) % nx
        group = np.arange(N) // (3 * nx)
        slot = np.arange(N) % 3
        step = np.where(slot == 0, np.where(group == 0, 1e-4 * self.beta, 1e-9),
                        np.where(slot == 1, 1e-6, 1e-3))
        rows, cols, vals = [], [], []
        for color in range(3):
            for gr in range(2):
                for sl in range(3):
                    pert = (node % 3 == color) & (group == gr) & (slot == sl)
                    idx = np.nonzero(pert)[0]
                    dy = np.zeros(N)
                    dy[idx] = step[idx]
                    dud = np.zeros(2 * nx)
                    if sl == 0:  # the time derivative follows slot 0
                        dud[gr * nx + node[idx]] = c_udot * step[idx]
                    dF = (self.residual(y + dy, dud, check=False) - F0)
                    for k in idx:  # rows touched by node k: its neighbours, both groups
                        i = node[k]
                        near = [j for j in (i - 1, i, i + 1) if 0 <= j < nx]
                        r = np.array([3 * (G * nx + j) + s for G in (0, 1) for j in near
                                      for s in range(3)])
                        d = dF[r] / step[k]
                        keep = d != 0.0
                        rows.append(r[keep])
                        cols.append(np.full(int(keep.sum()), k))
                        vals.append(d[keep])
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                     np.concatenate(cols))), shape=(N, N))

    def newton_update(self, y: np.ndarray, c_udot: float, F: np.ndarray,
                      first: bool = True) -> np.ndarray:
        """−J⁻¹F with SuperLU (the factorisation kept within a step)."""
        lu = self._lu
        # on a chuck the contact's stiffness changes within a step: full Newton (the kept
        # Jacobian diverged at k = 1e11 Pa/m; a fresh one each time costs 1.3x)
        if first or lu is None or self.support == "chuck":
            J = self.jacobian(y, c_udot).tocsc()
            try:
                lu = self._lu = splu(J, permc_spec="COLAMD")
            except RuntimeError as exc:
                raise SolverError(f"sparse LU failed: {exc}", {}) from None
        return lu.solve(-F)

    def profile(self, y: np.ndarray):
        """(x, gap, pressure) along the beam."""
        g, _, v, _, _ = self.split(y)
        return self.grid.x, g.copy(), v.copy()

    def leading_front(self, gap: np.ndarray) -> float:
        """The front of the top group's gap, m."""
        return gap_front(self.grid.x, gap[: self.nx], self.z0, self.front_tol)
