"""The steady window of a front trajectory x(t) and its velocity with uncertainty.

Used the same way for simulated fronts and for fronts tracked on IR sequences: the
velocity is the slope of position against *time* (never frame index) over the steady
window, after the initiation transient (docs/physics.md §1: the thesis fits 2 s – 4.5 s).

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0, 5, 101)
>>> x = 0.012 * t - 0.004 * np.exp(-t / 0.3)           # transient, then 12 mm/s
>>> fit = fit_steady_velocity(t, x)
>>> round(fit.velocity_m_s * 1e3, 2), round(fit.t_start_s, 2)
(12.01, 1.2)
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from bondlab.errors import InputError

__all__ = ["DRIFT_NOISE_DEGREE", "HEAVY_TAIL_RATIO", "THESIS_WINDOW_S", "SteadyFit",
           "correlated_slope_u", "fit_residuals", "fit_steady_velocity", "heavy_tailed",
           "heteroscedastic_slope_u", "local_velocity", "pooled_autocorrelation",
           "residual_autocorrelation", "rho_estimable", "student_factor"]

#: The thesis's fit window for simulated fronts (docs/physics.md §3).
THESIS_WINDOW_S = (2.0, 4.5)

#: Degree of the polynomial whose residuals give the position noise of a drifting window.
DRIFT_NOISE_DEGREE = 3


@dataclass(frozen=True)
class SteadyFit:
    """A linear fit x = x0 + v t over the steady window.

    Attributes
    ----------
    velocity_m_s, velocity_u_m_s : float
        Slope and its standard uncertainty (fit standard error, k = 1).
    t_start_s, t_end_s : float
        The window used.
    n_points : int
        Points inside the window.
    residual_rms_m : float
        RMS of the fit residuals (position noise + jitter + unsteadiness).
    drift_rel : float
        Relative change of the local velocity across the window (0 for a perfectly
        steady front): ``|v_b − v_a| / |v|`` for the slopes of the window's two halves.
    drift_z : float
        That change in units of its own standard uncertainty (0 when the halves are too
        short to be compared, or the positions noiseless).
    drifting : bool
        The drift test was asked for (``drift_z`` argument) and the change is significant
        even on the shortest window allowed: the front is not steady within ``u``. The
        velocity is then the mean speed over the window, ``u`` its uncertainty (from the
        noise about a parabola, not the curvature); the steady speed the front tends to
        lies beyond it, by about ``drift_rel`` or more.
    autocorrelation : float
        Lag-1 autocorrelation of the residuals used in ``velocity_u_m_s`` (0 when not
        asked for).
    """

    velocity_m_s: float
    velocity_u_m_s: float
    t_start_s: float
    t_end_s: float
    n_points: int
    residual_rms_m: float
    drift_rel: float
    drift_z: float = 0.0
    drifting: bool = False
    autocorrelation: float = 0.0

    def to_dict(self) -> dict:
        return asdict(self)


def _linear_fit(t, x):
    tm = t.mean()
    dt = t - tm
    sxx = float(np.dot(dt, dt))
    v = float(np.dot(dt, x - x.mean()) / sxx)
    r = x - (x.mean() + v * dt)
    dof = max(t.size - 2, 1)
    s2 = float(np.dot(r, r)) / dof
    return v, float(np.sqrt(s2 / sxx)), float(np.sqrt(np.mean(r * r)))


def _residuals(t, x):
    dt = t - t.mean()
    v = float(np.dot(dt, x - x.mean()) / np.dot(dt, dt))
    return x - (x.mean() + v * dt)


def residual_autocorrelation(t, r, degree: int = 1) -> float:
    """Lag-1 autocorrelation of polynomial fit residuals, corrected for the fit.

    The residuals of a fitted line are correlated even for white position noise: with
    ``M`` the residual maker of the fit (``p = degree + 1`` parameters) and ``A`` the
    lag-1 matrix, white noise gives ``E[Σ r_i r_{i+1}] / E[Σ r_i²] = tr(M A) / (n − p) =
    ρ₀`` (≈ −2/n for a line); for AR(1) errors the sample value is further pulled down,
    ``E[ρ̂] ≈ ρ₀ + ρ (1 − 3p/n)`` (the Marriott–Pope small-sample bias of a mean,
    ``(1 + 3ρ)/n``, becomes ``(2 + 6ρ)/n`` for a line; checked by simulation to ±0.01 for
    n = 12–40, ρ = 0–0.6; ``3p/n`` for a polynomial is the same count of fitted
    parameters). The estimate returned, ``(ρ̂ − ρ₀) / (1 − 3p/n)``, is clipped to
    ``[0, 0.8]``: only a positive correlation widens the uncertainty (a negative one, as
    the aliasing of pixel locking at low noise can give, is not trusted to narrow it).
    Where the attenuation ``1 − 3p/n`` is below 1/4 (n < 4p: 8 points for a line, 16
    for a cubic) the residuals hold too little of the correlation to measure it, and 0 is
    returned.

    Parameters
    ----------
    t, r : ndarray
        Times (s) and residuals (m) of the polynomial fit, in time order.
    degree : int, optional
        Degree of the fitted polynomial (1: a straight line).

    Returns
    -------
    float
    """
    return pooled_autocorrelation([(t, r, degree)]) or 0.0


def _lag_moments(t, r, degree: int) -> tuple[float, float, float] | None:
    """``(Σ r_i r_{i+1}, ρ₀ Σ r², (1 − 3p/n) Σ r²)`` of one residual series, None where
    ρ is not estimable from it (see :func:`residual_autocorrelation`)."""
    n = r.size
    p = degree + 1
    rr = float(np.dot(r, r))
    if not rho_estimable(n, degree) or rr <= 0:
        return None
    # tr(M A) = −Σ_i H_{i,i+1} for the hat matrix H of the design [1, t, …, t^degree]
    X = np.vander(t - t.mean(), p, increasing=True)
    H = X @ np.linalg.solve(X.T @ X, X.T)
    rho0 = -float(np.sum(np.diagonal(H, 1))) / (n - p)
    return float(np.dot(r[:-1], r[1:])), rho0 * rr, (1.0 - 3.0 * p / n) * rr


def pooled_autocorrelation(parts) -> float | None:
    """Lag-1 autocorrelation ρ shared by several residual series (one AR(1) process).

    The measuring lines of one recording see the same camera noise, timestamps and front:
    their detection errors are one process, and ρ is better measured from all their
    residuals than from each line's 8–60 alone. Each series ``j`` contributes, in
    expectation, ``E[Σ r r₊₁] = E[Σ r²] (ρ₀ⱼ + ρ (1 − 3p/nⱼ))`` (see
    :func:`residual_autocorrelation`), so ``ρ = Σ_j (Σ r r₊₁ − ρ₀ⱼ Σ r²) /
    Σ_j (1 − 3p/nⱼ) Σ r²``, clipped to ``[0, 0.8]``. With one series this is
    :func:`residual_autocorrelation`; with three its sampling error is √3 smaller. That
    matters: a slope uncertainty widened by a noisy, clipped ``max(ρ̂, 0)`` over-covers
    (white noise, 24 points: the line's pulls have std 0.97, and the mean of three lines
    0.91, because the mean's ``u² = Σ u_i²/9`` is dominated by the line whose ρ̂ came out
    large; pooled: 1.00 and 0.97; AR(1) ρ = 0.2–0.6: 1.02–1.07 and 1.00–1.02, simulated).

    Parameters
    ----------
    parts : iterable of (t, r, degree)
        Times, residuals (time order) and the degree of the polynomial fitted to each.

    Returns
    -------
    float or None
        None where no series is long enough (:func:`rho_estimable`).
    """
    moments = [m for t, r, degree in parts
               if (m := _lag_moments(np.asarray(t, float), np.asarray(r, float), degree))]
    if not moments:
        return None
    lag, base, scale = (float(sum(col)) for col in zip(*moments, strict=True))
    return float(np.clip((lag - base) / scale, 0.0, 0.8))


def rho_estimable(n: int, degree: int = 1) -> bool:
    """Whether :func:`residual_autocorrelation` measures ρ from ``n`` residuals of a
    polynomial of ``degree`` (attenuation ``1 − 3p/n`` ≥ 1/4 and n ≥ 8)."""
    return n >= 8 and 1.0 - 3.0 * (degree + 1) / n >= 0.25


def student_factor(dof: int) -> float:
    """``sqrt(ν / (ν − 2))``: the standard deviation of Student's t with ν = ``dof``.

    A slope error divided by its standard error estimated from ν residual degrees of
    freedom is t-distributed: the standard uncertainty (GUM Supplement 1, 6.4.9) is the
    standard error times this factor. It is applied where the residuals are too few for
    ρ to be estimated (:func:`rho_estimable`); where ρ is estimated, the widening by the
    clipped ``max(ρ̂, 0)`` already covers the t tail (white noise, simulated: pull
    standard deviation 0.97–0.99 for n = 10–60 points). 1 for ν < 3 (no finite variance:
    left as the plain standard error).
    """
    return float(np.sqrt(dof / (dof - 2.0))) if dof >= 3 else 1.0


#: Residual RMS over their robust σ (1.4826 MAD) beyond which the residuals are taken as
#: heavy-tailed (a few misdetected frames), see :func:`correlated_slope_u`.
HEAVY_TAIL_RATIO = 2.0


def heteroscedastic_slope_u(t, r) -> float:
    """Cluster-robust (HC2) sandwich standard error of a straight-line slope.

    Errors independent between *events* but of unequal size: ``Var(v) = Σ_c (Σ_{i∈c} d_i
    e_i)² / (dᵀd)²`` (d = t − t̄), each e_i estimated by ``r_i / sqrt(1 − h_ii)`` (h: the
    leverages of the line fit; unbiased for each point). An event ``c`` is a run of
    consecutive residuals beyond 3 robust σ (one bubble displaces the front one way as
    it comes, the other way as it goes: the errors of its frames are dependent and nearly
    cancel in the slope), every other point its own.
    """
    d = t - t.mean()
    sxx = float(np.dot(d, d))
    h = 1.0 / t.size + d * d / sxx
    score = d * r / np.sqrt(1.0 - h)
    sigma = 1.4826 * float(np.median(np.abs(r - np.median(r))))
    large = np.abs(r) > 3.0 * sigma
    # event labels: a new one at every point, except a large residual following a large one
    label = np.cumsum(~(large & np.concatenate([[False], large[:-1]])))
    sums = np.bincount(label, weights=score)
    return float(np.sqrt(np.sum(sums * sums))) / sxx


def heavy_tailed(r) -> bool:
    """Residuals whose RMS exceeds :data:`HEAVY_TAIL_RATIO` times their robust σ.

    Gaussian residuals pass it by chance 5 % of the time at 8 points, 1.4 % at 16, 0.3 %
    at 24 (simulated); the sandwich used then is unbiased for them too, only noisier.
    """
    sigma = 1.4826 * float(np.median(np.abs(r - np.median(r))))
    return r.size >= 8 and float(np.sqrt(np.mean(r * r))) > HEAVY_TAIL_RATIO * sigma


def correlated_slope_u(t, x, rho: float | None = None) -> tuple[float, float, float, float]:
    """Slope of a straight-line fit and its standard uncertainty for AR(1) residuals.

    For errors ``e`` with lag-1 autocorrelation ρ (correlation matrix ``R_ij =
    ρ^|i−j|``, consecutive points) the least-squares slope ``v = dᵀx / dᵀd``
    (``d = t − t̄``) has variance ``σ² dᵀRd / (dᵀd)²``, and the residual variance
    ``s² = rᵀr / (n − 2)`` estimates ``σ² tr(M R) / (n − 2)`` (M: residual maker), less
    than σ² for ρ > 0. So ``u² = s² (n − 2) dᵀRd / (tr(M R) (dᵀd)²)``: for large n the
    white-noise variance times ``(1 + ρ)/(1 − ρ)`` (effective number of points
    ``n (1 − ρ)/(1 + ρ)``). ρ from :func:`residual_autocorrelation`; for fewer points
    than it needs, the white-noise error times :func:`student_factor` (n − 2).

    Heavy-tailed residuals (:func:`heavy_tailed`: a few frames misdetected by far more
    than the noise, as on a bubble) are not a stationary process: the slope error is that
    of those few frames, weighted by their lever arm ``t_i − t̄``, and the white (or AR(1))
    formula, which spreads their variance over every frame, overstates it for a central
    frame and understates it for an end one. The slope uncertainty is then the
    cluster-robust sandwich (:func:`heteroscedastic_slope_u`) and ρ is 0.

    ``rho`` given (e.g. :func:`pooled_autocorrelation` over several lines): used instead
    of this series' own estimate (not for heavy-tailed residuals).

    Returns
    -------
    (v, u, rms, rho)
    """
    v, u, rms = _linear_fit(t, x)
    r = _residuals(t, x)
    if heavy_tailed(r):
        return v, heteroscedastic_slope_u(t, r), rms, 0.0
    if rho is None and not rho_estimable(t.size, 1):
        return v, u * student_factor(t.size - 2), rms, 0.0
    rho = residual_autocorrelation(t, r) if rho is None else float(rho)
    if rho <= 0:
        return v, u, rms, 0.0
    n = t.size
    lag = np.abs(np.subtract.outer(np.arange(n), np.arange(n)))
    R = rho ** lag
    d = t - t.mean()
    X = np.column_stack([np.ones(n), d])
    M = np.eye(n) - X @ np.linalg.solve(X.T @ X, X.T)
    ratio = (n - 2) * float(d @ R @ d) / (float(np.trace(M @ R)) * float(d @ d))
    return v, u * float(np.sqrt(ratio)), rms, rho


def local_velocity(t: np.ndarray, x: np.ndarray, span: int = 7) -> np.ndarray:
    """Slope of x(t) by sliding linear fits over ``span`` points (edges: one-sided)."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    n = t.size
    span = max(3, min(span, n))
    half = span // 2
    out = np.empty(n)
    for i in range(n):
        lo = min(max(i - half, 0), n - span)
        tt, xx = t[lo:lo + span], x[lo:lo + span]
        out[i] = _linear_fit(tt, xx)[0]
    return out


