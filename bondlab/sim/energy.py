"""Energy audit of a 1D or 2D time run: where the adhesion work goes (docs/physics.md §3).

The plate equation of eq. II.7 is the variation of the potential energy

    Π(u) = ∫ [ D/2 u_xx² − G u − W(g) ] dx,   W(g) = Ea exp(−z²), z = (g − z0)/β,

(δΠ/δu = D u_xxxx − G − Matt = v, Matt = ∂W/∂g, eq. II.6), and Reynolds' equation
12 η u_t = (m v_x)_x, m = (g + p)³, turns the power ∫ v u_t into dissipation and edge
work, by parts:

    dΠ/dt = − ∫ m v_x² / (12 η) dx + [ v m v_x / (12 η) ]_edges.

Over a run, then, the adhesion work A = ∫ W(t) − ∫ W(0) pays for the change of bending
energy ΔB, the change of gravitational potential ΔΓ (−G u: the plate's weight coming down
releases energy, ΔΓ < 0) and the viscous dissipation V, less the pressure work P done at
the edges; the residual ΔB + ΔΓ + V − A − P is zero for the exact solution. At a
reservoir edge v = 0 and at a watertight one the flux m v_x vanishes, so P is zero in
every time run of this model; it is reported so that the balance is complete.

The discrete sums use the dual-cell widths of the grid (the weights under which the
three-point operators are symmetric) and the face mobilities of the Reynolds rows, so the
semi-discrete balance is exact in the interior; the residual that remains measures the
time stepping, the far-edge half cell and the regrids, and vanishes with resolution.

The two-plate models (:mod:`bondlab.sim.pair`, :mod:`bondlab.sim.pair2d`) add the bottom
wafer's bending energy (from its natural shape) and its weight; the well and the air
film see the gap g = u_top − u_bottom.

In 2D (J, the whole beam: a half beam's sums are doubled) the same balance holds with
Π = ∫∫ [B(u) − G u − W(g)] dA. The plate rows of :class:`BondingProblem2D`, with the
curvature unknown eliminated through its own rows, are an affine force ``E u + f0`` per
unit area; weighted by the dual-cell areas, K = A E is symmetric (the free edges'
moment and shear closure included, see :mod:`bondlab.sim.problem2d`), so it is the
Hessian of the discrete bending energy ½ uᵀK u + uᵀ(A f0), which the audit sums. The
dissipation is summed over the faces, each with its mobility, pressure gradient, length
and transverse width.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np
import scipy.sparse as sp

from bondlab.sim.grid import dual_cell_widths
from bondlab.sim.pair import BondingPair1D, chuck_potential
from bondlab.sim.pair2d import BondingPair2D
from bondlab.sim.problem import BondingProblem1D
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.trackers import SimState, Tracker

__all__ = ["EnergyAudit", "EnergyTracker", "cell_areas", "elastic_form", "plate_energy",
           "power_balance"]


def cell_areas(problem: BondingProblem2D) -> np.ndarray:
    """Dual-cell area of every node, m² (doubled on a half beam: whole-beam sums)."""
    area = np.kron(dual_cell_widths(problem.y), dual_cell_widths(problem.grid.x))
    return 2.0 * area if problem.symmetric else area


def elastic_form(problem: BondingProblem2D):
    """The 2D plate's bending energy as a quadratic form of the free altitudes (cached).

    Returns
    -------
    plate : ndarray of bool
        The nodes with a plate row (altitude not imposed).
    K_pp, K_pf : sparse matrix
        Area-weighted elastic stiffness, plate × plate (symmetric) and plate × imposed.
    c : ndarray
        Area-weighted constant force of the plate rows (a given edge moment, a clamp).
    """
    cached = getattr(problem, "_elastic_form_cache", None)
    if cached is not None:
        return cached
    n, A = problem.n, problem._A.tocsr()
    iu, iw, ip = 3 * np.arange(n), 3 * np.arange(n) + 1, 3 * np.arange(n) + 2
    inv_cw = sp.diags(1.0 / A[iw][:, iw].diagonal())
    Pw = A[ip][:, iw]
    E = A[ip][:, iu] - Pw @ inv_cw @ A[iw][:, iu]  # plate force per area: E u + f0
    f0 = -(Pw @ (inv_cw @ problem._b[iw]))
    plate = problem._plate_rows
    weights = sp.diags(cell_areas(problem)[plate])
    K = (weights @ E[plate]).tocsc()
    cached = (plate, K[:, np.nonzero(plate)[0]].tocsr(), K[:, np.nonzero(~plate)[0]].tocsr(),
              weights @ f0[plate])
    setattr(problem, "_elastic_form_cache", cached)  # noqa: B010  (a per-problem cache)
    return cached


def _form_energy(problem, d: np.ndarray) -> float:
    """The bending energy of the altitudes ``d`` under :func:`elastic_form`, J."""
    plate, K_pp, K_pf, c = elastic_form(problem)
    up, uf = d[plate], d[~plate]
    return float(0.5 * up @ (K_pp @ up) + up @ (K_pf @ uf + c))


def _plate_energy_2d(problem: BondingProblem2D, y: np.ndarray) -> tuple[float, float, float]:
    u = y.reshape(problem.n, 3)[:, 0]
    # from the start edge's altitude (K kills constants)
    bending = _form_energy(problem, u - (problem.s[0] + problem.z0))
    area = cell_areas(problem)
    gravity = -problem.G * float(np.sum(area * u))
    well = float(np.sum(area * problem.adhesion_depth(u - problem.s)))
    return bending, gravity, well


def _bending_1d(problem, u: np.ndarray, w_ends: np.ndarray, D: float) -> float:
    """∫ D/2 u_xx² on the 1D grid (three-point inside, the given w at the two ends)."""
    curv = w_ends.copy()
    a, b, c = problem.a[1:-1], problem.b[1:-1], problem.c[1:-1]
    curv[1:-1] = a * u[:-2] + b * u[1:-1] + c * u[2:]
    with np.errstate(under="ignore"):  # a wafer at rest on a chuck: curvatures of 1e-200
        return 0.5 * D * float(np.sum(dual_cell_widths(problem.grid.x) * curv**2))


def _pair_energy(problem: BondingPair1D, y: np.ndarray) -> tuple[float, float, float]:
    """Both plates' bending energy and weight, and the well, of a two-plate state, J/m."""
    g, w, _, ub, wb = problem.split(y)
    u_top = g + problem.s_nat + ub
    d = dual_cell_widths(problem.grid.x)
    bending = (_bending_1d(problem, u_top, w, problem.D)
               + _bending_1d(problem, ub, wb, problem.D_b))
    gravity = -float(np.sum(d * (problem.G * u_top + problem.G_b * ub)))
    if problem.support == "chuck":  # the chuck's contact potential, with the weight's
        contact = chuck_potential(problem.s_nat + ub, problem.chuck_stiffness)
        gravity += float(np.sum(d * contact))
    well = float(np.sum(d * problem.adhesion_depth(g)))
    return bending, gravity, well


