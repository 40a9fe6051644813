"""Grid, operators and the analytic Jacobian of the 1D problem."""

import numpy as np
import pytest
from jacobian_check import assert_same_jacobian, fd_jacobian

from bondlab.params import Scene
from bondlab.sim.grid import adhesive_zone_length, front_zone_grid, zone_grid
from bondlab.sim.linalg import BAND, banded_solve
from bondlab.sim.problem import BondingProblem1D, substrate_profile


def test_zone_grid_is_fine_where_asked_and_smoothly_graded():
    g = zone_grid(0.2, 1e-4, 0.05, 0.08)
    h = g.h
    assert g.x[0] == 0.0 and g.x[-1] == pytest.approx(0.2)
    fine = (g.x[:-1] >= 0.05 - 1e-9) & (g.x[:-1] < 0.08 - 1e-9)
    np.testing.assert_allclose(h[fine], 1e-4, rtol=1e-9)
    assert np.all(h > 0) and np.max(h[1:] / h[:-1]) < 1.09 + 1e-9
    assert np.min(h[1:] / h[:-1]) > 1 / 1.09 - 1e-9
    # a larger fine zone keeps every fine node: regridding is exact there
    g2 = front_zone_grid(0.2, 1e-4, 0.1)
    g1 = front_zone_grid(0.2, 1e-4, 0.06)
    common = g1.x[g1.x <= 0.06 + 1e-12]
    np.testing.assert_allclose(g2.x[: common.size], common, atol=1e-15)


def test_second_derivative_exact_on_quadratics():
    g = zone_grid(0.2, 2e-4, 0.03, 0.05, growth=1.07)
    a, b, c = g.second_derivative_weights()
    f = 3.0 * g.x**2 - g.x + 1.0
    d2 = a[1:-1] * f[:-2] + b[1:-1] * f[1:-1] + c[1:-1] * f[2:]
    np.testing.assert_allclose(d2, 6.0, rtol=1e-7)


def test_adhesive_zone_length_base():
    s = Scene()
    assert adhesive_zone_length(s.plate.D, 10e-9, 0.04) == pytest.approx(0.2886e-3, rel=1e-3)


def _dense(J):
    n = J.shape[0]
    A = np.zeros((n, n))
    for off in range(-BAND, BAND + 1):
        for k in range(n):
            j = k + off
            if 0 <= j < n:
                A[k, j] = J[k, off + BAND]
    return A


@pytest.mark.parametrize(
    "overrides",
    [
        [],
        ["edges.start=\"clamped\"", "edges.start_fluid=\"watertight\""],
        ["edges.far=\"clamped\"", "edges.far_fluid=\"watertight\""],
        ["edges.far_fluid=\"watertight\"", "substrate.shape=\"bow\"", "substrate.bow=1e-4"],
        ["substrate.shape=\"sinusoid\"", "substrate.amplitude=5e-6"],
    ],
)
@pytest.mark.parametrize("static", [False, True])
def test_analytic_jacobian_matches_finite_differences(overrides, static, rng):
    scene = Scene().with_overrides(["plate.width=inf", *overrides])
    grid = zone_grid(0.2, 4e-3, 0.02, 0.06)
    prob = BondingProblem1D(scene, grid, static=static)
    y = prob.initial_state().reshape(-1, 3)
    # a state with the gap inside the adhesion well in places, and non-zero w and v
    y[:, 0] = prob.s + scene.adhesion.z0 + rng.uniform(-2, 2, grid.n) * scene.adhesion.beta \
        + np.where(grid.x > 0.05, 1e-5, 0.0)
    y[:, 1] = rng.normal(size=grid.n) * 1e-2
    y[:, 2] = rng.normal(size=grid.n) * 10.0
    y = y.ravel()
    udot = rng.normal(size=grid.n) * 1e-4
    c = 37.0
    A = _dense(prob.jacobian(y, c))
    assert_same_jacobian(A, fd_jacobian(prob, y, udot, c), atol=2e-5)


def test_banded_solve_matches_dense(rng):
    n = 60
    J = rng.normal(size=(n, 2 * BAND + 1))
    J[:, BAND] += 20.0
    for off in range(-BAND, BAND + 1):  # entries outside the matrix are zero
        if off > 0:
            J[n - off:, off + BAND] = 0
        elif off < 0:
            J[: -off, off + BAND] = 0
    A0 = _dense(J)
    x_true = rng.normal(size=n)
    b = A0 @ x_true
    J[::7] *= 1e-12  # badly scaled rows (the air mobility spans decades)
    b[::7] *= 1e-12
    np.testing.assert_allclose(banded_solve(J, b), x_true, rtol=1e-9, atol=1e-9)


def test_substrate_profiles():
    s = Scene().with_overrides(["substrate.shape=\"bow\"", "substrate.bow=3e-5"])
    x = np.linspace(0, 0.2, 5)
    z, dz = substrate_profile(s, x)
    np.testing.assert_allclose(z, [0, 0.75 * 3e-5, 3e-5, 0.75 * 3e-5, 0], atol=1e-18)  # II.17
    assert dz[2] == 0.0
    s = Scene().with_overrides(["substrate.shape=\"sinusoid\"", "substrate.amplitude=5e-6"])
    z, _ = substrate_profile(s, np.array([0.025]))  # a sin(n pi x / R - pi), n = 2
    assert z[0] == pytest.approx(5e-6 * np.sin(2 * np.pi * 0.025 / 0.1 - np.pi))
