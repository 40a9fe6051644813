"""Implicit time stepping and static Newton solves of a discrete bonding problem.

* :class:`BDF2Stepper` — variable-step BDF2 (backward Euler for the first step) on the
  index-1 DAE of :mod:`bondlab.sim.problem`, with a Milne-device error estimate (corrector
  minus quadratic predictor) that sizes the steps, and Newton iterations with the analytic
  banded Jacobian solved by LAPACK's banded LU (``scipy.linalg.solve_banded``).
* :func:`solve_static` — the equilibrium on a blade (u_t = 0) by damped Newton, with
  continuation in the well width β from a wide, easy well down to the scene's value.

Failures raise :class:`bondlab.errors.SolverError` with a diagnostics dict; no NaN or
negative gap is ever returned as a state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from bondlab.errors import SolverError

__all__ = ["BDF2Stepper", "StepperOptions", "solve_static"]


@dataclass
class StepperOptions:
    """Tolerances of the time stepper.

    Parameters
    ----------
    rtol : float
        Relative tolerance on the gap per step.
    atol : float
        Absolute tolerance on the gap, m (default: set from z0 by the driver).
    dt0 : float
        First step, s.
    dt_max : float
        Largest step, s.
    newton_tol : float
        Newton stops when the update is below this fraction of the step tolerance.
    max_newton : int
        Newton iterations before a step is retried smaller.
    dt_min : float
        Smallest step before the run fails, s.
    """

    rtol: float = 1e-3
    atol: float = 2e-9
    dt0: float = 1e-7
    dt_max: float = 0.05
    newton_tol: float = 0.2
    max_newton: int = 8
    dt_min: float = 1e-12


@dataclass
class StepperStats:
    steps: int = 0
    rejected: int = 0
    newton_failures: int = 0
    newton_iterations: int = 0
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"steps": self.steps, "rejected_steps": self.rejected,
                "newton_failures": self.newton_failures,
                "newton_iterations": self.newton_iterations, **self.extra}


class _NewtonFailed(Exception):
    pass


class BDF2Stepper:
    """Adaptive BDF2 for ``F(y, u_t) = 0`` where only the u-components carry a time derivative.

    Parameters
    ----------
    problem : BondingProblem1D or BondingProblem2D
        Provides ``residual(y, udot)``, ``newton_update(y, c_udot, F, first)`` (the
        Newton correction −J⁻¹F with J = ∂F/∂y + c_udot ∂F/∂u_t), ``n`` and the substrate
        altitude ``s`` per node (to form the gap).
    y0 : ndarray
        Initial state, shape (3n,).
    options : StepperOptions
    """

    def __init__(self, problem, y0: np.ndarray, options: StepperOptions | None = None):
        self.problem = problem
        self.opt = options or StepperOptions()
        self.t = 0.0
        self.y = np.array(y0, dtype=float)
        self.history: list[tuple[float, np.ndarray]] = [(0.0, self.y.copy())]
        self.dt = self.opt.dt0
        self.stats = StepperStats()

    # -- helpers -------------------------------------------------------------------
    def _u(self, y):
        return y.reshape(-1, 3)[:, 0]

    def _scale(self, y):
        g = self._u(y) - self.problem.s
        return self.opt.atol + self.opt.rtol * np.abs(g)

    def _coefficients(self, dt):
        """BDF coefficients (α0, α1, α2) of u_t ≈ (α0 u + α1 u_n + α2 u_{n−1}) / dt."""
        if len(self.history) < 2:
            return 1.0, -1.0, 0.0
        dt_prev = self.history[-1][0] - self.history[-2][0]
        w = dt / dt_prev
        return (1 + 2 * w) / (1 + w), -(1 + w), w * w / (1 + w)

    def _predict(self, t_new):
        """Polynomial extrapolation of the history (up to quadratic) to t_new."""
        pts = self.history[-3:]
        ts = [p[0] for p in pts]
        y = np.zeros_like(self.y)
        for j, (tj, yj) in enumerate(pts):
            lj = 1.0
            for k, tk in enumerate(ts):
                if k != j:
                    lj *= (t_new - tk) / (tj - tk)
            y += lj * yj
        return y

    def _error_factor(self, dt, coeffs):
        """Milne factor turning (corrector − quadratic predictor) into the BDF2 local error."""
        t = [self.history[-1][0], self.history[-2][0], self.history[-3][0]]
        t_new = t[0] + dt
        tn, tn1 = t[0] - t_new, t[1] - t_new
        a0, a1, a2 = coeffs
        d_est = (a1 * tn**3 + a2 * tn1**3) / (6.0 * dt)  # y = τ³/6, exact y'(0) = 0
        c_lte = -dt * d_est / a0
        c_pred = -(tn * tn1 * (t[2] - t_new)) / 6.0  # y_exact − y_pred for y''' = 1
        return c_lte / (c_lte + c_pred)

    def _newton(self, y, u_hist, coeffs, dt):
        prob = self.problem
        a0, a1, a2 = coeffs
        c_udot = a0 / dt
        u_const = (a1 * u_hist[0] + a2 * u_hist[1]) / dt
        scale = self._scale(y)
        prev = np.inf
        refresh = True
        for it in range(1, self.opt.max_newton + 1):
            udot = c_udot * self._u(y) + u_const
            F = prob.residual(y, udot)
            if not np.all(np.isfinite(F)):
                raise _NewtonFailed("non-finite residual")
            # a problem may reuse its factorisation (chord Newton) unless told to refresh
            dy = prob.newton_update(y, c_udot, F, first=refresh)
            self.stats.newton_iterations += 1
            if not np.all(np.isfinite(dy)):
                raise _NewtonFailed("non-finite Newton update")
            y = y + dy
            norm = np.max(np.abs(self._u(dy)) / scale)
            if np.min(self._u(y) - prob.s) <= 0.0:
                raise _NewtonFailed("negative gap")
            if norm < self.opt.newton_tol:
                return y, it
            if norm > 2.0 * prev and it > 2:
                raise _NewtonFailed("Newton diverging")
            refresh = norm > 0.25 * prev  # slow contraction: take a fresh Jacobian
            prev = norm
        raise _NewtonFailed("Newton did not converge")

    # -- one step -------------------------------------------------------------------
    def step(self, t_limit: float) -> None:
        """Advance by one accepted step (not beyond ``t_limit``)."""
        opt = self.opt
        while True:
            dt = min(self.dt, opt.dt_max, t_limit - self.t)
            if dt < opt.dt_min:
                raise SolverError(
                    f"time step fell below {opt.dt_min:g} s at t = {self.t:.6g} s",
                    {"t_s": self.t, "dt_s": dt, **self.stats.as_dict()},
                )
            coeffs = self._coefficients(dt)
            u_n = self._u(self.history[-1][1])
            u_nm1 = self._u(self.history[-2][1]) if len(self.history) >= 2 else u_n
            y_pred = self._predict(self.t + dt) if len(self.history) >= 2 else self.y.copy()
            try:
                y_new, _ = self._newton(y_pred, (u_n, u_nm1), coeffs, dt)
            except _NewtonFailed as exc:
                self.stats.newton_failures += 1
                self.dt = 0.25 * dt
                self._last_failure = str(exc)
                if self.dt < opt.dt_min:
                    raise SolverError(
                        f"{exc} at t = {self.t:.6g} s with dt = {dt:.3g} s",
                        {"t_s": self.t, "dt_s": dt, "reason": str(exc),
                         **self.stats.as_dict()},
                    ) from None
                continue
            if len(self.history) >= 3:
                fac = self._error_factor(dt, coeffs)
                err = np.max(np.abs(fac * self._u(y_new - y_pred)) / self._scale(y_new))
            else:
                err = 0.0  # start-up steps: tiny and accepted
            if err > 1.0:
                self.stats.rejected += 1
                self.dt = dt * max(0.2, 0.9 * err ** (-1.0 / 3.0))
                continue
            self.t += dt
            self.y = y_new
            self.history.append((self.t, y_new))
            if len(self.history) > 3:
                self.history.pop(0)
            self.stats.steps += 1
            grow = 2.0 if err == 0.0 else min(2.0, max(0.5, 0.9 * err ** (-1.0 / 3.0)))
            self.dt = dt * grow
            return

    def remap(self, mapping) -> None:
        """Apply ``mapping(y) -> y_new`` to the state and history (after a regrid)."""
        self.y = mapping(self.y)
        self.history = [(t, mapping(y)) for t, y in self.history]


def _static_stage(problem, y, tol, max_iter):
    """Damped Newton at the problem's current β; returns (y, iterations) or None."""
    udot = np.zeros(problem.n)
    s = problem.s
    for it in range(1, max_iter + 1):
        F = problem.residual(y, udot)
        dy = problem.newton_update(y, 0.0, F, first=True)
        du = dy.reshape(-1, 3)[:, 0]
        # damping: never let one update take the gap below half of what it was
        g = y.reshape(-1, 3)[:, 0] - s
        shrink = np.where(du < 0, -0.5 * g / np.minimum(du, -1e-300), np.inf)
        lam = min(1.0, float(np.min(shrink)))
        y = y + lam * dy
        if not np.all(np.isfinite(y)):
            return None, it
        if lam == 1.0 and np.max(np.abs(du)) < tol:
            return y, it
    return None, max_iter


