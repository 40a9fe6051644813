"""The steady window of a front trajectory x(t) and its velocity with uncertainty.

Used the same way for simulated fronts and for fronts tracked on IR sequences: the
velocity is the slope of position against *time* (never frame index) over the steady
window, after the initiation transient (PHYSICS.md §1: the thesis fits 2 s – 4.5 s).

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

__all__ = ["THESIS_WINDOW_S", "SteadyFit", "fit_steady_velocity", "local_velocity"]

#: The thesis's fit window for simulated fronts (PHYSICS.md §3).
THESIS_WINDOW_S = (2.0, 4.5)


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
        steady front).
    """

    velocity_m_s: float
    velocity_u_m_s: float
    t_start_s: float
    t_end_s: float
    n_points: int
    residual_rms_m: float
    drift_rel: float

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
                        min_points: int = 5, source: str = "front") -> SteadyFit:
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
    if isinstance(window, str):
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
    v, u, rms = _linear_fit(ts, xs)
    half = ts.size // 2
    if half >= 3:
        v_a = _linear_fit(ts[:half], xs[:half])[0]
        v_b = _linear_fit(ts[half:], xs[half:])[0]
        drift = abs(v_b - v_a) / max(abs(v), 1e-300)
    else:
        drift = 0.0
    return SteadyFit(v, u, float(ts[0]), float(ts[-1]), int(ts.size), rms, float(drift))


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
