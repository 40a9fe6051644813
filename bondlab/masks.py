"""Cavity masks: the thesis patterns of ``model/masks`` and the scene's ``[[cavity]]`` entries.

A mask file holds rectangles (``[[rect]]``: x0, x1, y0, y1) and polygons (``[[polygon]]``:
x, y vertex lists) in metres, x from the start edge and y from the lower long edge.
:func:`cavity_depth` turns a scene's cavities into a depth field on any grid: inside a
cavity there is no adhesion and the air sees the gap plus the depth (PHYSICS.md §3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.path import Path as PolygonPath

from bondlab._toml import read_toml
from bondlab.errors import InputError
from bondlab.params import Cavity, Scene, model_dir

__all__ = ["Mask", "cavity_depth", "cavity_shapes", "list_masks", "load_mask"]


@dataclass(frozen=True)
class Mask:
    """Shapes of one mask file: rectangles ``(x0, x1, y0, y1)`` and polygons ``(xs, ys)``."""

    name: str
    rects: tuple[tuple[float, float, float, float], ...]
    polygons: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...]
    description: str = ""


def list_masks() -> list[str]:
    """Names of the bundled masks."""
    return sorted(p.stem for p in (model_dir() / "masks").glob("*.toml"))


def load_mask(name: str | Path) -> Mask:
    """Load a mask by bundled name (``"trench_left"``) or by path to a TOML file."""
    p = Path(name)
    if not p.exists():
        p = model_dir() / "masks" / (Path(name).stem + ".toml")
    if not p.exists():
        raise InputError(str(name), "mask", "one of " + ", ".join(list_masks()) + " or a file")
    data = read_toml(p, "a mask TOML file")
    rects = []
    for i, r in enumerate(data.get("rect", [])):
        try:
            x0, x1, y0, y1 = (float(r[k]) for k in ("x0", "x1", "y0", "y1"))
        except (KeyError, TypeError, ValueError):
            raise InputError(str(p), f"rect[{i}]", "numbers x0, x1, y0, y1") from None
        if not (x0 < x1 and y0 < y1):
            raise InputError(str(p), f"rect[{i}]", "x0 < x1 and y0 < y1", (x0, x1, y0, y1))
        rects.append((x0, x1, y0, y1))
    polys = []
    for i, poly in enumerate(data.get("polygon", [])):
        xs, ys = poly.get("x", []), poly.get("y", [])
        if len(xs) < 3 or len(xs) != len(ys):
            raise InputError(str(p), f"polygon[{i}]", "x and y lists of the same length >= 3")
        polys.append((tuple(map(float, xs)), tuple(map(float, ys))))
    if not rects and not polys:
        raise InputError(str(p), "rect/polygon", "at least one shape")
    return Mask(str(data.get("name", p.stem)), tuple(rects), tuple(polys),
                str(data.get("description", "")))


def cavity_shapes(cav: Cavity):
    """Rectangles ``(x0, x1, y0, y1)`` and polygons ``(xs, ys)`` of one cavity entry, m."""
    if cav.kind == "rect":
        return [(cav.x0, cav.x1, cav.y0, cav.y1)], []
    mask = load_mask(cav.file)
    dx = cav.x0
    dy = cav.y0 if math.isfinite(cav.y0) else 0.0
    rects = [(a + dx, b + dx, c + dy, d + dy) for a, b, c, d in mask.rects]
    polys = [(tuple(x + dx for x in xs), tuple(y + dy for y in ys)) for xs, ys in mask.polygons]
    return rects, polys


def cavity_depth(scene: Scene, x: np.ndarray, y: np.ndarray | None = None) -> np.ndarray:
    """Cavity depth p(x, y) on a grid (0 where the surface is bonded-able).

    Parameters
    ----------
    scene : Scene
    x : ndarray
        Cell-centre x coordinates, m (1D).
    y : ndarray, optional
        Cell-centre y coordinates, m (1D). Omitted for a 1D (infinitely wide) scene:
        only cavities spanning the whole width (trenches) count there.

    Returns
    -------
    ndarray
        Depth, m, shape ``(len(x),)`` or ``(len(y), len(x))``; overlapping cavities take
        the deepest.
    """
    x = np.asarray(x, dtype=float)
    one_d = y is None
    yy = np.array([0.0]) if one_d else np.asarray(y, dtype=float)
    X, Y = np.meshgrid(x, yy)
    depth = np.zeros_like(X)
    for cav in scene.cavities:
        rects, polys = cavity_shapes(cav)
        for x0, x1, y0, y1 in rects:
            if one_d and not (math.isinf(y0) and math.isinf(y1)):
                continue
            inside = (X >= x0) & (X < x1) & (Y >= y0) & (Y < y1)
            depth = np.where(inside, np.maximum(depth, cav.depth), depth)
        if one_d:
            continue
        for xs, ys in polys:
            path = PolygonPath(np.column_stack([xs, ys]))
            inside = path.contains_points(np.column_stack([X.ravel(), Y.ravel()]))
            depth = np.where(inside.reshape(X.shape), np.maximum(depth, cav.depth), depth)
    return depth[0] if one_d else depth
