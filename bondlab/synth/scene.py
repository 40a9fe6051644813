"""Bonding-wave scenes: gap fields with a moving contact line, rendered as IR frames.

Geometry (SI inside; pixel centres at integer coordinates): x = col / (px_per_mm_x · 1e3),
y = row / (px_per_mm_y · 1e3). The front runs along +x; bonded (gap 0) is behind it
(x < x_f), the gap rises ahead of it with s = x − x_f up to the air cushion:

* ``"power"``: g(s) = cushion · min(1, s / ramp)^{3/2};
* ``"cubic"``: g(s) = (cushion / 2) · (3 ŝ² − ŝ³), ŝ = min(s / ramp, 1) — the clamped-arm
  profile of docs/physics.md §2 / eq. II.9 with the cushion as the opening;
* a callable ``g(s_m)`` or a pair of arrays ``(s_m, g_m)`` (a simulator profile, linearly
  interpolated, constant beyond its last point).

The contact line at row y and time t is
``x_f(y, t) = min(x_c(t), x_stop) + tan(tilt) · (y − y_c) − bow · ((y − y_c) / h)²``
(y_c, h: beam centre and half width; ``bow > 0`` makes the beam edges lag: a curved front),
with ``x_c(t) = x0 + v t + v δ τ (1 − exp(−t/τ))``: a front still relaxing from its
initiation transient, whose local speed ``v (1 + δ exp(−t/τ))`` tends to the steady ``v``
(δ = ``relax_rel``, τ = ``relax_tau_s``; δ = 0, the default: steady from t = 0).

Cavity stripes parallel to the propagation never bond: inside them the gap is
g + depth (their depth shows behind the front). Particle bubbles are unbonded bumps
``height · (1 − (r/R)²)²`` (fringes in rings) around fixed points. The blade is an opaque
region x ≥ ``blade_x_m``. Off-beam rows are background.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import cast

import numpy as np

from bondlab._deprecated import renamed_fields
from bondlab.errors import InputError
from bondlab.synth.render import REFLECTANCE_SI, WAVELENGTH_M, expose, pixel_transmission

__all__ = [
    "WaveSpec",
    "front_positions_m",
    "gap_field",
    "gap_profile",
    "illumination_field",
    "particle_bubbles",
    "render_wave_frame",
    "truth_lines_px",
]

_BLOCK_SAMPLES = 2_000_000  # gap samples per rendering block (~16 MB per temporary)


@renamed_fields({"px_mm_x": "px_per_mm_x", "px_mm_y": "px_per_mm_y"})
@dataclass(frozen=True)
class WaveSpec:
    """Everything needed to render a synthetic bonding-wave recording.

    Attributes
    ----------
    name : str
        Sequence name (files ``<name>NNNNNN.<ext>``, timestamps ``<name>.txt``).
    shape : (rows, cols)
        Frame size in pixels.
    n_frames : int
        Frames the camera would have taken (before drops).
    fps : float
        True frame rate.
    velocity_m_s : float
        Steady front velocity along +x.
    relax_rel, relax_tau_s : float
        Initiation transient still relaxing: the local speed is
        ``velocity_m_s (1 + relax_rel exp(−t / relax_tau_s))`` (see module docstring).
    x0_m : float
        Contact line (beam centre line) at t = 0, from column 0.
    stop_x_m : float or None
        The front stops there (stopped front, e.g. on a blade).
    px_per_mm_x, px_per_mm_y : float
        Pixels per mm along x and y (``px_per_mm_y`` None: same as x); ``px_mm_x`` and
        ``px_mm_y`` are their deprecated names (constructor and attributes, one release).
    profile : {"power", "cubic"}, callable or (s_m, g_m)
        Gap ahead of the contact line.
    cushion_m : float
        Air cushion (gap far ahead of the front).
    ramp_m : float
        Distance over which the analytic profiles reach the cushion.
    beam_edges_px : (top, bottom) or None
        Rows of the beam's long edges (half-open); None: 10 % and 90 % of the height.
    tilt_rad, bow_m : float
        Front tilt and curvature (see module docstring).
    cavities : tuple of (y0_m, y1_m, depth_m)
        Never-bonded stripes parallel to x.
    bubbles : tuple of (x_m, y_m, radius_m, height_m)
        Particle bubbles at given places.
    n_particles : int
        Extra bubbles at seeded random places inside the beam.
    blade_x_m : float or None
        Opaque blade for x ≥ this.
    vignetting : float
        Relative illumination loss at the image corners (quadratic fall-off).
    blur_px, supersample, noise_rel, bit_depth : float, int, float, int
        Camera (see :func:`~bondlab.synth.render.render_gap_image`).
    wavelength_m, reflectance, coherence_gap_m : float
        Optics.
    drop_fraction : float
        Fraction of frames dropped by the camera (in runs); first and last are kept.
    drop_run_max : int
        Longest run of consecutive dropped frames.
    jitter_s : float
        Standard deviation of the timestamp jitter.
    ext : str
        Frame file format: tif, png, bmp or jpg (8-bit only for bmp/jpg).
    timestamp_layout, separator, decimal_comma, clock_start_s
        Timestamp file format (see :func:`bondlab.io.timestamps.format_timestamps`).
    seed : int
        Seeds every random choice (drops, jitter, particles, noise).
    """

    name: str = "wave"
    shape: tuple[int, int] = (96, 256)
    n_frames: int = 30
    fps: float = 12.0
    velocity_m_s: float = 0.02
    x0_m: float = 2e-3
    relax_rel: float = 0.0
    relax_tau_s: float = 1.0
    stop_x_m: float | None = None
    px_per_mm_x: float = 10.0
    px_per_mm_y: float | None = None
    profile: str | Callable | tuple = "power"
    cushion_m: float = 30e-6
    ramp_m: float = 8e-3
    beam_edges_px: tuple[int, int] | None = None
    tilt_rad: float = 0.0
    bow_m: float = 0.0
    cavities: tuple = ()
    bubbles: tuple = ()
    n_particles: int = 0
    blade_x_m: float | None = None
    vignetting: float = 0.2
    blur_px: float = 1.0
    supersample: int = 3
    noise_rel: float = 0.01
    bit_depth: int = 16
    wavelength_m: float = WAVELENGTH_M
    reflectance: float = REFLECTANCE_SI
    coherence_gap_m: float = 20e-6
    drop_fraction: float = 0.0
    drop_run_max: int = 3
    jitter_s: float = 0.0
    ext: str = "tif"
    timestamp_layout: str = "index seconds"
    separator: str = "\t"
    decimal_comma: bool = False
    clock_start_s: float = 0.0
    seed: int = 0

    @property
    def px_per_m_x(self) -> float:
        """Pixels per metre along x."""
        return self.px_per_mm_x * 1e3

    @property
    def px_per_m_y(self) -> float:
        """Pixels per metre along y."""
        return (self.px_per_mm_x if self.px_per_mm_y is None else self.px_per_mm_y) * 1e3

    @property
    def beam_edges(self) -> tuple[int, int]:
        """(top, bottom) beam rows, half-open."""
        if self.beam_edges_px is not None:
            return int(self.beam_edges_px[0]), int(self.beam_edges_px[1])
        rows = self.shape[0]
        return round(0.1 * rows), round(0.9 * rows)

    def validate(self) -> None:
        """Raise :class:`InputError` on an impossible spec."""
        rows, cols = self.shape
        top, bottom = self.beam_edges
        checks = [
            (rows >= 4 and cols >= 4, "shape", "at least 4 × 4 pixels"),
            (self.n_frames >= 2, "n_frames", ">= 2"),
            (self.fps > 0, "fps", "> 0"),
            (0 <= top < bottom <= rows, "beam_edges_px", f"0 <= top < bottom <= {rows}"),
            (0 <= self.drop_fraction <= 0.5, "drop_fraction", "between 0 and 0.5"),
            (self.drop_run_max >= 1, "drop_run_max", ">= 1"),
            (self.cushion_m > 0 and self.ramp_m > 0, "cushion_m/ramp_m", "> 0"),
            (self.ext in ("tif", "tiff", "png", "bmp", "jpg"), "ext", "tif, png, bmp or jpg"),
            (self.bit_depth == 8 or self.ext in ("tif", "tiff", "png"), "bit_depth",
             "8 for bmp/jpg frames"),
            (self.jitter_s >= 0, "jitter_s", ">= 0"),
            (self.supersample >= 1, "supersample", ">= 1"),
            (self.relax_tau_s > 0, "relax_tau_s", "> 0"),
        ]
        for ok, field_name, expected in checks:
            if not ok:
                raise InputError("WaveSpec", field_name, expected, got=getattr(
                    self, field_name.split("/")[0], None))


def gap_profile(spec: WaveSpec) -> Callable[[np.ndarray], np.ndarray]:
    """The gap g(s) ahead of the contact line (s > 0) as a vectorised function, metres.

    Examples
    --------
    >>> g = gap_profile(WaveSpec(profile="cubic", cushion_m=30e-6, ramp_m=1e-3))
    >>> [round(float(v) * 1e6, 3) for v in g(np.array([0.0, 0.5e-3, 1e-3, 2e-3]))]
    [0.0, 9.375, 30.0, 30.0]
    """
    profile, cushion, ramp = spec.profile, spec.cushion_m, spec.ramp_m
    if isinstance(profile, str):
        if profile == "power":
            return lambda s: cushion * np.clip(s / ramp, 0.0, 1.0) ** 1.5
        if profile == "cubic":  # eq. II.9 / docs/physics.md §2, g = (tb/2)(3ŝ² − ŝ³)
            def cubic(s):
                sh = np.clip(s / ramp, 0.0, 1.0)
                return 0.5 * cushion * (3.0 * sh**2 - sh**3)

            return cubic
        raise InputError("WaveSpec", "profile", "'power', 'cubic', a callable or (s_m, g_m)",
                         got=profile)
    if callable(profile):
        return lambda s: np.maximum(np.asarray(profile(np.maximum(s, 0.0)), float), 0.0)
    try:
        s_tab, g_tab = (np.asarray(v, dtype=np.float64) for v in profile)
    except (TypeError, ValueError):
        raise InputError("WaveSpec", "profile", "a pair of 1D arrays (s_m, g_m)") from None
    if s_tab.ndim != 1 or s_tab.shape != g_tab.shape or s_tab.size < 2 or np.any(
        np.diff(s_tab) <= 0
    ):
        raise InputError("WaveSpec", "profile", "increasing s_m and g_m of the same length")
    return lambda s: np.maximum(np.interp(s, s_tab, g_tab), 0.0)


def truth_lines_px(spec: WaveSpec) -> list[int]:
    """Rows of the measuring lines at w/4, w/2 and 3w/4 of the beam (docs/physics.md §1)."""
    top, bottom = spec.beam_edges
    width = bottom - top
    return [int(top + round(width * f)) for f in (0.25, 0.5, 0.75)]


def front_positions_m(spec: WaveSpec, t_s: float, rows) -> np.ndarray:
    """Contact-line x (m) at time ``t_s`` on the given rows (see module docstring)."""
    rows = np.asarray(rows, dtype=np.float64)
    top, bottom = spec.beam_edges
    y = rows / spec.px_per_m_y
    y_c = 0.5 * (top + bottom - 1) / spec.px_per_m_y
    half = max(0.5 * (bottom - top) / spec.px_per_m_y, 1e-12)
    x_c = spec.x0_m + spec.velocity_m_s * t_s
    if spec.relax_rel:
        tau = spec.relax_tau_s
        x_c += spec.velocity_m_s * spec.relax_rel * tau * -math.expm1(-t_s / tau)
    if spec.stop_x_m is not None:
        x_c = min(x_c, spec.stop_x_m)
    return x_c + math.tan(spec.tilt_rad) * (y - y_c) - spec.bow_m * ((y - y_c) / half) ** 2


def particle_bubbles(spec: WaveSpec) -> list[tuple[float, float, float, float]]:
    """All bubbles (x_m, y_m, radius_m, height_m): the given ones plus seeded particles."""
    bubbles = [cast(tuple[float, float, float, float], tuple(float(v) for v in b))
               for b in spec.bubbles]  # (x_m, y_m, radius_m, height_m) as given
    if spec.n_particles:
        rng = np.random.default_rng([spec.seed, 1])
        top, bottom = spec.beam_edges
        cols = spec.shape[1]
        for _ in range(spec.n_particles):
            radius = rng.uniform(0.3e-3, 0.8e-3)
            x = rng.uniform(0.05, 0.95) * cols / spec.px_per_m_x
            y = rng.uniform(top + 0.2 * (bottom - top), bottom - 0.2 * (bottom - top))
            bubbles.append((x, y / spec.px_per_m_y, radius, rng.uniform(0.8e-6, 2.5e-6)))
    return bubbles


def gap_field(
    spec: WaveSpec, t_s: float, bubbles=None, supersample: int = 1, rows=None
) -> np.ndarray:
    """Air gap (m) over the frame at time ``t_s``: front, cavities and bubbles.

    With ``supersample = k`` the gap is sampled at k × k points per pixel (sub-pixel
    centres), shape ``(k rows, k cols)``, for pixel integration in
    :func:`~bondlab.synth.render.render_gap_image`. ``rows = (r0, r1)`` limits the field
    to pixel rows r0 ≤ row < r1.
    """
    n_rows, cols = spec.shape
    r0, r1 = (0, n_rows) if rows is None else rows
    k = int(supersample)
    sub_x = (np.arange(cols * k) + 0.5) / k - 0.5  # pixel coordinates of sub-pixel centres
    sub_y = r0 + (np.arange((r1 - r0) * k) + 0.5) / k - 0.5
    x = sub_x / spec.px_per_m_x
    y = sub_y / spec.px_per_m_y
    x_front = front_positions_m(spec, t_s, sub_y)
    s = x[None, :] - x_front[:, None]
    gap = np.where(s > 0, gap_profile(spec)(np.maximum(s, 0.0)), 0.0)
    for y0, y1, depth in spec.cavities:  # never bonded: the gap is the front's + depth
        inside = (y >= y0) & (y < y1)
        gap[inside] += depth
    for xb, yb, radius, height in (particle_bubbles(spec) if bubbles is None else bubbles):
        r2 = ((x[None, :] - xb) ** 2 + (y[:, None] - yb) ** 2) / radius**2
        bump = np.where(r2 < 1.0, height * (1.0 - np.minimum(r2, 1.0)) ** 2, 0.0)
        gap = np.maximum(gap, bump)
    return gap


def illumination_field(spec: WaveSpec) -> np.ndarray:
    """Relative illumination with quadratic vignetting (1 at the centre)."""
    rows, cols = spec.shape
    y, x = np.mgrid[0:rows, 0:cols].astype(np.float64)
    r2 = ((x - (cols - 1) / 2) ** 2 + (y - (rows - 1) / 2) ** 2) / (
        ((cols - 1) / 2) ** 2 + ((rows - 1) / 2) ** 2
    )
    return 1.0 - spec.vignetting * r2


def render_wave_frame(spec: WaveSpec, t_s: float, *, rng=None, bubbles=None) -> np.ndarray:
    """Render the IR frame at true time ``t_s``.

    Parameters
    ----------
    spec : WaveSpec
    t_s : float
        True acquisition time.
    rng : Generator, int or None, optional
        Noise source (None: seeded from ``spec.seed``).
    bubbles : list, optional
        Precomputed :func:`particle_bubbles`.

    Returns
    -------
    ndarray of uint8 or uint16

    Examples
    --------
    >>> img = render_wave_frame(WaveSpec(shape=(40, 120), noise_rel=0.0), 0.0)
    >>> img.shape, bool(img[20, 5] > img[20, 30])  # bonded is bright
    ((40, 120), True)
    """
    spec.validate()
    rows, cols = spec.shape
    top, bottom = spec.beam_edges
    outside = np.ones(spec.shape, dtype=bool)
    outside[top:bottom] = False
    opaque = None
    if spec.blade_x_m is not None:
        x = np.arange(cols) / spec.px_per_m_x
        opaque = np.broadcast_to(x >= spec.blade_x_m, spec.shape) & ~outside
    k = spec.supersample
    bubbles = particle_bubbles(spec) if bubbles is None else bubbles
    intensity = np.empty(spec.shape)
    block = max(1, _BLOCK_SAMPLES // (cols * k * k))  # pixel rows per block: bounded memory
    for r0 in range(0, rows, block):
        r1 = min(rows, r0 + block)
        gap = gap_field(spec, t_s, bubbles, supersample=k, rows=(r0, r1))
        intensity[r0:r1] = pixel_transmission(
            gap, k, spec.wavelength_m, spec.reflectance, spec.coherence_gap_m
        )
    return expose(
        intensity,
        bit_depth=spec.bit_depth,
        noise_rel=spec.noise_rel,
        blur_px=spec.blur_px,
        illumination=illumination_field(spec),
        opaque_mask=opaque,
        outside_mask=outside,
        rng=np.random.default_rng([spec.seed, 2]) if rng is None else rng,
    )
