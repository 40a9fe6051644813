"""The two-plate model in 2D: the top wafer bonding onto a deformable bottom wafer.

The 2D counterpart of :class:`bondlab.sim.pair.BondingPair1D` (docs/physics.md §3), built
from two :class:`~bondlab.sim.problem2d.BondingProblem2D` operators on the same tensor
grid: the top plate's (its edges, its air film, its adhesion well) and the bottom
wafer's (its rigidity and its support). The gap ``g = u_top − (s + u_b)`` is the
time-stepped unknown; the bottom wafer bends by ``u_b`` away from its natural shape s::

    w − Δ(g + s + u_b) = 0,   D Δw − v − G − Matt(g) = 0              (top, eq. II.7)
    w_b − Δu_b = 0,           D_b Δw_b + v + Matt(g) − G_b = 0        (bottom: −p, −Matt,
                                                                        its own weight)
    ∇·(m ∇v) − 12 η g_t = 0,  m = (g + p)³                            (Reynolds)

with the Kirchhoff free-edge closure of :mod:`bondlab.sim.problem2d` on both plates'
free edges. The bottom wafer's support (``substrate.support``) acts on the lines x = 0
and x = L across the beam: ``clamped`` (u_b = 0, ∂x u_b = 0 on both), ``spacer`` (the
same, and u_b = H on the line nearest ``spacer_x``, Fig. IV.31), ``free`` (u_b = 0 on the
start line, where the pair's mid-plane keeps its slope, ∂x(u_top + u_b) = 0, and free
elsewhere: two identical free wafers are the symmetric pair), ``chuck`` (lying on a flat
rigid chuck at altitude 0: pressed on it on the start line, s + u_b = 0 with no moment,
free on the far line and the long sides, and pushed up where it would sink into the
chuck by the one-sided contact pressure of :func:`bondlab.sim.pair.chuck_pressure`, as in
1D; full Newton steps, the contact's stiffness changing within a step).
"""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from bondlab.errors import InputError, SolverError
from bondlab.params import Scene
from bondlab.sim.discrete import AdhesionWell
from bondlab.sim.grid import Grid1D
from bondlab.sim.linalg import SparseNewton
from bondlab.sim.pair import (
    CHUCK_SMOOTHING,
    CHUCK_STIFFNESS,
    BondingPair1D,
    chuck_pressure,
    chuck_pressure_slope,
)
from bondlab.sim.problem2d import BondingProblem2D

__all__ = ["BondingPair2D", "bottom_scene"]


def bottom_scene(scene: Scene) -> Scene:
    """The bottom wafer as a plate: its thickness and E, flat (u_b is measured from its
    natural shape), no cavities; the start line clamped unless the support is ``free`` or
    ``chuck`` (a pivot there, the far line free)."""
    sub = scene.substrate
    free = sub.support in ("free", "chuck")
    bottom = scene.with_overrides([
        f"plate.thickness={sub.thickness}", f"plate.E={sub.E}", "substrate.shape=flat",
        "substrate.deformable=false", f"edges.start={'pivot' if free else 'clamped'}",
        f"edges.far={'free' if free else 'pivot'}"])
    return dataclasses.replace(bottom, cavities=())


def _interleave(slots: list[sp.spmatrix]) -> sp.csr_matrix:
    """Rows of three (n × m) blocks interleaved as rows 3k, 3k + 1, 3k + 2."""
    n = slots[0].shape[0]
    perm = np.arange(3 * n).reshape(3, n).T.ravel()
    return sp.vstack(slots, format="csr")[perm]


