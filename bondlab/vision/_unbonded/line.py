"""One measuring line: blade edge → fringe extrema → contact point (pixel units).

:func:`measure_line` runs the named steps on one band-averaged profile with the blade on
the right: the profile's levels and the blade edge (:mod:`.edge`), the fringe extrema
(:mod:`.fringes`), then the contact point ``x_c`` from the extrema positions fitted with
the DCB opening profile (eq. II.9) ``x_m = x_c + (x_load − x_c) u_m``, linear in ``x_c``
given the exact cubic roots ``u_m`` and the load point ``x_load = x_blade + b``
(:func:`fit_contact`), and its uncertainties (:func:`bias_uncertainties`,
:func:`order_test`, :func:`contact_u`). A free fit of ``(x_c, L)`` tests the beam-theory
profile (:func:`free_length`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2 as chi2_dist

from bondlab.errors import InputError
from bondlab.vision._unbonded.edge import (
    edge_by_area,
    edge_variance_u,
    locate_blade_edge,
    pixel_noise,
    profile_levels,
)
from bondlab.vision._unbonded.fringes import (
    FINESSE_SI,
    FringeModel,
    detect_extrema,
    extremum_fractions,
    first_half_period,
    fringe_sequence,
    subpixel_extrema,
)

__all__ = ["LINES_ALPHA", "ContactFit", "LineFit", "bias_uncertainties", "contact_u",
           "first_curvature", "fit_contact", "free_length", "measure_line", "order_test"]

#: Probability below which a χ² says the extrema (or the lines) disagree beyond their
#: uncertainties.
LINES_ALPHA = 0.01


@dataclass(frozen=True)
class LineFit:
    """One line measured (pixel units along the profile, blade on the right).

    Attributes
    ----------
    x_edge, u_edge : float
        Blade edge and its uncertainty.
    x_fringe : float
        First dark fringe (locator bias taken off).
    u_fringe_noise : float
        Its parabola vertex's uncertainty from the pixel noise.
    u_fringe_scale : float
        √χ² of the contact fit where the fringe orders may be wrong (χ² test), else 1.
    u_blur_fringe : float
        Its uncertainty from the error of the measured blur.
    c2_fringe : float
        Curvature of its parabola (intensity/px²; nan on fewer than 3 pixels).
    x_contact, u_contact : float
        Contact point and its uncertainty.
    x_load : float
        Load point ``x_edge + b``.
    extrema : ndarray
        Extrema positions, m = 1, 2, ... (bias taken off).
    sys_contact, sys_fringe : float
        Fringe-shape systematic (Airy against two-beam cosine, /√12) of the contact point
        and of the first dark fringe.
    blur_var, u_blur_var : float
        Smoothing variance measured on the edge (px²) and its uncertainty.
    rms : float
        Rms residual of the extrema about the opening profile.
    L_fit : float
        ``L`` of the free ``(x_c, L)`` fit (nan on fewer than 3 extrema).
    n : int
        Number of extrema.
    half_period : float
        Half period of the first fringes, ``L (u₂ − u₁)``.
    chi2 : float
        χ²/dof of the contact fit (at least 1).
    """

    x_edge: float
    u_edge: float
    x_fringe: float
    u_fringe_noise: float
    u_fringe_scale: float
    u_blur_fringe: float
    c2_fringe: float
    x_contact: float
    u_contact: float
    x_load: float
    extrema: np.ndarray
    sys_contact: float
    sys_fringe: float
    blur_var: float
    u_blur_var: float
    rms: float
    L_fit: float
    n: int
    half_period: float
    chi2: float


@dataclass(frozen=True)
class ContactFit:
    """The contact point fitted to the extrema.

    Attributes
    ----------
    x_c : float
        Contact point (px).
    x_c_model : float
        The contact point the locator bias was last evaluated at (that of the pass before).
    xs, raw : ndarray
        Extrema with and without the locator bias taken off (px).
    w, c : ndarray
        Weights ``1/u²`` and ``1 − u_m`` of the linear fit in ``x_c``.
    """

    x_c: float
    x_c_model: float
    xs: np.ndarray
    raw: np.ndarray
    w: np.ndarray
    c: np.ndarray

    def contact_weights(self) -> np.ndarray:
        """``K_m = w_m c_m / Σ w c²``: ``δx_c = Σ K_m δx_m``."""
        return self.w * self.c / float(np.sum(self.w * self.c * self.c))


def _linear_contact(xs, x_load, ufrac, w, c) -> float:
    """``x_c`` of ``x_m = x_c + (x_load − x_c) u_m``, weighted least squares (eq. II.9)."""
    return float(np.sum(w * c * (xs - x_load * ufrac)) / np.sum(w * c * c))


def fit_contact(raw: np.ndarray, us: np.ndarray, windows: list[tuple[int, int]],
                ufrac: np.ndarray, x_load: float, model: FringeModel) -> ContactFit:
    """Contact point ``x_c`` from the extrema, less the locator bias at that ``x_c``.

    The bias depends on ``x_c`` and ``L = x_load − x_c``: three passes, then the final
    linear fit on the corrected extrema.
    """
    w = 1.0 / us**2
    c = 1.0 - ufrac
    xs = raw
    for _ in range(3):
        x_c = _linear_contact(xs, x_load, ufrac, w, c)
        xs = raw - model.bias(windows, ufrac, x_c, max(x_load - x_c, 1.0))
    return ContactFit(x_c=_linear_contact(xs, x_load, ufrac, w, c), x_c_model=x_c, xs=xs,
                      raw=raw, w=w, c=c)


def bias_uncertainties(fit: ContactFit, windows, ufrac, x_load: float, model: FringeModel,
                       u_var: float) -> tuple[float, float, float, float]:
    """What the locator-bias correction leaves on ``x_c`` and on the first dark fringe.

    Propagated to ``x_c`` through its linear fit (``δx_c = Σ K_m δx_m``) and to ``x_1``:

    * the blur σ² measured on this line's own edge, with its noise ``u_var`` (independent
      per line);
    * the fringe shape: the Airy fringes of the model against the two-beam cosine that
      partially coherent light tends to at larger gaps (common to the lines; the true
      shape is anywhere between, a uniform spread of that difference: /√12).

    Returns
    -------
    u_blur_contact, u_blur_fringe, sys_contact, sys_fringe : float
    """
    K = fit.contact_weights()
    L_now = max(x_load - fit.x_c, 1.0)
    bias = fit.raw - fit.xs
    d_var = 0.05
    dbias = (model.bias(windows, ufrac, fit.x_c, L_now, blur_var=model.blur_var + d_var)
             - bias) / d_var
    shape = model.bias(windows, ufrac, fit.x_c, L_now, finesse=1e-3 * FINESSE_SI) - bias
    return (abs(float(K @ dbias)) * u_var, abs(float(dbias[0])) * u_var,
            abs(float(K @ shape)) / math.sqrt(12.0), abs(float(shape[0])) / math.sqrt(12.0))


def order_test(fit: ContactFit, x_load: float, ufrac: np.ndarray) -> tuple[float, float, bool]:
    """Rms residual, χ²/dof (at least 1) and whether the fringe orders may be wrong.

    One parameter (``x_c``): any second extremum tests the fringe orders; wrong orders
    show as a χ² probability under :data:`LINES_ALPHA`.
    """
    xs = fit.xs
    resid = xs - (fit.x_c + (x_load - fit.x_c) * ufrac)
    rms = float(math.sqrt(np.mean(resid**2)))
    chi2, orders_wrong = 1.0, False
    if xs.size >= 2:
        chi2 = max(float(np.sum(fit.w * resid**2)) / (xs.size - 1), 1.0)
        orders_wrong = bool(chi2_dist.sf(chi2 * (xs.size - 1), xs.size - 1) < LINES_ALPHA)
    return rms, chi2, orders_wrong


def contact_u(fit: ContactFit, ufrac: np.ndarray, chi2: float, u_edge: float,
              u_blur: float) -> float:
    """Standard uncertainty (px) of ``x_c``.

    Its linear fit's ``1/Σ w c²`` (times χ²/dof where a second extremum tests it), the
    load point's through ``∂x_c/∂x_load = −Σ w c u / Σ w c²`` (``x_load = x_edge + b``)
    and the blur's (:func:`bias_uncertainties`).
    """
    var_c = 1.0 / float(np.sum(fit.w * fit.c * fit.c))
    if fit.xs.size >= 2:
        var_c *= chi2
    dxc_dload = -float(np.sum(fit.w * fit.c * ufrac) / np.sum(fit.w * fit.c * fit.c))
    return math.sqrt(var_c + (dxc_dload * u_edge) ** 2 + u_blur**2)


def first_curvature(p: np.ndarray, window: tuple[int, int]) -> float:
    """Curvature (intensity/px²) of the first dark fringe's parabola (nan under 3 pixels).

    Its vertex u is ∝ 1/|c₂|, shared with the other lines' (:func:`.combine.first_fringe_u`).
    """
    lo, hi = window
    if hi - lo < 3:
        return math.nan
    return float(np.polyfit(np.arange(lo, hi) - 0.5 * (lo + hi - 1), p[lo:hi], 2)[0])


def free_length(fit: ContactFit, ufrac: np.ndarray) -> float:
    """``L`` of the free weighted fit ``x_m = x_c + L u_m`` (nan on fewer than 3 extrema)."""
    if fit.xs.size < 3:
        return math.nan
    sw = np.sqrt(fit.w)
    A = np.vstack([np.ones_like(ufrac), ufrac]).T * sw[:, None]
    return float(np.linalg.lstsq(A, fit.xs * sw, rcond=None)[0][1])


def measure_line(p: np.ndarray, *, tb: float, wavelength: float, b_px: float,
                 max_extrema: int, source: str,
                 offsets: np.ndarray | None = None) -> LineFit:
    """Measure one band-averaged profile with the blade on the right (pixel units).

    Parameters
    ----------
    p : ndarray
        The profile (float).
    tb, wavelength : float
        Blade thickness and wavelength (m).
    b_px : float
        Bevel length (px): the load point is ``b_px`` behind the visible edge.
    max_extrema : int
        Longest fringe sequence used.
    source : str
        Named in errors.
    offsets : ndarray, optional
        Contact point of each row of the band relative to its mean (px; a bowed front).

    Raises
    ------
    InputError
        No blade, no fringe, unresolved fringes, gaps reaching the blade thickness.
    """
    levels = profile_levels(p, source)
    edge = locate_blade_edge(p, levels, source)
    mins, maxs = detect_extrema(levels, edge.x, source)
    noise_u = pixel_noise(p, int(mins[0]), levels.tail)
    _, u_edge = edge_by_area(p, edge.j, edge.level_front, levels.opaque, noise_u,
                             edge.n_front, n_opaque=levels.tail)
    raw, us, windows = subpixel_extrema(p, fringe_sequence(mins, maxs, max_extrema), noise_u)
    ufrac = extremum_fractions(raw.size, tb, wavelength, source)
    if np.any(np.diff(raw) <= 0.0):
        raise InputError(source, "fringe", "resolved fringes (their sub-pixel extrema in "
                         "order); the pixel may be too coarse for this unbonded length")
    model = FringeModel(tb=tb, wavelength=wavelength, blur_var=edge.blur_var,
                        offsets=offsets)
    x_load = edge.x + b_px
    fit = fit_contact(raw, us, windows, ufrac, x_load, model)
    u_var = edge_variance_u(p, edge.j, edge.x, noise_u, u_edge)
    u_blur_contact, u_blur_fringe, sys_contact, sys_fringe = bias_uncertainties(
        fit, windows, ufrac, x_load, model, u_var)
    rms, chi2, orders_wrong = order_test(fit, x_load, ufrac)
    return LineFit(
        x_edge=edge.x, u_edge=u_edge, x_fringe=float(fit.xs[0]),
        u_fringe_noise=float(us[0]),
        # wrong fringe orders show in χ², and move the first fringe too; a smaller excess
        # is the narrow fringes' (near the blade), not the first fringe's
        u_fringe_scale=math.sqrt(chi2) if orders_wrong else 1.0,
        u_blur_fringe=u_blur_fringe, c2_fringe=first_curvature(p, windows[0]),
        x_contact=fit.x_c,
        u_contact=contact_u(fit, ufrac, chi2, u_edge, u_blur_contact),
        x_load=x_load, extrema=fit.xs, sys_contact=sys_contact, sys_fringe=sys_fringe,
        blur_var=edge.blur_var, u_blur_var=u_var, rms=rms, L_fit=free_length(fit, ufrac),
        # the first fringes are the widest; tested against MIN_HALF_PERIOD_PX on the whole
        # picture (measure_unbonded: one line's wrong fit must not keep its own wrong
        # fringes while the others are refused)
        n=int(raw.size), half_period=first_half_period(max(x_load - fit.x_c_model, 1.0),
                                                         tb, wavelength),
        chi2=chi2,
    )
