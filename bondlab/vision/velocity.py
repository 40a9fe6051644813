"""Front velocity from a tracked sequence (docs/physics.md §1): the last stage of the
tracker (:mod:`~bondlab.vision.geometry` → :mod:`~bondlab.vision.locate` →
:mod:`~bondlab.vision.track` → velocity).

:func:`front_velocity` — :class:`~bondlab.vision.track.FrontTrack` →
:class:`VelocityResult`: per line the slope of x against the *timestamps* (never the
frame index) over the steady window
(:func:`bondlab.steady.fit_steady_velocity`: end of the initiation transient → the front
leaves the field or stops), outliers removed against a running median, an uncertainty,
and a status:

``steady``          a velocity was measured, and the front was steady within its ``u``
                    over the window (the slopes of the window's two halves agree within
                    3 standard uncertainties);
``drifting``        a velocity was measured, but its local value still changes
                    significantly (the halves' slopes differ by more than 3 combined
                    standard uncertainties) across the shortest window allowed (a front still
                    relaxing from the initiation transient when it leaves the field or
                    the recording ends): the velocity is the mean speed over the window,
                    ``u`` its uncertainty, ``drift_rel`` the relative change of speed
                    between the window's halves (the steady speed lies beyond);
``stopped``         the front came to rest (``stop_x_m``, ``stop_t_s``); the velocity of
                    the moving part is given when it was seen on enough frames;
``too_fast``        the front crossed the field in fewer than 3 frames (it was gone on a
                    later frame, or the bonded length jumped by half the field in one
                    interval): only a lower bound (``velocity_lower_bound_m_s``) is
                    given, no velocity;
``too_few_frames``  the front was seen on too few frames to fit a velocity (fewer than 3,
                    and not because it was too fast: a single-frame sequence, or a front
                    that entered just before the recording ended);
``no_front``        no front was seen.

The uncertainty of each line velocity and of their mean: see
:mod:`bondlab.vision.uncertainty`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from scipy.ndimage import median_filter

from bondlab.steady import (
    fit_residuals,
    fit_steady_velocity,
    pooled_autocorrelation,
)
from bondlab.vision.uncertainty import (
    _jitter_slope_u,
    _line_u,
    _mean_u2,
    _timestamp_jitter,
)

if TYPE_CHECKING:
    from bondlab.vision.track import FrontTrack

__all__ = ["DRIFT_Z", "STATUSES", "LineVelocity", "VelocityResult", "front_velocity"]

#: Status of a velocity measurement.
STATUSES = ("steady", "drifting", "stopped", "too_fast", "too_few_frames", "no_front")
#: Drift test of the steady window: the slopes of its two halves must agree within this
#: many combined standard uncertainties (:func:`bondlab.steady.fit_steady_velocity`).
DRIFT_Z = 3.0


@dataclass(frozen=True)
class LineVelocity:
    """Velocity of the front on one measuring line (SI units).

    Attributes
    ----------
    line : int
    y_m : float
        Line position across the beam.
    status : str
        One of :data:`STATUSES`.
    velocity_m_s, velocity_u_m_s : float or None
        Steady velocity and its standard uncertainty (None when not measurable).
    t_start_s, t_end_s : float or None
        Steady window.
    n_points : int
        Positions in the fit.
    frames_seen : int
        Frames on which the front was located.
    outliers : int
        Positions rejected as inconsistent with their neighbours (bubble, fringe).
    outlier_frames : tuple of int
        Their frame numbers.
    residual_rms_m : float or None
        RMS of the fit residuals.
    velocity_lower_bound_m_s : float or None
        ``too_fast`` only: the front moved at least this fast.
    stop_x_m, stop_t_s : float or None
        ``stopped`` only: where and from when the front rested.
    drift_rel : float or None
        Relative change of the local speed between the two halves of the window
        (``drifting`` when significant).
    """

    line: int
    y_m: float
    status: str
    velocity_m_s: float | None = None
    velocity_u_m_s: float | None = None
    t_start_s: float | None = None
    t_end_s: float | None = None
    n_points: int = 0
    frames_seen: int = 0
    outliers: int = 0
    residual_rms_m: float | None = None
    velocity_lower_bound_m_s: float | None = None
    stop_x_m: float | None = None
    stop_t_s: float | None = None
    outlier_frames: tuple = ()
    drift_rel: float | None = None
    frames_fitted: tuple = field(default=(), repr=False)

    def to_dict(self) -> dict:
        """JSON-ready dict (``frames_fitted`` left out)."""
        out = asdict(self)
        out.pop("frames_fitted")
        out["outlier_frames"] = list(self.outlier_frames)
        return out


@dataclass(frozen=True)
class VelocityResult:
    """Front velocity of a sequence: per line and overall (output of
    :func:`front_velocity`).

    Attributes
    ----------
    velocity_m_s, velocity_u_m_s : float or None
        Mean over the lines with a velocity, and its standard uncertainty.
    status : str
        ``no_front`` if no line saw a front; else ``too_fast`` if any line was
        ``too_fast``; else ``too_few_frames`` if every line that saw a front was; else
        ``stopped`` if every other line saw it stop; else ``drifting`` if any line's window drifted;
        else ``steady`` (see the module docstring). No velocity with ``too_fast`` and
        ``too_few_frames``.
    lines : list of LineVelocity
    frames_used : int
        Frames whose positions entered a velocity fit.
    dropped_frames : list of int
    velocity_lower_bound_m_s : float or None
        Largest lower bound over ``too_fast`` lines.
    stop_x_m, stop_t_s : float or None
        Mean stop position and earliest stop time over ``stopped`` lines.
    timestamp_jitter_s : float
        Estimated timestamp jitter σ_t.
    metadata : dict
        Tracking parameters plus the velocity settings.
    """

    velocity_m_s: float | None
    velocity_u_m_s: float | None
    status: str
    lines: list
    frames_used: int
    dropped_frames: list
    velocity_lower_bound_m_s: float | None = None
    stop_x_m: float | None = None
    stop_t_s: float | None = None
    timestamp_jitter_s: float = 0.0
    metadata: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready dict: SI units, unit-suffixed keys, ``lines`` as a list of dicts."""
        return {
            "velocity_m_s": self.velocity_m_s,
            "velocity_u_m_s": self.velocity_u_m_s,
            "status": self.status,
            "lines": [ln.to_dict() for ln in self.lines],
            "frames_used": self.frames_used,
            "dropped_frames": list(self.dropped_frames),
            "velocity_lower_bound_m_s": self.velocity_lower_bound_m_s,
            "stop_x_m": self.stop_x_m,
            "stop_t_s": self.stop_t_s,
            "timestamp_jitter_s": self.timestamp_jitter_s,
            "metadata": self.metadata,
        }


