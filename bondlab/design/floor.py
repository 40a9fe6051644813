r"""Does the plate reach a cavity's floor? The screen's depth criterion (``--margin depth``).

In the thesis model a cavity carries no adhesion at any depth (Matt = 0 inside it,
docs/physics.md §3): the depth only widens the air's gap. A real cavity's floor is the
same bondable surface, lowered by p: once the plate comes within the adhesion range of it,
z0 + n β (eq. II.5: the well has fallen to e⁻⁹ at 3β, the trench criterion's range,
:mod:`bondlab.design.trench`), the floor bonds and the cavity is bonded shut. The screen
takes such a cavity as bondable surface (its wc comes back) and such a trench as no trench.

**How far the plate comes down towards the floor** (all at rest, the air drained):

* A *trench* (a cavity across the whole width, x1 ≤ x < x2): while the front stalls at x1
  the plate is the clamped-free cantilever of the trench criterion, at z0 + δ(ξ) above the
  top surface with δ(ξ) = d_s(ξ) − w_q(ξ) (substrate drop below the tangent minus the
  weight's sag, :mod:`bondlab.design.trench`). The floor is within range where
  p + δ(ξ) ≤ n β for some 0 ≤ ξ ≤ ℓ, so the trench is bonded shut when

      p ≤ p* = n β − min_{0≤ξ≤ℓ} δ(ξ)      (δ(0) = 0, so p* ≥ n β).

  On a dome whose curvature exceeds the weight's, |κ| > q L²/(2D), δ grows from 0 and
  p* = n β exactly (3β = 30 nm on the thesis beam).
* A *roof* (a cavity that does not span the width): behind the front it is bonded round
  its rim and sags under its weight q = ρ g tw. Its sag is bounded by the strip of its
  shorter supported span (Timoshenko, plate strips): a span c bonded on both sides sags
  q c⁴/(384 D), one ending on a free long edge (or the start or far edge) q c⁴/(8 D); a
  plate supported on more of its rim sags less, so the smaller of the x and y strips is an
  upper bound. The roof is bonded shut when p ≤ p* = n β + sag (the 18 mm-wide triangle
  cavity: sag 0.8 nm).

Both are far below the etched depths of the thesis (0.75–19.5 µm): the criterion only
matters for cavities a few tens of nm deep. A deeper cavity changes nothing on the screen
(Eac, El and the trench gap do not depend on p), so the verdict is monotone in the depth:
shallower can only bond more. The simulator keeps Matt = 0 in a cavity at any depth, so
it cannot confirm a cavity bonded shut; the record says so.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from bondlab.design.path import BeamPath
from bondlab.design.substrate import Substrate
from bondlab.design.trench import RANGE_BETAS, gravity_sag
from bondlab.masks import cavity_shapes
from bondlab.params import Scene

__all__ = ["FLOOR_NOTE", "FloorCheck", "bonded_path", "floor_checks", "scaled_depths"]

#: Why the simulator cannot confirm a cavity bonded shut.
FLOOR_NOTE = ("the simulator has no adhesion on a cavity floor at any depth (Matt = 0 "
              "inside a cavity, docs/physics.md §3): a cavity the screen finds bonded shut "
              "(its floor within z0 + n·β of the plate) is still a cavity there")
#: Samples of the cantilever over a trench.
_XI_SAMPLES = 257
#: Strip sags below their support, per q c⁴ / D: clamped both sides, one side free.
_CLAMPED, _CANTILEVER = 1.0 / 384.0, 1.0 / 8.0


@dataclass(frozen=True)
class FloorCheck:
    """One cavity shape: how close the plate comes to its floor.

    Attributes
    ----------
    kind : str
        ``"trench"`` (across the whole width) or ``"roof"``.
    x0_m, x1_m : float
        Its extent along the path, m.
    depth_m : float
        Its depth p, m.
    sag_m : float
        How far the plate comes below the top surface over it, m (trench: −min δ ≥ 0;
        roof: the strip bound).
    reach_m : float
        p*: the deepest floor within the adhesion range, n β + sag, m.
    """

    kind: str
    x0_m: float
    x1_m: float
    depth_m: float
    sag_m: float
    reach_m: float

    @property
    def bonded_shut(self) -> bool:
        """True when the floor is within the adhesion range (p ≤ p*)."""
        return self.depth_m <= self.reach_m

    def to_dict(self) -> dict:
        return dataclasses.asdict(self) | {"bonded_shut": self.bonded_shut}


def scaled_depths(scene: Scene, scale: float) -> Scene:
    """The scene with every cavity's depth multiplied by ``scale``."""
    cavs = tuple(dataclasses.replace(c, depth=c.depth * scale) for c in scene.cavities)
    return dataclasses.replace(scene, cavities=cavs)


