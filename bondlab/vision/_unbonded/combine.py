"""The measuring lines combined: their mean, its uncertainty, and a front bowed across the beam.

Each line has its own noise; the lines also test their uncertainties (χ² about their
mean, a Birge ratio where they disagree), and a front bowed across the beam (symmetric
about its mid-line) makes them differ for real: that shape is not scatter
(:func:`combine_lines`, :func:`significant_bow`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.stats import chi2 as chi2_dist

from bondlab.vision._unbonded.line import LINES_ALPHA, LineFit

__all__ = ["BIRGE_ALPHA", "chi2_about", "combine_lines", "first_fringe_u", "line_record",
           "significant_bow"]

#: Probability below which the lines' scatter scales the uncertainty of their mean.
BIRGE_ALPHA = 0.05


def chi2_about(values: np.ndarray, u: np.ndarray, design: np.ndarray) -> tuple[float, int]:
    """χ² of ``values`` (uncertainties ``u``) about their weighted fit by ``design``."""
    w = 1.0 / u**2
    sol = np.linalg.lstsq(design * np.sqrt(w)[:, None], values * np.sqrt(w), rcond=None)[0]
    return float(np.sum(w * (values - design @ sol) ** 2)), values.size - design.shape[1]


def combine_lines(values: np.ndarray, u: np.ndarray, bow: np.ndarray) -> tuple[float, float]:
    """Mean over the lines and its uncertainty (statistical part).

    Each line has its own noise, so the mean's uncertainty is ``√(Σ u_i²)/n``. The lines
    also test their ``u_i``: where their χ² about the mean (``n − 1`` degrees of freedom)
    says they disagree (probability under :data:`BIRGE_ALPHA`), it scales ``u`` by
    ``√(χ²/dof)`` (Birge ratio). Not where it is merely above 1: ``max(χ²/dof, 1)`` with
    two degrees of freedom widens calibrated lines' ``u²`` by 1.37 on average (the mean's
    pulls: std 0.92 at best). A front bowed across the beam (symmetric about its
    mid-line) makes the lines differ for real: the mean still
    measures the mean over the bands, and that scatter is shape, not uncertainty. So where
    the lines disagree about their mean (χ² probability under :data:`.line.LINES_ALPHA`),
    the bow ``c₀ + c₂ (y − y₀)²`` (``bow``: the band's mean of ``(y − y₀)²``) is fitted,
    and if it explains them, the scatter about the bow (``n − 2`` dof) scales ``u``
    instead.
    """
    n = values.size
    mean = float(values.mean())
    u_mean = float(np.sqrt(np.sum(u**2))) / n
    if n < 2:
        return mean, u_mean
    chi2, dof = chi2_about(values, u, np.ones((n, 1)))
    if n >= 3 and chi2_dist.sf(chi2, dof) < LINES_ALPHA and np.ptp(bow) > 0:
        chi2_b, dof_b = chi2_about(values, u, np.vstack([np.ones(n), bow]).T)
        if chi2_dist.sf(chi2_b, dof_b) >= LINES_ALPHA:
            chi2, dof = chi2_b, dof_b
    if chi2_dist.sf(chi2, dof) >= BIRGE_ALPHA:
        return mean, u_mean
    return mean, u_mean * math.sqrt(max(chi2 / dof, 1.0))


def significant_bow(x_contact, u_contact, bow) -> float:
    """Bow ``c₂`` (px/px²) of the lines' contact points, 0 unless it is needed.

    The test of :func:`combine_lines`: the lines disagree about a straight front
    (χ² probability under :data:`.line.LINES_ALPHA`) and ``c₀ + c₂ (y − y₀)²`` explains
    them.
    """
    x, u, q = (np.asarray(a, dtype=float) for a in (x_contact, u_contact, bow))
    if x.size < 3 or np.ptp(q) <= 0 or not np.all(u > 0):
        return 0.0
    chi2, dof = chi2_about(x, u, np.ones((x.size, 1)))
    design = np.vstack([np.ones(x.size), q]).T
    chi2_b, dof_b = chi2_about(x, u, design)
    if chi2_dist.sf(chi2, dof) >= LINES_ALPHA or chi2_dist.sf(chi2_b, dof_b) < LINES_ALPHA:
        return 0.0
    w = 1.0 / u**2
    sol = np.linalg.lstsq(design * np.sqrt(w)[:, None], x * np.sqrt(w), rcond=None)[0]
    return float(sol[1])


def first_fringe_u(fits: Sequence[LineFit]) -> list[float]:
    """Standard uncertainty (px) of each line's first dark fringe.

    The parabola vertex's u from the pixel noise is ``∝ 1/|c₂|`` (c₂: the fitted
    curvature). At high noise one line's c₂ is off by ±30 %, and a noisy u is a
    miscalibrated one: the lines with u too small have heavy-tailed pulls, and the mean
    over the lines, whose u² = Σ u_i²/n² is dominated by those with u too large,
    over-covers. The lines read the same fringe (a bow changes its curvature only to
    second order), so the vertex u uses the lines' mean |c₂|. With the
    blur's error (``u_blur_fringe``) and, where the fringe orders may be wrong (χ² test),
    the χ² scale.
    """
    c2 = np.array([abs(f.c2_fringe) for f in fits])
    ok = np.isfinite(c2) & (c2 > 0)
    mean_c2 = float(c2[ok].mean()) if ok.any() else math.nan
    out = []
    for f, c, good in zip(fits, c2, ok, strict=True):
        u = f.u_fringe_noise * (c / mean_c2 if good else 1.0)
        out.append(math.hypot(u * f.u_fringe_scale, f.u_blur_fringe))
    return out


def line_record(fit: LineFit, i: int, yc: int, px: float, to_img: Callable[[float], float],
                bow: float, u_fringe: float) -> dict:
    """One line's row of :attr:`bondlab.vision.unbonded.UnbondedLength.lines` (SI).

    ``px``: metres per pixel; ``to_img``: profile pixel → image x (m); ``bow``: the band's
    mean of ``(y − y₀)²``, y₀ the beam's mid-line (image centre); ``u_fringe``: the first
    dark fringe's uncertainty (px, :func:`first_fringe_u`).
    """
    return {
        "line": i, "y_m": yc * px,
        "x_blade_m": to_img(fit.x_edge), "x_fringe_m": to_img(fit.x_fringe),
        "x_contact_m": to_img(fit.x_contact),
        "Lc_m": (fit.x_edge - fit.x_fringe) * px,
        "Lc_u_m": math.hypot(fit.u_edge, u_fringe) * px,
        "a_m": (fit.x_fringe - fit.x_contact) * px,
        "L_m": (fit.x_load - fit.x_contact) * px,
        "L_u_m": math.hypot(fit.u_edge, fit.u_contact) * px,
        "Lc_sys_u_m": fit.sys_fringe * px, "L_sys_u_m": fit.sys_contact * px,
        "L_fit_m": fit.L_fit * px if math.isfinite(fit.L_fit) else None,
        "n_extrema": fit.n, "profile_rms_m": fit.rms * px,
        "_half_period": fit.half_period,
        "_bow": bow,
    }
