"""Closed-form laws of the bonding wave and the blade test (docs/physics.md §2 and §4).

All functions are vectorised over numpy arrays and take SI units. Equation numbers are the
thesis's (D. Radisson, *Direct bonding of patterned surfaces*, Grenoble, 2014).

Every closed form carries where it holds: :data:`VALIDITY` maps each law to a
:class:`Validity`, one range per quantity it depends on (the ones in its formula and the
model parameters it ignores, such as β, tb and the plate's weight), with the tolerance that
holds inside and where the range comes from. The velocity and static-length laws were
measured here one parameter at a time, a decade either side of the thesis value, against
the converged 1D models (``bench/law_validity.py``; the tables are in BENCHMARKS.md);
:func:`outside_validity` says which ranges a scene leaves.

Examples
--------
>>> from bondlab.params import Scene
>>> s = Scene()
>>> round(float(velocity_1d(s.adhesion.Ea, s.adhesion.z0, s.fluid.eta, s.plate.D)) * 1e3, 2)
8.09
>>> round(float(velocity_2d(0.04, 50e-9, 1.85e-5, s.plate.D, 0.02)) * 1e3, 2)
13.85
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bondlab.params import Scene

__all__ = [
    "A1D",
    "BOLTZMANN",
    "VALIDITY",
    "Validity",
    "adhesion_from_static_length",
    "apparent_energy",
    "bow_elastic_energy",
    "kelvin_radius",
    "law_for_scene",
    "law_parameters",
    "outside_validity",
    "particle_defect_radius",
    "reduction_distance",
    "scene_laws",
    "spacer_elastic_energy",
    "spacer_profile",
    "static_unbonded_length",
    "velocity_1d",
    "velocity_2d",
    "velocity_2d_dimensionless",
    "velocity_2d_v0",
    "velocity_infinite",
]

#: Prefactor of the Rieutord 1D law (eq. IV.1).
A1D = 0.95**0.75 / (9.0 * 12.0**0.25)
#: Boltzmann constant, J/K.
BOLTZMANN = 1.380649e-23
#: Number density of liquid water, m⁻³ (eq. V.1).
WATER_DENSITY_M3 = 33.36e27
#: Surface tension of water, J m⁻² (eq. V.1).
WATER_SURFACE_TENSION = 72e-3


def velocity_1d(Ea, z0, eta, D):
    """Rieutord 1D front velocity (eq. IV.1).

    v1D = A1D Ea^(5/4) z0^(1/2) / (η D^(1/4)), A1D = 0.95^(3/4) / (9 · 12^(1/4)).

    Parameters
    ----------
    Ea : float or ndarray
        Adhesion energy, J m⁻².
    z0 : float or ndarray
        Cut-off gap, m.
    eta : float or ndarray
        Air viscosity, Pa s.
    D : float or ndarray
        Flexural rigidity, J.

    Returns
    -------
    float or ndarray
        Velocity, m s⁻¹ (8.09 mm/s for table II.2).
    """
    Ea, z0, eta, D = np.broadcast_arrays(*map(np.asarray, (Ea, z0, eta, D)))
    return A1D * Ea**1.25 * np.sqrt(z0) / (eta * D**0.25)


def velocity_infinite(Ea, z0, eta, D):
    """Velocity of the thesis's infinite-width simulation, v∞ = √2 · v1D (eq. IV.2)."""
    return np.sqrt(2.0) * velocity_1d(Ea, z0, eta, D)


def velocity_2d_v0(Ea, z0, eta, D):
    """Infinite-width limit of the 2D law, v0 = 0.08 Ea^(5/4) z0^(1/2) / (η D^(1/4)) (IV.6)."""
    Ea, z0, eta, D = map(np.asarray, (Ea, z0, eta, D))
    return 0.08 * Ea**1.25 * np.sqrt(z0) / (eta * D**0.25)


