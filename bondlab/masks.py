"""Cavity masks: the thesis patterns of ``model/masks`` and the scene's ``[[cavity]]`` entries.

A mask file holds rectangles (``[[rect]]``: x0, x1, y0, y1), polygons (``[[polygon]]``:
x, y vertex lists) and stripe zones (``[[stripes]]``: zone, x0, x1, count, cavity_width)
in metres, x from the start edge and y from the lower long edge of a beam ``width`` wide
(0.02 m unless the file says otherwise). A stripe zone is the thesis's tournament layout
(docs/physics.md §6): ``count`` cavity stripes parallel to x, laid evenly at pitch
w / count with the cavity centres at (k + ½) · w / count, clipped to the beam; a
half-integer count (B5's 2.5) leaves half a cavity at the upper long edge y = w.
:func:`cavity_depth` turns a scene's cavities into a depth field on any grid: inside a
cavity there is no adhesion and the air sees the gap plus the depth (docs/physics.md §3).
:func:`weighting_rule` gives the thesis's inputs of the 2D law for one stripe zone
(docs/physics.md §4): the widest bonded strip wi and Eac = Ea · wc / w.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.path import Path as PolygonPath

from bondlab._toml import read_toml
from bondlab._validate import finite_number, positive_int
from bondlab.errors import InputError
from bondlab.laws import apparent_energy, velocity_2d
from bondlab.params import Cavity, Scene, model_dir

__all__ = [
    "TOURNAMENT_EA",
    "TOURNAMENT_SAMPLES",
    "Mask",
    "WeightingRule",
    "Zone",
    "cavity_depth",
    "cavity_shapes",
    "list_masks",
    "load_mask",
    "stripe_cavities",
    "tournament_scene_name",
    "weighting_rule",
    "zone_law_velocity",
]

#: The tournament samples the thesis simulated, zone by zone (docs/physics.md §6, IV.4.1):
#: sample, mask, cavity depth (m).
TOURNAMENT_SAMPLES = (
    ("S2B5", "tournament_B5", 6.5e-6),
    ("S3B1", "tournament_B1", 4.8e-6),
    ("S3B6", "tournament_B6", 4.8e-6),
    ("S8B1", "tournament_B1", 19.5e-6),
    ("S8B6", "tournament_B6", 19.5e-6),
)
#: Adhesion energy of the tournament simulations: measured 35 mJ/m² + the thesis's 24 mJ/m²
#: offset (docs/physics.md §4, §6), J m⁻².
TOURNAMENT_EA = 0.059

_DEFAULT_WIDTH = 0.02


@dataclass(frozen=True)
class Zone:
    """One stripe zone of a mask: cavity stripes parallel to x over ``x0 … x1``.

    Parameters
    ----------
    zone : int
        Zone number along the beam (1, 2, 3 for the tournament masks).
    x0, x1 : float
        Extent along the propagation, m.
    width : float
        Beam width w the stripes are laid on, m.
    count : float
        Number of cavities n as the thesis counts them (2.5 for B5's zone 1).
    cavity_width : float
        Width of one whole cavity stripe, m.
    stripes : tuple of (float, float)
        ``(y0, y1)`` of every stripe, clipped to the beam, m.
    """

    zone: int
    x0: float
    x1: float
    width: float
    count: float
    cavity_width: float
    stripes: tuple[tuple[float, float], ...]

    @property
    def pitch(self) -> float:
        """Stripe pitch w / n, m."""
        return self.width / self.count

    @property
    def cavity_total(self) -> float:
        """Summed width of the cavities across the beam, m."""
        return sum(y1 - y0 for y0, y1 in self.stripes)

    @property
    def cavity_ratio(self) -> float:
        """Cavity surface ratio of the zone (0.25 for B1)."""
        return self.cavity_total / self.width

    @property
    def bonded_width(self) -> float:
        """Bonded width wc = w − summed cavity widths, m (docs/physics.md §6)."""
        return self.width - self.cavity_total

    @property
    def bonded_strips(self) -> tuple[float, ...]:
        """Widths of the bonded strips from y = 0 to y = w (edge strips included), m."""
        edges = [0.0]
        for y0, y1 in self.stripes:
            edges += [y0, y1]
        edges.append(self.width)
        widths = [b - a for a, b in zip(edges[::2], edges[1::2], strict=True)]
        return tuple(w for w in widths if w > 1e-12)

    @property
    def wi(self) -> float:
        """The thesis's wi: the widest bonded strip, m ("where strips are unequal, the largest")."""
        return max(self.bonded_strips)


@dataclass(frozen=True)
class Mask:
    """Shapes of one mask file: rectangles ``(x0, x1, y0, y1)``, polygons ``(xs, ys)``.

    Stripe zones (:class:`Zone`) are expanded into ``rects`` too, so every consumer of
    ``rects`` sees them; ``zones`` keeps their layout for the laws.
    """

    name: str
    rects: tuple[tuple[float, float, float, float], ...]
    polygons: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...]
    description: str = ""
    width: float = _DEFAULT_WIDTH
    zones: tuple[Zone, ...] = ()

    def zone(self, number: int) -> Zone:
        """The stripe zone numbered ``number`` (InputError if the mask has none such)."""
        for z in self.zones:
            if z.zone == number:
                return z
        have = ", ".join(str(z.zone) for z in self.zones) or "none"
        raise InputError(self.name, "zone", f"one of the mask's stripe zones ({have})", number)


