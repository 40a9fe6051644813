"""The two-plate cost where the deformable bottom wafer is clamped at its ends.

A bottom wafer (rigidity D_b, natural shape s) clamped at x = 0 and x = L, and for the
``spacer`` support also lifted by H at x_s (the simulator's supports,
:class:`bondlab.sim.pair.BondingPair1D`), bonds over [0, a] with the top plate (rigidity
D, flat when free). Behind the front the two plates share the bottom's displacement u from
its natural shape: the top is bent to s'' + u'', the bottom to u''. Ahead of it the top
plate is free and straight (no weight), so the whole system is one beam u on [0, L] with
the bending moment

    M = D (s'' + u'') + D_b u''   on [0, a],        M = D_b u''   on (a, L],

piecewise linear (no load), M(x) = m0 + m1 x + f (x − x_s)₊ with f the spacer's reaction.
The clamps (u = u' = 0 at both ends) and the spacer (u(x_s) = H) fix (m0, m1, f); every
integral is closed form in s, s' (:meth:`ClampedBottom.moments`).

**The cost of advancing the front.** With the supports held fixed, bonding d a more stores
dU = El da, where U is the minimum elastic energy. The stiffness (and the natural curvature
the section feels) jumps at the front, so the cost is the jump of W − M κ across it (the
beam's configurational force: the variation of U with the interface, w and w' continuous,
M continuous) with W the energy density and κ the curvature on each side::

    El(a) = [W_L(κ_L) − M κ_L] − [W_R(κ_R) − M κ_R],
    W_L = D κ²/2 + D_b (κ − s'')²/2,  κ_L = (M + D_b s'')/(D + D_b),
    W_R = D_b (κ − s'')²/2,           κ_R = s'' + M/D_b.

Limits: M = 0 (a bottom wafer free to bend) gives D D_b/(D + D_b) · s''²/2, the free
pair's cost (:attr:`bondlab.design.substrate.Substrate.pair_factor`); D_b → ∞ (rigid) gives
D s''²/2 (IV.15, IV.16). With a flat natural shape, El = M²/2 · D/(D_b (D + D_b)).
The weight of the plates is left out here (the screen scales the cost at the front by the
rigid bottom's weight relief, :meth:`Substrate.front_cost`). The check is
``tests/design/test_clamped_pair.py``: the closed form against dU/da of a finite-difference
minimisation of the same energy.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["ClampedBottom"]

Shape = Callable[[np.ndarray], np.ndarray]


def _plus(z):
    return np.maximum(z, 0.0)


def _slope_terms(y, xs):
    """∫_0^y φ_j dt for φ = (1, t, (t − x_s)₊) (the last 0 without a spacer)."""
    z = 0.0 * y if xs is None else _plus(y - xs)
    return [y, y**2 / 2, z**2 / 2]


def _rise_terms(x, y, xs):
    """∫_0^y (x − t) φ_j dt for y ≤ x."""
    z = 0.0 * y if xs is None else _plus(y - xs)
    X = x if xs is None else x - xs
    return [x * y - y**2 / 2, x * y**2 / 2 - y**3 / 3, X * z**2 / 2 - z**3 / 3]


@dataclass(frozen=True)
class ClampedBottom:
    """A deformable bottom wafer clamped at x = 0 and x = ``length`` (module docstring).

    Parameters
    ----------
    D_b : float
        Its rigidity E_b t_b³ / (12 (1 − ν²)), N m.
    length : float
        Clamp-to-clamp length (the beam's length 2R), m.
    spacer_x : float or None
        Where the spacer lifts it (``support = "spacer"``), m; None: clamped only.
    spacer_height : float
        The lift H at ``spacer_x``, m.
    """

    D_b: float
    length: float
    spacer_x: float | None = None
    spacer_height: float = 0.0

    def moments(self, a, D: float, s: Shape, s_x: Shape) -> np.ndarray:
        """(m0, m1, f) of the moment line for bonded lengths ``a``, shape (len(a), 3).

        ``D = 0`` is the bare bottom wafer on its supports (its rest shape).
        """
        a = np.atleast_1d(np.asarray(a, dtype=float))
        L, k = self.length, 1.0 / self.D_b
        kL = 1.0 / (D + self.D_b)
        d = k - kL  # compliance removed behind the front
        xs = self.spacer_x

        def first(x, y):  # ∫_0^x c φ_j, c = k − d·1[t < y]: φ = (1, t, (t − x_s)₊)
            return [k * f - d * p for f, p in zip(_slope_terms(x, xs), _slope_terms(y, xs),
                                                  strict=True)]

        def second(x, y):  # ∫_0^x (x − t) c φ_j, y ≤ x
            return [k * f - d * p for f, p in zip(_rise_terms(x, x, xs),
                                                  _rise_terms(x, y, xs), strict=True)]

        s0, t0 = float(s(np.zeros(1))[0]), float(s_x(np.zeros(1))[0])

        def forcing1(y):  # D kL ∫_0^y s''
            return D * kL * (s_x(y) - t0)

        def forcing2(x, y):  # D kL ∫_0^y (x − t) s''(t) dt
            return D * kL * ((x - y) * s_x(y) - x * t0 + s(y) - s0)

        rows = [(first(L, a), forcing1(a)), (second(L, a), forcing2(L, a))]
        if xs is not None:
            y = np.minimum(a, xs)
            rows.append((second(xs, y), forcing2(xs, y) + self.spacer_height))
        n = len(rows)
        A = np.empty((a.size, n, n))
        rhs = np.empty((a.size, n))
        for i, (coef, force) in enumerate(rows):
            for j in range(n):
                A[:, i, j] = np.broadcast_to(coef[j], a.shape)
            rhs[:, i] = np.broadcast_to(force, a.shape)
        m = np.linalg.solve(A, rhs[..., None])[..., 0]
        return m if n == 3 else np.concatenate([m, np.zeros((a.size, 1))], axis=1)

    def moment(self, x, a, D: float, s: Shape, s_x: Shape) -> np.ndarray:
        """Bending moment M at ``x`` for bonded lengths ``a`` (same shape), N."""
        x = np.asarray(x, dtype=float)
        m = self.moments(np.broadcast_to(a, x.shape).ravel(), D, s, s_x)
        xf = x.ravel()
        kink = 0.0 if self.spacer_x is None else _plus(xf - self.spacer_x)
        return (m[:, 0] + m[:, 1] * xf + m[:, 2] * kink).reshape(x.shape)

    def cost(self, a, D: float, s: Shape, s_x: Shape, s_xx: Shape) -> np.ndarray:
        """Elastic cost El(a) of advancing the front at x = a, J m⁻² (module docstring)."""
        a = np.asarray(a, dtype=float)
        M = self.moment(a, a, D, s, s_x)
        c = np.asarray(s_xx(a), dtype=float)
        kl = (M + self.D_b * c) / (D + self.D_b)
        kr = c + M / self.D_b
        left = 0.5 * D * kl**2 + 0.5 * self.D_b * (kl - c) ** 2 - M * kl
        right = 0.5 * self.D_b * (kr - c) ** 2 - M * kr
        return left - right

    def rest(self, x, s: Shape, s_x: Shape) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The bare bottom wafer's displacement, slope and curvature on its supports
        (nothing bonded, no weight): zero unless the spacer lifts it, m, 1, m⁻¹."""
        x = np.asarray(x, dtype=float)
        if self.spacer_x is None or self.spacer_height == 0.0:
            z = np.zeros_like(x)
            return z, z, z
        m0, m1, f = self.moments(np.zeros(1), 0.0, s, s_x)[0]
        zk = _plus(x - self.spacer_x)
        k = 1.0 / self.D_b
        u = k * (m0 * x**2 / 2 + m1 * x**3 / 6 + f * zk**3 / 6)
        u_x = k * (m0 * x + m1 * x**2 / 2 + f * zk**2 / 2)
        u_xx = k * (m0 + m1 * x + f * zk)
        return u, u_x, u_xx