def fit_steady_velocity(t, x, window="auto", *, tol_rel: float = 0.03,
                        min_points: int = 5, source: str = "front",
                        correlated: bool = False, drift_z: float | None = None,
                        rho: float | None = None) -> SteadyFit:
    """Velocity of a front over its steady window.

    Parameters
    ----------
    t, x : array_like
        Times (s) and front positions (m), same length; NaN positions are dropped.
    window : "auto", "thesis" or (t0, t1)
        ``"auto"`` finds the end of the initiation transient: the earliest time after which
        the local velocity stays within ``tol_rel`` (or three times its own scatter, if
        larger) of the velocity of the last half of the record. ``"thesis"`` is 2–4.5 s.
    tol_rel : float
        Relative band that defines "steady".
    min_points : int
        Fewer points than this in the window is an error.
    source : str
        Named in error messages.
    correlated : bool
        Widen the slope uncertainty for positively autocorrelated residuals
        (:func:`correlated_slope_u`); otherwise the white-noise fit standard error.
    drift_z : float, optional
        Test the window for drift: the slopes ``v_a``, ``v_b`` of its two halves (each
        with its standard uncertainty from the residuals of the two half-window fits) must
        agree within ``drift_z`` combined standard uncertainties. With ``"auto"``, a
        window that fails is shortened from its start (by a quarter each time, down to
        the last half of the record, and ``max(2 min_points, 8)`` points) until it
        passes; one that still fails is ``drifting``. None (default): no test.
    rho : float, optional
        With ``correlated``: the residuals' lag-1 autocorrelation, measured elsewhere
        (:func:`pooled_autocorrelation` over the lines of a recording, from their
        :func:`fit_residuals`) instead of from this window alone. The window, the
        velocity and the drift test do not depend on it.

    Returns
    -------
    SteadyFit
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.shape != x.shape or t.ndim != 1:
        raise InputError(source, "t/x", "two 1D arrays of the same length")
    keep = np.isfinite(t) & np.isfinite(x)
    t, x = t[keep], x[keep]
    order = np.argsort(t, kind="stable")
    t, x = t[order], x[order]
    if t.size < min_points:
        raise InputError(source, "points", f"at least {min_points} front positions", t.size)
    if isinstance(window, str) and window == "thesis":
        window = THESIS_WINDOW_S
    auto = isinstance(window, str)
    if auto:
        if window != "auto":
            raise InputError(source, "window", '"auto", "thesis" or (t0, t1)', window)
        t0 = _transient_end(t, x, tol_rel)
        t1 = float(t[-1])
    else:
        t0, t1 = (float(w) for w in window)
    sel = (t >= t0) & (t <= t1)
    if sel.sum() < min_points:
        raise InputError(source, "window", f"at least {min_points} points in "
                         f"[{t0:.4g}, {t1:.4g}] s", int(sel.sum()))
    ts, xs = t[sel], x[sel]
    if drift_z is not None and auto:
        # never shorter than the record's last half: a shorter window would pass the
        # test by losing its power, not by being steady
        shortest = max(2 * min_points, 8, (t.size + 1) // 2)
        while ts.size > shortest and _half_drift(ts, xs)[1] > drift_z:
            keep = max(shortest, ts.size - max(1, ts.size // 4))
            ts, xs = ts[-keep:], xs[-keep:]
    given = rho
    if correlated:
        v, u, rms, rho = correlated_slope_u(ts, xs, given)
    else:
        (v, u, rms), rho = _linear_fit(ts, xs), 0.0
    dv, z = _half_drift(ts, xs)
    drifting = drift_z is not None and z > drift_z
    if drifting:
        u, rho = _drifting_slope_u(ts, xs, correlated, given)
    drift = dv / max(abs(v), 1e-300)
    return SteadyFit(v, u, float(ts[0]), float(ts[-1]), int(ts.size), rms, float(drift),
                     float(z), bool(drifting), float(rho))


def fit_residuals(t, x, fit: SteadyFit) -> tuple[np.ndarray, np.ndarray, int] | None:
    """The residuals whose autocorrelation :func:`fit_steady_velocity` uses for ``fit``.

    ``(t, r, degree)`` over the fit's window: about the line for a steady window, about
    the cubic (:data:`DRIFT_NOISE_DEGREE`) for a drifting one; None for heavy-tailed
    line residuals (their slope uncertainty uses no ρ) and for too few points. ``t, x``
    sorted, finite, as passed to the fit. For :func:`pooled_autocorrelation`.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    sel = (t >= fit.t_start_s) & (t <= fit.t_end_s)
    ts, xs = t[sel], x[sel]
    if ts.size < 8:
        return None
    if fit.drifting:
        d = ts - ts.mean()
        return ts, xs - np.polyval(np.polyfit(d, xs, DRIFT_NOISE_DEGREE), d), DRIFT_NOISE_DEGREE
    r = _residuals(ts, xs)
    return None if heavy_tailed(r) else (ts, r, 1)


