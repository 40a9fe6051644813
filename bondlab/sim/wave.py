"""Travelling-wave (quasi-steady) solver: the front in the frame moving with it (1D).

For a uniform flat beam the front settles to a shape that translates at a constant speed
c. In the moving frame u_t = −c u_x, and the model of :mod:`bondlab.sim.problem` becomes a
steady problem with one more unknown, c, and one more equation that pins the front
(|g − z0| = tol, PHYSICS.md §3) at a chosen position x_f. A pseudo-transient continuation
ending in plain Newton gives the velocity; only its initial guess comes from a coarse,
short time run.

The 2D version (finite width) is not part of this release: on the 2D problem the
pseudo-transient iteration keeps drifting in the sixth digit of c and never meets its
convergence test (see the issue note).

The window runs from 10 mm behind the front (bonded, u = z0) to the scene's far edge, whose
condition (free, or a given curvature) sets the outer plate shape: the answer depends
weakly on that outer geometry (the front position x_f, i.e. the length of plate still to
bond, and the far-field curvature), and :func:`outer_sensitivity` says how much.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from bondlab.errors import InputError, SolverError
from bondlab.laws import velocity_infinite
from bondlab.params import Scene
from bondlab.sim.grid import adhesive_zone_length, zone_grid
from bondlab.sim.linalg import BAND
from bondlab.sim.problem import BondingProblem1D

__all__ = ["WaveResult", "outer_sensitivity", "travelling_wave"]


@dataclass
class WaveResult:
    """A travelling-wave solution.

    Attributes
    ----------
    velocity_m_s : float
        The wave speed c.
    front_m : float
        Where the front was pinned (lab frame, from the start edge).
    wall_s : float
    error_estimate_rel : float or None
        Richardson estimate from a solve with cells × 2.
    diagnostics : dict
    """

    scene: Scene
    model: str
    velocity_m_s: float
    front_m: float
    wall_s: float
    error_estimate_rel: float | None = None
    velocity_extrapolated_m_s: float | None = None
    profile: dict = field(default_factory=dict)
    diagnostics: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = {"scene": self.scene.name, "model": self.model, "status": "steady",
               "velocity_m_s": self.velocity_m_s, "front_center_m": self.front_m,
               "wall_s": self.wall_s, "error_estimate_rel": self.error_estimate_rel,
               "velocity_extrapolated_m_s": self.velocity_extrapolated_m_s,
               "diagnostics": self.diagnostics}
        return out


def _band_to_csr(J: np.ndarray) -> sp.csr_matrix:
    n = J.shape[0]
    rows, cols, vals = [], [], []
    k = np.arange(n)
    for off in range(-BAND, BAND + 1):
        j = k + off
        ok = (j >= 0) & (j < n)
        rows.append(k[ok])
        cols.append(j[ok])
        vals.append(J[ok, off + BAND])
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(n, n))


def _x_derivative(x: np.ndarray) -> sp.csr_matrix:
    """Central u_x on nodes (one-sided at the ends)."""
    n = x.size
    rows, cols, vals = [], [], []
    for i in range(n):
        a, b = max(i - 1, 0), min(i + 1, n - 1)
        rows += [i, i]
        cols += [a, b]
        vals += [-1.0 / (x[b] - x[a]), 1.0 / (x[b] - x[a])]
    return sp.csr_matrix((vals, (rows, cols)), shape=(n, n))


class _WaveSystem:
    """Bordered system [F(y, u_t = −c u_x); pin(y)] in (y, c)."""

    def __init__(self, problem, x_pin: float):
        self.p = problem
        n = problem.n
        x = problem.grid.x
        self.Dx = _x_derivative(x)
        self.pin = int(np.argmin(np.abs(x - x_pin)))
        self.x_pin = float(x[self.pin])
        rey = np.zeros(3 * n, bool)
        rey[3:-3:3] = True  # interior Reynolds rows (slot 0)
        self.rey = rey
        self.eta = problem.eta

    #: pseudo-time step and the state it relaxes from (pseudo-transient continuation)
    dtau = math.inf
    u_old = None

    def residual(self, y, c):
        u = y.reshape(-1, 3)[:, 0]
        udot = -c * (self.Dx @ u)
        if math.isfinite(self.dtau):
            udot = udot + (u - self.u_old) / self.dtau
        F = self.p.residual(y, udot)
        g = u[self.pin] - self.p.s[self.pin]
        return np.concatenate([F, [(g - self.p.z0 - self.p.front_tol) / self.p.z0]])

    def jacobian(self, y, c):
        n = self.p.n
        u = y.reshape(-1, 3)[:, 0]
        J = _band_to_csr(self.p.jacobian(y, 0.0))
        # 12 eta c Dx on the u columns of the Reynolds rows; ∂/∂c = 12 eta (Dx u)
        sel = np.nonzero(self.rey)[0]
        Dxu = self.Dx @ u
        Dcoo = self.Dx.tocoo()
        node_rows = sel // 3
        keep = np.isin(Dcoo.row, node_rows)
        extra = sp.csr_matrix((12.0 * self.eta * c * Dcoo.data[keep],
                               (3 * Dcoo.row[keep], 3 * Dcoo.col[keep])), shape=(3 * n, 3 * n))
        if math.isfinite(self.dtau):
            k = sel
            extra = extra + sp.csr_matrix((np.full(k.size, -12.0 * self.eta / self.dtau),
                                           (k, k)), shape=(3 * n, 3 * n))
        col_c = np.zeros(3 * n)
        col_c[sel] = 12.0 * self.eta * Dxu[node_rows]
        pin_row = sp.csr_matrix(([1.0 / self.p.z0], ([0], [3 * self.pin])), shape=(1, 3 * n))
        return sp.bmat([[J + extra, sp.csr_matrix(col_c[:, None])],
                        [pin_row, sp.csr_matrix((1, 1))]], format="csc")


def _newton(system, y, c, tol, max_iter):
    s = system.p.s
    for it in range(1, max_iter + 1):
        R = system.residual(y, c)
        J = system.jacobian(y, c)
        scale = np.asarray(abs(J).max(axis=1).todense()).ravel()
        try:
            d = splu((sp.diags(1.0 / scale) @ J).tocsc()).solve(-R / scale)
        except RuntimeError:
            return None, c, it
        dy, dc = d[:-1], d[-1]
        du = dy.reshape(-1, 3)[:, 0]
        g = y.reshape(-1, 3)[:, 0] - s
        shrink = np.where(du < 0, -0.5 * g / np.minimum(du, -1e-300), np.inf)
        lam = min(1.0, float(np.min(shrink)), 0.5 * abs(c) / max(abs(dc), 1e-300))
        y, c = y + lam * dy, c + lam * dc
        if not (np.all(np.isfinite(y)) and math.isfinite(c)) or c <= 0:
            return None, c, it
        if lam == 1.0 and np.max(np.abs(du)) < tol and abs(dc) < 1e-9 * abs(c):
            return y, c, it
    return None, c, max_iter


def _guess(scene: Scene, x_front: float, x_lab: np.ndarray):
    """Gap, pressure and speed of a coarse 1D time run when its front passed x_front.

    Only the Newton initial guess comes from time stepping (cells of 1.5 per adhesive
    zone, a fraction of a second of wall time); the answer is the steady solve's.
    """
    from bondlab.sim.run import Resolution, _run_wave

    p, a = scene.plate, scene.adhesion
    one = replace(scene, plate=replace(p, width=math.inf), cavities=(), source=scene.source)
    v_law = float(velocity_infinite(a.Ea, a.z0, scene.fluid.eta, p.D))
    t_end = 1.6 * x_front / v_law
    one = replace(one, run=replace(one.run, t_end=t_end))
    front, prof, _, _, _ = _run_wave(one, Resolution.for_scene(one, 1.5), progress=False,
                                     snapshot_interval=t_end / 80, t_end=t_end)
    t_hit = float(np.interp(x_front, front["x_front_m"], front["t_s"]))
    times = prof["t_s"].unique()
    t_snap = times[np.argmin(np.abs(times - t_hit))]
    snap = prof[prof["t_s"] == t_snap]
    x_snap = float(np.interp(t_snap, front["t_s"], front["x_front_m"]))
    xs = snap["x_m"].to_numpy() - x_snap + x_front  # shift the snapshot's front onto x_front
    gap = np.interp(x_lab, xs, snap["gap_m"].to_numpy())
    pres = np.interp(x_lab, xs, snap["pressure_Pa"].to_numpy(), left=0.0, right=0.0)
    k = np.searchsorted(front["t_s"], t_snap)
    lo, hi = max(k - 20, 0), min(k + 20, len(front) - 1)
    c = float((front["x_front_m"].iloc[hi] - front["x_front_m"].iloc[lo])
              / (front["t_s"].iloc[hi] - front["t_s"].iloc[lo]))
    return np.maximum(gap, 0.5 * a.z0), pres, c


def _solve(scene: Scene, h_fine: float, x_front: float, far_curvature: float):
    p, a = scene.plate, scene.adhesion
    ell = adhesive_zone_length(p.D, a.beta, a.Ea)
    behind = max(40 * ell, 10e-3)
    x0 = x_front - behind
    if x0 < 0:
        raise InputError(scene.source, "front", f"a front at least {behind:.3g} m from the "
                         "start edge", x_front)
    length = p.length - x0
    win = replace(scene, plate=replace(p, length=length),
                  edges=replace(scene.edges, start="pivot", start_fluid="watertight"),
                  cavities=(), source=scene.source)
    grid = zone_grid(length, h_fine, behind - 10 * ell - 2e-3, behind + 12e-3)
    prob = BondingProblem1D(win, grid)
    prob.far_curvature = far_curvature
    system = _WaveSystem(prob, behind)
    gap0, v0, c = _guess(scene, x_front, grid.x + x0 - (system.x_pin + x0 - x_front))
    y = np.zeros((grid.x.size, 3))
    y[:, 0] = prob.s[: grid.x.size] + gap0
    y[:, 2] = v0
    y = y.ravel()
    # Pseudo-transient continuation: implicit steps of the moving-frame dynamics, the speed
    # an unknown that keeps the front pinned, with growing steps; done when the state no
    # longer changes (then the pseudo-time term is negligible and y solves the steady
    # problem) or when a plain Newton solve (infinite step) converges.
    iters, dtau, pseudo_steps, rate = 0, 2e-3, 0, math.inf
    while True:
        system.dtau = dtau
        u_old = y.reshape(-1, 3)[:, 0].copy()
        system.u_old = u_old
        out, c_new, it = _newton(system, y, c, 1e-13 if not math.isfinite(dtau) else 1e-11,
                                 25)
        iters += it
        pseudo_steps += 1
        if out is None:
            if dtau < 1e-6 or pseudo_steps > 400:
                raise SolverError(
                    "travelling-wave solve did not converge",
                    {"iterations": iters, "pseudo_dt_s": dtau, "velocity_m_s": c_new,
                     "pseudo_steps": pseudo_steps, "unknowns": y.size + 1})
            dtau = 0.3 * (dtau if math.isfinite(dtau) else 10.0)
            continue
        u_new = out.reshape(-1, 3)[:, 0]
        if math.isfinite(dtau):
            slope = np.max(np.abs(system.Dx @ u_new)) * c_new
            rate = np.max(np.abs(u_new - u_old)) / dtau / slope
        dc_rel = abs(c_new - c) / c_new
        y, c = out, c_new
        if not math.isfinite(dtau) or (rate < 1e-4 and dc_rel < 2e-6):
            break
        dtau = math.inf if dtau > 50.0 else dtau * (4.0 if it <= 4 else 1.5)
    system.dtau = math.inf
    steady_residual = float(np.max(np.abs(system.residual(y, c)[:-1])))
    gap = y.reshape(-1, 3)[:, 0] - prob.s
    diag = {"newton_iterations": iters, "pseudo_steps": pseudo_steps,
            "pseudo_rate_rel": float(rate), "steady_residual": steady_residual, "nodes": prob.n}
    return c, system.x_pin + x0, diag, gap


def travelling_wave(scene: Scene, *, front_m: float | None = None,
                    far_curvature: float = 0.0, h_fine: float | None = None,
                    error_estimate: bool = True) -> WaveResult:
    """Velocity of the steady travelling front on an infinitely wide plate.

    Parameters
    ----------
    scene : Scene
        A flat, uniform scene (no cavities, flat substrate); its width is ignored.
    front_m : float, optional
        Where the front is (lab frame), m: sets the length of plate still to bond, the
        outer geometry. Default: a quarter of the beam length.
    far_curvature : float
        Curvature imposed at the far edge (0 = free edge), m⁻¹.
    h_fine : float, optional
        Cell size in the front zone (default ℓ/3, as the time stepper).
    error_estimate : bool
        Also solve with cells × 2 and report the Richardson estimate.

    Returns
    -------
    WaveResult
    """
    if scene.substrate.shape != "flat" or scene.cavities:
        raise InputError(scene.source, "substrate/cavity", "a flat beam without cavities "
                         "for the travelling-wave model (use the time-stepping models)")
    a, p = scene.adhesion, scene.plate
    h = h_fine or adhesive_zone_length(p.D, a.beta, a.Ea) / 3.0
    x_f = 0.25 * p.length if front_m is None else float(front_m)
    t0 = time.perf_counter()
    c, x_pin, diag, _ = _solve(scene, h, x_f, far_curvature)
    wall = time.perf_counter() - t0
    res = WaveResult(scene, "wave", c, x_pin, wall,
                     diagnostics={**diag, "h_fine_m": h, "far_curvature_m-1": far_curvature})
    if error_estimate:
        c2 = _solve(scene, 2 * h, x_f, far_curvature)[0]
        res.error_estimate_rel = abs(c - c2) / 3.0 / c
        res.velocity_extrapolated_m_s = c + (c - c2) / 3.0
        res.diagnostics["companion"] = {"h_fine_m": 2 * h, "velocity_m_s": c2}
    return res


def outer_sensitivity(scene: Scene, fronts_m=None, h_fine=None) -> dict:
    """How much the wave speed depends on the outer geometry (the length left to bond).

    Returns
    -------
    list of dict
        ``front_m``, ``velocity_m_s`` for each front position, and the relative spread.
    """
    p = scene.plate
    fronts = fronts_m if fronts_m is not None else np.array([0.15, 0.25, 0.4, 0.55]) * p.length
    rows = []
    for xf in fronts:
        r = travelling_wave(scene, front_m=float(xf), h_fine=h_fine, error_estimate=False)
        rows.append({"front_m": float(xf), "velocity_m_s": r.velocity_m_s})
    v = np.array([r["velocity_m_s"] for r in rows])
    return {"rows": rows, "spread_rel": float((v.max() - v.min()) / v.mean())}
