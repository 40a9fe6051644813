"""Richardson extrapolation: a run's own discretisation error from a coarser companion.

Every simulator of :mod:`bondlab.sim` is second order (BDF2 in time with the step
tolerance scaled as cells³, three-point formulas in space), so a companion with cells × 2
has an error 2² = 4 times larger, and the difference of the two is 3 times the fine run's
error (docs/physics.md §5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["RichardsonEstimate", "richardson"]


@dataclass(frozen=True)
class RichardsonEstimate:
    """The extrapolated value and the fine run's estimated relative error.

    Attributes
    ----------
    extrapolated : float
        ``fine + (fine − coarse) / (ratio^order − 1)``.
    error_rel : float
        ``|fine − coarse| / (ratio^order − 1) / |fine|`` (inf when ``fine`` is 0).
    """

    extrapolated: float
    error_rel: float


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
    return RichardsonEstimate(fine + (fine - coarse) / den, error)
