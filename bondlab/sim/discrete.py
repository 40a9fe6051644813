"""What every discrete bonding problem offers, and the pieces the 1D and 2D ones share.

:class:`DiscreteProblem` is the protocol the stepper, the static solver, the controller
and the travelling-wave solver rely on; :class:`~bondlab.sim.problem.BondingProblem1D`
and :class:`~bondlab.sim.problem2d.BondingProblem2D` implement it. :class:`AdhesionWell`
is the adhesion well of both (eq. II.6), and :func:`remap_state` moves a state onto
another problem's nodes (after a regrid, or between two travelling-wave windows).

Nodes are numbered row by row, ``k = j · nx + i`` for x-node i on row j (a 1D problem is
one row), with the three unknowns (u, w, v) interleaved per node.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from scipy.interpolate import CubicSpline

from bondlab.params import Scene
from bondlab.sim.grid import Grid1D

__all__ = ["AdhesionWell", "DiscreteProblem", "remap_state"]

_EXP_CAP = 600.0  # exp(-600) is still a normal double: no underflow under seterr(all="raise")


@runtime_checkable
class DiscreteProblem(Protocol):
    """A scene discretised on a grid: residual, Jacobian, initial state and fronts.

    Attributes
    ----------
    scene : Scene
    grid : Grid1D
        Nodes along the propagation direction x.
    n, nx, ny : int
        Nodes in all, along x, and rows across the beam (1 in 1D).
    s : ndarray
        Substrate altitude at every node, m (the gap is ``u − s``).
    adhesive : ndarray
        1 where the surfaces can bond (no cavity), 0 in a cavity, at every node.
    z0, beta, Ea, eta, front_tol : float
        Well position and width, adhesion energy, air viscosity, front threshold.
    """

    scene: Scene
    grid: Grid1D
    n: int
    nx: int
    ny: int
    s: np.ndarray
    adhesive: np.ndarray
    z0: float
    beta: float
    Ea: float
    eta: float
    front_tol: float

    def residual(self, y: np.ndarray, udot: np.ndarray) -> np.ndarray:
        """F(y, u_t), shape (3n,)."""

    def jacobian(self, y: np.ndarray, c_udot: float):
        """∂F/∂y + c_udot ∂F/∂u_t (banded array in 1D, sparse matrix in 2D)."""

    def newton_update(self, y: np.ndarray, c_udot: float, F: np.ndarray,
                      first: bool = True) -> np.ndarray:
        """The Newton correction −J⁻¹F."""

    def initial_state(self) -> np.ndarray:
        """The scene's initial plate, shape (3n,)."""

    def profile(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, gap, pressure) along the centre line."""

    def leading_front(self, gap: np.ndarray) -> float:
        """The front furthest from the start edge, m."""

    def row_fronts(self, gap: np.ndarray) -> np.ndarray:
        """The front on every row, m."""


class AdhesionWell:
    """The adhesion well Matt(g) of eq. II.6, shared by the 1D and 2D problems.

    A mixin: the problem carries ``Ea``, ``z0``, ``beta`` (which the static solver's
    continuation changes in place) and ``adhesive`` (1 where the substrate bonds, 0 over
    cavities).
    """

    Ea: float
    z0: float
    beta: float
    adhesive: np.ndarray

    def attraction(self, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Matt(g) (eq. II.6) and its derivative; zero inside cavities.

        Parameters
        ----------
        g : ndarray
            Gap at every node, m.

        Returns
        -------
        matt, dmatt : ndarray
            The attraction, Pa, and ∂Matt/∂g, Pa/m.
        """
        z = (g - self.z0) / self.beta
        e = np.exp(-np.minimum(z * z, _EXP_CAP))
        k = 2.0 * self.Ea / self.beta * self.adhesive
        p, dp, _ = self._contact(g)
        return -k * z * e + p, -k / self.beta * e * (1.0 - 2.0 * z * z) + dp

    def _contact(self, g: np.ndarray):
        """The substrate's contact below the well: pressure, its derivative, potential.

        The Gaussian well's repulsion is bounded (0.86 Ea/β at z = −1/√2) and vanishes
        below z0 − 3β, so a plate pressed on a crest harder than that (a wavy substrate's
        island, a free edge's corner) would fall through the substrate. Below
        g_c = z0 − 3β the substrate pushes back with p = P0 (g_c − g)² / (g g_c),
        P0 = 2 Ea/β, which is C¹ at g_c and grows without bound as g → 0; its potential
        is Φ = P0/g_c [g_c² ln(g_c/g) − 2 g_c (g_c − g) + (g_c² − g²)/2]. Zero wherever
        g ≥ g_c: a run that never goes 3β under the well is unchanged.
        """
        gc = self.z0 - 3.0 * self.beta
        zero = np.zeros_like(g)
        if gc <= 0.0 or np.min(g) >= gc:
            return zero, zero, zero
        P0 = 2.0 * self.Ea / self.beta * self.adhesive
        under = g < gc
        gs = np.where(under, np.maximum(g, 1e-6 * gc), gc)
        p = np.where(under, P0 * (gc - gs) ** 2 / (gs * gc), 0.0)
        dp = np.where(under, -P0 * (gc**2 - gs**2) / (gc * gs**2), 0.0)
        phi = np.where(under, P0 / gc * (gc**2 * np.log(gc / gs) - 2.0 * gc * (gc - gs)
                                         + 0.5 * (gc**2 - gs**2)), 0.0)
        return p, dp, phi

    def adhesion_depth(self, g: np.ndarray) -> np.ndarray:
        """How deep in the well a gap sits: W(g) = Ea exp(−z²), z = (g − z0)/β, J/m².

        The well's potential energy is −W (Matt = ∂W/∂g): −Ea where the plate is
        bonded, 0 far from the substrate and over cavities; below the well W includes
        the contact's −Φ (:meth:`_contact`).
        """
        z = (g - self.z0) / self.beta
        return self.Ea * self.adhesive * np.exp(-np.minimum(z * z, _EXP_CAP)) \
            - self._contact(g)[2]


