"""Adhesion energy from the blade (double-cantilever-beam, Maszara) test.

A blade of thickness ``tb`` is inserted between two bonded wafers; the bonding front stops
at an unbonded length ``L`` from the blade. The camera sees ``Lc`` (visible blade edge to
first dark interference fringe); ``b`` (bevelled blade edge, from microscopy) and ``a``
(first fringe to the true contact point, from the opening profile) complete it:
``L = Lc + a + b`` (thesis section III.3).

Everything inside is SI (m, Pa, J/m²). Names that leave the module through the CLI carry
their unit (``L_m``, ``energy_J_m2``).

Beam models
-----------
* identical wafers: ``E = 3 Ee tw³ tb² / (16 L⁴)``;
* two different wafers (eq. I.3):
  ``E = (3/8) Ee1 tw1³ Ee2 tw2³ / (Ee1 tw1³ + Ee2 tw2³) · tb² / L⁴``;
* one wafer on a rigid one (eq. II.11): ``Ea = 9 D tb² / (2 L⁴)``, ``D = Ee tw³ / 12``.

``Ee`` is the plate modulus along the beam, ``E/(1 − ν²)`` with ``ν`` the in-plane Poisson
ratio (exact for an isotropic plate and for a (100) wafer bent along <110>, where the
in-plane transverse modulus equals the longitudinal one).

Anisotropic crack-length correction
-----------------------------------
The thesis cites El-Zein & Reifsnider (1988) as used by Fournel et al. (2012); that text was
not available. **The form implemented here is the public Williams/Hashemi orthotropic DCB
correction** (Hashemi, Kinloch & Williams 1989; ISO 15024)::

    G = 3 E11 h³ δ² / (16 (a + χ h)⁴)
    χ = sqrt( E11 / (11 G13) · (3 − 2 (Γ / (1 + Γ))²) ),   Γ = 1.18 sqrt(E11 E22) / G13

with ``h`` one arm's thickness (``tw``), ``δ`` the total opening (``tb``), ``a`` the crack
length (``L``), ``E11`` the modulus along the beam and ``E22`` the through-thickness modulus
(this is the reading that gives χ ≈ 0.63 for <110> beams of a (100) wafer; using the
in-plane transverse modulus instead would give 0.62). In the energy the plate modulus
``Ee`` replaces ``E11`` so that switching the correction off recovers the thesis formula.
The correction is checked against an independent Timoshenko-beam-on-Winkler-foundation
solution in ``tests/energy/test_dcb.py``.

References
----------
.. [1] D. Radisson, *Direct bonding of patterned surfaces*, PhD thesis, Université de
   Grenoble, 2014, eqs. I.3, II.9, II.11, II.12 and section III.3.
.. [2] W. P. Maszara, G. Goetz, A. Caviglia, J. B. McKitterick, *J. Appl. Phys.* 64, 4943
   (1988).
.. [3] S. Hashemi, A. J. Kinloch, J. G. Williams, *Proc. R. Soc. Lond. A* 347, 173 (1989);
   J. G. Williams, *Compos. Sci. Technol.* 35, 367 (1989).
.. [4] F. Fournel, L. Continni, C. Morales, et al., *J. Appl. Phys.* 111, 104907 (2012).
.. [5] J. J. Wortman, R. A. Evans, *J. Appl. Phys.* 36, 153 (1965) (Si elastic constants).

The code, by concern (every public name is importable from here too):
:mod:`bondlab.energy.materials` (materials, orthotropic Si, χ), :mod:`bondlab.energy.beams`
(the three beam formulas, one vectorised kernel), :mod:`bondlab.energy.profile` (opening
profile, fringe offset ``a``, ``L = Lc + a + b``) and :mod:`bondlab.energy.measurement`
(one measurement, a series).
"""

from bondlab.energy.beams import adhesion_energy, apparent_energy, dcb_energy
from bondlab.energy.materials import (
    MATERIALS,
    SI_C11,
    SI_C12,
    SI_C44,
    Material,
    OrthotropicConstants,
    crack_length_correction,
    get_material,
    orthotropic_constants,
)
from bondlab.energy.measurement import (
    EnergyResult,
    energy_from_fringes,
    energy_series,
    plot_energy_series,
)
from bondlab.energy.profile import (  # _cubic_fraction: bondlab/vision/unbonded.py's import
    DEFAULT_WAVELENGTH,
    _cubic_fraction,  # noqa: F401
    fringe_offset,
    opening_profile,
    unbonded_length,
)

__all__ = [
    "DEFAULT_WAVELENGTH",
    "MATERIALS",
    "SI_C11",
    "SI_C12",
    "SI_C44",
    "EnergyResult",
    "Material",
    "OrthotropicConstants",
    "adhesion_energy",
    "apparent_energy",
    "crack_length_correction",
    "dcb_energy",
    "energy_from_fringes",
    "energy_series",
    "fringe_offset",
    "get_material",
    "opening_profile",
    "orthotropic_constants",
    "plot_energy_series",
    "unbonded_length",
]

