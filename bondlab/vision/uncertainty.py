"""Uncertainty of the front velocity (docs/physics.md §1), for
:func:`bondlab.vision.velocity.front_velocity`.

Uncertainty of a line velocity (k = 1): ``u = sqrt(u_stat² + u_cal²)`` with
``u_stat² = max(u_fit, |v| σ_t / sqrt(Σ (t − t̄)²))² + u_lock²``. ``u_fit`` is the fit
standard error (position noise and timestamp jitter both show in the residuals), for
residuals with a lag-1 autocorrelation ρ > 0 (detection errors that persist over
consecutive frames: fringes, bubbles, shading) the exact AR(1) slope variance, about
``(1 + ρ)/(1 − ρ)`` times the white one (:func:`bondlab.steady.correlated_slope_u`), with
ρ measured on the residuals of all the lines together
(:func:`bondlab.steady.pooled_autocorrelation`: one camera, one front, one error
process; a line's own 24 residuals give ρ̂ ± 0.25, and the mean's ``u`` then over-covers,
see :func:`bondlab.steady.pooled_autocorrelation`); for
heavy-tailed residuals (a few frames misdetected far beyond the noise, as on a bubble) the
cluster-robust sandwich (:func:`bondlab.steady.heteroscedastic_slope_u`); for a
``drifting`` window it comes from the residuals about a cubic (the noise, not the
curvature); where the residuals are too few to measure ρ, it is scaled by the Student
factor ``sqrt(ν/(ν − 2))`` (:func:`bondlab.steady.student_factor`). It is floored by the
slope error that the timestamp jitter σ_t alone would
cause (σ_t: robust scatter of the intervals between consecutive frames / √2). ``u_lock``
is the pixel-locking term of a front that steps a near-integer number of pixels per frame
(:func:`_pixel_locking_u`, 0 otherwise). ``u_cal = |v| u(px_mm)/px_mm`` from the
calibration. The overall velocity is the mean over lines,
``u² = max(u_mean², u_jitter²) + u_cal²`` with ``u_mean² = Σ u_stat,i² / n²``, or
the scatter between lines ``s² / n`` when a χ² test at 95 % says the lines scatter more
than their ``u`` allow (errors of one line that its residuals miss); the timestamp-jitter
and calibration terms are common to all lines and not averaged down.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from scipy.stats import chi2

from bondlab.steady import DRIFT_NOISE_DEGREE

if TYPE_CHECKING:
    from bondlab.vision.track import FrontTrack

__all__: list[str] = []


def _timestamp_jitter(frame_numbers: np.ndarray, times_s: np.ndarray) -> float:
    """Robust scatter of consecutive-frame intervals / √2 (σ of one timestamp)."""
    if frame_numbers.size < 4:
        return 0.0
    dn = np.diff(frame_numbers)
    dt = np.diff(times_s)[dn == 1]
    if dt.size < 3:
        return 0.0
    return float(1.4826 * np.median(np.abs(dt - np.median(dt))) / math.sqrt(2.0))


def _pixel_locking_u(x_m: np.ndarray, m_per_px: float, t_s: np.ndarray,
                     degree: int = 2) -> float:
    """Slope uncertainty from the sub-pixel locator error when it cannot average out.

    A sub-pixel locator has an error ``b(φ)`` that depends on where the edge falls between
    pixels (φ: the sub-pixel phase; pixel locking). When the front moves a near-integer
    number of pixels per frame the phase creeps through less than one pixel over the
    window: ``b`` then varies slowly and smoothly in time, the residuals look like a
    gentle curve (not noise) and the error enters the slope, up to ``~(b_end − b_start)/T``.
    The phase sweep ``S = |Σ w_i|`` (``w_i``: the frame-to-frame steps less their nearest
    integers) tells: for ``S < 1`` the slope error ``√2 · rms / T`` is added (rms: of the
    residuals about a parabola, the scale of ``b`` without a drift's curvature; T: the
    window); 0 otherwise.

    The whole RMS is taken, white part included. Taking only its smooth part (variance
    less the white part that first differences measure) was tried: at 4 % noise it
    lifts the 3-line mean's pull std from 0.77 to 0.81 (the term fires on the 8–9 % of
    lines whose steps happen to be near-integer, and there the RMS is the noise), but at
    "8-bit, noise 1 %" it drops coverage (0.90 → 1.14 at 160 recordings, 1.34 at 40; per
    line 0.90 → 1.00): there the locking error is common to the lines (one front, one
    sub-pixel phase), which the mean's ``Σ u_i²/n²`` averages down as if independent;
    the whole RMS happens to cover that. The right model (the lines' common residual
    part as a term not averaged down) is not done yet.
    """
    if x_m.size < 4:
        return 0.0
    d = t_s - t_s.mean()
    degree = min(degree, x_m.size - 2)
    rms_m = float(np.sqrt(np.mean((x_m - np.polyval(np.polyfit(d, x_m, degree), d)) ** 2)))
    steps = np.diff(x_m) / m_per_px
    sweep = abs(float(np.sum(steps - np.round(steps))))
    span = float(t_s[-1] - t_s[0])
    if sweep >= 1.0 or span <= 0:
        return 0.0
    return math.sqrt(2.0) * rms_m / span


def _line_u(fit, t, x, sel, *, m_per_px, jitter_s, scale_u_rel) -> float:
    """Standard uncertainty of a line velocity (see the module docstring)."""
    v = fit.velocity_m_s
    ts = t[sel]
    sxx = float(np.sum((ts - ts.mean()) ** 2))
    u_jitter = abs(v) * jitter_s / math.sqrt(sxx) if sxx > 0 else 0.0
    u_stat = math.hypot(max(fit.velocity_u_m_s, u_jitter),
                        _pixel_locking_u(x[sel], m_per_px, ts,
                                         DRIFT_NOISE_DEGREE if fit.drifting else 2))
    return math.hypot(u_stat, abs(v) * scale_u_rel)


def _mean_u2(u_lines: np.ndarray, scatter2: float, level: float = 0.95) -> float:
    """Variance of the mean of the line velocities.

    ``Σ u_i² / n²`` when the lines are independent and their ``u_i`` right; the scatter
    between lines ``s² / n`` instead when it is larger than they allow: ``s² / (Σ u_i² / n)``
    is χ²(n − 1)/(n − 1) for calibrated lines, so the scatter is used when the ratio exceeds
    its ``level`` quantile (a line error that the line's residuals miss: a bubble row,
    a misdetection).
    """
    n = u_lines.size
    independent = float(np.sum(u_lines**2)) / n**2
    if n < 2 or independent <= 0:
        return max(independent, scatter2)
    ratio = scatter2 / independent
    return scatter2 if ratio > chi2.ppf(level, n - 1) / (n - 1) else independent


def _jitter_slope_u(v: float, jitter_s: float, track: FrontTrack, lines) -> float:
    """Slope uncertainty that the timestamp jitter alone causes, ``|v| σ_t / √Σ(t − t̄)²``,
    over the frames every line fitted (the smallest such Σ, the least favourable)."""
    if jitter_s <= 0:
        return 0.0
    time_of = dict(zip(track.frame_numbers.tolist(), track.times_s.tolist(), strict=True))
    sxx = []
    for ln in lines:
        t = np.array([time_of[f] for f in ln.frames_fitted if f in time_of])
        if t.size >= 2:
            sxx.append(float(np.sum((t - t.mean()) ** 2)))
    return v * jitter_s / math.sqrt(min(sxx)) if sxx and min(sxx) > 0 else 0.0
