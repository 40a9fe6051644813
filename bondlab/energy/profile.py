"""The opening profile of the DCB arms, the fringe offset ``a`` and ``L = Lc + a + b``
(thesis eq. II.9 and section III.3; the model: :mod:`bondlab.energy.dcb`).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from bondlab.energy._checks import checked
from bondlab.errors import InputError

__all__ = ["DEFAULT_WAVELENGTH", "fringe_offset", "opening_profile", "unbonded_length"]

#: Default IR wavelength of the interferometric camera (m).
DEFAULT_WAVELENGTH = 1.1e-6


def opening_profile(s, L: float, tb: float, *, chi_h: float = 0.0) -> np.ndarray:
    """Gap between the wafers at distance ``s`` behind the contact point.

    Two Timoshenko/Euler arms clamped at the contact point and opened by ``tb`` at ``L``
    (eq. II.9): ``g(s) = (tb/2) (3 (s/L)² − (s/L)³)`` for ``0 ≤ s ≤ L``, 0 for ``s < 0``
    (bonded) and ``tb`` beyond ``L`` (blade). With the crack-length correction the arms are
    clamped ``chi_h`` inside the bonded area: the cubic is evaluated with ``s + chi_h`` over
    ``L + chi_h``, and the gap then jumps at ``s = 0`` to a small positive value (the root
    rotation of the arms).

    Parameters
    ----------
    s : array_like
        Distance behind the contact point, towards the blade (m).
    L : float
        Unbonded length (m).
    tb : float
        Blade thickness (m).
    chi_h : float
        Crack-length offset ``χ tw`` (m); 0 for the plain clamped profile.

    Returns
    -------
    ndarray
        Gap (m), same shape as ``s``.

    Examples
    --------
    >>> float(opening_profile(0.05, 0.05, 300e-6))
    0.0003
    """
    L = checked(L, "opening_profile", "L")
    tb = checked(tb, "opening_profile", "tb")
    chi_h = checked(chi_h, "opening_profile", "chi_h", zero=True)
    s = np.asarray(s, dtype=float)
    u = np.clip((s + chi_h) / (L + chi_h), 0.0, 1.0)
    g = 0.5 * tb * (3.0 * u**2 - u**3)  # eq. II.9 (symmetric pair)
    return np.where(s < 0.0, 0.0, g)


def _cubic_fraction(q: float) -> float:
    """Root u in (0, 1] of ``3u² − u³ = q`` (0 < q ≤ 2), from numpy's companion matrix."""
    roots = np.roots([-1.0, 3.0, 0.0, -q])
    real = roots[np.abs(roots.imag) <= 1e-9 * max(1.0, float(np.abs(roots).max()))].real
    inside = real[(real > 0.0) & (real <= 1.0 + 1e-12)]
    u = float(inside.min())
    # one Newton polish step on the exact cubic (companion roots are ~1e-15 relative)
    f = 3.0 * u**2 - u**3 - q
    df = 6.0 * u - 3.0 * u**2
    if df > 0.0:
        u -= f / df
    return min(u, 1.0)


def fringe_offset(
    L: float,
    tb: float,
    wavelength: float = DEFAULT_WAVELENGTH,
    *,
    order: int = 0,
    chi_h: float = 0.0,
) -> float:
    """Distance ``a`` from the contact point to dark fringe ``order`` (default: the first).

    Dark fringe ``k`` sits where the gap is ``(2k + 1) λ/4``. On the opening profile of
    :func:`opening_profile` the cubic ``(tb/2)(3u² − u³) = (2k+1) λ/4`` (``u = s/L``) is
    solved exactly (numpy roots + one Newton step); for small λ/tb, ``a ≈ L sqrt(λ/(6 tb))``.
    With ``chi_h > 0`` (crack-length correction) the cubic is solved on the effective length
    ``L + chi_h`` and ``a = s − chi_h``, clipped at 0 when the root rotation alone already
    opens the gap beyond the fringe.

    Parameters
    ----------
    L : float
        Unbonded length (m).
    tb : float
        Blade thickness (m).
    wavelength : float
        IR wavelength λ (m).
    order : int
        Fringe order k ≥ 0.
    chi_h : float
        Crack-length offset χ tw (m).

    Returns
    -------
    float
        a (m).

    References
    ----------
    .. [1] D. Radisson, thesis (2014), eq. II.9 and section III.3.

    Examples
    --------
    >>> round(fringe_offset(62.5e-3, 310e-6, 1.1e-6) * 1e3, 3)
    1.526
    """
    L = checked(L, "fringe_offset", "L")
    tb = checked(tb, "fringe_offset", "tb")
    wavelength = checked(wavelength, "fringe_offset", "wavelength")
    chi_h = checked(chi_h, "fringe_offset", "chi_h", zero=True)
    if tb >= L:
        raise InputError("fringe_offset", "tb", f"a blade thinner than L = {L!r} m", tb)
    if int(order) != order or order < 0:
        raise InputError("fringe_offset", "order", "an integer ≥ 0", order)
    gap = (2 * int(order) + 1) * wavelength / 4.0
    if gap >= tb:
        raise InputError("fringe_offset", "wavelength",
                         f"a fringe gap (2k+1)·λ/4 below the blade thickness {tb!r} m", gap)
    Le = L + chi_h
    s = Le * _cubic_fraction(2.0 * gap / tb)
    return max(s - chi_h, 0.0)


def unbonded_length(
    Lc: float,
    tb: float,
    *,
    b: float = 1e-3,
    a: float | None = None,
    wavelength: float = DEFAULT_WAVELENGTH,
    chi_h: float = 0.0,
) -> tuple[float, float]:
    """Unbonded length ``L = Lc + a + b`` with ``a`` solved self-consistently.

    ``a`` depends on ``L`` through the opening profile (:func:`fringe_offset`); the scalar
    equation ``L − Lc − b − a(L) = 0`` is monotone (``da/dL ≈ sqrt(λ/(6 tb)) ≪ 1``) and is
    solved with Brent's method.

    Parameters
    ----------
    Lc : float
        Visible blade edge to first dark fringe (m).
    tb : float
        Blade thickness (m).
    b : float
        Bevelled blade edge length (m).
    a : float, optional
        Fringe offset (m); computed from the profile when omitted.
    wavelength : float
        IR wavelength (m).
    chi_h : float
        Crack-length offset used for the profile (m).

    Returns
    -------
    L, a : float
        Unbonded length and fringe offset (m).

    Examples
    --------
    >>> L, a = unbonded_length(60e-3, 310e-6, b=1e-3)
    >>> round(L * 1e3, 3), round(a * 1e3, 3)
    (62.527, 1.527)
    """
    Lc = checked(Lc, "unbonded_length", "Lc")
    tb = checked(tb, "unbonded_length", "tb")
    b = checked(b, "unbonded_length", "b", zero=True)
    wavelength = checked(wavelength, "unbonded_length", "wavelength")
    if a is not None:
        a = checked(a, "unbonded_length", "a", zero=True)
        return Lc + a + b, a
    lo = Lc + b
    if tb >= lo:
        raise InputError("unbonded_length", "tb", f"a blade thinner than Lc + b = {lo!r} m", tb)
    fringe_offset(lo, tb, wavelength, chi_h=chi_h)  # validates λ against tb

    def residual(L):
        return L - lo - fringe_offset(L, tb, wavelength, chi_h=chi_h)

    hi = 2.0 * lo + 2.0 * chi_h
    L = brentq(residual, lo, hi, xtol=1e-15, rtol=1e-14, maxiter=200)
    return float(L), float(L - lo)