def _theil_sen_predict(tt: np.ndarray, xx: np.ndarray, t0: float) -> float:
    dt = tt[:, None] - tt[None, :]
    dx = xx[:, None] - xx[None, :]
    upper = np.triu(np.ones_like(dt, dtype=bool), 1) & (dt != 0)
    slope = float(np.median(dx[upper] / dt[upper])) if upper.any() else 0.0
    return float(np.median(xx - slope * tt)) + slope * t0


def _outliers(t: np.ndarray, x: np.ndarray, floor: float, side: int = 4) -> np.ndarray:
    """Positions inconsistent with the Theil–Sen lines through both their ``side`` previous
    and ``side`` next neighbours (one side at the ends of the record): a misdetection on a
    bubble or a fringe. A kink (the front stops) agrees with one side and is kept."""
    n = x.size
    if n < 5:
        return np.zeros(n, dtype=bool)
    resid = np.full(n, np.inf)
    for i in range(n):
        for lo, hi in ((max(i - side, 0), i), (i + 1, min(i + 1 + side, n))):
            if hi - lo >= 3:
                r = abs(x[i] - _theil_sen_predict(t[lo:hi], x[lo:hi], t[i]))
                resid[i] = min(resid[i], r)
    finite = np.isfinite(resid)
    sigma = 1.4826 * float(np.median(resid[finite])) if finite.any() else 0.0
    return finite & (resid > max(floor, 5.0 * sigma))


