"""Geometry of a recording, found once per sequence: the beam's long edges, the bonded
strips of a beam with cavity stripes, the measuring lines, the illumination along each
line and the optical blur (docs/physics.md §1).

The first stage of the tracker (geometry → :mod:`~bondlab.vision.locate` →
:mod:`~bondlab.vision.track` → :mod:`~bondlab.vision.velocity`, as trackpy's locate →
link → analyse).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.ndimage import gaussian_filter

from bondlab.errors import InputError

__all__ = ["beam_edges", "bonded_strips", "measuring_lines", "shading_profile"]


def beam_edges(image) -> tuple[int, int]:
    """Rows of the beam's long edges (half-open ``top, bottom``) on an oriented frame.

    Off-beam rows (holder, background) are darker than the beam; the beam is the longest
    run of rows whose mean is above the midpoint between the background and beam levels.
    A frame filled by the beam gives ``(0, rows)``.

    Parameters
    ----------
    image : array_like, 2D
        Frame with the front along +x (beam along x).

    Returns
    -------
    (int, int)

    Examples
    --------
    >>> img = np.full((50, 80), 100.0); img[10:40] = 900.0
    >>> beam_edges(img)
    (10, 40)
    """
    img = np.asarray(image, dtype=np.float64)
    if img.ndim != 2:
        raise InputError("beam_edges", "image", "a 2D frame", got=f"shape {img.shape}")
    rows = img.mean(axis=1)
    low, high = np.percentile(rows, 2), np.percentile(rows, 80)
    if high <= 0 or (high - low) < 0.25 * high:
        return 0, img.shape[0]
    above = rows > 0.5 * (low + high)
    runs = _runs(above)
    if not runs:
        return 0, img.shape[0]
    top, bottom = max(runs, key=lambda r: r[1] - r[0])
    return int(top), int(bottom)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Half-open (start, stop) of every run of True."""
    padded = np.concatenate(([False], np.asarray(mask, bool), [False]))
    change = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(change[::2], change[1::2], strict=True)]


def bonded_strips(image, edges: tuple[int, int], *, min_rows: int = 3,
                  bonded_rel: float = 0.75) -> list[tuple[int, int]]:
    """Bonded strips of a beam with cavity stripes parallel to the propagation.

    On a frame where part of the beam is bonded (use the last one), a pixel is bonded when
    it is brighter than ``bonded_rel`` × the beam's bright level (99th percentile): a
    cavity never bonds, so its rows stay darker. Rows bonded over at least half as many
    columns as the best row form the strips.

    Parameters
    ----------
    image : array_like, 2D
        Oriented frame.
    edges : (top, bottom)
        Beam rows, from :func:`beam_edges`.
    min_rows : int, optional
        Narrower runs are ignored.
    bonded_rel : float, optional
        Bonded threshold relative to the bright level.

    Returns
    -------
    list of (row0, row1)
        Half-open row ranges; ``[edges]`` for a flat beam (or when nothing is bonded yet).

    Examples
    --------
    >>> img = np.full((60, 100), 500.0); img[:, :50] = 1000.0   # bonded left half
    >>> img[20:30, :50] = 550.0                                 # a cavity stripe
    >>> bonded_strips(img, (0, 60))
    [(0, 20), (30, 60)]
    """
    top, bottom = int(edges[0]), int(edges[1])
    beam = gaussian_filter(np.asarray(image, dtype=np.float64)[top:bottom], 1.5,
                           mode="nearest")
    bright = float(np.percentile(beam, 99))
    if bright <= 0:
        return [(top, bottom)]
    frac = (beam > bonded_rel * bright).mean(axis=1)
    if frac.max() < 0.03:
        return [(top, bottom)]
    runs = [(a + top, b + top) for a, b in _runs(frac >= 0.5 * frac.max())
            if b - a >= min_rows]
    covered = sum(b - a for a, b in runs)
    if len(runs) <= 1 or covered >= 0.95 * (bottom - top):
        return [(top, bottom)]
    return runs