class BondingPair2D(SparseNewton, AdhesionWell):
    """Two plates on a tensor grid: the top wafer and a deformable bottom wafer (2D).

    Parameters
    ----------
    scene : Scene
        A scene with ``substrate.deformable = true`` and a finite width.
    grid : Grid1D
        Nodes along x.
    y : ndarray
        Nodes across the beam (as :class:`BondingProblem2D`).
    symmetric : bool
        Half the beam with a symmetry line at y[0].
    front_tol : float
        Front threshold, m.

    Notes
    -----
    The state is the top group, (g, w, v) per node, then the bottom group, (u_b, w_b, 0)
    per node; ``n``, ``ny`` and ``s`` count both groups (``ny`` rows each of ``nx``
    nodes, twice over), which is the view of the stepper, the regrid and the trackers:
    slot 0 of the top group is the gap itself (``s`` = 0), and the bottom group's
    algebraic u_b is seen over a "substrate" at −1 m. The real gap's positivity is
    checked in the residual.
    """

    def __init__(self, scene: Scene, grid: Grid1D, y: np.ndarray, symmetric: bool,
                 front_tol: float = 15e-9):
        if scene.substrate.support == "chuck" and scene.gravity.g <= 0.0:
            raise InputError(scene.source, "gravity.g", "> 0 for a bottom wafer lying on a "
                             "chuck (its weight holds it there)", scene.gravity.g)
        self.scene, self.grid = scene, grid
        self.top = BondingProblem2D(scene, grid, y, symmetric, front_tol=front_tol)
        self.bot = BondingProblem2D(bottom_scene(scene), grid, y, symmetric)
        t, sub, pl = self.top, scene.substrate, scene.plate
        self.Ea, self.z0, self.beta, self.eta = t.Ea, t.z0, t.beta, t.eta
        self.front_tol, self.adhesive, self.depth = front_tol, t.adhesive, t.depth
        self.D, self.D_b = t.D, self.bot.D
        self.G, self.G_b = t.G, -pl.rho * scene.gravity.g * sub.thickness
        self.support, self.H = sub.support, sub.spacer_height
        self.symmetric, self.nx, self.N = symmetric, t.nx, t.n
        self.n, self.ny = 2 * t.n, 2 * t.ny
        self.y = np.concatenate([t.y, t.y])  # the remap's view: two groups of rows
        self.row_y = t.y  # the rows of the gap (row_fronts, field)
        self.s_nat = t.s.copy()
        self.s = np.concatenate([np.zeros(t.n), np.full(t.n, -1.0)])
        self.k_spacer = int(np.argmin(np.abs(grid.x - sub.spacer_x)))
        #: Contact stiffness of the chuck, Pa/m (:data:`bondlab.sim.pair.CHUCK_STIFFNESS`).
        self.chuck_stiffness = CHUCK_STIFFNESS
        self._build()
        self._lu = None
        self.factorizations = 0

    # -- the linear part ----------------------------------------------------------------
    def _bottom_rows(self):
        """The bottom wafer's curvature and plate rows (N × 3N each, its own layout), its
        plate nodes, and the same rows as the energy form sees them."""
        b, N = self.bot, self.N
        A = b._A.tolil()
        if self.support in ("clamped", "spacer"):  # far line clamped: w_b = 2 (u_{e−1} − u_e)/h_e²
            he = b.hx[-1]
            for k in np.nonzero(b.far_node)[0]:
                A[3 * k + 1, 3 * k] += 2.0 / he**2
                A[3 * k + 1, 3 * (k - 1)] -= 2.0 / he**2
        A = A.tocsr()
        plate = b._plate_rows.copy()
        spacer = (b.i_of == self.k_spacer) if self.support == "spacer" else np.zeros(N, bool)
        plate &= ~spacer
        keep_uw = sp.diags(np.tile([1.0, 1.0, 0.0], N))  # drop the bottom's own v
        curv, prow = A[1::3] @ keep_uw, A[2::3] @ keep_uw
        prow = sp.diags((~spacer).astype(float)) @ prow + sp.csr_matrix(
            (np.ones(spacer.sum()), (np.nonzero(spacer)[0], 3 * np.nonzero(spacer)[0])),
            shape=(N, 3 * N))
        self.bottom_form = SimpleNamespace(  # for the energy audit (energy.elastic_form)
            _A=_interleave([sp.csr_matrix((N, 3 * N)), curv, prow]), _b=np.zeros(3 * N),
            _plate_rows=plate, n=N, y=b.y, grid=b.grid, symmetric=b.symmetric)
        return curv, prow, plate, spacer

    def _build(self):
        t, N = self.top, self.N
        ucol = sp.diags(np.tile([1.0, 0.0, 0.0], N))
        fixed_rows = np.zeros(3 * N)
        fixed_rows[3 * np.nonzero(t.u_fixed)[0] + 2] = 1.0  # g = z0 (+ lift) there
        A_tt = t._A
        A_tb = sp.diags(1.0 - fixed_rows) @ A_tt @ ucol  # u_top = g + s + u_b
        s_vec = np.zeros(3 * N)
        s_vec[0::3] = self.s_nat
        b_t = t._b + A_tt @ s_vec
        curv, prow, plate, spacer = self._bottom_rows()
        self.plate_b = plate
        dummy = sp.csr_matrix((np.ones(N), (np.arange(N), 3 * np.arange(N) + 2)),
                              shape=(N, 3 * N))
        coup_v = sp.csr_matrix((plate.astype(float), (np.arange(N), 3 * np.arange(N) + 2)),
                               shape=(N, 3 * N))  # + v on the bottom's plate rows
        zero = sp.csr_matrix((N, 3 * N))
        b_b = np.zeros((N, 3))
        b_b[:, 0] = np.where(plate, -self.G_b, 0.0) - np.where(spacer, self.H, 0.0)
        if self.support == "chuck":  # pressed on the chuck on the start line: s + u_b = 0
            b_b[t.start_node, 0] = self.s_nat[t.start_node]
        if self.support == "free":  # start line: (g + s + 2 u_b)_x = 0, not w_b's row
            curv, coup_s, c_s = self._midplane_rows(curv)
        else:
            coup_s, c_s = zero, np.zeros(N)
        b_b[:, 1] = c_s
        A_bt = _interleave([coup_v, coup_s, zero])
        A_bb = _interleave([prow, curv, dummy])
        self._A = sp.bmat([[A_tt, A_tb], [A_bt, A_bb]], format="csr")
        self._b = np.concatenate([b_t, b_b.ravel()])
        self._plate_t = t._plate_rows

    def _midplane_rows(self, curv):
        """Replace the bottom's curvature rows on the start line by the mid-plane slope."""
        t, N = self.top, self.N
        start = np.nonzero(t.start_node)[0]
        h0 = t.hx[0]
        keep = np.ones(N)
        keep[start] = 0.0
        r = np.concatenate([start, start, start, start])
        c = np.concatenate([3 * start, 3 * (start + 1), 3 * start, 3 * (start + 1)])
        v = np.concatenate([np.full(start.size, -1.0 / h0), np.full(start.size, 1.0 / h0),
                            np.full(start.size, -2.0 / h0), np.full(start.size, 2.0 / h0)])
        top_part = sp.csr_matrix((v[: 2 * start.size], (r[: 2 * start.size],
                                                         c[: 2 * start.size])), (N, 3 * N))
        bot_part = sp.csr_matrix((v[2 * start.size:], (r[2 * start.size:],
                                                        c[2 * start.size:])), (N, 3 * N))
        c_s = np.zeros(N)
        c_s[start] = (self.s_nat[start + 1] - self.s_nat[start]) / h0
        return sp.diags(keep) @ curv + bot_part, top_part, c_s

    # -- the nonlinear residual and its Jacobian --------------------------------------
    def split(self, y: np.ndarray):
        """(g, w, v, u_b, w_b) of a state, each per node."""
        Y = y.reshape(2, self.N, 3)
        return Y[0, :, 0], Y[0, :, 1], Y[0, :, 2], Y[1, :, 0], Y[1, :, 1]

    def _film(self, g, v):
        t = self.top
        ga = g + self.depth
        mf = 0.5 * (ga[t.fa] ** 3 + ga[t.fb] ** 3)
        return ga, mf, (v[t.fb] - v[t.fa]) / t.fh

    def residual(self, y: np.ndarray, udot: np.ndarray) -> np.ndarray:
        """Residual of both plates and the air, shape (6N,)."""
        g, _, v, _, _ = self.split(y)
        if np.min(g) <= 0.0:
            return np.full(6 * self.N, np.nan)  # a negative gap: the step is refused
        t, N = self.top, self.N
        F = (self._A @ y + self._b).reshape(2, N, 3)
        matt, _ = self.attraction(g)
        F[0, :, 2] -= np.where(self._plate_t, matt, 0.0)
        F[1, :, 0] += np.where(self.plate_b, matt, 0.0)
        if self.support == "chuck":
            F[1, :, 0] -= np.where(self.plate_b, self._on_chuck(y)[0], 0.0)
        _, mf, grad = self._film(g, v)
        div = np.zeros(N)
        np.add.at(div, t.fa, mf * grad / t.fdca)
        np.add.at(div, t.fb, -mf * grad / t.fdcb)
        F[0, :, 0] += np.where(t._reynolds_rows, div - 12.0 * self.eta * udot[:N], 0.0)
        return F.ravel()

    def jacobian(self, y: np.ndarray, c_udot: float) -> sp.csc_matrix:
        """Sparse ∂F/∂y + c_udot ∂F/∂g_t."""
        t, N = self.top, self.N
        g, _, v, _, _ = self.split(y)
        _, dmatt = self.attraction(g)
        ga, mf, grad = self._film(g, v)
        dm = 1.5 * ga**2
        fa, fb = t.fa, t.fb
        ka, kb = t._reynolds_rows[fa], t._reynolds_rows[fb]
        ca, cb, gv = 1.0 / t.fdca, 1.0 / t.fdcb, mf / t.fh
        rows = [3 * fa] * 4 + [3 * fb] * 4
        cols = [3 * fb + 2, 3 * fa + 2, 3 * fa, 3 * fb] * 2
        vals = [gv * ca, -gv * ca, grad * dm[fa] * ca, grad * dm[fb] * ca,
                -gv * cb, gv * cb, -grad * dm[fa] * cb, -grad * dm[fb] * cb]
        masks = [ka] * 4 + [kb] * 4
        r = [a[m] for a, m in zip(rows, masks, strict=True)]
        c = [a[m] for a, m in zip(cols, masks, strict=True)]
        d = [a[m] for a, m in zip(vals, masks, strict=True)]
        k = np.arange(N)
        rr, pt, pb = t._reynolds_rows, self._plate_t, self.plate_b
        r += [3 * k[rr], 3 * k[pt] + 2, 3 * (N + k[pb])]
        c += [3 * k[rr], 3 * k[pt], 3 * k[pb]]
        d += [np.full(rr.sum(), -12.0 * self.eta * c_udot), -dmatt[pt], dmatt[pb]]
        if self.support == "chuck":
            r.append(3 * (N + k[pb]))
            c.append(3 * (N + k[pb]))
            d.append(self._on_chuck(y)[1][pb])
        J = self._A + sp.csr_matrix((np.concatenate(d), (np.concatenate(r),
                                                         np.concatenate(c))),
                                    shape=(6 * N, 6 * N))
        return J.tocsc()

    def _on_chuck(self, y: np.ndarray):
        """The chuck's upward pressure on the bottom wafer at every node and its
        stiffness −∂P/∂z (:func:`bondlab.sim.pair.chuck_pressure`), Pa and Pa/m."""
        z = self.s_nat + self.split(y)[3]
        return (chuck_pressure(z, self.chuck_stiffness),
                chuck_pressure_slope(z, self.chuck_stiffness))

    def newton_update(self, y: np.ndarray, c_udot: float, F: np.ndarray,
                      first: bool = True) -> np.ndarray:
        """−J⁻¹F (:class:`~bondlab.sim.linalg.SparseNewton`); on a chuck a fresh
        factorisation every iteration (the contact's stiffness changes within a step)."""
        return super().newton_update(y, c_udot, F, first or self.support == "chuck")

    # -- start, fronts, profiles --------------------------------------------------------
    def initial_state(self) -> np.ndarray:
        """The 1D pair's start (:meth:`BondingPair1D.initial_state`) on every row; a
        supported bottom wafer is then put at rest on its support in 2D (v = Matt = 0)."""
        one = BondingPair1D(self.scene, self.grid).initial_state().reshape(2, self.nx, 3)
        Y = np.zeros((2, self.top.ny, self.nx, 3))
        Y[:, :, :, 0] = one[:, None, :, 0]
        y = Y.ravel()
        if self.support != "free":
            y = self.bottom_at_rest(y)
        return self._consistent(y)

    def bottom_at_rest(self, y: np.ndarray) -> np.ndarray:
        """``y`` with the bottom wafer at rest on its support under its own weight, the
        top group as it is (v and Matt left out: the bottom rows are then linear, but for
        the chuck's contact, solved by Newton from just inside the chuck, as in 1D, until
        the update is below 1e-13 m).

        Raises
        ------
        SolverError
            The wafer does not come to rest on the chuck (no convergence in 100 steps).
        """
        N3, A = 3 * self.N, self._A
        y = y.copy()
        rhs = -(self._b[N3:] + A[N3:, :N3] @ np.where(np.arange(N3) % 3 == 2, 0.0, y[:N3]))
        A_bb = A[N3:, N3:].tocsc()
        if self.support != "chuck":
            y[N3:] = spsolve(A_bb, rhs)
            return y
        rows = 3 * np.nonzero(self.plate_b)[0]
        y[N3::3] = -2.0 * CHUCK_SMOOTHING - np.min(self.s_nat)  # just inside it (as 1D)
        for _ in range(100):
            P, k = self._on_chuck(y)
            F = A_bb @ y[N3:] - rhs
            F[rows] -= P[self.plate_b]
            J = A_bb + sp.csc_matrix((k[self.plate_b], (rows, rows)), shape=A_bb.shape)
            dy = spsolve(J, -F)
            y[N3:] += dy
            if np.max(np.abs(dy[0::3])) < 1e-13:
                return y
        raise SolverError("the bottom wafer does not come to rest on the chuck "
                          "(Newton, 100 steps)", {"support": "chuck"})

    def _consistent(self, y: np.ndarray, c_udot: float = 1e12, max_iter: int = 200):
        """The start made consistent: w, v, the bottom wafer and the algebraic gaps (the
        reservoir edges') solved with the gap elsewhere held (a step of 1e-12 s), by Newton
        damped so that no gap inside the well moves by more than β/5 per iteration.

        Started with w = v = 0, the first step's Newton otherwise throws the free side
        edges' gaps across the well, where the two plates in series (half the stiffness
        of one on a rigid wafer) snap to and fro and Newton cycles.
        """
        g0 = self.split(y)[0].copy()
        udot = np.zeros(2 * self.N)
        for _ in range(max_iter):
            udot[: self.N] = c_udot * (self.split(y)[0] - g0)
            F = self.residual(y, udot)
            if not np.all(np.isfinite(F)):
                break
            dy = self.newton_update(y, c_udot, F, first=True)
            g, dg = self.split(y)[0], self.split(dy)[0]
            room = 0.2 * np.maximum(self.beta, 0.5 * np.abs(g - self.z0))
            y = y + min(1.0, float(np.min(room / np.maximum(np.abs(dg), 1e-300)))) * dy
            if np.max(np.abs(dg)) < 1e-3 * self.beta:
                return y
        raise SolverError("no consistent start of the two-plate problem",
                          {"max_update_m": float(np.max(np.abs(dg)))})

    def profile(self, y: np.ndarray):
        """(x, gap, pressure) along the centre row."""
        g, _, v, _, _ = self.split(y)
        j = 0 if self.symmetric else self.top.ny // 2
        G, V = g.reshape(self.top.ny, self.nx), v.reshape(self.top.ny, self.nx)
        return self.grid.x, G[j].copy(), V[j].copy()

    def field(self, y: np.ndarray):
        """(x, y, gap, pressure) on every row, as :meth:`BondingProblem2D.field`: the gap
        u_top − u_bottom and the air pressure are (ny, nx) arrays."""
        g, _, v, _, _ = self.split(y)
        ny = self.top.ny
        return (self.grid.x, np.asarray(self.row_y), g.reshape(ny, self.nx).copy(),
                v.reshape(ny, self.nx).copy())

    def row_fronts(self, gap: np.ndarray) -> np.ndarray:
        """The front on every row of the top group, m."""
        return self.top.row_fronts(np.asarray(gap)[: self.N])

    def leading_front(self, gap: np.ndarray) -> float:
        """The front furthest from the start edge, m."""
        return float(np.max(self.row_fronts(gap)))