def _lower_bound(t, x, t_all, x_end, growth=None) -> float | None:
    """Lower bound of the speed of a front seen on fewer than 3 frames.

    The largest of: the mean speed between its sightings; the rest of the field crossed
    before the next frame (it was gone then); the bonded length grown between two
    consecutive frames (``growth``: (Δt, Δlength) pairs, for a front never caught)."""
    bounds = []
    if t.size >= 2 and t[-1] > t[0]:
        bounds.append((x[-1] - x[0]) / (t[-1] - t[0]))
    later = t_all[t_all > t[-1]] if t.size else t_all[:0]
    if t.size and later.size:  # gone on the next frame: it crossed the rest of the field
        bounds.append((x_end - x[-1]) / (later[0] - t[-1]))
    if growth is not None:
        bounds.extend(dl / dt for dt, dl in growth if dt > 0)
    bounds = [b for b in bounds if b > 0]
    return float(max(bounds)) if bounds else None


def _growth(fraction, t_all, x_end) -> list | None:
    """(Δt, Δlength) of the intervals in which the bonded length along the line grew by
    half the field or more: a front too fast to be caught (None without fractions)."""
    if fraction is None or fraction.size < 2:
        return None
    jumps = np.diff(fraction) * x_end
    return [(dt, dl) for dt, dl in zip(np.diff(t_all), jumps, strict=True)
            if dl > 0.5 * x_end]


def _too_few(line, y_m, t, x, t_all, x_end, growth) -> LineVelocity | None:
    """The record of a line whose front was seen on fewer than 3 frames (None: 3 or more).

    Too fast only if it was gone on a later frame (it crossed the rest of the field in one
    interval) or swept half the field in one; otherwise the recording simply holds too few
    frames of it (a single frame, a front entering at the very end)."""
    n_seen = int(t.size)
    if n_seen >= 3:
        return None
    if n_seen == 0:
        if growth:
            return LineVelocity(line, y_m, "too_fast",
                                velocity_lower_bound_m_s=_lower_bound(t, x, t_all, x_end,
                                                                      growth))
        return LineVelocity(line, y_m, "no_front")
    gone_later = bool(np.any(t_all > t[-1]))
    if gone_later or growth:
        return LineVelocity(line, y_m, "too_fast", frames_seen=n_seen,
                            velocity_lower_bound_m_s=_lower_bound(t, x, t_all, x_end,
                                                                  growth))
    return LineVelocity(line, y_m, "too_few_frames", frames_seen=n_seen)


def _stop(t, x, m_per_px) -> tuple[int, bool, float]:
    """Where the front came to rest: (first index of the trailing block at rest, whether it
    stopped, the rest position). Stopped: a trailing block of >= 3 positions at rest,
    where a moving front would clearly have advanced."""
    resid_sigma = 0.0
    if x.size >= 5:
        r = x - median_filter(x, size=5, mode="nearest")
        resid_sigma = 1.4826 * float(np.median(np.abs(r)))
    tol = max(1.5 * m_per_px, 4.0 * resid_sigma)
    x_final = float(np.median(x[-3:]))
    k_stop = x.size
    while k_stop > 0 and abs(x[k_stop - 1] - x_final) <= tol:
        k_stop -= 1
    stopped = False
    if x.size - k_stop >= 3:
        if k_stop < 2:
            stopped = True
        else:
            v_move = (x[k_stop - 1] - x[0]) / max(t[k_stop - 1] - t[0], 1e-300)
            stopped = v_move * (t[-1] - t[k_stop]) > 4.0 * tol
    return k_stop, stopped, x_final