def measuring_lines(strips: list[tuple[int, int]], n_lines: int = 3,
                    width_px: int | None = None) -> pd.DataFrame:
    """Rows and widths of the measuring lines.

    One strip (a flat beam): ``n_lines`` lines at ``top + round(w (i+1)/(n+1))`` (w/4,
    w/2, 3w/4 for three). Several strips (cavities): one line at the centre of each strip,
    as wide as the strip less 2 px on each side.

    Parameters
    ----------
    strips : list of (row0, row1)
        From :func:`bonded_strips`.
    n_lines : int, optional
        Lines on a flat beam.
    width_px : int, optional
        Rows averaged per line (default: w / (2 (n + 1)), at most 15, at least 1).

    Returns
    -------
    DataFrame
        ``line``, ``strip``, ``row``, ``width_px``.

    Examples
    --------
    >>> measuring_lines([(20, 180)], 3)["row"].tolist()
    [60, 100, 140]
    """
    if int(n_lines) < 1:
        raise InputError("--lines", "lines", "at least one measuring line", got=n_lines)
    records = []
    if len(strips) == 1:
        top, bottom = strips[0]
        w = bottom - top
        default = max(1, min(15, int(w / (2 * (n_lines + 1)))))
        width = default if width_px is None else max(1, int(width_px))
        for i in range(int(n_lines)):
            records.append((i, 0, int(top + round(w * (i + 1) / (n_lines + 1))), width))
    else:
        for s, (r0, r1) in enumerate(strips):
            width = max(1, min(r1 - r0 - 4, 15 if width_px is None else int(width_px)))
            records.append((s, s, int((r0 + r1 - 1) // 2), width))
    return pd.DataFrame(records, columns=["line", "strip", "row", "width_px"])


def shading_profile(last_profile, bonded_level: float, *, min_fraction: float = 0.2,
                    clip: float = 3.0) -> np.ndarray:
    """Relative illumination along a measuring line, from the bonded part of the last frame.

    Behind the front the wafers are bonded (transmission 1), so the last frame's profile
    there is the illumination (lamp, vignetting) times a constant. A shading gradient
    ``I'(x)`` shifts an edge located by its gradient by about ``σ² I'/I`` (σ: the edge's
    width), a bias that changes with x and so biases the velocity (a few 1e-4 for 20 %
    corner vignetting on 10-px-wide edges). The tracked fronts never go past the last
    frame's, so dividing every profile by this illumination removes the bias where the
    front is seen.

    A parabola is fitted to the columns brighter than ``bonded_level`` (iteratively
    clipping darker outliers: bubbles, dust), normalised to 1 at their mean, and
    continued linearly beyond the fitted span; ones when fewer than ``min_fraction`` of
    the columns are bonded.

    Parameters
    ----------
    last_profile : ndarray
        Band-averaged profile of the last frame.
    bonded_level : float
        Threshold above which a column is bonded.
    min_fraction : float, optional
        Fewest bonded columns (fraction of the line) for a correction.
    clip : float, optional
        The correction stays within ``[1/clip, clip]``.

    Returns
    -------
    ndarray
        Divide the line's profiles by it.

    Examples
    --------
    >>> x = np.arange(200.0)
    >>> lamp = 1.0 - 0.2 * ((x - 100) / 100) ** 2
    >>> p = 1000.0 * lamp * np.where(x < 120, 1.0, 0.3)
    >>> s = shading_profile(p, 700.0)
    >>> bool(np.allclose(s[:120] / s[0], lamp[:120] / lamp[0], rtol=1e-9))
    True
    """
    p = np.asarray(last_profile, dtype=np.float64)
    n = p.size
    x = np.arange(n, dtype=np.float64)
    keep = p > bonded_level
    if keep.sum() < max(8, min_fraction * n):
        return np.ones(n)
    for _ in range(4):
        c = np.polyfit(x[keep], p[keep], 2)
        r = p - np.polyval(c, x)
        sigma = 1.4826 * float(np.median(np.abs(r[keep])))
        new = keep & (r > -4.0 * sigma - 1e-12)
        if new.sum() == keep.sum() or new.sum() < 8:
            break
        keep = new
    lo, hi = float(x[keep][0]), float(x[keep][-1])
    fit = np.polyval(c, np.clip(x, lo, hi))
    slope = np.polyval(np.polyder(c), np.clip(x, lo, hi))
    fit = fit + slope * (x - np.clip(x, lo, hi))  # linear continuation outside the span
    mean = float(np.mean(np.polyval(c, x[keep])))
    if not mean > 0:
        return np.ones(n)
    return np.clip(fit / mean, 1.0 / clip, clip)


def _beam_edge_variance(image, edges: tuple[int, int], half_width: int = 6) -> float:
    """Spread (px²) of the beam's long edges: optical blur σ² plus the pixel's 1/12.

    Each long edge is a step between the background and the beam, smoothed by the same
    blur and pixel integration as the front; the second moment of its derivative across
    ``2 half_width`` rows is that variance. 0 when no edge lies inside the frame.
    """
    img = np.asarray(image, dtype=np.float64)
    rows = img.mean(axis=1)
    out = []
    for edge, sign in ((edges[0], 1.0), (edges[1], -1.0)):
        k0, k1 = edge - half_width, edge + half_width
        if k0 < 0 or k1 >= rows.size or edges[1] - edges[0] < 2 * half_width + 2:
            continue
        d = sign * np.diff(rows[k0:k1 + 1])
        if not d.sum() > 0:
            continue
        y = np.arange(k0, k1) + 0.5
        m = float(np.sum(y * d) / d.sum())
        out.append(float(np.sum((y - m) ** 2 * d) / d.sum()))
    return float(np.clip(np.mean(out), 0.0, 25.0)) if out else 0.0