def _pair2d_energy(problem: BondingPair2D, y: np.ndarray) -> tuple[float, float, float]:
    """Both plates' bending energy (each its own quadratic form, the bottom one's from
    its natural shape) and weight, and the well, of a 2D two-plate state, J."""
    g, _, _, ub, _ = problem.split(y)
    top = problem.top
    u_top = g + problem.s_nat + ub
    bending = (_form_energy(top, u_top - (top.s[0] + top.z0))
               + _form_energy(problem.bottom_form, ub))
    area = cell_areas(top)
    gravity = -float(np.sum(area * (problem.G * u_top + problem.G_b * ub)))
    if problem.support == "chuck":  # the chuck's contact potential, with the weight's
        contact = chuck_potential(problem.s_nat + ub, problem.chuck_stiffness)
        gravity += float(np.sum(area * np.where(problem.plate_b, contact, 0.0)))
    well = float(np.sum(area * problem.adhesion_depth(g)))
    return bending, gravity, well


def _power_balance_2d(problem: BondingProblem2D, y: np.ndarray) -> tuple[float, float]:
    if isinstance(problem, BondingPair2D):
        g, _, v, _, _ = problem.split(y)
        _, mf, grad = problem._film(g, v)
        problem = problem.top
    else:
        Y = y.reshape(problem.n, 3)
        v = Y[:, 2]
        _, mf, grad = problem._reynolds(Y[:, 0], v)
    area = cell_areas(problem)
    across = area[problem.fa] / problem.fdca  # each face's width across it
    k = 12.0 * problem.eta
    dissipation = float(np.sum(mf * grad**2 * problem.fh * across)) / k
    out = np.zeros(problem.n)  # air flux into every node's cell from its faces
    np.add.at(out, problem.fa, mf * grad * across)
    np.add.at(out, problem.fb, -mf * grad * across)
    fixed = problem.v_fixed  # the only cells whose flux balance is not a Reynolds row
    return dissipation, float(np.sum(v[fixed] * out[fixed])) / k