def _shapes(scene: Scene):
    """(rect or None, poly or None, depth) of every cavity shape, in the scene's order."""
    for cav in scene.cavities:
        rects, polys = cavity_shapes(cav)
        for r in rects:
            yield r, None, cav.depth
        for p in polys:
            yield None, p, cav.depth


def _trench_sag(x1: float, x2: float, substrate: Substrate, length: float, q: float,
                D: float) -> float:
    """−min δ(ξ) over the trench: how far the cantilever from x1 dips below the top, m."""
    ell = x2 - x1
    xi = np.linspace(0.0, ell, _XI_SAMPLES)
    s1, t1 = float(substrate.height(x1)), float(substrate.slope(x1))
    drop = s1 + t1 * xi - np.asarray(substrate.height(x1 + xi), dtype=float)
    delta = drop - gravity_sag(xi, max(length - x1, ell), q, D)
    return max(0.0, -float(np.min(delta)))


def _strip(c: float, free: int, q: float, D: float) -> float:
    """Sag of a strip of span c with ``free`` (0, 1, 2) unsupported ends, m."""
    if free >= 2:
        return math.inf
    return (_CANTILEVER if free else _CLAMPED) * q * c**4 / D


def _roof_sag(x0, x1, y0, y1, length: float, width: float, q: float, D: float) -> float:
    """Upper bound of a roof's sag: the smaller of its x and y strips, m."""
    free_x = int(x0 <= 0.0) + int(x1 >= length)
    free_y = int(y0 <= 0.0) + int(y1 >= width)
    return min(_strip(x1 - x0, free_x, q, D), _strip(y1 - y0, free_y, q, D))


def _checked(scene: Scene, substrate: Substrate, range_betas: float):
    """(rect, poly, FloorCheck or None) of every shape; None: not a cavity of the path."""
    L, D, q = scene.plate.length, scene.plate.D, -scene.G
    one_d = scene.plate.is_1d
    w = 1.0 if one_d else scene.plate.width
    nb = range_betas * scene.adhesion.beta
    for rect, poly, depth in _shapes(scene):
        if rect is not None:
            x0, x1, y0, y1 = rect
        else:
            x0, x1, y0, y1 = min(poly[0]), max(poly[0]), min(poly[1]), max(poly[1])
        on_path = not one_d or (math.isinf(y0) and math.isinf(y1))  # BeamPath's rule
        x0, x1 = max(x0, 0.0), min(x1, L)
        y0, y1 = (0.0, w) if one_d else (max(y0, 0.0), min(y1, w))
        if not on_path or x1 <= x0 or y1 <= y0:
            yield rect, poly, None
            continue
        if rect is not None and y0 <= 0.0 and y1 >= w:
            sag, kind = _trench_sag(x0, x1, substrate, L, q, D), "trench"
        else:
            sag, kind = _roof_sag(x0, x1, y0, y1, L, w, q, D), "roof"
        yield rect, poly, FloorCheck(kind, float(x0), float(x1), float(depth), sag, nb + sag)


def floor_checks(scene: Scene, substrate: Substrate,
                 range_betas: float = RANGE_BETAS) -> list[FloorCheck]:
    """The floor check of every cavity shape on the path (module docstring).

    Returns
    -------
    list of FloorCheck
        In the order of the scene's cavities and their shapes.
    """
    return [c for _, _, c in _checked(scene, substrate, range_betas) if c is not None]


def bonded_path(scene: Scene, substrate: Substrate,
                range_betas: float = RANGE_BETAS) -> BeamPath:
    """The scene's path without the cavities bonded shut (module docstring).

    Returns
    -------
    BeamPath
        Its ``floors`` attribute lists the checks (:func:`floor_checks`); the scene's own
        path when no cavity is bonded shut.
    """
    items = list(_checked(scene, substrate, range_betas))
    checks = [c for _, _, c in items if c is not None]
    if any(c.bonded_shut for c in checks):
        keep = [(r, p) for r, p, c in items if c is None or not c.bonded_shut]
        path = BeamPath(scene, shapes=([r for r, _ in keep if r is not None],
                                       [p for r, p in keep if r is None]))
    else:
        path = BeamPath(scene)
    path.floors = checks
    return path
