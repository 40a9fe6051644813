"""The static energy screen: does the front sweep the whole path, and if not, where and why?

Along the path x (from the start edge), the front advances where the adhesion energy it
gains per unit area, Eac(x) = Ea · wc(x)/w (:mod:`bondlab.design.path`), pays the elastic
cost of bending the plate onto the substrate, El(x) (:mod:`bondlab.design.substrate`; eqs.
IV.15, IV.16). The front stops at the first x with Eac(x) < El(x) (thesis IV.4.4: "bonding
fails when the elastic cost exceeds the adhesion energy"). Over a trench (wc = 0) the
energy argument is replaced by the re-bond criterion of :mod:`bondlab.design.trench`.

The elastic cost is the one at the front (:meth:`Substrate.front_cost`): on a dome, the
weight of the free plate beyond the front (a cantilever to the free far edge) bends it
towards the substrate and relieves part of El; the 1D simulator agrees (a 400 µm bow
under the triangle stops the front at 128 mm with the weight, at 115.5 mm without it,
where the screen says 116.5 mm). At the far edge the relief vanishes, so the margins of a
uniform beam are still El = Ea (IV.16).

The stop is located on a sampled path (the breakpoints of the geometry plus a uniform
sampling) and then refined by bisection on the exact functions, so it does not depend on
the sampling. Ch. V finds Eac = Ea·wc/w within 10 %: :func:`screen` also reports the
verdict with Eac scaled by 0.9 and 1.1, so a verdict that flips inside that band is
flagged as not robust.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bondlab.design.floor import bonded_path
from bondlab.design.path import BeamPath
from bondlab.design.substrate import Substrate
from bondlab.design.trench import RANGE_BETAS, TrenchCheck, check_trench
from bondlab.laws import apparent_energy
from bondlab.params import Scene

__all__ = ["EAC_UNCERTAINTY", "ScreenResult", "front_weight", "screen", "verdict"]

#: Relative uncertainty of Eac = Ea·wc/w measured in Ch. V (samples S13, S14).
EAC_UNCERTAINTY = 0.10
#: Uniform samples along the path (on top of the geometry's breakpoints).
_SAMPLES = 2001


@dataclass(frozen=True)
class Verdict:
    """Where the front stops (``None``: it sweeps the whole path) and why."""

    stop_x: float | None
    kind: str | None = None  # "energy" or "trench"
    cause: str | None = None
    trench: TrenchCheck | None = None

    @property
    def bonds_fully(self) -> bool:
        """True when the front reaches the far edge."""
        return self.stop_x is None


@dataclass(frozen=True)
class ScreenResult:
    """The screen's answer for one scene and substrate.

    Attributes
    ----------
    verdict : Verdict
        At the nominal Eac.
    x, wc, Eac, El : ndarray
        The sampled path (m), bonded width (m), Eac and the front's elastic cost El
        (:meth:`Substrate.front_cost`, J m⁻²), for tables and pictures.
    trenches : list of TrenchCheck
        Every trench of the path, checked whether or not the front reaches it.
    low, high : Verdict
        The verdict with Eac × (1 − 10 %) and × (1 + 10 %).
    floors : list of FloorCheck or None
        How close the plate comes to each cavity's floor (:mod:`bondlab.design.floor`;
        the path leaves out those bonded shut); None: not checked (a path given without).
    """

    verdict: Verdict
    x: np.ndarray
    wc: np.ndarray
    Eac: np.ndarray
    El: np.ndarray
    trenches: list[TrenchCheck]
    low: Verdict
    high: Verdict
    Ea: float
    D: float
    substrate: Substrate
    path: BeamPath = field(repr=False)
    q_front: float = 0.0
    floors: list | None = None

    @property
    def shut(self) -> list:
        """The cavity shapes bonded shut (their floor within the adhesion range)."""
        return [c for c in self.floors or () if c.bonded_shut]

    @property
    def robust(self) -> bool:
        """True when the verdict is the same over Eac ± 10 %."""
        return self.low.bonds_fully == self.high.bonds_fully


def _samples(path: BeamPath) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Samples x (uniform, plus each breakpoint and points just either side of it), wc(x)
    and the in-trench mask, cached on the path (they depend on the geometry only)."""
    cached: tuple[np.ndarray, np.ndarray, np.ndarray] | None = getattr(
        path, "_screen_samples", None)
    if cached is not None:
        return cached
    L = path.length
    eps = 1e-9 * L
    bp = path.breakpoints
    x = np.concatenate([np.linspace(0.0, L, _SAMPLES), bp, bp - eps, bp + eps])
    x = np.unique(x[(x >= 0.0) & (x < L)])
    cached = (x, path.bonded_width(x), path.in_trench(x))
    path._screen_samples = cached
    return cached


def _refine(f, a: float, b: float, tol: float) -> float:
    """Bisection for the first x in (a, b] with f(x) < 0, given f(a) >= 0 > f(b)."""
    while b - a > tol:
        m = 0.5 * (a + b)
        if f(m) < 0.0:
            b = m
        else:
            a = m
    return b