def _drifting_slope_u(ts, xs, correlated: bool,
                      given: float | None = None) -> tuple[float, float]:
    """Uncertainty of the line slope over a drifting window: its mean speed.

    The least-squares slope ``dᵀx / dᵀd`` of a curved x(t) estimates the same slope of
    the noiseless trajectory, with an error ``dᵀe / dᵀd`` from the noise e only; the
    curvature that fills the line's residuals is no error of that mean speed. So the
    noise is taken from the residuals of a cubic (:data:`DRIFT_NOISE_DEGREE`, n − 4
    degrees of freedom; a parabola for fewer than 8 points), widened for their
    autocorrelation when ``correlated``. A parabola is not enough: a relaxing front
    (speed ``v (1 + a e^{−t/τ})``) over a window of ~2τ leaves a cubic term in the
    parabola's residuals that doubles their RMS and fakes a strong autocorrelation.
    Below 16 points ρ is not estimable from a cubic's residuals and the white-noise error
    is scaled by :func:`student_factor` (n − 4).
    """
    d = ts - ts.mean()
    sxx = float(np.dot(d, d))
    n = ts.size
    degree = DRIFT_NOISE_DEGREE if n >= 8 else 2
    r = xs - np.polyval(np.polyfit(d, xs, degree), d)
    s2 = float(np.dot(r, r)) / max(n - degree - 1, 1)
    u = float(np.sqrt(s2 / sxx))
    if correlated and given is None and not rho_estimable(n, degree):
        return u * student_factor(n - degree - 1), 0.0
    if not correlated:
        rho = 0.0
    else:
        rho = residual_autocorrelation(ts, r, degree) if given is None else float(given)
    if rho > 0:
        R = rho ** np.abs(np.subtract.outer(np.arange(n), np.arange(n)))
        X = np.vander(d, degree + 1, increasing=True)
        M = np.eye(n) - X @ np.linalg.solve(X.T @ X, X.T)
        u *= float(np.sqrt((n - degree - 1) * float(d @ R @ d)
                           / (float(np.trace(M @ R)) * sxx)))
    return u, float(rho)


