"""The two-plate cost on a bottom wafer clamped at both ends (bondlab.design.clamped): the
configurational force against dU/da of the same energy, the supports it must honour, and
its closed-form ends (the free pair's cost at a = 0, (1 + D/D_b) × the rigid one at the
far clamp)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.integrate import trapezoid
from scipy.sparse.linalg import spsolve

from bondlab.design import substrate_of
from bondlab.design.clamped import ClampedBottom
from bondlab.design.command import with_substrate
from bondlab.design.margin import margin
from bondlab.design.substrate import Substrate
from bondlab.params import load_scene

D = 160e9 / (1 - 0.22**2) * 725e-6**3 / 12  # the thesis wafer, N m
L = 0.2
GX, GW = np.polynomial.legendre.leggauss(20)

CASES = {
    "bow, clamped": (Substrate(shape="bow", R=0.1, bow=400e-6), ClampedBottom(D, L)),
    "flat, spacer": (Substrate(), ClampedBottom(D, L, 0.085, 400e-6)),
    "bow, stiff, spacer": (Substrate(shape="bow", R=0.1, bow=200e-6),
                           ClampedBottom(3 * D, L, 0.12, 300e-6)),
    "waviness, clamped": (Substrate(shape="sinusoid", R=0.1, amplitude=20e-6, periods=2),
                          ClampedBottom(D, L)),
}


def _nodes(a: float, cb: ClampedBottom):
    """Gauss-Legendre nodes and weights on [0, L], panels split at a and the spacer."""
    cuts = sorted({0.0, a, L} | ({cb.spacer_x} if cb.spacer_x else set()))
    xs, ws = [], []
    for lo, hi in itertools.pairwise(cuts):
        for p0, p1 in itertools.pairwise(np.linspace(lo, hi, 41)):
            xs.append(0.5 * (p1 - p0) * GX + 0.5 * (p0 + p1))
            ws.append(0.5 * (p1 - p0) * GW)
    return np.concatenate(xs), np.concatenate(ws)


def _state(a: float, sub: Substrate, cb: ClampedBottom):
    """(x, weights, bonded mask, curvature of the bottom wafer, u'') from the moment line."""
    x, w = _nodes(a, cb)
    M = cb.moment(x, np.full_like(x, a), D, sub.natural_height, sub.natural_slope)
    c = sub.natural_curvature(x)
    left = x < a
    kappa = np.where(left, (M + cb.D_b * c) / (D + cb.D_b), c + M / cb.D_b)
    return x, w, left, kappa, kappa - c


def _energy(a: float, sub: Substrate, cb: ClampedBottom) -> float:
    _, w, left, kappa, u_xx = _state(a, sub, cb)
    W = np.where(left, 0.5 * D * kappa**2, 0.0) + 0.5 * cb.D_b * u_xx**2
    return float(np.sum(w * W))


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("a", [0.03, 0.07, 0.12, 0.17])
def test_the_cost_is_the_derivative_of_the_stored_energy(name, a):
    sub, cb = CASES[name]
    da = 1e-5
    dU = (_energy(a + da, sub, cb) - _energy(a - da, sub, cb)) / (2 * da)
    El = float(cb.cost(np.array([a]), D, sub.natural_height, sub.natural_slope,
                       sub.natural_curvature)[0])
    assert El == pytest.approx(dU, rel=2e-4, abs=1e-8)


@pytest.mark.parametrize("name", list(CASES))
def test_the_bottom_wafer_keeps_its_clamps_and_its_spacer(name):
    sub, cb = CASES[name]
    x, w, _, _, u_xx = _state(0.09, sub, cb)
    scale = L * float(np.max(np.abs(u_xx)))
    assert abs(np.sum(w * u_xx)) < 1e-10 * scale  # u'(L) = 0
    assert abs(np.sum(w * (L - x) * u_xx)) < 1e-10 * scale * L  # u(L) = 0
    if cb.spacer_x is not None:
        lift = np.sum(w * (cb.spacer_x - x) * u_xx * (x < cb.spacer_x))
        assert lift == pytest.approx(cb.spacer_height, rel=1e-9)


def _fd_energy(a: float, sub: Substrate, cb: ClampedBottom, n: int = 4000) -> float:
    """Minimum of the same energy by finite differences (ghost nodes for the clamps)."""
    h = L / n
    x = np.arange(n + 1) * h
    i = np.arange(n + 1)
    cols = np.stack([i - 1, i, i + 1])
    cols = np.where(cols < 0, 1, np.where(cols > n, n - 1, cols))
    vals = np.array([1.0, -2.0, 1.0])[:, None] * np.ones(n + 1) / h**2
    Dxx = sp.csr_matrix((vals.ravel(), (np.tile(i, 3), cols.ravel())), shape=(n + 1, n + 1))
    wq = np.full(n + 1, h)
    wq[[0, -1]] = h / 2
    chi = (x < a).astype(float)
    c = sub.natural_curvature(x)
    K = (Dxx.T @ sp.diags(wq * (D * chi + cb.D_b)) @ Dxx).tocsr()
    b = Dxx.T @ (wq * D * chi * c)
    free = np.arange(1, n)
    u = np.zeros(n + 1)
    u[free] = spsolve(K[free][:, free].tocsc(), -b[free])
    return float(0.5 * u @ (K @ u) + b @ u + np.sum(wq * 0.5 * D * chi * c**2))


def test_the_cost_agrees_with_a_finite_difference_minimisation():
    """Independent of the moment line: the discrete energy's staircase in a, differenced
    over 20 cells around a cell's midpoint."""
    sub, cb = CASES["bow, clamped"]
    n, m = 4000, 10
    h = L / n
    for a in (0.05, 0.1, 0.15):
        a0 = (round(a / h) + 0.5) * h
        dU = (_fd_energy(a0 + m * h, sub, cb, n) - _fd_energy(a0 - m * h, sub, cb, n)) \
            / (2 * m * h)
        El = float(cb.cost(np.array([a0]), D, sub.natural_height, sub.natural_slope,
                           sub.natural_curvature)[0])
        assert El == pytest.approx(dU, rel=1e-3)


