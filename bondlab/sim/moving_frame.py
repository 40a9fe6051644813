"""Moving-frame machinery of the travelling-wave solver (:mod:`bondlab.sim.wave`).

The bordered system [F(y, u_t = −c u_x); pin(y)] in (state, speed), its Newton solve and
the pseudo-transient continuation that reaches it (docs/physics.md §3).
"""

from __future__ import annotations

import contextvars
import math
import sys
import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from bondlab.errors import SolverError
from bondlab.sim.linalg import BAND


class WaveProgress:
    """Progress of a travelling-wave solve on a terminal (silent when stderr is not a TTY
    or when ``enabled`` is False, as under ``--json`` and in the tests).

    Used as a context manager around the solves; :func:`_relax` reports every
    pseudo-time step to the innermost one: the stage (``stage``, set by the caller),
    the pseudo step, the Newton iterations so far, the relative change of the state per
    front time (the convergence measure of the relaxation), the speed and the wall time.
    """

    def __init__(self, enabled: bool | None = None):
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.stage, self.t0, self._status, self._token = "wave", time.perf_counter(), None, None

    def __enter__(self):
        if self.enabled:
            from rich.console import Console

            self._status = Console(stderr=True).status(self.stage)
            self._status.start()
        self._token = _PROGRESS.set(self)
        return self

    def __exit__(self, *exc):
        _PROGRESS.reset(self._token)
        if self._status is not None:
            self._status.stop()
            self._status = None
        return False

    def describe(self, step: int, newton: int, change: float, c: float) -> str:
        """The line shown for one pseudo-time step."""
        return (f"{self.stage}: pseudo step {step:3d} · Newton {newton:4d} · change "
                f"{change:8.2e} · c {c * 1e3:8.3f} mm/s · wall "
                f"{time.perf_counter() - self.t0:6.1f} s")

    def report(self, step: int, newton: int, change: float, c: float) -> None:
        if self._status is not None:
            self._status.update(self.describe(step, newton, change, c))


