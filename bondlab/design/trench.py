r"""Does the plate come back into adhesion range beyond a trench? A static criterion.

A trench (a cavity across the whole width, x1 ≤ x < x2, width ℓ = x2 − x1) carries no
adhesion, so the front stalls at its near edge x1. It goes on only if the plate touches
the bondable surface again at the far edge x2, i.e. comes back within the range of the
adhesion well, z0 plus a few β (eq. II.5: the well Ep = −Ea exp(−(g − z0)²/β²) has fallen
to e⁻⁹ ≈ 10⁻⁴ of its depth at 3β). The thesis's 4 cm trench simulations on a flat
substrate always go on, and "to stop a bonding wave in the simulation one needs to add
some bow" (docs/physics.md §6): the criterion below has both limits.

**Derivation.** Behind x1 the plate is bonded, so at x1 it has the substrate's altitude
(+ z0) and slope. Beyond x1 it is free: a cantilever clamped at x1 with the substrate's
tangent, of free length L = 2R − x1 up to the free far edge, under its weight
q = ρ g tw = −G (eq. II.4), the air having drained (the static end state of a stall). Its
sag below the tangent at ξ = x − x1 is the clamped-free beam's

    w_q(ξ) = q ξ² (6L² − 4Lξ + ξ²) / (24 D).

The substrate falls below the same tangent by

    d_s(ξ) = s(x1) + s'(x1) ξ − s(x1 + ξ)   ( = −κ ξ²/2 for a constant curvature κ;
                                              a sin profile: exact from eq. II.18 ).

So the gap at the far edge of the trench, above the adhesion equilibrium z0, is

    δ = d_s(ℓ) − w_q(ℓ),

and the plate re-bonds when δ ≤ n β (``range_betas`` n = 3 by default). The criterion
does not involve Ea (the adhesion acts only within range) nor the cavity depth (the
plate does not reach the trench bottom: w_q ≪ p).

**Limiting cases.** Flat substrate: d_s = 0, δ = −w_q ≤ 0, it always re-bonds (with or
without gravity). A substrate that is concave (dome, κ < 0) at the trench lifts the
tangent above it by |κ| ℓ²/2; gravity pulls it down by ≈ q L² ℓ² / (4D) for ℓ ≪ L; the
front stops when (|κ| − q L²/(2D)) ℓ²/2 > n β, so a large enough amplitude or curvature
always stops it, a narrow trench or a convex stretch (κ > 0, the tangent dips into the
substrate) never does.

**Consequence.** The energy screen already stops the front where D κ²/2 > Eac, i.e.
|κ| > sqrt(2 Eac / D). A trench can only stop a front that the energy lets through if
(|κ| − q L²/(2D)) ℓ²/2 > n β with |κ| < sqrt(2 Ea / D): without gravity, only trenches
wider than ℓ* = sqrt(2 n β / sqrt(2 Ea / D)) — 0.76 mm on the thesis beam at
Ea = 30 mJ/m², β = 10 nm, n = 3 — and wider still with the weight. The criterion depends
on the adhesion range n β, which the thesis's well takes as a regularisation (β ≤ 50 nm,
docs/physics.md §3): it is reported with each trench (``range_m``) for that reason.
"""

from __future__ import annotations

from dataclasses import dataclass

from bondlab.design.substrate import Substrate

__all__ = ["TrenchCheck", "check_trench", "gravity_sag"]

#: Default adhesion range beyond z0, in units of β (eq. II.5: exp(−9) at 3β).
RANGE_BETAS = 3.0


def gravity_sag(xi, L: float, q: float, D: float):
    """Sag below its root tangent of a clamped-free plate under a uniform load, m.

    w_q(ξ) = q ξ² (6L² − 4Lξ + ξ²) / (24 D), for 0 ≤ ξ ≤ L (q > 0 pulls down).
    """
    return q * xi**2 * (6.0 * L**2 - 4.0 * L * xi + xi**2) / (24.0 * D)


@dataclass(frozen=True)
class TrenchCheck:
    """Static re-bond check of one trench.

    Attributes
    ----------
    x1, x2 : float
        Near (front side) and far edges of the trench, m.
    substrate_drop_m : float
        d_s(ℓ): how far the substrate falls below the plate's tangent at x1, m.
    gravity_sag_m : float
        w_q(ℓ): sag of the free plate under its weight at x2, m.
    gap_m : float
        δ = d_s − w_q, gap above z0 at the far edge, m.
    range_m : float
        Adhesion range n β beyond z0, m.
    """

    x1: float
    x2: float
    substrate_drop_m: float
    gravity_sag_m: float
    gap_m: float
    range_m: float

    @property
    def width(self) -> float:
        """Trench width ℓ, m."""
        return self.x2 - self.x1

    @property
    def rebonds(self) -> bool:
        """True when the plate comes back into adhesion range at x2 (δ ≤ n β)."""
        return self.gap_m <= self.range_m

    def cause(self, label: str) -> str:
        """The stop message of a trench that stops the front."""
        return (f"the plate does not come back into adhesion range after the trench at "
                f"x = {self.x1 * 1e3:.2f} mm ({self.width * 1e6:.0f} um wide): gap "
                f"{self.gap_m * 1e9:.1f} nm > {self.range_m * 1e9:.1f} nm at its far edge "
                f"({label})")


def check_trench(x1: float, x2: float, substrate: Substrate, *, length: float, D: float,
                 q: float, beta: float, range_betas: float = RANGE_BETAS) -> TrenchCheck:
    """Static re-bond criterion of one trench (module docstring).

    Parameters
    ----------
    x1, x2 : float
        Trench edges, m (the front arrives at x1).
    substrate : Substrate
    length : float
        Beam length 2R, m (the free plate runs from x1 to the far edge).
    D : float
        Flexural rigidity of the plate, J.
    q : float
        Weight per unit area pulling the plate down, ρ g tw = −G, Pa (0: no gravity).
    beta : float
        Width β of the adhesion well, m (eq. II.5).
    range_betas : float
        Adhesion range in units of β.

    Returns
    -------
    TrenchCheck
    """
    ell = x2 - x1
    s1 = float(substrate.height(x1))
    drop = s1 + float(substrate.slope(x1)) * ell - float(substrate.height(x2))
    L = max(length - x1, ell)
    sag = float(gravity_sag(ell, L, q, D))
    return TrenchCheck(float(x1), float(x2), drop, sag, drop - sag, range_betas * beta)