def _half_drift(ts, xs) -> tuple[float, float]:
    """``|v_b − v_a|`` of the window's two halves and its ratio to its uncertainty.

    The halves' slope uncertainties share one residual variance, that of the two
    half-window line fits together (n − 4 degrees of freedom). It is not widened for
    autocorrelation: a drift (curvature of x(t)) is what correlates the residuals of a
    single line, and the widening would hide the very drift the test looks for.
    """
    half = ts.size // 2
    if half < 3:
        return 0.0, 0.0
    parts = [(ts[:half], xs[:half]), (ts[half:], xs[half:])]
    slopes, sxx, resid = [], [], []
    for tt, xx in parts:
        dt = tt - tt.mean()
        sxx.append(float(np.dot(dt, dt)))
        slopes.append(float(np.dot(dt, xx - xx.mean())) / sxx[-1])
        resid.append(xx - (xx.mean() + slopes[-1] * dt))
    dv = abs(slopes[1] - slopes[0])
    if ts.size < 7:  # fewer than 3 degrees of freedom: no test
        return dv, 0.0
    r = np.concatenate(resid)
    s2 = float(np.dot(r, r)) / (ts.size - 4)
    u_dv = float(np.sqrt(s2 * (1.0 / sxx[0] + 1.0 / sxx[1])))
    return dv, (dv / u_dv if u_dv > 0 else 0.0)  # noiseless (simulated): no test


def _transient_end(t, x, tol_rel):
    n = t.size
    span = max(5, n // 20)
    vloc = local_velocity(t, x, span)
    tail = vloc[n // 2:]
    v_ref = float(np.median(tail))
    scatter = float(np.std(tail))
    band = max(tol_rel * abs(v_ref), 3.0 * scatter)
    outside = np.nonzero(np.abs(vloc - v_ref) > band)[0]
    outside = outside[outside < n // 2]  # the transient is in the first half by definition
    start = int(outside[-1]) + 1 + span // 2 if outside.size else 0
    start = min(start, n // 2)
    return float(t[start])