def velocity_2d(Ea, z0, eta, D, w):
    """2D law for a flat beam of width w (eq. IV.6).

    v = 0.08 Ea^(5/4) z0^(1/2)/(η D^(1/4)) + 0.4 Ea z0/(η w) + 2 Ea^(3/4) z0^(3/2) D^(1/4)/(η w²)

    ``w = inf`` gives the first term alone. 13.85 mm/s for table II.2 at w = 2 cm.
    """
    Ea, z0, eta, D, w = map(np.asarray, (Ea, z0, eta, D, w))
    inv_w = 1.0 / w
    return (
        velocity_2d_v0(Ea, z0, eta, D)
        + 0.4 * Ea * z0 / eta * inv_w
        + 2.0 * Ea**0.75 * z0**1.5 * D**0.25 / eta * inv_w**2
    )


def reduction_distance(Ea, z0, D):
    """Reduction distance d = 5 z0^(1/2) D^(1/4) / Ea^(1/4) of the 2D law (eq. IV.9), m."""
    Ea, z0, D = map(np.asarray, (Ea, z0, D))
    return 5.0 * np.sqrt(z0) * D**0.25 / Ea**0.25


def velocity_2d_dimensionless(w_over_d):
    """Dimensionless 2D law v/v0 = 1 + d/w + (d/w)² (eq. IV.10), as a function of w/d."""
    r = 1.0 / np.asarray(w_over_d, dtype=float)
    return 1.0 + r + r**2


def static_unbonded_length(tb, D, Ea):
    """Unbonded length of one plate on a rigid one held open by a blade (eq. II.12).

    L = (9/2)^(1/4) · tb^(1/2) · D^(1/4) / Ea^(1/4)  (49.98 mm for tb = 100 µm, table II.2).
    """
    tb, D, Ea = map(np.asarray, (tb, D, Ea))
    return 4.5**0.25 * np.sqrt(tb) * D**0.25 / Ea**0.25


def adhesion_from_static_length(L, tb, D):
    """Adhesion energy from the unbonded length, one plate on a rigid one (eq. II.11).

    Ea = 9 D tb² / (2 L⁴).
    """
    L, tb, D = map(np.asarray, (L, tb, D))
    return 9.0 * D * tb**2 / (2.0 * L**4)


def bow_elastic_energy(b, R, D):
    """Elastic energy per area to flatten a constant-curvature bow b over half length R (IV.16).

    El = 2 D b² / R⁴ (4.44 mJ/m² for b = 200 µm, table II.2).
    """
    b, R, D = map(np.asarray, (b, R, D))
    return 2.0 * D * b**2 / R**4


def spacer_profile(x, b, Rb):
    """Spacer-clamped bow profile u = b (3x² − 2x³/Rb) / Rb² (eq. IV.14)."""
    x, b, Rb = map(np.asarray, (x, b, Rb))
    return b * (3.0 * x**2 - 2.0 * x**3 / Rb) / Rb**2


def spacer_elastic_energy(x, b, Rb, D):
    """Local elastic energy of the spacer profile, El(x) = 18 b² D (1 − 2x/Rb)² / Rb⁴ (IV.15).

    Its maximum (x = 0) is 60.8 mJ/m² for b = 200 µm, Rb = 9 cm, table II.2.
    """
    x, b, Rb, D = map(np.asarray, (x, b, Rb, D))
    return 18.0 * b**2 * D * (1.0 - 2.0 * x / Rb) ** 2 / Rb**4


def apparent_energy(Ea, wc, w):
    """Apparent adhesion energy of a beam with cavities, Eac = Ea · wc / w (docs/physics.md §2)."""
    Ea, wc, w = map(np.asarray, (Ea, wc, w))
    return Ea * wc / w


def particle_defect_radius(tw, Ee, Ea, H):
    """Radius of the unbonded area around a particle of height H (eq. I.2).

    Rd = (tw³ Ee / (3 Ea))^(1/4) · H^(1/2), valid for Rd > 2 tw (2Rd = 0.97 cm for base
    wafers, Ea = 40 mJ/m², H = 1 µm).
    """
    tw, Ee, Ea, H = map(np.asarray, (tw, Ee, Ea, H))
    return (tw**3 * Ee / (3.0 * Ea)) ** 0.25 * np.sqrt(H)


