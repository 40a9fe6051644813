"""Richardson extrapolation: a run's own discretisation error from a coarser companion.

Every simulator of :mod:`bondlab.sim` is second order (BDF2 in time with the step
tolerance scaled as cells³, three-point formulas in space), so a companion with cells × 2
has an error 2² = 4 times larger, and the difference of the two is 3 times the fine run's
error (docs/physics.md §5). Where that companion is too coarse to be in the asymptotic
range (its error falls faster than the order assumed), :func:`richardson3` takes a third
resolution between the two and the order they show.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

__all__ = ["RichardsonEstimate", "observed_order", "richardson", "richardson3"]


@dataclass(frozen=True)
class RichardsonEstimate:
    """The extrapolated value and the fine run's estimated relative error.

    Attributes
    ----------
    extrapolated : float
        ``fine + (fine − coarse) / (ratio^order − 1)``.
    error_rel : float
        ``|fine − coarse| / (ratio^order − 1) / |fine|`` (inf when ``fine`` is 0).
    order : float
        The order of convergence used.
    """

    extrapolated: float
    error_rel: float
    order: float = 2.0


def richardson(fine: float, coarse: float, order: float = 2.0,
               ratio: float = 2.0) -> RichardsonEstimate:
    """Richardson extrapolation of a quantity computed at two resolutions.

    Parameters
    ----------
    fine : float
        The value at the fine resolution.
    coarse : float
        The value with cells × ``ratio``.
    order : float
        Order of convergence of the discretisation error.
    ratio : float
        Cell-size ratio of the two resolutions.

    Returns
    -------
    RichardsonEstimate

    Examples
    --------
    >>> est = richardson(1.01, 1.04)  # error 0.01 h², then 0.04
    >>> round(est.extrapolated, 12), round(est.error_rel, 6)
    (1.0, 0.009901)
    """
    den = ratio**order - 1.0
    error = abs(fine - coarse) / den / abs(fine) if fine != 0 else math.inf
    return RichardsonEstimate(fine + (fine - coarse) / den, error, order)


def observed_order(fine: float, mid: float, coarse: float, r_mid: float,
                   r_coarse: float) -> float | None:
    """Order p of the error C h^p that three resolutions show, or None when they do not.

    The cells of ``mid`` and ``coarse`` are ``r_mid`` and ``r_coarse`` > ``r_mid`` times
    those of ``fine``; p solves (coarse − mid) / (mid − fine) =
    (r_coarse^p − r_mid^p) / (r_mid^p − 1), the right side increasing in p.

    Returns
    -------
    float or None
        p in (0, 20]; None when the differences change sign (no monotone convergence) or
        their ratio is that of no positive order.

    Examples
    --------
    >>> round(observed_order(1.0 + 0.01, 1.0 + 0.0225, 1.0 + 0.04, 1.5, 2.0), 6)
    2.0
    """
    d_mid, d_coarse = mid - fine, coarse - mid
    if d_mid == 0.0 or d_mid * d_coarse <= 0.0:
        return None
    target = d_coarse / d_mid

    def gap(p):
        return (r_coarse**p - r_mid**p) / (r_mid**p - 1.0) - target

    lo, hi = 1e-6, 20.0
    if gap(lo) > 0.0 or gap(hi) < 0.0:
        return None
    return float(brentq(gap, lo, hi, xtol=1e-10))


def richardson3(fine: float, mid: float, coarse: float, r_mid: float = 1.5,
                r_coarse: float = 2.0, order_range: tuple[float, float] = (1.0, 2.0)
                ) -> RichardsonEstimate:
    """Richardson estimate from three resolutions: the order they show, kept in a range.

    The error of ``fine`` from its nearest companion ``mid`` at the observed order
    (:func:`observed_order`) limited to ``order_range`` (never faster than the scheme's
    order, never slower than the safe one); when the three do not converge monotonically,
    the larger of the two companions' estimates at the lower order.

    Parameters
    ----------
    fine, mid, coarse : float
        The value on cells h, ``r_mid`` h and ``r_coarse`` h.
    r_mid, r_coarse : float
        Cell ratios of ``mid`` and ``coarse`` to ``fine``.
    order_range : (float, float)
        Lowest and highest order assumed.

    Returns
    -------
    RichardsonEstimate
        Its ``order`` is the one used.

    Examples
    --------
    A coarse companion far from the asymptotic range (error 0.003 h + 0.002 h⁴, 0.50 %
    on h = 1): two resolutions at first order say 3.3 %, three 0.77 %.

    >>> f = lambda h: 1.0 + 0.003 * h + 2e-3 * h**4
    >>> round(richardson(f(1), f(2), order=1.0).error_rel, 4)
    0.0328
    >>> est = richardson3(f(1), f(1.5), f(2))
    >>> round(est.error_rel, 4), est.order
    (0.0077, 2.0)
    """
    lo, hi = order_range
    p = observed_order(fine, mid, coarse, r_mid, r_coarse)
    if p is None:
        return max(richardson(fine, mid, lo, r_mid), richardson(fine, coarse, lo, r_coarse),
                   key=lambda e: e.error_rel)
    return richardson(fine, mid, min(max(p, lo), hi), r_mid)