def list_masks() -> list[str]:
    """Names of the bundled masks."""
    return sorted(p.stem for p in (model_dir() / "masks").glob("*.toml"))


def _stripe_layout(count: float, cavity_width: float, width: float):
    """Stripes at pitch w/n, centres at (k + ½) w/n, clipped to ``0 … width`` (m)."""
    pitch = width / count
    stripes = []
    k = 0
    while (y0 := (k + 0.5) * pitch - 0.5 * cavity_width) < width - 1e-12:
        stripes.append((round(y0, 12), round(min(y0 + cavity_width, width), 12)))
        k += 1
    return tuple(stripes)


def _load_zone(src: str, i: int, table, width: float) -> Zone:
    key = f"stripes[{i}]"
    if not isinstance(table, dict):
        raise InputError(src, key, "a table zone, x0, x1, count, cavity_width")
    number = positive_int(table.get("zone"), src, f"{key}.zone")
    x0, x1, count, cw = (finite_number(table.get(n), src, f"{key}.{n}")
                         for n in ("x0", "x1", "count", "cavity_width"))
    if not x0 < x1:
        raise InputError(src, f"{key}.x0/x1", "x0 < x1", (x0, x1))
    if not (count > 0 and 0 < cw < width / count):
        raise InputError(src, f"{key}.count/cavity_width",
                         f"count > 0 and 0 < cavity_width < width / count = pitch "
                         f"(width {width})", (count, cw))
    return Zone(number, x0, x1, width, count, cw, _stripe_layout(count, cw, width))


def load_mask(name: str | Path) -> Mask:
    """Load a mask by bundled name (``"trench_left"``) or by path to a TOML file."""
    p = Path(name)
    if not p.exists():
        p = model_dir() / "masks" / (Path(name).stem + ".toml")
    if not p.exists():
        raise InputError(str(name), "mask", "one of " + ", ".join(list_masks()) + " or a file")
    data = read_toml(p, "a mask TOML file")
    width = finite_number(data.get("width", _DEFAULT_WIDTH), str(p), "width", positive=True,
                          expected="a finite beam width > 0, m")
    rects = []
    for i, r in enumerate(data.get("rect", [])):
        try:
            x0, x1, y0, y1 = (float(r[k]) for k in ("x0", "x1", "y0", "y1"))
        except (KeyError, TypeError, ValueError):
            raise InputError(str(p), f"rect[{i}]", "numbers x0, x1, y0, y1") from None
        if not (x0 < x1 and y0 < y1):
            raise InputError(str(p), f"rect[{i}]", "x0 < x1 and y0 < y1", (x0, x1, y0, y1))
        rects.append((x0, x1, y0, y1))
    zones = tuple(_load_zone(str(p), i, t, width) for i, t in enumerate(data.get("stripes", [])))
    numbers = [z.zone for z in zones]
    if len(set(numbers)) != len(numbers):
        raise InputError(str(p), "stripes.zone", "each zone number once", numbers)
    for z in zones:
        rects += [(z.x0, z.x1, y0, y1) for y0, y1 in z.stripes]
    polys = []
    for i, poly in enumerate(data.get("polygon", [])):
        xs, ys = poly.get("x", []), poly.get("y", [])
        if len(xs) < 3 or len(xs) != len(ys):
            raise InputError(str(p), f"polygon[{i}]", "x and y lists of the same length >= 3")
        polys.append((tuple(map(float, xs)), tuple(map(float, ys))))
    if not rects and not polys:
        raise InputError(str(p), "rect/polygon/stripes", "at least one shape")
    return Mask(str(data.get("name", p.stem)), tuple(rects), tuple(polys),
                str(data.get("description", "")), width, zones)