def plate_energy(problem: BondingProblem1D | BondingProblem2D,
                 y: np.ndarray) -> tuple[float, float, float]:
    """Bending energy, gravitational potential and well depth of a state, J/m (1D), J (2D).

    Parameters
    ----------
    problem : BondingProblem1D
    y : ndarray
        A state of ``problem``.

    Returns
    -------
    bending : float
        ∫ D/2 u_xx² (the three-point u_xx inside, the boundary condition's w at the ends);
        in 2D the quadratic form of :func:`elastic_form`.
    gravity : float
        ∫ −G u.
    well : float
        ∫ W(g), W = Ea exp(−z²): the adhesion work is its increase.
    """
    if isinstance(problem, BondingPair2D):
        return _pair2d_energy(problem, y)
    if isinstance(problem, BondingProblem2D):
        return _plate_energy_2d(problem, y)
    if isinstance(problem, BondingPair1D):
        return _pair_energy(problem, y)
    Y = y.reshape(problem.n, 3)
    u = Y[:, 0]
    curv = Y[:, 1].copy()
    a, b, c = problem.a[1:-1], problem.b[1:-1], problem.c[1:-1]
    curv[1:-1] = a * u[:-2] + b * u[1:-1] + c * u[2:]
    d = dual_cell_widths(problem.grid.x)
    bending = 0.5 * problem.D * float(np.sum(d * curv**2))
    gravity = -problem.G * float(np.sum(d * u))
    well = float(np.sum(d * problem.adhesion_depth(u - problem.s)))
    return bending, gravity, well


def power_balance(problem: BondingProblem1D | BondingProblem2D,
                  y: np.ndarray) -> tuple[float, float]:
    """Viscous dissipation rate and pressure power at the edges of a state, W/m (1D), W (2D).

    Returns
    -------
    dissipation : float
        ∫ m v_x² / (12 η), summed over the faces with the Reynolds rows' mobilities.
    edge_power : float
        [v m v_x / (12 η)] from the start edge to the far edge (2D: the power of the
        pressure at the reservoir edges' cells).
    """
    if isinstance(problem, BondingProblem2D | BondingPair2D):
        return _power_balance_2d(problem, y)
    Y = y.reshape(-1, 3)[: problem.nx]
    u, v = Y[:, 0], Y[:, 2]
    m = problem.air_gap(u) ** 3  # a pair's slot 0 is the gap, and air_gap takes it
    mf = 0.5 * (m[:-1] + m[1:])
    dv = np.diff(v)
    flux = mf * dv / problem.grid.h
    k = 12.0 * problem.eta
    dissipation = float(np.sum(flux * dv)) / k
    edge_power = (v[-1] * flux[-1] - v[0] * flux[0]) / k
    return dissipation, float(edge_power)


@dataclass(frozen=True)
class EnergyAudit:
    """The energy balance of a run, J per metre of width (1D) or J (2D, ``unit = "J"``).

    Attributes
    ----------
    adhesion_work : float
        A: the increase of ∫ W(g), the energy the well released.
    bending_energy : float
        ΔB, the change of the plate's bending energy.
    gravitational_potential : float
        ΔΓ, the change of ∫ −G u.
    viscous_dissipation : float
        V, the air's dissipation ∫∫ m v_x² / (12 η).
    pressure_work : float
        P, the work of the air pressure at the edges (zero at reservoir and watertight
        edges).
    t_start_s, t_end_s : float
        The span the balance covers.
    """

    adhesion_work: float
    bending_energy: float
    gravitational_potential: float
    viscous_dissipation: float
    pressure_work: float
    t_start_s: float = 0.0
    t_end_s: float = 0.0
    unit: str = "J_per_m"

    @property
    def residual(self) -> float:
        """ΔB + ΔΓ + V − A − P (zero for the exact solution), J/m."""
        return (self.bending_energy + self.gravitational_potential + self.viscous_dissipation
                - self.adhesion_work - self.pressure_work)

    @property
    def residual_rel(self) -> float:
        """|residual| / A."""
        return abs(self.residual) / abs(self.adhesion_work) if self.adhesion_work else np.inf

    @property
    def residual_rel_largest(self) -> float:
        """|residual| / the largest term (|A|, |ΔB|, |ΔΓ|, V, |P|).

        The same as :attr:`residual_rel` wherever the adhesion work is the largest term
        (a running front without gravity; with it the weight coming down adds to the
        dissipation V, a few % above A); where the energy goes elsewhere (a conformed
        plate on a waviness springing back: its bending energy dissipated in the air, the
        adhesion work near zero as one span unbonds and an island bonds) it stays the
        balance's relative error, where |residual| / A does not.
        """
        largest = max(abs(self.adhesion_work), abs(self.bending_energy),
                      abs(self.gravitational_potential), abs(self.viscous_dissipation),
                      abs(self.pressure_work))
        return abs(self.residual) / largest if largest else np.inf

    def to_dict(self) -> dict:
        """JSON-ready: every term in J/m (1D) or J (2D), the residual, ``residual_rel`` and
        ``residual_rel_largest``."""
        terms = {"adhesion_work": self.adhesion_work, "bending_energy": self.bending_energy,
                 "gravitational_potential": self.gravitational_potential,
                 "viscous_dissipation": self.viscous_dissipation,
                 "pressure_work": self.pressure_work, "residual": self.residual}
        out: dict[str, float | None] = {f"{k}_{self.unit}": float(v)
                                        for k, v in terms.items()}
        for key in ("residual_rel", "residual_rel_largest"):
            rel = getattr(self, key)
            out[key] = float(rel) if np.isfinite(rel) else None
        out.update(t_start_s=float(self.t_start_s), t_end_s=float(self.t_end_s))
        return out