def test_the_ends_of_a_clamped_pair_on_a_bow():
    """Nothing bonded: the bottom wafer is unloaded (M = 0), the free pair's cost
    D D_b/(D + D_b) κ²/2. All bonded between clamps in the natural shape: u = 0, M = D κ,
    El = (1 + D/D_b) D κ²/2. In between the stored energy is the rigid bottom's at the
    far clamp: ∫₀ᴸ El da = L D κ²/2."""
    sub = Substrate(shape="bow", R=0.1, bow=400e-6, clamped=ClampedBottom(2 * D, L))
    rigid = 0.5 * D * (2 * 400e-6 / 0.1**2) ** 2
    a = np.linspace(0.0, L, 4001)
    El = sub.elastic_energy(a, D)
    assert El[0] == pytest.approx(rigid * 2 / 3, rel=1e-9)
    assert El[-1] == pytest.approx(rigid * 1.5, rel=1e-9)
    assert trapezoid(El, a) == pytest.approx(L * rigid, rel=1e-6)


def test_a_rigid_bottom_is_the_limit_of_a_stiff_clamped_one():
    sub = Substrate(shape="sinusoid", R=0.1, amplitude=10e-6, periods=3)
    stiff = Substrate(shape="sinusoid", R=0.1, amplitude=10e-6, periods=3,
                      clamped=ClampedBottom(1e6 * D, L))
    a = np.linspace(0.01, 0.19, 37)
    np.testing.assert_allclose(stiff.elastic_energy(a, D), sub.elastic_energy(a, D),
                               rtol=1e-4, atol=1e-6 * float(np.max(sub.elastic_energy(a, D))))


def test_the_bow_margin_of_a_clamped_identical_pair_is_set_at_the_far_clamp():
    """El(L) = 2 × 2 D b²/R⁴ = Ea: b* = R² sqrt(Ea/(4 D)), the rigid margin / √2 (the
    rigid bottom charged before was not an upper bound of the front's cost)."""
    sc = load_scene("thesis_beam_1d").with_overrides(
        ["gravity.g=0", "substrate.deformable=true", "substrate.support=clamped"])
    sc = with_substrate(sc, 300e-6, None, None)
    sub = substrate_of(sc)
    assert sub.clamped is not None and sub.clamped.D_b == pytest.approx(sc.plate.D)
    Ea, R = sc.adhesion.Ea, sc.plate.R
    m = margin("bow", sc, sub, Ea)
    assert m["critical"] == pytest.approx(R**2 * math.sqrt(Ea / (4 * sc.plate.D)), rel=2e-3)


def test_a_spacer_lifts_the_bare_bottom_wafer_to_its_height():
    sub = Substrate(clamped=ClampedBottom(D, L, 0.085, 300e-6))
    x = np.array([0.0, 0.085, L])
    np.testing.assert_allclose(sub.height(x), [0.0, 300e-6, 0.0], atol=1e-12)
    np.testing.assert_allclose(sub.slope(np.array([0.0, L])), 0.0, atol=1e-12)
    assert sub.deviation_name == "spacer_height" and sub.deviation == 300e-6
    assert sub.with_deviation(200e-6).clamped.spacer_height == 200e-6
