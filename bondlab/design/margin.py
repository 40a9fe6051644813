"""Margins of the screen's verdict, by bisection: how far a parameter can go before it flips.

* ``bow``: the substrate's deviation from flat — the bow b (``bow``, ``spacer``; a flat
  substrate is given a bow, eq. II.17) or the waviness amplitude a (``sinusoid``). More of
  it raises El everywhere (El ∝ b², IV.15/IV.16) and lifts the plate above the substrate
  beyond a trench (gap ∝ b): the verdict is monotone in it.
* ``Ea``: the adhesion energy. Less of it lowers Eac = Ea·wc/w: monotone too. The trench
  criterion does not involve Ea, so a trench that stops the front gives no Ea margin.
* ``depth``: the static screen does not depend on the cavity depth (Eac, El and the trench
  gap are depth-free), so it defines no depth margin, and none is bisected on the
  simulation either (not implemented: the depth sets the air's escape and the front's
  speed and stalls, which only a run per depth could bisect).

The critical value is bracketed by doubling (or halving) from the current one, then
bisected to a relative tolerance of 1e-6. For a flat uniform beam on a bow, the bow
margin is the closed form El = Ea (IV.16): b_max = R² sqrt(Ea / (2D)).
"""

from __future__ import annotations

import math

from bondlab._validate import ARGUMENT
from bondlab.design.floor import bonded_path, scaled_depths
from bondlab.design.path import BeamPath
from bondlab.design.screen import front_weight, verdict
from bondlab.design.substrate import Substrate
from bondlab.errors import InputError
from bondlab.params import Scene

__all__ = ["MARGINS", "margin"]

MARGINS = ("bow", "Ea", "depth")
_RTOL = 1e-6
_DOUBLINGS = 80


def _critical(bonds, value: float, up_is_worse: bool):
    """Critical value where ``bonds(v)`` flips, bracketed from ``value`` (None: no flip).

    ``bonds`` is monotone: True below the critical value when ``up_is_worse``.
    """
    now = bonds(value)
    lo = hi = value if value > 0 else 1e-9
    step = 2.0 if (now == up_is_worse) else 0.5  # move towards the flip
    for _ in range(_DOUBLINGS):
        nxt = (hi if step > 1 else lo) * step
        if bonds(nxt) != now:
            lo, hi = (hi, nxt) if step > 1 else (nxt, lo)
            break
        lo = hi = nxt
    else:
        return None
    while hi - lo > _RTOL * hi:
        mid = 0.5 * (lo + hi)
        if bonds(mid) == bonds(lo):
            lo = mid
        else:
            hi = mid
    return lo if bonds(lo) else hi  # the last value that still bonds fully


def margin(kind: str, scene: Scene, substrate: Substrate, Ea: float,
           path: BeamPath | None = None) -> dict:
    """Margin of the screen's verdict in one parameter (module docstring).

    Parameters
    ----------
    kind : str
        ``bow``, ``Ea`` or ``depth``.
    scene : Scene
    substrate : Substrate
    Ea : float
        Current adhesion energy, J m⁻².
    path : BeamPath, optional

    Returns
    -------
    dict
        ``parameter``, ``value``, ``critical`` (the last value that still bonds fully, or
        null with ``reason``), ``margin`` (how far the parameter can move the bad way —
        more bow, less Ea — before the front stops, > 0; < 0: how far it must move the
        good way for the front to bond fully), ``margin_rel`` (margin / value), ``units``,
        ``model_used`` ("screen").
    """
    if kind not in MARGINS:
        raise InputError(ARGUMENT, "margin", "one of " + ", ".join(MARGINS), kind)
    if kind == "depth":
        return _depth_margin(scene, substrate, Ea)
    path = BeamPath(scene) if path is None else path
    D, q, beta = scene.plate.D, -scene.G, scene.adhesion.beta
    qf = front_weight(scene)

    if kind == "bow":
        name = substrate.deviation_name or "bow"
        param = f"substrate.{name}"
        value = substrate.deviation

        def bonds(v):
            return verdict(path, substrate.with_deviation(v), Ea, D, q=q, beta=beta,
                           locate=False, q_front=qf).bonds_fully

        crit = _critical(bonds, value, up_is_worse=True)
    else:
        param, value = "adhesion.Ea", float(Ea)

        def bonds(v):
            return verdict(path, substrate, v, D, q=q, beta=beta, locate=False,
                           q_front=qf).bonds_fully

        crit = _critical(bonds, value, up_is_worse=False)
    units = "m" if kind == "bow" else "J m-2"
    out = {"parameter": param, "value": value, "critical": crit, "units": units,
           "model_used": "screen"}
    if crit is None:
        out |= {"margin": None, "margin_rel": None,
                "reason": f"the verdict does not flip for any {param} the bisection can "
                          "reach (a trench that stops the front at any Ea, or a front that "
                          "bonds at any bow)"}
        return out
    out["margin"] = crit - value if kind == "bow" else value - crit
    out["margin_rel"] = out["margin"] / value if value > 0 else None
    if not math.isfinite(out["margin"]):  # pragma: no cover - guarded by the bracket
        raise InputError(ARGUMENT, "margin", f"a finite {kind} margin", out["margin"])
    return out


def _depth_margin(scene: Scene, substrate: Substrate, Ea: float) -> dict:
    """The depth margin (module docstring): every depth scaled, bisected on the screen."""
    D, q, beta = scene.plate.D, -scene.G, scene.adhesion.beta
    qf = front_weight(scene)
    value = max((c.depth for c in scene.cavities), default=None)
    out = {"parameter": "cavity.depth", "value": value, "critical": None, "margin": None,
           "margin_rel": None, "units": "m", "model_used": "screen"}
    paths: dict = {}

    def bonds(v):
        sc = scaled_depths(scene, v / value)
        path = bonded_path(sc, substrate)
        key = tuple(c.bonded_shut for c in path.floors)
        path = paths.setdefault(key, path)  # the samples are cached on the path
        return verdict(path, substrate, Ea, D, q=q, beta=beta, locate=False,
                       q_front=qf).bonds_fully

    if value is None or not bonded_path(scene, substrate).floors:
        return out | {"reason": "the scene has no cavity on the front's path"}
    if bonds(value):
        return out | {"reason": "the front bonds fully and no depth stops it: a deeper "
                                "cavity changes nothing on the screen (Eac, El and the "
                                "trench gap do not depend on the depth), a shallower one "
                                "only bonds more (docs/physics.md §7)"}
    crit = _critical(bonds, value, up_is_worse=True)
    if crit is None:
        return out | {"reason": "the front stops even with every cavity bonded shut (its "
                                "floor within the adhesion range): no depth flips it"}
    return out | {"critical": crit, "margin": crit - value,
                  "margin_rel": (crit - value) / value}