def _step_integral(t1: float, t2: float, r1: float, r2: float) -> float:
    """∫ r dt over a step, r a power of t through both ends (trapezoid where it cannot be).

    After the start the dissipation decays like 1/t (an inconsistent start relaxing on
    the time scale of the step itself), where the trapezoidal rule is 20 % off over one
    step of ratio 3; a power law is exact there, and second-order accurate on a smooth
    rate as the trapezoid is.
    """
    if t1 <= 0 or r1 <= 0 or r2 <= 0 or r1 == r2:
        return 0.5 * (r1 + r2) * (t2 - t1)
    ratio = t2 / t1
    alpha = np.log(r2 / r1) / np.log(ratio)
    if abs(alpha + 1.0) < 1e-9:
        return float(r1 * t1 * np.log(ratio))
    return float(r1 * t1 * (ratio ** (alpha + 1.0) - 1.0) / (alpha + 1.0))


class EnergyTracker(Tracker):
    """Keeps the energy balance of a run (1D or 2D) at every accepted step
    (:class:`EnergyAudit`).

    The audit runs from the end of the stepper's start-up (its first two steps, 0.3 µs,
    which it accepts without an error estimate) to the last step: the start state is not
    one of the model's (w and v are 0, and at a free edge over a reservoir the edge
    node's altitude is algebraic), and the start-up steps only make it consistent. The
    energies are differences between the last state and that one; the dissipation is
    integrated over every step as a power of t through its two ends
    (:func:`_step_integral`), the edge work by the trapezoidal rule.
    """

    #: The audit starts after this many accepted steps (see the class notes).
    start_step = 2

    def __init__(self, interval: float | None = None, t_from: float = 0.0):
        super().__init__(interval)
        #: The audit starts at the first accepted step at or after this time, s (0: the
        #: end of the start-up; later: the balance of the steady part of a run alone).
        self.t_from = float(t_from)
        self._start = self._last = (0.0, 0.0, 0.0)
        self._t = self._t_start = 0.0
        self._rates = (0.0, 0.0)
        self._dissipated = self._edge_work = 0.0
        self._unit = "J_per_m"

    def initialize(self, state: SimState) -> None:
        self._seen = 0
        self._started = False
        two_d = isinstance(state.problem, BondingProblem2D | BondingPair2D)
        self._unit = "J" if two_d else "J_per_m"

    def handle(self, state: SimState):
        self._seen += 1
        if self._seen < self.start_step or state.t < self.t_from:
            return None
        problem = cast("BondingProblem1D | BondingProblem2D", state.problem)
        rates = power_balance(problem, state.y)
        energies = plate_energy(problem, state.y)
        if not self._started:
            self._started = True
            self._start, self._t_start = energies, state.t
        else:
            self._dissipated += _step_integral(self._t, state.t, self._rates[0], rates[0])
            self._edge_work += 0.5 * (self._rates[1] + rates[1]) * (state.t - self._t)
        self._t, self._rates, self._last = state.t, rates, energies
        return None

    @property
    def audit(self) -> EnergyAudit:
        """The balance from the first state to the last one handled."""
        (b0, g0, w0), (b1, g1, w1) = self._start, self._last
        return EnergyAudit(w1 - w0, b1 - b0, g1 - g0, self._dissipated, self._edge_work,
                           self._t_start, self._t, self._unit)