def tournament_scene_name(sample: str, zone: int) -> str:
    """Name of the bundled scene of one tournament run, ``tournament_<sample>_z<zone>``."""
    return f"tournament_{sample}_z{zone}"


def stripe_cavities(zone: Zone, length: float, depth: float) -> list[dict]:
    """A zone's stripes laid over the whole beam length, as scene ``[[cavity]]`` tables.

    This is how the tournament scenes simulate one zone on its own (the thesis simulated
    each zone separately, IV.4.1): the stripes are uniform along x from 0 to ``length``,
    so the front reaches the steady state of that zone alone.

    Parameters
    ----------
    zone : Zone
    length : float
        Beam length 2R, m.
    depth : float
        Cavity depth p, m.

    Returns
    -------
    list of dict
        ``kind = "rect"`` cavities, one per stripe.
    """
    return [{"kind": "rect", "x0": 0.0, "x1": float(length), "y0": y0, "y1": y1,
             "depth": float(depth)} for y0, y1 in zone.stripes]


@dataclass(frozen=True)
class WeightingRule:
    """The thesis's inputs of the 2D law for a striped zone (docs/physics.md §4).

    Attributes
    ----------
    wi_m : float
        Width of the widest bonded strip, m: the narrower "beam" of the 2D law.
    wc_m : float
        Bonded width of the beam, m.
    Eac_J_m2 : float
        Apparent adhesion energy Ea · wc / w, J m⁻².
    """

    wi_m: float
    wc_m: float
    Eac_J_m2: float


def weighting_rule(zone: Zone, Ea: float) -> WeightingRule:
    """Weighting-rule inputs of the 2D law for one stripe zone (docs/physics.md §4).

    "Each bonded strip of width wi behaves like a narrower beam, with Ea weighted by
    wc/w": the 2D law (eq. IV.6) is taken at width wi with Eac = Ea · wc / w.

    Parameters
    ----------
    zone : Zone
    Ea : float
        Adhesion energy of the bonded surface, J m⁻².

    Returns
    -------
    WeightingRule

    Examples
    --------
    >>> z = load_mask("tournament_B6").zone(3)     # 20 x 0.5 mm at pitch 1 mm
    >>> r = weighting_rule(z, 0.059)
    >>> round(r.wi_m * 1e3, 6), round(r.wc_m * 1e3, 6), round(r.Eac_J_m2, 6)
    (0.5, 10.0, 0.0295)
    """
    wc = zone.bonded_width
    return WeightingRule(zone.wi, wc, float(apparent_energy(Ea, wc, zone.width)))


def zone_law_velocity(zone: Zone, scene: Scene) -> float:
    """2D law velocity (eq. IV.6) of a stripe zone by the weighting rule, m s⁻¹.

    The scene gives Ea, z0, η and D; the zone gives wi and wc (:func:`weighting_rule`).
    """
    rule = weighting_rule(zone, scene.adhesion.Ea)
    a = scene.adhesion
    return float(velocity_2d(rule.Eac_J_m2, a.z0, scene.fluid.eta, scene.plate.D, rule.wi_m))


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
