"""Finite-difference Jacobians of the discrete problems, for the tests."""

import numpy as np


def fd_jacobian(problem, y, udot, c):
    """Central differences of residual(y, udot) with udot = c u + const (BDF form)."""
    num = np.zeros((y.size, y.size))
    for j in range(y.size):
        step = 1e-12 if j % 3 == 0 else (1e-8 if j % 3 == 1 else 1e-4)  # u, w, v
        yp, ym = y.copy(), y.copy()
        yp[j] += step
        ym[j] -= step
        up, um = udot.copy(), udot.copy()
        if j % 3 == 0:  # u_t depends on u through the BDF coefficient c
            up[j // 3] += c * step
            um[j // 3] -= c * step
        num[:, j] = (problem.residual(yp, up) - problem.residual(ym, um)) / (2 * step)
    return num


def assert_same_jacobian(analytic, numeric, atol):
    """Compare row-scaled Jacobians (rows span many decades)."""
    scale = np.maximum(np.abs(analytic).max(axis=1, keepdims=True), 1e-300)
    np.testing.assert_allclose(analytic / scale, numeric / scale, atol=atol)