#: The innermost :class:`WaveProgress` (None: no report).
_PROGRESS: contextvars.ContextVar = contextvars.ContextVar("wave_progress", default=None)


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
    """Bordered system [F(y, u_t = −c u_x); pin(y)] in (y, c), 1D or 2D.

    Parameters
    ----------
    problem : BondingProblem1D or BondingProblem2D
    Dx : sparse matrix
        u_x on the nodes (along the propagation).
    reynolds : ndarray of bool
        Nodes whose Reynolds row carries the −12 η u_t term.
    pin : int
        Node where the front is pinned (|g − z0| = tol).
    """

    def __init__(self, problem, Dx: sp.csr_matrix, reynolds: np.ndarray, pin: int):
        self.p, self.Dx, self.pin = problem, Dx.tocsr(), int(pin)
        n = problem.n
        self.sel = 3 * np.nonzero(reynolds)[0]  # Reynolds rows (slot 0)
        Dcoo = self.Dx.tocoo()
        keep = reynolds[Dcoo.row]
        self._Drow, self._Dcol = 3 * Dcoo.row[keep], 3 * Dcoo.col[keep]
        self._Dval = Dcoo.data[keep]
        self.eta = problem.eta
        self.shape = (3 * n, 3 * n)

    #: pseudo-time step and the state it relaxes from (pseudo-transient continuation)
    dtau = math.inf
    u_old: np.ndarray | None = None
    #: nodes well ahead of the front, where a gap of a few z0 means a second contact
    ahead: np.ndarray | None = None

    def residual(self, y, c):
        u = y.reshape(-1, 3)[:, 0]
        udot = -c * (self.Dx @ u)
        if math.isfinite(self.dtau):
            udot = udot + (u - self.u_old) / self.dtau
        F = self.p.residual(y, udot)
        g = u[self.pin] - self.p.s[self.pin]
        return np.concatenate([F, [(g - self.p.z0 - self.p.front_tol) / self.p.z0]])

    def jacobian(self, y, c):
        u = y.reshape(-1, 3)[:, 0]
        J = self.p.jacobian(y, 0.0)
        J = _band_to_csr(J) if isinstance(J, np.ndarray) else J.tocsr()
        # 12 eta c Dx on the u columns of the Reynolds rows; ∂/∂c = 12 eta (Dx u)
        rows, cols, vals = [self._Drow], [self._Dcol], [12.0 * self.eta * c * self._Dval]
        if math.isfinite(self.dtau):
            rows.append(self.sel)
            cols.append(self.sel)
            vals.append(np.full(self.sel.size, -12.0 * self.eta / self.dtau))
        extra = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                      np.concatenate(cols))), shape=self.shape)
        col_c = np.zeros(self.shape[0])
        col_c[self.sel] = 12.0 * self.eta * (self.Dx @ u)[self.sel // 3]
        pin_row = sp.csr_matrix(([1.0 / self.p.z0], ([0], [3 * self.pin])),
                                shape=(1, self.shape[0]))
        return sp.bmat([[J + extra, sp.csr_matrix(col_c[:, None])],
                        [pin_row, sp.csr_matrix((1, 1))]], format="csc")


#: Chord Newton in the moving frame: the factorisation of the bordered Jacobian is kept
#: over the iterations of a pseudo-time step, and on into the next steps, while each
#: Newton step shrinks by at least this factor, and refreshed when one does not or is
#: damped (the factorisation is most of the cost of a large 2D solve; BENCHMARKS.md,
#: issue 12).
CHORD_CONTRACTION = 0.3


#: A Newton solve of one pseudo-time step that needs more factorisations than this has
#: failed: the step is retried shorter (a failing solve went on to 10-22 factorisations
#: of 25 iterations, most of the CPU of S2B5 zone 1's full width; the converging ones
#: took at most 9).
NEWTON_MAX_FACTORISATIONS = 8


#: Moving-frame systems with at least this many unknowns (the 2D windows) take exact
#: Newton steps between factorisations, by GMRES right-preconditioned with the kept
#: factorisation (:func:`_krylov_step`), instead of chord steps: there a factorisation
#: costs some 40 LU solves (13 193 nodes: 0.83 s against 0.02 s), and the chord steps
#: that did not contract asked for most of them (S2B5 zone 1's full width: 82 of 131 for
#: a stale chord, 22 after a damped step, 18 for a rejected carried one). Each Newton
#: solve converges to the same tolerance as before: the same waves (all 15 tournament
#: zones to the printed 5 digits; BENCHMARKS.md, issue 12).
KRYLOV_MIN_UNKNOWNS = 20_000
#: GMRES of one Newton step: the row-scaled residual cut by KRYLOV_RTOL within
#: KRYLOV_MAX_ITER iterations, else a fresh factorisation (S2B5 zone 1, CPU: 85.5 s at
#: 1e-6 and 40, 78.5 at 1e-4 and 40, 79.0 at 1e-6 and 20, 68.8 at 1e-4 and 20).
KRYLOV_RTOL, KRYLOV_MAX_ITER = 1e-4, 20
#: With exact steps a Newton solve that needs more than KRYLOV_NEWTON_ITER iterations has
#: failed (the converging ones took at most 11 on S2B5 zone 1, the failing ones went on
#: with damped steps): the pseudo-time step is retried shorter. Until the first pseudo
#: step has converged a solve may take 25 (the first step of S3B6 zone 3 from its period
#: converged in 18 iterations, and the shorter ones stall its front).
KRYLOV_NEWTON_ITER = 12
#: ... and the pseudo-time step grows ×4 after a solve of at most 4 iterations,
#: ×KRYLOV_EASY_GROWTH after one of at most 9 and ×1.5 after a harder one (the chord
#: rule, ×4 after one factorisation, made every step "easy" and each failed step that
#: followed cost a long Newton solve: S2B5 zone 1 95.4 s at ×2 against 124.6 s at ×4).
KRYLOV_EASY_GROWTH = 2.0


def _factor(system, y, c):
    """Row-scaled sparse LU of the bordered Jacobian at (y, c), or None when singular."""
    J = system.jacobian(y, c)
    scale = np.asarray(abs(J).max(axis=1).todense()).ravel()
    try:
        return splu((sp.diags(1.0 / scale) @ J).tocsc()), scale
    except RuntimeError:
        return None


def _krylov_step(system, y, c, R, lu):
    """The Newton step at (y, c) by GMRES on the row-scaled bordered system, right
    preconditioned by the factorisation ``lu`` of an earlier iterate (:func:`_factor`), so
    that it minimises the row-scaled residual itself (the unknowns' scales, metres and
    pascals, differ by ten orders); None when it does not reach :data:`KRYLOV_RTOL`."""
    from scipy.sparse.linalg import LinearOperator, gmres

    A = (sp.diags(1.0 / lu[1]) @ system.jacobian(y, c)).tocsr()
    b = -R / lu[1]
    AM = LinearOperator(A.shape, matvec=lambda v: A @ lu[0].solve(v), dtype=float)
    with np.errstate(under="ignore"):  # (squares of residuals far below one)
        z, info = gmres(AM, b, rtol=KRYLOV_RTOL, atol=0.0, restart=KRYLOV_MAX_ITER,
                        maxiter=1)
        d = lu[0].solve(z)
        reached = np.linalg.norm(A @ d - b) <= 10.0 * KRYLOV_RTOL * np.linalg.norm(b)
    return d if info == 0 and reached else None


def _newton(system, y, c, tol, max_iter, lu=None):
    """Damped Newton on the bordered system from the factorisation ``lu`` (of
    :func:`_factor`, an earlier pseudo-time step's; None: a fresh one): chord steps, or on
    large systems GMRES steps preconditioned by it (:data:`KRYLOV_MIN_UNKNOWNS`); (y, c,
    iterations, factorisations, the factorisation in use), y None when it fails."""
    s = system.p.s
    krylov = system.shape[0] >= KRYLOV_MIN_UNKNOWNS
    fresh, last, factorisations, carried = False, math.inf, 0, lu is not None and not krylov
    for it in range(1, max_iter + 1):
        R = system.residual(y, c)
        if lu is None:
            if factorisations >= NEWTON_MAX_FACTORISATIONS:  # not converging: a shorter
                return None, c, it, factorisations, None   # pseudo-time step instead
            lu, fresh = _factor(system, y, c), True
            factorisations += 1
            if lu is None:
                return None, c, it, factorisations, None
        if krylov and not fresh:
            d = _krylov_step(system, y, c, R, lu)
            if d is None:  # the kept factorisation no longer preconditions: a fresh one
                lu = None
                continue
        else:
            d = lu[0].solve(-R / lu[1])
        dy, dc = d[:-1], d[-1]
        du = dy.reshape(-1, 3)[:, 0]
        size = float(np.max(np.abs(du)))
        if not (krylov or fresh) and not size <= CHORD_CONTRACTION * last:  # stale
            lu, last = None, math.inf
            continue
        fresh, last = False, size
        g = y.reshape(-1, 3)[:, 0] - s
        shrink = np.where(du < 0, -0.5 * g / np.minimum(du, -1e-300), np.inf)
        lam = min(1.0, float(np.min(shrink)), 0.5 * abs(c) / max(abs(dc), 1e-300))
        if carried:  # the first step from an earlier step's factorisation: taken only
            carried = False  # when it cuts the residual by CHORD_CONTRACTION
            R_new = system.residual(y + lam * dy, c + lam * dc)
            if not (lam == 1.0 and np.max(np.abs(R_new / lu[1]))
                    <= CHORD_CONTRACTION * np.max(np.abs(R / lu[1]))):
                lu, last = None, math.inf
                continue
        y, c = y + lam * dy, c + lam * dc
        if not (np.all(np.isfinite(y)) and math.isfinite(c)) or c <= 0:
            return None, c, it, factorisations, None
        if lam == 1.0 and size < tol and abs(dc) < 1e-9 * abs(c):
            return y, c, it, factorisations, lu
        if lam < 1.0 and not krylov:  # a damped chord step: the next from a fresh one
            lu, last = None, math.inf
    return None, c, max_iter, factorisations, None


#: A gap below this many z0 further than _TOUCHDOWN_AHEAD_M ahead of the pinned front is a
#: second contact: the plate reaches the substrate ahead of the front.
_TOUCHDOWN_GAPS = 4.0
_TOUCHDOWN_AHEAD_M = 6e-3


#: Front speed at which the pseudo-time steps of :func:`_relax` are those given in seconds
#: (the base scene's); for another start speed c they scale by this / c, so that a scene
#: that differs by a time scale only (η, eq. II.7) takes the same path.
_PSEUDO_SPEED_M_S = 11.4e-3

#: From a close start (``carry``: a converged wave of a neighbouring beam or of other
#: cells) the pseudo-time steps of :func:`_relax` begin this many times longer: fewer
#: steps, and so fewer factorisations, to the same wave (S3B1 z1 full width: 60.3 s CPU
#: instead of 91.6 s on the same machine, c equal to 1.1e-8; BENCHMARKS.md, issue 12).
CLOSE_START_DTAU = 30.0


def _growth(it: int, nf: int, carry: bool, krylov: bool) -> float:
    """Growth of the pseudo-time step after a solve of ``it`` Newton iterations and ``nf``
    factorisations: fast after an easy one (:data:`KRYLOV_EASY_GROWTH`)."""
    if krylov:  # (nf is 0 or 1 there: the Newton iterations say how easy)
        return 4.0 if it <= 4 else KRYLOV_EASY_GROWTH if it <= 9 else 1.5
    return 4.0 if it <= 4 or nf == 1 or (carry and nf == 0) else 1.5


def _relax(system: _WaveSystem, y: np.ndarray, c: float, carry: bool = False,
           far: bool = False):
    """Pseudo-transient continuation to the steady moving-frame solution.

    Implicit steps of the moving-frame dynamics, the speed an unknown that keeps the front
    pinned, with growing steps; done when the state no longer changes (then the
    pseudo-time term is negligible and y solves the steady problem) or when a plain
    Newton solve (infinite step) converges. The Newton solves are chord iterations
    (:data:`CHORD_CONTRACTION`), on the 2D windows exact steps by GMRES preconditioned
    with the kept factorisation (:data:`KRYLOV_MIN_UNKNOWNS`): they converge to the same
    tolerance as full Newton, so the solution is the same (measured: 1e-12 relative in c
    on a 16 mm striped beam).
    ``carry``: a start close to the solution (the width continuation of
    :mod:`bondlab.sim.stripes`): the first step is :data:`CLOSE_START_DTAU` times longer
    and the factorisation is carried on into the next pseudo-time steps (from a
    far start, the flat 1D wave, carrying it changed the pseudo-time path of the 4 mm
    beam of S3B1 z2 into a touchdown ahead of the front). ``far``: a start carried on but
    far from the solution (the full width from its one period,
    :func:`bondlab.sim.full_width.period_start`): the first step is not lengthened, and a
    failed Newton solve whose speed fell below 5 % of the start ends the relaxation as a
    stall (the caller then tries a long first step; S3B6 zone 3's front stalls along the
    short steps, and its failed solves showed it at once: c from 36 to 0.009 mm/s).

    The pseudo-time steps are kept even from a start close to the solution (a
    converged wave of a neighbouring beam): plain Newton from there can land on another
    steady solution of the striped beam (measured: 0.5 % off in c on a 16 mm beam with
    four stripes, 4 % on its companion at cells x 2), the steps follow the dynamics to
    the one the front reaches.

    Returns
    -------
    y, c, diagnostics
    """
    if not (math.isfinite(c) and c > 0):  # the start run's front did not advance
        raise SolverError("travelling-wave solve: the starting front does not advance "
                          "(the front stops)", {"velocity_m_s": c})
    unit = _PSEUDO_SPEED_M_S / c  # pseudo-time steps scale with the front's time
    dtau0 = 2e-3 * unit * (CLOSE_START_DTAU if carry and not far else 1.0)
    iters, dtau, pseudo_steps, rate, c_start = 0, dtau0, 0, math.inf, c
    factorisations, lu = 0, None
    krylov, converged = system.shape[0] >= KRYLOV_MIN_UNKNOWNS, False
    while True:
        if not (carry or krylov):  # (a preconditioner is carried on: krylov)
            lu = None
        system.dtau = dtau
        u_old = y.reshape(-1, 3)[:, 0].copy()
        system.u_old = u_old
        max_iter = KRYLOV_NEWTON_ITER if krylov and converged else 25
        tol = 1e-13 if not math.isfinite(dtau) else 1e-11
        out, c_new, it, nf, lu = _newton(system, y, c, tol, max_iter, lu)
        iters, factorisations = iters + it, factorisations + nf
        pseudo_steps += 1
        # a converged speed that falls below 5 % of the start: the front stalls, no wave
        # (a failed Newton solve's last iterate says nothing, retry with a shorter step;
        # but from a far start that collapse is the stall coming: ``far``)
        stalls = (out is not None or far) and c_new < 0.05 * c_start
        if out is None or stalls:
            if dtau < 1e-6 * unit or pseudo_steps > 200 or stalls:
                stall = " (the front stalls)" if stalls else ""
                raise SolverError(
                    "travelling-wave solve did not converge" + stall,
                    {"iterations": iters, "pseudo_dt_s": dtau, "velocity_m_s": c_new,
                     "pseudo_steps": pseudo_steps, "unknowns": y.size + 1})
            dtau = 0.3 * (dtau if math.isfinite(dtau) else 10.0 * unit)
            continue
        converged = True
        u_new = out.reshape(-1, 3)[:, 0]
        if system.ahead is not None and np.min((u_new - system.p.s)[system.ahead]) < \
                _TOUCHDOWN_GAPS * system.p.z0:
            raise SolverError(
                "no travelling wave: the plate reaches the substrate ahead of the front "
                "(shorten the window ahead of the front or use the 2d time stepping)",
                {"pseudo_steps": pseudo_steps, "velocity_m_s": c_new})
        if math.isfinite(dtau):
            slope = np.max(np.abs(system.Dx @ u_new)) * c_new
            rate = np.max(np.abs(u_new - u_old)) / dtau / slope
        dc_rel = abs(c_new - c) / c_new
        y, c = out, c_new
        if _PROGRESS.get() is not None:
            _PROGRESS.get().report(pseudo_steps, iters, rate, c)
        if not math.isfinite(dtau) or (rate < 1e-4 and dc_rel < 2e-6):
            break
        dtau = math.inf if dtau > 50.0 * unit else dtau * _growth(it, nf, carry, krylov)
    system.dtau = math.inf
    R, J = system.residual(y, c), system.jacobian(y, c)
    row_scale = np.asarray(abs(J).max(axis=1).todense()).ravel()
    steady_residual = float(np.max(np.abs(R / row_scale)))  # in units of the unknowns
    diag = {"newton_iterations": iters, "factorisations": factorisations,
            "pseudo_steps": pseudo_steps,
            "pseudo_rate_rel": float(rate), "steady_residual": steady_residual,
            "nodes": int(system.p.n)}
    return y, float(c), diag
