"""A scene turned into the discrete 2D system on a tensor grid (finite volumes).

The same mixed form as the 1D model (:mod:`bondlab.sim.problem`), with the curvature
unknown ``w = Δu`` (the thesis's P + Q, eq. II.15)::

    w − Δu = 0
    D Δw − v − G − Matt(g) = 0                 (plate, eq. II.7)
    ∇·(m ∇v) − 12 η u_t = 0,  m = (g + p)³     (Reynolds, eq. II.7)

(p the cavity depth.) The mobility of a face is the mean of its two nodes', except across
a cavity edge, where the two half cells carry the air in series and it is their harmonic
mean (:data:`HARMONIC_EDGES`).

Nodes sit on a tensor grid ``x_i × y_j`` (both non-uniform); every operator is the
five-point finite-volume Laplacian on the dual cells, with zero normal flux as the natural
condition (symmetry line, watertight edges). Free edges (table II.1) take the Kirchhoff
conditions with Poisson's ratio: zero bending moment, ``u_nn + ν u_tt = 0``, written
``w = (1 − ν) u_tt`` (u_tt is a tangential difference along the edge), and zero effective
shear, ``∂n(u_nn + (2 − ν) u_tt) = 0``, which enters the plate equation's boundary flux
as ``∂n w = −(1 − ν) ∂n u_tt``. At a free–free corner both moments vanish: w = 0, and
the tangential differences end on half-cell rows there (no corner force, u_xy = 0), so
that the plate operator, weighted by the cell areas, is symmetric: the gradient of a
discrete bending energy, which the energy audit sums (:mod:`bondlab.sim.energy`). A far
edge may also carry a given moment (``far_curvature``), the outer plate's, when the
travelling-wave solver cuts the plate ahead of the front.

The Jacobian is assembled sparse (its linear part once), and factorised by SuperLU; within
a time step the factorisation is reused (chord Newton).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from bondlab.masks import cavity_depth
from bondlab.params import Scene
from bondlab.sim.discrete import AdhesionWell
from bondlab.sim.fronts import gap_front
from bondlab.sim.grid import Grid1D, dual_cell_widths
from bondlab.sim.linalg import SparseNewton
from bondlab.sim.problem import BondingProblem1D, substrate_profile

__all__ = ["BondingProblem2D"]

#: Face mobility across a cavity edge: the harmonic mean of the two half cells' (True)
#: or their mean (False, the scheme before; kept to measure the difference). One period
#: of S8B6 zone 1 at ℓ/3, edge spacing 2, 1, ½, ¼, ⅛ x cells: 65.56, 66.30, 66.46, 66.44,
#: 66.46 mm/s harmonic; 75.48, 70.87, 68.63, 67.51, 66.99 with the mean (first order in
#: the edge spacing): ``python bench/patterns.py --edges tournament_S8B6_z1``.
HARMONIC_EDGES = True


def _dual_widths(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.diff(z), dual_cell_widths(z)


def _rows(mask: np.ndarray, M: sp.spmatrix) -> sp.csr_matrix:
    """M with the rows outside ``mask`` zeroed."""
    return sp.diags(mask.astype(float)) @ M


def _second_difference_1d(z: np.ndarray) -> sp.csr_matrix:
    """Three-point f'' on nodes z, and the half-cell rows 2 (f₁ − f₀)/h₀² at both ends.

    The end rows are the finite-volume second difference of the end node's half cell with
    no flux through its outer side, so the operator is symmetric under the dual-cell
    widths (d_i T_ij = d_j T_ji). They enter the free edges' shear only at a free–free
    corner, where the corner condition u_xy = 0 (no corner force) makes them consistent,
    and on a symmetry line (f'(z₀) = 0); with them the plate operator is the gradient of a
    discrete bending energy (:mod:`bondlab.sim.energy`).
    """
    n = z.size
    h = np.diff(z)
    rows, cols, vals = [0, 0, n - 1, n - 1], [0, 1, n - 1, n - 2], [
        -2.0 / h[0] ** 2, 2.0 / h[0] ** 2, -2.0 / h[-1] ** 2, 2.0 / h[-1] ** 2]
    for i in range(1, n - 1):
        hm, hp = h[i - 1], h[i]
        a, cc = 2.0 / (hm * (hm + hp)), 2.0 / (hp * (hm + hp))
        rows += [i, i, i]
        cols += [i - 1, i, i + 1]
        vals += [a, -(a + cc), cc]
    return sp.csr_matrix((vals, (rows, cols)), shape=(n, n))


class BondingProblem2D(SparseNewton, AdhesionWell):
    """The discrete 2D bonding problem of a scene.

    Parameters
    ----------
    scene : Scene
        A scene of finite width.
    grid : Grid1D
        Nodes along the propagation (x, from the start edge).
    y : ndarray
        Nodes across the beam, in the scene's frame (0 = lower long edge). For a
        ``symmetric`` problem they run from the centre line w/2 to the free edge w.
    symmetric : bool
        Solve half the beam with a symmetry line at y[0].
    static : bool
        The static blade equilibrium (far edge pivots at z0 + tb, u_t = 0).
    front_tol : float
        Threshold of the front definition, m (table II.2: 15 nm).
    far_curvature : float
        Bending curvature imposed on a free far edge, u_xx + ν u_yy = κ (m⁻¹; 0: moment
        free). The travelling-wave solver uses it to match an outer plate shape.
    """

    def __init__(self, scene: Scene, grid: Grid1D, y: np.ndarray, symmetric: bool,
                 static: bool = False, front_tol: float = 15e-9, far_curvature: float = 0.0):
        self.scene, self.grid, self.static = scene, grid, static
        self.far_curvature = float(far_curvature)
        self.y = np.asarray(y, dtype=float)
        self.symmetric, self.front_tol = symmetric, front_tol
        pl, ad = scene.plate, scene.adhesion
        self.D, self.G, self.eta, self.nu = pl.D, scene.G, scene.fluid.eta, pl.nu
        self.Ea, self.z0, self.beta = ad.Ea, ad.z0, ad.beta
        self.tb = scene.blade.thickness
        x = grid.x
        self.nx, self.ny = x.size, self.y.size
        self.n = self.nx * self.ny
        s1, sx1 = substrate_profile(scene, x)
        self.s = np.tile(s1, self.ny)
        self._s1, self._sx0 = s1, sx1[0]
        self.depth = cavity_depth(scene, x, self.y).ravel()
        self.adhesive = (self.depth == 0.0).astype(float)
        ed = scene.edges
        self.far = "blade" if static else ed.far
        self.start = ed.start
        self._classify(ed, static)
        self._faces()
        self._build_linear()
        self._lu = None
        self.factorizations = 0

    # -- geometry -------------------------------------------------------------------
    def _classify(self, ed, static):
        nx, ny = self.nx, self.ny
        k = np.arange(self.n)
        i, j = k % nx, k // nx
        self.i_of, self.j_of = i, j
        sides_free = ed.sides == "free"
        top_free = (j == ny - 1) & sides_free
        bottom_free = (j == 0) & sides_free & (not self.symmetric)
        self.top_free, self.bottom_free = top_free, bottom_free
        self.side_free = top_free | bottom_free
        self.start_node = i == 0
        self.far_node = i == nx - 1
        self.far_free = self.far_node & (self.far == "free")
        self.u_fixed = self.start_node | (self.far_node & (self.far != "free"))
        fluid_res = np.zeros(self.n, bool)
        if ed.start_fluid == "reservoir":
            fluid_res |= self.start_node
        if ("reservoir" if static else ed.far_fluid) == "reservoir":
            fluid_res |= self.far_node
        if ed.sides_fluid == "reservoir":
            fluid_res |= self.side_free
        self.v_fixed = fluid_res

    def _faces(self):
        nx, ny = self.nx, self.ny
        hx, dxc = _dual_widths(self.grid.x)
        hy, dyc = _dual_widths(self.y)
        self.hx, self.dxc, self.hy, self.dyc = hx, dxc, hy, dyc
        ix, jx = (a.ravel() for a in np.meshgrid(np.arange(nx - 1), np.arange(ny)))
        iy, jy = (a.ravel() for a in np.meshgrid(np.arange(nx), np.arange(ny - 1)))
        ax, ay = jx * nx + ix, jy * nx + iy
        self.fa = np.concatenate([ax, ay])
        self.fb = np.concatenate([ax + 1, ay + nx])
        self.fh = np.concatenate([hx[ix], hy[jy]])
        self.fdca = np.concatenate([dxc[ix], dyc[jy]])
        self.fdcb = np.concatenate([dxc[ix + 1], dyc[jy + 1]])
        # faces across a cavity edge (the depth jumps): the two half cells carry the air
        # in series there, so their mobility is the harmonic mean (_face_mobility)
        self.fjump = self.depth[self.fa] != self.depth[self.fb]

    def _laplacian(self) -> sp.csr_matrix:
        fa, fb, fh = self.fa, self.fb, self.fh
        ca, cb = 1.0 / (fh * self.fdca), 1.0 / (fh * self.fdcb)
        rows = np.concatenate([fa, fa, fb, fb])
        cols = np.concatenate([fb, fa, fa, fb])
        vals = np.concatenate([ca, -ca, cb, -cb])
        return sp.csr_matrix((vals, (rows, cols)), shape=(self.n, self.n))

    def _tangential(self):
        """u_xx along x (for edges parallel to x) and u_yy along y, at every node."""
        Txx1 = _second_difference_1d(self.grid.x)
        Tyy1 = _second_difference_1d(self.y)
        Txx = sp.kron(sp.identity(self.ny), Txx1, format="csr")
        Tyy = sp.kron(Tyy1, sp.identity(self.nx), format="csr")
        return Txx, Tyy

    def _build_linear(self):
        """Linear part of the residual, F = A y + b + (nonlinear terms)."""
        n, D, nu = self.n, self.D, self.nu
        L0 = self._laplacian()
        Txx, Tyy = self._tangential()
        eye = sp.identity(n, format="csr")
        Z = sp.csr_matrix((n, n))
        rows = _rows

        # curvature rows (slot 1)
        interior_def = ~(self.u_fixed | self.far_free | self.side_free)
        corner = self.far_free & self.side_free
        far_only = self.far_free & ~self.side_free
        side_only = self.side_free & ~self.far_free & ~self.u_fixed
        w_zero = self.u_fixed | corner
        Cu = -rows(interior_def, L0) - (1 - nu) * (rows(far_only, Tyy) + rows(side_only, Txx))
        Cw = rows(interior_def | far_only | side_only | w_zero, eye)
        b_c = np.zeros(n)
        if self.start == "clamped":  # w = 2 ((u1 − u0)/h0 − s_x)/h0 on the start edge
            h0 = self.hx[0]
            k0 = np.nonzero(self.start_node & ~(self.far_node & (self.far != "free")))[0]
            Cu = Cu.tolil()
            for k in k0:
                Cu[k, k] += 2.0 / h0**2
                Cu[k, k + 1] += -2.0 / h0**2
            Cu = Cu.tocsr()
            b_c[k0] = 2.0 * self._sx0 / h0
        # a far-edge moment: u_xx + nu u_yy = kappa, so w − (1 − nu) u_yy = kappa; at a
        # free–free corner u_yy + nu u_xx = 0 as well, so w = kappa / (1 + nu)
        b_c[far_only] -= self.far_curvature
        b_c[corner] -= self.far_curvature / (1.0 + nu)
        # plate rows (slot 2)
        plate = ~self.u_fixed
        Pw = D * rows(plate, L0)
        Pu = D * rows(plate, self._free_edge_shear(Txx, Tyy)) + rows(self.u_fixed, eye)
        Pv = -rows(plate, eye)
        lift = np.where(self.far_node & (self.far == "blade"), self.tb, 0.0)
        b_p = np.where(plate, -self.G, -(self.s + self.z0 + lift))
        # fluid rows (slot 0): v = 0 on reservoir edges; Reynolds elsewhere (nonlinear)
        Fv = rows(self.v_fixed, eye)
        blocks = [[Z, Z, Fv], [Cu, Cw, Z], [Pu, Pw, Pv]]
        A = sp.bmat(blocks, format="csr")
        # interleave: row slot r of node k -> 3k + r, unknown c of node k -> 3k + c
        perm = np.arange(3 * n).reshape(3, n).T.ravel()
        self._A = A[perm][:, perm].tocsr()
        self._b = np.column_stack([np.zeros(n), b_c, b_p]).ravel()
        self._reynolds_rows = ~self.v_fixed
        self._plate_rows = plate

    def _free_edge_shear(self, Txx, Tyy) -> sp.csr_matrix:
        """The free edges' boundary flux of the plate equation, −(1 − ν) ∂n u_tt / cell."""
        n, nu = self.n, self.nu

        def shifted_difference(M, shift):
            """(M u)_k − (M u)_{k−shift} as a matrix."""
            S = sp.eye(n, k=-shift, format="csr")
            return M - S @ M

        shear = sp.csr_matrix((n, n))
        if self.far_free.any():
            g = sp.diags(np.where(self.far_free, 1.0 / (self.hx[-1] * self.dxc[-1]), 0.0))
            shear = shear - (1 - nu) * (g @ shifted_difference(Tyy, 1))
        if self.top_free.any():
            g = sp.diags(np.where(self.top_free, 1.0 / (self.hy[-1] * self.dyc[-1]), 0.0))
            shear = shear - (1 - nu) * (g @ shifted_difference(Txx, self.nx))
        if self.bottom_free.any():
            g = sp.diags(np.where(self.bottom_free, 1.0 / (self.hy[0] * self.dyc[0]), 0.0))
            shear = shear - (1 - nu) * (g @ shifted_difference(Txx, -self.nx))
        return shear

    # -- model pieces (the well, Matt, is :class:`AdhesionWell`'s) ----------------------
    def _reynolds(self, u, v):
        """Face mobilities, fluxes and the rows they feed."""
        ga = u - self.s + self.depth
        mf, _, _ = self._face_mobility(ga)
        grad = (v[self.fb] - v[self.fa]) / self.fh
        return ga, mf, grad

    def _face_mobility(self, ga):
        """Mobility (g + p)³ on every face and its derivatives in u at its two nodes.

        The mean of the two nodes' mobilities, except across a cavity edge (``fjump``):
        the edge lies midway between the two nodes (:func:`bondlab.sim.stripes.
        stripe_nodes`), so the flux crosses half a cell of each gap in series, and the
        face mobility is their harmonic mean. (The mean there lets the air cross the
        bonded half cell at the cavity's mobility: the strip loses half a cell to the
        cavity, an error first order in the edge spacing.)
        """
        m = ga**3
        ma, mb = m[self.fa], m[self.fb]
        da, db = 3.0 * ga[self.fa] ** 2, 3.0 * ga[self.fb] ** 2
        if not HARMONIC_EDGES:
            return 0.5 * (ma + mb), 0.5 * da, 0.5 * db
        jump = self.fjump
        tot = np.where(jump, ma + mb, 1.0)
        mf = np.where(jump, 2.0 * ma * mb / tot, 0.5 * (ma + mb))
        wa = np.where(jump, 2.0 * mb**2 / tot**2, 0.5)
        wb = np.where(jump, 2.0 * ma**2 / tot**2, 0.5)
        return mf, wa * da, wb * db

    def residual(self, y: np.ndarray, udot: np.ndarray) -> np.ndarray:
        """Residual F(y, u_t), shape (3n,), unknowns interleaved (u, w, v) per node."""
        Y = y.reshape(self.n, 3)
        u, v = Y[:, 0], Y[:, 2]
        F = (self._A @ y + self._b).reshape(self.n, 3)
        matt, _ = self.attraction(u - self.s)
        F[:, 2] -= np.where(self._plate_rows, matt, 0.0)
        _, mf, grad = self._reynolds(u, v)
        flux = mf * grad
        div = np.zeros(self.n)
        np.add.at(div, self.fa, flux / self.fdca)
        np.add.at(div, self.fb, -flux / self.fdcb)
        F[:, 0] += np.where(self._reynolds_rows, div - 12.0 * self.eta * udot, 0.0)
        return F.ravel()

    def jacobian(self, y: np.ndarray, c_udot: float) -> sp.csc_matrix:
        """Sparse ∂F/∂y + c_udot ∂F/∂u_t."""
        n = self.n
        Y = y.reshape(n, 3)
        u, v = Y[:, 0], Y[:, 2]
        _, dmatt = self.attraction(u - self.s)
        mf, dma, dmb = self._face_mobility(u - self.s + self.depth)
        grad = (v[self.fb] - v[self.fa]) / self.fh
        fa, fb = self.fa, self.fb
        keep_a, keep_b = self._reynolds_rows[fa], self._reynolds_rows[fb]
        ra, rb = 3 * fa, 3 * fb
        ua, ub, va, vb = 3 * fa, 3 * fb, 3 * fa + 2, 3 * fb + 2
        ca, cb = 1.0 / self.fdca, 1.0 / self.fdcb
        gv = mf / self.fh
        rows = [ra, ra, ra, ra, rb, rb, rb, rb]
        cols = [vb, va, ua, ub, vb, va, ua, ub]
        vals = [gv * ca, -gv * ca, grad * dma * ca, grad * dmb * ca,
                -gv * cb, gv * cb, -grad * dma * cb, -grad * dmb * cb]
        masks = [keep_a] * 4 + [keep_b] * 4
        r = np.concatenate([a[m] for a, m in zip(rows, masks, strict=True)])
        c = np.concatenate([a[m] for a, m in zip(cols, masks, strict=True)])
        d = np.concatenate([a[m] for a, m in zip(vals, masks, strict=True)])
        k = np.arange(n)
        rr = self._reynolds_rows
        pr = self._plate_rows
        r = np.concatenate([r, 3 * k[rr], 3 * k[pr] + 2])
        c = np.concatenate([c, 3 * k[rr], 3 * k[pr]])
        d = np.concatenate([d, np.full(rr.sum(), -12.0 * self.eta * c_udot), -dmatt[pr]])
        J = self._A + sp.csr_matrix((d, (r, c)), shape=(3 * n, 3 * n))
        return J.tocsc()

    # -- fronts -------------------------------------------------------------------------
    def row_fronts(self, gap: np.ndarray) -> np.ndarray:
        """Front position on every row y_j, m."""
        G = gap.reshape(self.ny, self.nx)
        return np.array([gap_front(self.grid.x, G[j], self.z0, self.front_tol)
                         for j in range(self.ny)])

    def profile(self, y: np.ndarray):
        """(x, gap, pressure) along the centre row (y[0] for a symmetric problem)."""
        j = 0 if self.symmetric else self.ny // 2
        Y = y.reshape(self.ny, self.nx, 3)[j]
        return self.grid.x, Y[:, 0] - self._s1, Y[:, 2]

    def field(self, y: np.ndarray):
        """(x, y, gap, pressure) on every row: gap and pressure are (ny, nx) arrays (a
        symmetric problem holds the rows from the centre line to the free edge)."""
        Y = y.reshape(self.ny, self.nx, 3)
        return self.grid.x, np.asarray(self.y), Y[:, :, 0] - self._s1, Y[:, :, 2]

    def leading_front(self, gap: np.ndarray) -> float:
        """The front furthest from the start edge, m."""
        return float(np.max(self.row_fronts(gap)))

    def initial_state(self) -> np.ndarray:
        """The 1D initial profile (II.8 or II.9) on every row; w and v start at 0."""
        one = BondingProblem1D(self.scene, self.grid, static=self.static)
        u1 = one.initial_state().reshape(-1, 3)[:, 0]
        y = np.zeros((self.n, 3))
        y[:, 0] = np.tile(u1, self.ny)
        return y.ravel()