def kelvin_radius(rh_percent, T=296.15, gamma=WATER_SURFACE_TENSION, n=WATER_DENSITY_M3):
    """Kelvin radius rK = −γ / (n kB T ln(RH/100)) (eq. V.1), m.

    Parameters
    ----------
    rh_percent : float or ndarray
        Relative humidity in percent, in (0, 100).
    T : float
        Temperature, K.
    """
    rh = np.asarray(rh_percent, dtype=float)
    return -gamma / (n * BOLTZMANN * T * np.log(rh / 100.0))


def scene_laws(scene: Scene) -> dict:
    """All closed-form predictions for a scene, unit-suffixed (the ``bondlab laws`` output).

    Returns
    -------
    dict
        ``v1D_m_s`` (IV.1), ``v_inf_m_s`` (IV.2), ``v2D_m_s`` (IV.6 at the scene width; the
        ``v0`` term alone when width = inf), ``v0_m_s``, ``d_m`` (IV.9), ``w_over_d``,
        ``static_L_m`` (II.12 for the scene's blade), ``El_bow_J_m2`` (IV.16 for the scene's
        bow), ``Ea_effective_J_m2`` (Ea − El), ``v2D_bow_m_s`` (2D law with Ea − El), and the
        derived plate quantities ``D_J``, ``Ee_Pa``, ``G_Pa``; ``law`` names the closed form
        that answers the scene (:func:`law_for_scene`) and ``outside_validated_range``
        lists the validated ranges (:data:`VALIDITY`) the scene leaves (empty: inside).
    """
    p, a, f = scene.plate, scene.adhesion, scene.fluid
    D = p.D
    El = float(bow_elastic_energy(scene.substrate.bow, p.R, D))
    if scene.substrate.shape == "spacer":
        sub = scene.substrate
        El = float(spacer_elastic_energy(0.0, sub.bow, sub.spacer_length, D))
    elif scene.substrate.shape != "bow":
        El = 0.0
    Ea_eff = a.Ea - El
    d = float(reduction_distance(a.Ea, a.z0, D))
    out = {
        "scene": scene.name,
        "D_J": D,
        "Ee_Pa": p.Ee,
        "G_Pa": scene.G,
        "v1D_m_s": float(velocity_1d(a.Ea, a.z0, f.eta, D)),
        "v_inf_m_s": float(velocity_infinite(a.Ea, a.z0, f.eta, D)),
        "v0_m_s": float(velocity_2d_v0(a.Ea, a.z0, f.eta, D)),
        "v2D_m_s": float(velocity_2d(a.Ea, a.z0, f.eta, D, p.width)),
        "d_m": d,
        "w_over_d": p.width / d,
        "static_L_m": float(static_unbonded_length(scene.blade.thickness, D, a.Ea)),
        "El_bow_J_m2": El,
        "Ea_effective_J_m2": Ea_eff,
        "law": law_for_scene(scene),
        "outside_validated_range": outside_validity(scene),
    }
    if Ea_eff > 0:
        out["v2D_bow_m_s"] = float(velocity_2d(Ea_eff, a.z0, f.eta, D, p.width))
        out["v_inf_bow_m_s"] = float(velocity_infinite(Ea_eff, a.z0, f.eta, D))
    else:
        out["v2D_bow_m_s"] = 0.0
        out["v_inf_bow_m_s"] = 0.0
        out["note"] = "bow elastic energy exceeds Ea: the front is expected to stop"
    return out


# -- validated ranges ----------------------------------------------------------------------


#: Relative slack on the ends of a validated range (a bound written as 5e-9 and the same
#: value reached as 1e-8 / 2 are the same point).
_SLACK = 1e-9


@dataclass(frozen=True)
class Validity:
    """Where a closed form holds.

    Attributes
    ----------
    law : str
        The equation (thesis numbering).
    ranges : dict
        Quantity (a key of :func:`law_parameters`, or a name of the law's own arguments)
        → (lo, hi), inclusive. Every quantity the law depends on has one, including the
        model parameters it ignores.
    tolerance_rel : float
        Largest relative error against the reference inside the ranges.
    source : str
        Where the ranges come from (thesis, or our measurement and how).
    """

    law: str
    ranges: dict = field(default_factory=dict)
    tolerance_rel: float = 0.0
    source: str = ""

    def outside(self, values: dict) -> list[str]:
        """One line per quantity of ``values`` outside its range (empty: inside).

        Quantities of ``ranges`` missing from ``values`` are not checked.
        """
        out = []
        for key, (lo, hi) in self.ranges.items():
            if key not in values:
                continue
            v = values[key]
            inside = lo - _SLACK * abs(lo) <= v <= hi + _SLACK * abs(hi)
            if not (isinstance(v, (int, float)) and not math.isnan(v) and inside):
                out.append(f"{key} = {v:.3g} outside [{lo:g}, {hi:g}] ({self.law} validated "
                           "range)")
        return out