def _energy_cause(x: float, Eac: float, El: float, wc: float | None, label: str) -> str:
    """The stop message: the values just past the stop (a jump) or at the crossing; no
    bonded width (``wc`` None) on the infinitely wide plate."""
    where = f"x = {x * 1e3:.2f} mm" + ("" if wc is None else f" (wc = {wc * 1e3:.2f} mm)")
    start = "the front does not start: " if x <= 0.0 else ""
    if El - Eac > 0.01 * El:
        return (f"{start}El {El * 1e3:.3g} mJ/m² > Eac {Eac * 1e3:.3g} mJ/m² at {where} "
                f"({label})")
    return (f"El {El * 1e3:.3g} mJ/m² reaches Eac = Ea·wc/w at {where} and exceeds it "
            f"beyond ({label})")


def front_weight(scene: Scene) -> float:
    """Weight per unit area that relieves the front's cost: ρ g tw with a free far edge."""
    return -scene.G if scene.edges.far == "free" else 0.0


def verdict(path: BeamPath, substrate: Substrate, Ea: float, D: float, *, q: float,
            beta: float, trenches: list[TrenchCheck] | None = None,
            range_betas: float = RANGE_BETAS, locate: bool = True,
            q_front: float | None = None) -> Verdict:
    """First stop along the path: Eac(x) < El(x) on the bonded surface, or a trench.

    Parameters
    ----------
    path : BeamPath
    substrate : Substrate
    Ea : float
        Adhesion energy, J m⁻².
    D : float
        Flexural rigidity of the plate, J.
    q : float
        Weight per unit area of the plate, ρ g tw, Pa (trench criterion).
    beta : float
        Width of the adhesion well, m (trench criterion).
    trenches : list of TrenchCheck, optional
        Precomputed trench checks (they do not depend on Ea).
    locate : bool
        Refine the stop by bisection and word its cause (``False``: the sampled stop
        only, enough for :attr:`Verdict.bonds_fully`, as the margins need).
    q_front : float, optional
        Weight relieving the front's cost (:func:`front_weight`; default ``q``).

    Returns
    -------
    Verdict
    """
    x, wc, trench_x = _samples(path)
    if trenches is None:
        trenches = [check_trench(a, b, substrate, length=path.length, D=D, q=q, beta=beta,
                                 range_betas=range_betas) for a, b in path.trenches()]
    qf = q if q_front is None else q_front

    def cost(xx):
        return substrate.front_cost(xx, D, qf, path.length)

    f_x = apparent_energy(Ea, wc, path.width) - cost(x)
    bad = (f_x < 0.0) & ~trench_x
    stop_energy = None
    if bad.any():
        i = int(np.argmax(bad))
        stop_energy = float(x[i])
        if locate and i > 0 and not trench_x[i - 1]:

            def f(xx):
                if path.in_trench(np.asarray(xx)):
                    return 0.0
                return float(path.apparent_energy(Ea, xx) - cost(xx))

            stop_energy = _refine(f, float(x[i - 1]), stop_energy, 1e-9 * path.length)
    stop_trench = next((t for t in trenches if not t.rebonds), None)
    label = substrate.label
    if stop_trench is not None and (stop_energy is None or stop_trench.x1 <= stop_energy):
        return Verdict(stop_trench.x1, "trench", stop_trench.cause(label), stop_trench)
    if stop_energy is None:
        return Verdict(None)
    if not locate:
        return Verdict(stop_energy, "energy")
    past = min(stop_energy + 1e-6 * path.length, np.nextafter(path.length, 0.0))
    Eac = float(path.apparent_energy(Ea, past))
    El = float(cost(past))
    wc_stop = None if path.one_d else float(path.bonded_width(stop_energy))
    return Verdict(stop_energy, "energy", _energy_cause(stop_energy, Eac, El, wc_stop, label))


def screen(scene: Scene, substrate: Substrate, *, Ea: float | None = None,
           path: BeamPath | None = None, range_betas: float = RANGE_BETAS) -> ScreenResult:
    """Run the static energy screen on a scene (module docstring).

    Parameters
    ----------
    scene : Scene
        Plate, adhesion (Ea, β), gravity and cavities.
    substrate : Substrate
        The substrate (:func:`bondlab.design.substrate.substrate_of` for the scene's own).
    Ea : float, optional
        Adhesion energy, J m⁻² (default: the scene's).
    path : BeamPath, optional
        The scene's path, when already built (default
        :func:`bondlab.design.floor.bonded_path`: without the cavities whose floor the
        plate reaches).

    Returns
    -------
    ScreenResult
    """
    path = bonded_path(scene, substrate, range_betas) if path is None else path
    Ea = scene.adhesion.Ea if Ea is None else float(Ea)
    D, beta, q = scene.plate.D, scene.adhesion.beta, -scene.G
    x, wc, _ = _samples(path)
    trenches = [check_trench(a, b, substrate, length=path.length, D=D, q=q, beta=beta,
                             range_betas=range_betas) for a, b in path.trenches()]
    qf = front_weight(scene)

    def at(ea: float) -> Verdict:
        return verdict(path, substrate, ea, D, q=q, beta=beta, trenches=trenches,
                       range_betas=range_betas, q_front=qf)

    nominal = at(Ea)
    low = at(Ea * (1.0 - EAC_UNCERTAINTY))
    high = at(Ea * (1.0 + EAC_UNCERTAINTY))
    return ScreenResult(nominal, x, wc, apparent_energy(Ea, wc, path.width),
                        substrate.front_cost(x, D, qf, path.length), trenches, low, high,
                        Ea, D, substrate, path, qf, getattr(path, "floors", None))