def _fit(t, x, line, window, tol_rel, rho):
    """Steady fit of one line: the steady-window search from 8 positions on, else the
    whole record (or the given window)."""
    if t.size >= 8:
        return fit_steady_velocity(t, x, window, tol_rel=tol_rel, min_points=5,
                                   source=f"line {line}", correlated=True,
                                   drift_z=DRIFT_Z, rho=rho)
    win = (float(t[0]), float(t[-1])) if isinstance(window, str) else window
    return fit_steady_velocity(t, x, win, tol_rel=tol_rel, min_points=3,
                               source=f"line {line}", correlated=True,
                               drift_z=DRIFT_Z, rho=rho)


def _line_velocity(line, y_m, t, x, t_all, frames, *, x_end, m_per_px, window, tol_rel,
                   jitter_s, scale_u_rel, fraction=None, rho=None,
                   residuals=None) -> LineVelocity:
    """Velocity of one line: sightings → outliers out → stop → steady fit → u."""
    seen = np.isfinite(x)
    t, x, frames = t[seen], x[seen], frames[seen]
    n_seen = int(t.size)
    early = _too_few(line, y_m, t, x, t_all, x_end, _growth(fraction, t_all, x_end))
    if early is not None:
        return early
    bad = _outliers(t, x, 3.0 * m_per_px)
    outlier_frames = tuple(int(f) for f in frames[bad])
    t, x, frames = t[~bad], x[~bad], frames[~bad]
    n_out = int(bad.sum())
    k_stop, stopped, x_final = _stop(t, x, m_per_px)
    stop_x = stop_t = None
    if stopped:
        stop_x, stop_t = x_final, float(t[k_stop])
        t, x, frames = t[:k_stop], x[:k_stop], frames[:k_stop]
    if t.size < 3:
        return LineVelocity(line, y_m, "stopped" if stopped else "too_few_frames",
                            frames_seen=n_seen, outliers=n_out, stop_x_m=stop_x,
                            stop_t_s=stop_t, outlier_frames=outlier_frames)
    fit = _fit(t, x, line, window, tol_rel, rho)
    if residuals is not None:
        part = fit_residuals(t, x, fit)
        if part is not None:
            residuals.append(part)
    status = "stopped" if stopped else ("drifting" if fit.drifting else "steady")
    sel = (t >= fit.t_start_s) & (t <= fit.t_end_s)
    u = _line_u(fit, t, x, sel, m_per_px=m_per_px, jitter_s=jitter_s,
                scale_u_rel=scale_u_rel)
    return LineVelocity(
        line, y_m, status, velocity_m_s=fit.velocity_m_s, velocity_u_m_s=u,
        t_start_s=fit.t_start_s, t_end_s=fit.t_end_s, n_points=fit.n_points,
        frames_seen=n_seen, outliers=n_out, residual_rms_m=fit.residual_rms_m,
        stop_x_m=stop_x, stop_t_s=stop_t, outlier_frames=outlier_frames,
        drift_rel=fit.drift_rel, frames_fitted=tuple(int(f) for f in frames[sel]),
    )


def _overall_status(lines: list[LineVelocity]) -> str:
    """Status of a sequence from its lines' (see :attr:`VelocityResult.status`)."""
    seen = [ln.status for ln in lines if ln.status != "no_front"]
    if not seen:
        return "no_front"
    if "too_fast" in seen:
        return "too_fast"
    measured = [ln.status for ln in lines if ln.status not in ("no_front", "too_few_frames")]
    if not measured:
        return "too_few_frames"
    if all(s == "stopped" for s in measured):
        return "stopped"
    return "drifting" if "drifting" in seen else "steady"