_MEASURED_1D = ("measured: bench/law_validity.py sweeps each parameter of thesis_beam_1d "
                "from a decade below to a decade above its thesis value, the others held, "
                "against the 1D travelling wave (Richardson-extrapolated; tb, and D where "
                "there is no travelling wave, against the 1D time stepper); the range is where "
                "the law is within the tolerance")
#: Ranges of the moving-front laws at w = inf (IV.1, IV.2, IV.6's v0), measured against the
#: 1D travelling wave (BENCHMARKS.md, "Where the laws hold"; for D < 1.1 J, where the soft
#: plate's far edge sags onto the substrate and there is no travelling wave, against the 1D
#: time stepper). Outside: z0 = 2.5 nm is 15 % off (β/z0 = 4: the well, not the cut-off,
#: sets the gap at the front; 2.33 mm/s against the law's 0.51 at z0 = 0.1 nm),
#: Ea = 2 mJ/m² 6 %, g = 98.1 m/s² 6 %; at β = 200 nm the 1D time stepper's front stops.
_FRONT_RANGES = {
    "Ea_J_m2": (0.004, 1.0),
    "z0_m": (5e-9, 5e-7),
    "beta_m": (1e-9, 1e-7),
    "beta_over_z0": (0.0, 2.0),
    "eta_Pa_s": (1.85e-6, 1.85e-4),
    "D_J": (0.27, 55.5),
    "tb_m": (1.5e-5, 1.5e-3),
    "weight_Pa": (0.0, 82.9),  # g up to 49 m/s² on the base plate
}
_FRONT = Validity("IV.2", _FRONT_RANGES, 0.05, _MEASURED_1D)