def _row_fraction(problem) -> np.ndarray:
    """Rows as a fraction of the modelled width (half beam: from the centre line)."""
    w = problem.scene.plate.width
    if problem.symmetric:
        return (problem.y - 0.5 * w) / (0.5 * w)
    return problem.y / w


def remap_state(y: np.ndarray, old: DiscreteProblem, new: DiscreteProblem,
                along: str = "linear") -> np.ndarray:
    """A state of ``old`` moved onto the nodes of ``new`` by linear interpolation.

    Along x every row is interpolated onto the new x-nodes (both in the same frame; beyond
    the old nodes a row keeps its end value). When the rows differ (2D, another width or
    other y-nodes) the result is then interpolated across the beam, rows placed by their
    fraction of the modelled width. The altitude is moved as the gap u − s: on a shaped
    substrate a chord of u under a crest would cut into the substrate (or out of the well
    of a bonded node), and the plate would fall through the substrate there.

    Parameters
    ----------
    y : ndarray
        State of ``old``, shape (3 · old.n,).
    old, new : DiscreteProblem
    along : {"linear", "cubic"}
        How the gap is interpolated along x. ``linear`` leaves a kink at every old node:
        on a finer new grid its curvature is concentrated on one new cell, and the
        bending energy of a smooth plate moved from cells H onto cells h grows by H/h
        there (the regrids of the 2D waviness run put 7.3e-6 J into the plate that way,
        2.5 % of its dissipation). ``cubic`` is a cubic spline of the gap (C², so the moved plate
        keeps its curvature), kept above the smaller of the two old gaps around each new
        node (no undershoot into the well or the substrate); the pressure and the
        curvature unknown stay linear (the first Newton iteration makes them
        consistent).

    Returns
    -------
    ndarray
        State of ``new``, shape (3 · new.n,).
    """
    Y = y.reshape(old.ny, old.nx, 3).copy()
    Y[:, :, 0] -= np.reshape(old.s, (old.ny, old.nx))  # the gap, not the altitude
    moved = np.empty((old.ny, new.nx, 3))
    for j in range(old.ny):
        for k in range(3):
            moved[j, :, k] = np.interp(new.grid.x, old.grid.x, Y[j, :, k])
    if along not in ("linear", "cubic"):
        raise ValueError(f"remap along={along!r}: 'linear' or 'cubic'")
    if along == "cubic":
        moved[:, :, 0] = _cubic_rows(old.grid.x, Y[:, :, 0], new.grid.x)
    if old.ny == new.ny and (old.ny == 1 or np.array_equal(_row_fraction(old),
                                                           _row_fraction(new))):
        moved[:, :, 0] += np.reshape(new.s, (new.ny, new.nx))
        return moved.ravel()
    f_old, f_new = _row_fraction(old), _row_fraction(new)
    out = np.empty((new.ny, new.nx, 3))
    for i in range(new.nx):
        for k in range(3):
            out[:, i, k] = np.interp(f_new, f_old, moved[:, i, k])
    out[:, :, 0] += np.reshape(new.s, (new.ny, new.nx))
    return out.ravel()


def _cubic_rows(x_old: np.ndarray, rows: np.ndarray, x_new: np.ndarray) -> np.ndarray:
    """Every row of ``rows`` (on ``x_old``) as a not-a-knot cubic spline on ``x_new``,
    no lower than the smaller old value of the interval around each new node; beyond
    the old nodes a row keeps its end value."""
    xs = np.clip(x_new, x_old[0], x_old[-1])
    i = np.clip(np.searchsorted(x_old, xs, side="right") - 1, 0, x_old.size - 2)
    spline = CubicSpline(x_old, rows, axis=1)(xs)
    floor = np.minimum(rows[:, i], rows[:, i + 1])
    return np.maximum(spline, floor)