def front_velocity(track: FrontTrack, *, window="auto", tol_rel: float = 0.03) -> VelocityResult:
    """Front velocity per line and overall, from the timestamps.

    Parameters
    ----------
    track : FrontTrack
        From :func:`bondlab.vision.track.track_fronts`.
    window : "auto", "thesis" or (t0, t1), optional
        Steady window (see :func:`bondlab.steady.fit_steady_velocity`); "auto" starts at
        the end of the initiation transient and ends where the front leaves the field or
        stops.
    tol_rel : float, optional
        Relative band that defines "steady".

    Returns
    -------
    VelocityResult

    Examples
    --------
    >>> import tempfile
    >>> from bondlab.io import open_sequence
    >>> from bondlab.synth import WaveSpec, render_sequence
    >>> from bondlab.vision.track import track_fronts
    >>> d = tempfile.mkdtemp()
    >>> _ = render_sequence(WaveSpec(shape=(64, 200), n_frames=12, supersample=1,
    ...                              velocity_m_s=0.01), d)
    >>> res = front_velocity(track_fronts(open_sequence(d, px_per_mm=10.0)))
    >>> res.status, round(res.velocity_m_s * 1e3, 1)
    ('steady', 10.0)
    """
    fronts = track.fronts
    m_per_px = 1.0 / track.px_per_m[0]
    jitter = _timestamp_jitter(track.frame_numbers, track.times_s)
    calls = []
    for geom in track.lines.itertuples(index=True):
        d = fronts[fronts["line"] == geom.line].sort_values("t_s")
        calls.append(((int(geom.line), float(geom.y_m), d["t_s"].to_numpy(float),
                       d["x_m"].to_numpy(float), track.times_s,
                       d["frame"].to_numpy(np.int64)), {
            "x_end": track.field_m[1], "m_per_px": m_per_px, "window": window,
            "tol_rel": tol_rel, "jitter_s": jitter, "scale_u_rel": track.scale_u_rel,
            "fraction": None if track.bonded_fraction is None
            or track.bonded_fraction.size == 0
            else track.bonded_fraction[:, int(geom.Index)]}))
    # the lines' detection errors are one process: their residuals' lag-1
    # autocorrelation is measured on all of them together, then each line's u redone
    # with it (window, velocity and status do not depend on it)
    residuals: list = []
    per_line = [_line_velocity(*a, **k, residuals=residuals) for a, k in calls]
    rho = pooled_autocorrelation(residuals)
    if rho is not None and len(residuals) > 1:
        per_line = [_line_velocity(*a, **k, rho=rho) if ln.velocity_m_s is not None else ln
                    for (a, k), ln in zip(calls, per_line, strict=True)]
    with_v = [ln for ln in per_line if ln.velocity_m_s is not None]
    v = u = None
    if with_v:
        vs = np.array([ln.velocity_m_s for ln in with_v])
        us = np.array([ln.velocity_u_m_s for ln in with_v])
        u_cal = np.abs(vs) * track.scale_u_rel   # common to every line: not averaged down
        u_stat = np.sqrt(np.maximum(us**2 - u_cal**2, 0.0))
        v = float(vs.mean())
        scatter2 = float(np.var(vs, ddof=1)) / vs.size if vs.size > 1 else 0.0
        # the timestamps are the same for every line: their jitter is not averaged down
        u_jit = _jitter_slope_u(abs(v), jitter, track, with_v)
        u = math.sqrt(max(_mean_u2(u_stat, scatter2), u_jit**2)
                      + (abs(v) * track.scale_u_rel) ** 2)
    status = _overall_status(per_line)
    bounds = [ln.velocity_lower_bound_m_s for ln in per_line
              if ln.velocity_lower_bound_m_s is not None]
    stops = [ln for ln in per_line if ln.status == "stopped"]
    stop_xs = [s.stop_x_m for s in stops if s.stop_x_m is not None]
    stop_ts = [s.stop_t_s for s in stops if s.stop_t_s is not None]
    if status in ("too_fast", "too_few_frames"):
        v = u = None
    frames_used = len({f for ln in per_line for f in ln.frames_fitted})
    metadata = dict(track.metadata)
    metadata.update({"window": window if isinstance(window, str) else list(window),
                     "tol_rel": tol_rel})
    return VelocityResult(
        velocity_m_s=v, velocity_u_m_s=u, status=status, lines=per_line,
        frames_used=frames_used, dropped_frames=list(track.dropped_frames),
        velocity_lower_bound_m_s=max(bounds) if bounds else None,
        stop_x_m=float(np.mean(stop_xs)) if stop_xs else None,
        stop_t_s=float(min(stop_ts)) if stop_ts else None,
        timestamp_jitter_s=jitter, metadata=metadata,
    )