#: Every closed form of this module and where it holds.
VALIDITY: dict[str, Validity] = {
    "velocity_1d": Validity(
        "IV.1", _FRONT_RANGES, 0.05,
        "Rieutord's 1D law; our model's infinitely wide plate runs at √2 v1D (IV.2): the "
        "ranges of velocity_infinite, " + _MEASURED_1D),
    "velocity_infinite": _FRONT,
    "velocity_2d_v0": Validity("IV.6 (v0)", _FRONT_RANGES, 0.05,
                               "v0 = 0.08 … is IV.2 within 0.7 %: " + _MEASURED_1D),
    "velocity_2d": Validity(
        "IV.6", {**_FRONT_RANGES, "w_over_d": (1.0, math.inf)}, 0.05,
        "w/d ≥ 1: the thesis's 2D simulations the law was fitted to (Fig. IV.9/IV.10, "
        "w/d from 1 up); the other ranges are those of IV.2 (" + _MEASURED_1D + ")"),
    "reduction_distance": Validity(
        "IV.9", {**_FRONT_RANGES, "w_over_d": (1.0, math.inf)}, 0.05,
        "a length of the 2D law IV.6: its ranges"),
    "velocity_2d_dimensionless": Validity(
        "IV.10", {**_FRONT_RANGES, "w_over_d": (1.0, math.inf)}, 0.05,
        "IV.6 in w/d: its ranges"),
    "static_unbonded_length": Validity(
        "II.12", {"Ea_J_m2": (0.004, 0.4), "z0_m": (5e-8, 5e-7), "beta_m": (1e-9, 3e-8),
                  "D_J": (0.55, 55.5), "tb_m": (1.5e-5, 4.5e-4), "weight_Pa": (0.0, 166.0),
                  "w_over_d": (1.0, math.inf)},
        0.05,
        "measured: bench/law_validity.py --blade sweeps each parameter of thesis_blade "
        "a decade either side of the thesis value against the 1D blade equilibrium (L of "
        "the fitted cantilever); outside: tb = 1.5 mm is 7 % off (large opening), the 1D "
        "equilibrium does not converge for z0 ≤ 15 nm or β = 100 nm (not validated); w/d: "
        "the 2D equilibrium's centre line is within 1.5 % of the 1D one at w/d = 5.2, "
        "narrower beams as the 2D law"),
    "adhesion_from_static_length": Validity(
        "II.11", {"Ea_J_m2": (0.004, 0.4), "D_J": (0.55, 55.5), "tb_m": (1.5e-5, 4.5e-4)},
        0.05, "the inverse of II.12: its ranges"),
    "bow_elastic_energy": Validity(
        "IV.16", {"b_over_R": (0.0, 4e-3)}, 1e-12,
        "exact for the constant-curvature profile II.17 of a Kirchhoff plate (El = D/2 "
        "u''²), any D; small deflection: b/R up to the thesis's 400 µm on R = 0.1 m"),
    "spacer_profile": Validity(
        "IV.14", {"b_over_Rb": (0.0, 6.7e-3)}, 1e-12,
        "the clamped beam's exact small-deflection shape; b/Rb up to the thesis's "
        "600 µm spacer on Rb = 9 cm (Tab. IV.4)"),
    "spacer_elastic_energy": Validity(
        "IV.15", {"b_over_Rb": (0.0, 6.7e-3)}, 1e-12,
        "exact for the profile IV.14 (El = D/2 u''²); b/Rb as IV.14"),
    "apparent_energy": Validity(
        "§2 (Eac = Ea wc/w)", {"wc_over_w": (0.1, 1.0)}, 0.10,
        "thesis Ch. V (triangles S13, S14): within the 10 % measurement error for a "
        "bonded fraction wc/w from 1 down to 0.1"),
    "particle_defect_radius": Validity(
        "I.2", {"Rd_over_tw": (2.0, math.inf)}, 0.0,
        "thesis: valid for Rd > 2 tw (tolerance not stated)"),
    "kelvin_radius": Validity(
        "V.1", {"rh_percent": (0.0, 100.0)}, 0.0,
        "definition (Kelvin equation), defined for 0 < RH < 100 %"),
}


def law_parameters(scene: Scene) -> dict:
    """The quantities the validated ranges of :data:`VALIDITY` are stated in, for a scene.

    Returns
    -------
    dict
        ``Ea_J_m2``, ``z0_m``, ``beta_m``, ``beta_over_z0``, ``eta_Pa_s``, ``D_J``,
        ``tb_m`` (blade), ``weight_Pa`` (ρ g tw, the plate's weight per area, −G of
        II.4) and ``w_over_d`` (``inf`` for an infinitely wide plate).
    """
    a, p = scene.adhesion, scene.plate
    if p.is_1d:
        w_over_d = math.inf
    else:
        w_over_d = p.width / float(reduction_distance(a.Ea, a.z0, p.D)) if a.Ea > 0 \
            else 0.0
    return {"Ea_J_m2": a.Ea, "z0_m": a.z0, "beta_m": a.beta, "beta_over_z0": a.beta / a.z0,
            "eta_Pa_s": scene.fluid.eta, "D_J": p.D, "tb_m": scene.blade.thickness,
            "weight_Pa": -scene.G, "w_over_d": w_over_d}


def law_for_scene(scene: Scene) -> str:
    """The closed form that answers a scene: II.12 on a blade, IV.2 at w = inf, else IV.6."""
    if scene.scenario == "blade":
        return "static_unbonded_length"
    return "velocity_infinite" if scene.plate.is_1d else "velocity_2d"


def outside_validity(scene: Scene, law: str | None = None) -> list[str]:
    """The validated ranges of ``law`` (default :func:`law_for_scene`) the scene leaves.

    Examples
    --------
    >>> outside_validity(Scene())
    []
    >>> outside_validity(Scene().with_overrides(["adhesion.z0=1e-10"]))[0]
    'z0_m = 1e-10 outside [5e-09, 5e-07] (IV.6 validated range)'
    """
    return VALIDITY[law or law_for_scene(scene)].outside(law_parameters(scene))
