"""The substrate the plate must conform to, and the elastic cost El(x) of conforming.

Behind the front the plate lies on the bottom wafer, so its curvature is the substrate's,
κ(x) = s''(x). Bending a Kirchhoff plate (rigidity D) to curvature κ in the propagation
direction (cylindrical bending) stores D κ² / 2 per unit area: this is the elastic cost
El(x) that the front pays per unit of bonded area, against the adhesion energy Eac(x) it
gains (the energy argument of thesis IV.4.4; docs/physics.md §4).

* ``bow`` (eq. II.17), s = b − b (x − R)² / R²: κ = −2b/R², so D κ²/2 = 2 D b² / R⁴, the
  thesis's eq. IV.16 (:func:`bondlab.laws.bow_elastic_energy`), uniform along the path.
* ``spacer`` (eqs. IV.14/IV.15), the bottom beam clamped at ξ = 0 and held at height b with
  zero slope by the spacer at ξ = Rb, s = b (3ξ² − 2ξ³/Rb)/Rb²: κ = 6b (1 − 2ξ/Rb)/Rb², so
  D κ²/2 = 18 b² D (1 − 2ξ/Rb)² / Rb⁴, eq. IV.15 (:func:`bondlab.laws.spacer_elastic_energy`).
  The scene's ``spacer`` puts the clamp at the start edge and the spacer at x = Rb
  (``substrate.spacer_length``), then keeps s = b (κ = 0) up to the far edge, as the
  simulator does (``bondlab.sim.problem.substrate_profile``). :class:`Substrate` also
  describes the thesis's Fig. IV.31 bench, which the scene cannot: the spacer at any
  ``x_spacer`` and the bottom beam clamped at both ends (``x_spacer ± Rb``), so that the
  profile comes back down symmetrically after the spacer.
* ``sinusoid`` (waviness, eq. II.18), s = a sin(nπx/R − π): κ = −a k² sin(kx − π) with
  k = nπ/R, so El(x) = D a² k⁴ sin²(kx − π) / 2, between 0 and D a² k⁴/2 (derived here: the
  thesis gives the profile, not its cost).
* ``flat``: κ = 0, El = 0.

**A deformable bottom wafer** (``[substrate] deformable = true``, two plates). Where the
bottom wafer is free to bend (``support = "free"``), the bonded pair takes the common
curvature κ that minimises D κ²/2 + D_b (κ − κ_s)²/2, κ = D_b κ_s / (D + D_b) (the two
Kirchhoff plates of the simulator bend each about its own mid-plane, coupled by the gap
only), and stores D D_b / (D + D_b) · κ_s² / 2: the rigid bottom's El times
:attr:`Substrate.pair_factor` = D_b / (D + D_b) (½ for two identical wafers). A bottom
wafer clamped at its ends (``clamped``, ``spacer``) is :attr:`Substrate.clamped`
(:mod:`bondlab.design.clamped`): the front's cost is the configurational force of the
clamped two-plate beam, which varies along the path and can exceed the rigid bottom's
locally (the integral of the cost, the stored energy, never does); the natural shape is
``shape`` and the altitude (:meth:`Substrate.height`) adds the spacer's lift of the bare
bottom wafer. With the plate's weight the relief of :meth:`Substrate.front_cost` is the
top plate's, and it scales the two-plate cost at the front (exact without weight).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from bondlab._validate import finite_number
from bondlab.design.clamped import ClampedBottom
from bondlab.errors import InputError
from bondlab.laws import bow_elastic_energy, spacer_elastic_energy
from bondlab.params import Scene

__all__ = ["Substrate", "bending_energy", "clamped_bottom", "pair_factor", "substrate_of"]


def bending_energy(kappa, D):
    """Bending energy per unit area of a plate bent to curvature κ, D κ² / 2, J m⁻²."""
    kappa = np.asarray(kappa, dtype=float)
    return 0.5 * D * kappa**2


@dataclass(frozen=True)
class Substrate:
    """Shape of the bottom wafer along the path, as the screen needs it.

    Parameters
    ----------
    shape : str
        ``flat``, ``bow``, ``sinusoid`` or ``spacer``.
    R : float
        Half length of the beam, m (bow and sinusoid).
    bow : float
        Bow height b, m (``bow``; ``spacer``: the height the spacer lifts the bottom beam).
    amplitude : float
        Sinusoid amplitude a, m.
    periods : int
        Sinusoid n (half periods per half length).
    Rb : float
        Clamp-to-spacer span of the spacer beam, m.
    x_spacer : float
        Position of the spacer along the path, m (the scene: x_spacer = Rb).
    far_clamp : bool
        ``True``: the bottom beam is also clamped at x_spacer + Rb and comes back down
        after the spacer (Fig. IV.31); ``False``: it stays at b (the scene's ``spacer``).
    pair_factor : float
        Fraction of the rigid bottom's elastic cost that bonding stores: D_b / (D + D_b)
        for a deformable bottom wafer free to bend, 1 for a rigid one (module docstring).
    clamped : ClampedBottom or None
        A deformable bottom wafer clamped at its ends (and lifted by a spacer): the front's
        cost is the two-plate beam's (:mod:`bondlab.design.clamped`); None: rigid or free.
    """

    shape: str = "flat"
    R: float = 0.1
    bow: float = 0.0
    amplitude: float = 0.0
    periods: int = 2
    Rb: float = 0.09
    x_spacer: float = 0.09
    far_clamp: bool = False
    pair_factor: float = 1.0
    clamped: ClampedBottom | None = None

    def __post_init__(self):
        if self.shape not in ("flat", "bow", "sinusoid", "spacer"):
            raise InputError("substrate", "shape", "flat, bow, sinusoid or spacer", self.shape)
        if not 0.0 < self.pair_factor <= 1.0:
            raise InputError("substrate", "pair_factor", "a fraction in (0, 1]",
                             self.pair_factor)
        for name in ("bow", "amplitude"):
            finite_number(getattr(self, name), "substrate", name, non_negative=True,
                          expected="a finite number >= 0, m")

    @property
    def k(self) -> float:
        """Wavenumber of the sinusoid nπ/R, m⁻¹ (eq. II.18)."""
        return self.periods * math.pi / self.R

    # -- the spacer beam's local coordinate ------------------------------------------------
    def _spacer_xi(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distance ξ from the nearest clamp on the spacer's branch, and its inside mask."""
        x0 = self.x_spacer - self.Rb
        xi = x - x0
        if self.far_clamp:
            xi = np.where(x > self.x_spacer, self.x_spacer + self.Rb - x, xi)
            inside = (xi >= 0.0) & (xi <= self.Rb)
        else:
            inside = (xi >= 0.0) & (xi <= self.Rb)
        return np.clip(xi, 0.0, self.Rb), inside

    def height(self, x) -> np.ndarray:
        """Altitude of the bottom wafer before bonding, m: the natural shape s(x), plus
        the spacer's lift of a clamped deformable bottom wafer."""
        return self.natural_height(x) + self._lift(x)[0]

    def slope(self, x) -> np.ndarray:
        """Slope of :meth:`height`, 1."""
        return self.natural_slope(x) + self._lift(x)[1]

    def curvature(self, x) -> np.ndarray:
        """Curvature of :meth:`height`, m⁻¹ (the module docstring gives each shape's)."""
        return self.natural_curvature(x) + self._lift(x)[2]

    def _lift(self, x):
        """The bare clamped bottom wafer's displacement from its natural shape (spacer)."""
        x = np.asarray(x, dtype=float)
        if self.clamped is None:
            return 0.0, 0.0, 0.0
        return self.clamped.rest(x, self.natural_height, self.natural_slope)

    def natural_height(self, x) -> np.ndarray:
        """Natural shape s(x) of the bottom wafer, m."""
        x = np.asarray(x, dtype=float)
        if self.shape == "bow":  # eq. II.17
            return self.bow - self.bow * (x - self.R) ** 2 / self.R**2
        if self.shape == "sinusoid":  # eq. II.18
            return self.amplitude * np.sin(self.k * x - math.pi)
        if self.shape == "spacer":  # eq. IV.14
            xi, inside = self._spacer_xi(x)
            s = self.bow * (3.0 * xi**2 - 2.0 * xi**3 / self.Rb) / self.Rb**2
            beyond = x > self.x_spacer
            if self.far_clamp:
                return np.where(inside, s, 0.0)
            return np.where(beyond, self.bow, np.where(inside, s, 0.0))
        return np.zeros_like(x)

    def natural_slope(self, x) -> np.ndarray:
        """Slope s'(x), 1."""
        x = np.asarray(x, dtype=float)
        if self.shape == "bow":
            return -2.0 * self.bow * (x - self.R) / self.R**2
        if self.shape == "sinusoid":
            return self.amplitude * self.k * np.cos(self.k * x - math.pi)
        if self.shape == "spacer":
            xi, inside = self._spacer_xi(x)
            ds = self.bow * (6.0 * xi - 6.0 * xi**2 / self.Rb) / self.Rb**2
            if self.far_clamp:
                ds = np.where(x > self.x_spacer, -ds, ds)
                return np.where(inside, ds, 0.0)
            return np.where(inside & (x <= self.x_spacer), ds, 0.0)
        return np.zeros_like(x)

    def natural_curvature(self, x) -> np.ndarray:
        """Curvature κ(x) = s''(x), m⁻¹."""
        x = np.asarray(x, dtype=float)
        if self.shape == "bow":
            return np.full(x.shape, -2.0 * self.bow / self.R**2)
        if self.shape == "sinusoid":
            return -self.amplitude * self.k**2 * np.sin(self.k * x - math.pi)
        if self.shape == "spacer":
            xi, inside = self._spacer_xi(x)
            kap = 6.0 * self.bow * (1.0 - 2.0 * xi / self.Rb) / self.Rb**2
            if not self.far_clamp:
                inside = inside & (x <= self.x_spacer)
            return np.where(inside, kap, 0.0)
        return np.zeros_like(x)

    def elastic_energy(self, x, D: float) -> np.ndarray:
        """Elastic cost El(x) of conforming a plate of rigidity D to the substrate, J m⁻².

        The closed forms of the thesis where it gives one (bow IV.16, spacer IV.15),
        D κ²/2 otherwise (waviness).
        """
        x = np.asarray(x, dtype=float)
        if self.clamped is not None:  # the clamped two-plate beam (bondlab.design.clamped)
            return self.clamped.cost(x, D, self.natural_height, self.natural_slope,
                                     self.natural_curvature)
        f = self.pair_factor  # two plates: D D_b / (D + D_b) for D (module docstring)
        if self.shape == "bow":
            return np.full(x.shape, f * float(bow_elastic_energy(self.bow, self.R, D)))
        if self.shape == "spacer":
            xi, inside = self._spacer_xi(x)
            if not self.far_clamp:
                inside = inside & (x <= self.x_spacer)
            return np.where(inside, f * spacer_elastic_energy(xi, self.bow, self.Rb, D), 0.0)
        return f * bending_energy(self.natural_curvature(x), D)

    def front_cost(self, x, D: float, q: float = 0.0, length: float | None = None):
        """Elastic cost at the front with the relief of the free plate's weight, J m⁻².

        Beyond a front at x the plate is a cantilever of length L = ``length`` − x (free
        far edge) whose weight q bends its root by κ_q = −q L²/(2D). Where the substrate
        is a dome (κ < 0) the free plate leaves it along its tangent and the front pays
        the curvature jump only, D (|κ| − q L²/(2D))²/2, and nothing once the weight
        bends the plate more than the substrate (it then lies on it ahead). Where κ ≥ 0
        the plate meets the substrate ahead and pays El = D κ²/2 (IV.15). Without weight
        (q = 0 or ``length`` None) this is :meth:`elastic_energy` (IV.15, IV.16); on two
        plates the same fraction ((|κ| − κ_q)/|κ|)² of their cost (module docstring).
        """
        x = np.asarray(x, dtype=float)
        El = self.elastic_energy(x, D)
        if q <= 0.0 or length is None:
            return El
        kap = self.curvature(x)
        relief = q * np.maximum(length - x, 0.0) ** 2 / (2.0 * D)
        dome = kap < 0.0
        left = np.maximum(-kap - relief, 0.0) / np.where(dome, -kap, 1.0)
        return np.where(dome, El * left**2, El)

    @property
    def label(self) -> str:
        """Short name of the cause, used in the stop message."""
        name = "spacer" if self._lifted else {"sinusoid": "waviness"}.get(self.shape,
                                                                          self.shape)
        return name if self.clamped is None else f"{name}, two plates"

    @property
    def _lifted(self) -> bool:
        """A naturally flat bottom wafer that only the spacer lifts (its H is the bow)."""
        return self.shape == "flat" and self.clamped is not None \
            and self.clamped.spacer_x is not None

    @property
    def deviation_name(self) -> str | None:
        """The parameter that measures how far from flat the substrate is."""
        if self._lifted:
            return "spacer_height"
        return {"bow": "bow", "spacer": "bow", "sinusoid": "amplitude"}.get(self.shape)

    @property
    def deviation(self) -> float:
        """Value of :attr:`deviation_name` (0 for a flat substrate), m."""
        if self._lifted and self.clamped is not None:
            return float(self.clamped.spacer_height)
        name = self.deviation_name
        return 0.0 if name is None else float(getattr(self, name))

    def with_deviation(self, value: float) -> Substrate:
        """The same shape with bow (or amplitude, or the spacer's lift H) ``value``; a flat
        one becomes a bow."""
        if self._lifted and self.clamped is not None:
            return replace(self, clamped=replace(self.clamped, spacer_height=float(value)))
        if self.shape == "flat":
            return replace(self, shape="bow", bow=float(value))
        if self.deviation_name == "amplitude":
            return replace(self, amplitude=float(value))
        return replace(self, bow=float(value))

    def to_dict(self) -> dict:
        """Unit-suffixed description for the result record."""
        out: dict = {"shape": self.shape}
        if self.shape in ("bow", "spacer"):
            out["bow_m"] = self.bow
        if self.shape == "sinusoid":
            out |= {"amplitude_m": self.amplitude, "periods": self.periods}
        if self.shape == "spacer":
            out |= {"Rb_m": self.Rb, "x_spacer_m": self.x_spacer, "far_clamp": self.far_clamp}
        if self.pair_factor != 1.0:
            out["pair_factor"] = self.pair_factor
        if self.clamped is not None:
            c = self.clamped
            out["clamped_bottom"] = {"D_b_N_m": c.D_b, "length_m": c.length,
                                     "spacer_x_m": c.spacer_x,
                                     "spacer_height_m": c.spacer_height}
        return out


def pair_factor(scene: Scene) -> float:
    """D_b / (D + D_b) for a deformable bottom wafer free to bend, else 1 (module
    docstring); D_b from ``substrate.E``, ``substrate.thickness`` and the plate's ν."""
    sub, pl = scene.substrate, scene.plate
    if not sub.deformable or sub.support != "free":
        return 1.0
    D_b = sub.E / (1.0 - pl.nu**2) * sub.thickness**3 / 12.0
    return D_b / (pl.D + D_b)


def clamped_bottom(scene: Scene) -> ClampedBottom | None:
    """The deformable bottom wafer clamped at both ends of the beam (and lifted by the
    spacer), as :class:`bondlab.sim.pair.BondingPair1D` holds it; None unless
    ``substrate.deformable`` with support ``clamped`` or ``spacer``."""
    sub, pl = scene.substrate, scene.plate
    if not sub.deformable or sub.support in ("free", "chuck"):
        return None
    spacer = sub.support == "spacer"
    return ClampedBottom(D_b=sub.E / (1.0 - pl.nu**2) * sub.thickness**3 / 12.0,
                         length=pl.length, spacer_x=sub.spacer_x if spacer else None,
                         spacer_height=sub.spacer_height if spacer else 0.0)


def substrate_of(scene: Scene) -> Substrate:
    """The scene's substrate (``[substrate]``), as the simulator sees it."""
    sub = scene.substrate
    return Substrate(shape=sub.shape, R=scene.plate.R, bow=sub.bow, amplitude=sub.amplitude,
                     periods=sub.periods, Rb=sub.spacer_length, x_spacer=sub.spacer_length,
                     far_clamp=False, pair_factor=pair_factor(scene),
                     clamped=clamped_bottom(scene))
