"""Synthetic IR picture of a stopped bonding front on a blade (DCB test, docs/physics.md §2).

The blade enters from one end of the beam (the right-hand side by default). Its load point
(full thickness ``tb``) is at ``x_load``; its visible, opaque edge is ``b`` closer to the
front (the bevel). The front has stopped at the contact point ``x_c = x_load − L``. Between
the contact point and the load point the gap is the DCB opening profile (eq. II.9, symmetric
pair) ``g(s) = (tb/2)(3 (s/L)² − (s/L)³)``; left of the contact point the wafers are bonded
(g = 0). The transmission of every pixel is that of ``supersample²`` sub-pixels averaged
(:func:`bondlab.synth.render.pixel_transmission`: the camera pixel integrates the fringes
instead of aliasing them); the opaque blade covers the exact fraction of each pixel beyond
its edge (a sub-pixel edge, not one snapped to a sampling grid); the picture is then
exposed (blur, noise, quantisation) by :func:`bondlab.synth.render.expose`.

Coordinates: column ``j`` has its centre at ``x = j · px`` (metres), row ``i`` at
``y = i · px``; rows = y, columns = x, as in the renderer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bondlab._deprecated import renamed_argument, renamed_fields
from bondlab._validate import finite_number
from bondlab.energy.dcb import fringe_offset, opening_profile
from bondlab.errors import InputError
from bondlab.synth.render import OPAQUE_LEVEL, REFLECTANCE_SI, expose, pixel_transmission

__all__ = ["StoppedFront", "render_stopped_front"]


@renamed_fields({"px_m": "m_per_px"})
@dataclass(frozen=True)
class StoppedFront:
    """A rendered stopped front and its ground truth (SI units).

    Attributes
    ----------
    image : ndarray
        uint8 or uint16 picture, rows = y, columns = x.
    m_per_px : float
        Pixel size, metres per pixel (``px_m``: its deprecated name, one release).
    blade_side : str
        ``"right"`` or ``"left"``.
    x_blade_m : float
        Visible blade edge (m, image coordinates).
    x_load_m : float
        Blade load point, ``x_blade ± b`` (m).
    x_contact_m : ndarray
        Contact point per row (m).
    L_m, Lc_m, a_m : ndarray
        Unbonded length, visible length (blade edge → first dark fringe) and fringe offset
        per row (m).
    b_m, tb_m, wavelength_m : float
        Bevel length, blade thickness, IR wavelength.
    """

    image: np.ndarray
    m_per_px: float
    blade_side: str
    x_blade_m: float
    x_load_m: float
    x_contact_m: np.ndarray
    L_m: np.ndarray
    Lc_m: np.ndarray
    a_m: np.ndarray
    b_m: float
    tb_m: float
    wavelength_m: float


def render_stopped_front(
    L_m: float,
    *,
    tb_m: float = 310e-6,
    b_m: float = 1e-3,
    mm_per_px: float | None = None,
    rows: int = 120,
    bonded_margin_m: float = 4e-3,
    blade_margin_m: float = 3e-3,
    front_sag_m: float = 0.0,
    blade_side: str = "right",
    wavelength_m: float = 1.1e-6,
    coherence_gap_m: float = 20e-6,
    blur_px: float = 1.0,
    noise_rel: float = 0.01,
    bit_depth: int = 16,
    supersample: int = 3,
    rng=None,
    px_mm: float | None = None,
) -> StoppedFront:
    """Render a stopped bonding front in front of a blade, with its ground truth.

    Parameters
    ----------
    L_m : float
        Unbonded length, blade load point → contact point, on the centre row (m).
    tb_m : float
        Blade thickness (m).
    b_m : float
        Bevelled blade edge (m): the visible edge is ``b`` closer to the front than the
        load point.
    mm_per_px : float
        Pixel size, mm per pixel (default 0.05, as ``bondlab lc --mm-per-px``).
    rows : int
        Image height (pixels).
    bonded_margin_m, blade_margin_m : float
        Bonded length shown before the contact point, blade length shown after its edge (m).
    front_sag_m : float
        Parabolic bow of the front: the contact point of the edge rows is this much farther
        from the blade than on the centre row (m).
    blade_side : {"right", "left"}
        End of the image where the blade is.
    wavelength_m, coherence_gap_m : float
        Optics, see :func:`bondlab.synth.render.transmission`.
    blur_px, noise_rel, bit_depth
        Camera, see :func:`bondlab.synth.render.render_gap_image`.
    supersample : int
        Sub-pixels per pixel and axis (1: render the pixel-centre gaps directly).
    rng : Generator, int or None
        Noise source.
    px_mm : float, optional
        Deprecated name of ``mm_per_px``, for one release.

    Returns
    -------
    StoppedFront

    References
    ----------
    .. [1] D. Radisson, thesis (2014), eq. II.9 and section III.3.

    Examples
    --------
    >>> sf = render_stopped_front(0.03, rows=20, noise_rel=0.0)
    >>> sf.image.dtype, sf.image.shape
    (dtype('uint16'), (20, 721))
    >>> round(float(sf.L_m[10]) * 1e3, 3)
    30.0
    """
    mm_per_px = renamed_argument("render_stopped_front", "px_mm", "mm_per_px", px_mm,
                                 mm_per_px)
    mm_per_px = 0.05 if mm_per_px is None else mm_per_px
    for name, value in (("L_m", L_m), ("tb_m", tb_m), ("mm_per_px", mm_per_px),
                        ("wavelength_m", wavelength_m)):
        finite_number(value, "render_stopped_front", name, positive=True,
                      expected="a positive number")
    for name, value in (("b_m", b_m), ("bonded_margin_m", bonded_margin_m),
                        ("blade_margin_m", blade_margin_m), ("front_sag_m", front_sag_m)):
        finite_number(value, "render_stopped_front", name, non_negative=True,
                      expected="a non-negative number")
    if b_m >= L_m:
        raise InputError("render_stopped_front", "b_m", "a bevel shorter than L", b_m)
    if blade_side not in ("right", "left"):
        raise InputError("render_stopped_front", "blade_side", "'right' or 'left'", blade_side)
    if int(rows) != rows or rows < 4:
        raise InputError("render_stopped_front", "rows", "an integer ≥ 4", rows)
    if int(supersample) != supersample or supersample < 1:
        raise InputError("render_stopped_front", "supersample", "an integer ≥ 1", supersample)
    rows, ss = int(rows), int(supersample)
    px = mm_per_px * 1e-3  # metres per pixel

    # geometry along the beam, blade on the right (mirrored at the end for "left")
    x_c0 = bonded_margin_m + front_sag_m
    x_load = x_c0 + L_m
    x_blade = x_load - b_m
    cols = math.ceil((x_blade + blade_margin_m) / px) + 1
    y = np.arange(rows) * px
    yc = 0.5 * (rows - 1) * px
    half = max(yc, px)
    x_contact = x_c0 - front_sag_m * ((y - yc) / half) ** 2
    L_rows = x_load - x_contact

    # sub-pixel sample coordinates: pixel j covers [j - 1/2, j + 1/2] px
    sub = (np.arange(ss) + 0.5) / ss - 0.5
    xs = (np.arange(cols)[:, None] + sub[None, :]).ravel() * px
    ys = (np.arange(rows)[:, None] + sub[None, :]).ravel() * px
    xc_s = x_c0 - front_sag_m * ((ys - yc) / half) ** 2
    gap = np.empty((ys.size, xs.size))
    for i, xc in enumerate(xc_s):
        gap[i] = opening_profile(xs - xc, x_load - xc, tb_m)
    transmission = pixel_transmission(gap, ss, wavelength_m, REFLECTANCE_SI, coherence_gap_m)
    # the blade covers the fraction of each pixel [j − ½, j + ½] beyond its edge: an exact
    # sub-pixel edge (a mask sampled on a grid would put it on the nearest cell boundary)
    cover = np.clip(np.arange(cols) + 0.5 - x_blade / px, 0.0, 1.0)
    intensity = transmission * (1.0 - cover) + OPAQUE_LEVEL * cover
    if blade_side == "left":
        intensity = intensity[:, ::-1]
    image = expose(intensity, bit_depth=bit_depth, noise_rel=noise_rel, blur_px=blur_px,
                   rng=rng)

    a_rows = np.array([fringe_offset(Lr, tb_m, wavelength_m) for Lr in L_rows])
    Lc_rows = L_rows - a_rows - b_m
    if blade_side == "left":
        width = (cols - 1) * px
        x_blade, x_load, x_contact = width - x_blade, width - x_load, width - x_contact
    return StoppedFront(image=image, m_per_px=px, blade_side=blade_side, x_blade_m=x_blade,
                        x_load_m=x_load, x_contact_m=x_contact, L_m=L_rows, Lc_m=Lc_rows,
                        a_m=a_rows, b_m=float(b_m), tb_m=float(tb_m),
                        wavelength_m=float(wavelength_m))