def solve_static(problem, y0: np.ndarray, beta_start: float = 8.0, tol: float = 1e-10,
                 max_iter: int = 30, max_stages: int = 40) -> tuple[np.ndarray, dict]:
    """Equilibrium (u_t = 0) by damped Newton with continuation in the well width β.

    The well width is lowered geometrically from ``beta_start · β`` to β; a stage that does
    not converge is retried from the last converged state with half the step in log β
    (on coarse grids the contact point jumps between cells and needs small stages).

    Parameters
    ----------
    problem : BondingProblem1D
        Built with ``static=True`` (blade at the far edge).
    y0 : ndarray
        Initial guess (the cubic profile II.9).
    beta_start : float
        First well width, in units of the scene's β.
    tol : float
        Convergence on the gap update, m.
    max_iter : int
        Newton iterations per stage.
    max_stages : int
        Stages (converged or not) before giving up.

    Returns
    -------
    y : ndarray
        The equilibrium state.
    diagnostics : dict

    Raises
    ------
    SolverError
        When the continuation cannot reach the scene's β.
    """
    t0 = time.perf_counter()
    beta = problem.beta
    log_target = np.log(beta)
    log_b = np.log(beta_start * beta)
    step = (log_b - log_target) / 5.0
    y = np.array(y0, dtype=float)
    iters = stages = 0
    converged_once = False
    try:
        while stages < max_stages:
            stages += 1
            trial_log = log_target if log_b - step <= log_target + 1e-12 else log_b - step
            if not converged_once:
                trial_log = log_b
            problem.beta = float(np.exp(trial_log))
            y_new, it = _static_stage(problem, y, tol, max_iter)
            iters += it
            if y_new is None:
                if not converged_once:
                    log_b += 0.5  # an easier (wider) first well
                    continue
                step *= 0.5
                continue
            y, log_b, converged_once = y_new, trial_log, True
            if trial_log <= log_target + 1e-12:
                return y, {"newton_iterations": iters, "continuation_stages": stages,
                           "wall_s": time.perf_counter() - t0}
            step *= 1.5
        raise SolverError(
            f"static Newton continuation did not reach beta = {beta:.3g} m in {max_stages} "
            f"stages (stuck at {np.exp(log_b):.3g} m): the grid may be too coarse for the "
            "adhesive zone",
            {"beta_reached_m": float(np.exp(log_b)), "newton_iterations": iters,
             "stages": stages},
        )
    finally:
        problem.beta = beta
