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
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from bondlab import laws
from bondlab.errors import InputError

__all__ = [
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
    "energy_from_fringes",
    "energy_series",
    "fringe_offset",
    "get_material",
    "opening_profile",
    "orthotropic_constants",
    "plot_energy_series",
    "unbonded_length",
]

#: Cubic elastic constants of silicon (Pa), as given in docs/physics.md §2.
SI_C11 = 165.7e9
SI_C12 = 63.9e9
SI_C44 = 79.6e9

#: Default IR wavelength of the interferometric camera (m).
DEFAULT_WAVELENGTH = 1.1e-6


# ---------------------------------------------------------------------------------------
# Materials
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Material:
    """Elastic constants of a wafer as seen by a DCB beam.

    Parameters
    ----------
    name : str
        Label.
    E : float
        Young's modulus along the beam, E11 (Pa).
    nu : float
        In-plane Poisson ratio ν12 (beam direction / in-plane transverse direction).
    E_thickness : float, optional
        Through-thickness modulus E33 (Pa), used by the crack-length correction.
        Defaults to ``E`` (isotropic).
    G13 : float, optional
        Transverse shear modulus in the beam/thickness plane (Pa). Defaults to the
        isotropic ``E / (2 (1 + ν))``.

    Examples
    --------
    >>> m = Material("glass", E=70e9, nu=0.22)
    >>> round(m.plate_modulus / 1e9, 2)
    73.56
    """

    name: str
    E: float
    nu: float
    E_thickness: float | None = None
    G13: float | None = None

    def __post_init__(self):
        for field, value in (("E", self.E), ("E_thickness", self.E_thickness),
                             ("G13", self.G13)):
            if value is not None and not (math.isfinite(value) and value > 0):
                raise InputError(f"material {self.name!r}", field, "a positive modulus in Pa",
                                 value)
        if not (math.isfinite(self.nu) and -1.0 < self.nu < 0.5):
            raise InputError(f"material {self.name!r}", "nu", "a Poisson ratio in (-1, 0.5)",
                             self.nu)
        if self.E_thickness is None:
            object.__setattr__(self, "E_thickness", float(self.E))
        if self.G13 is None:
            object.__setattr__(self, "G13", float(self.E) / (2.0 * (1.0 + self.nu)))

    @property
    def plate_modulus(self) -> float:
        """Plate modulus along the beam, ``Ee = E / (1 − ν²)`` (Pa)."""
        return self.E / (1.0 - self.nu**2)


@dataclass(frozen=True)
class OrthotropicConstants:
    """Engineering constants of a rotated cubic crystal (Pa, dimensionless ratios).

    Axis 1 is the beam direction, 2 the in-plane transverse direction, 3 the wafer normal.
    """

    E11: float
    E22: float
    E33: float
    nu12: float
    nu13: float
    nu23: float
    G12: float
    G13: float
    G23: float


def _cubic_compliance(C11: float, C12: float, C44: float) -> np.ndarray:
    """Fourth-order compliance tensor S_ijkl of a cubic crystal in its cube axes."""
    det = (C11 - C12) * (C11 + 2.0 * C12)
    S11 = (C11 + C12) / det
    S12 = -C12 / det
    S44 = 1.0 / C44
    S = np.zeros((3, 3, 3, 3))
    for i in range(3):
        for j in range(3):
            S[i, i, j, j] = S11 if i == j else S12
            if i != j:
                # tensor shear compliance: S_ijij = S_ijji = S44 / 4 (Voigt factor)
                S[i, j, i, j] = S[i, j, j, i] = S44 / 4.0
    return S


def orthotropic_constants(
    C11: float = SI_C11,
    C12: float = SI_C12,
    C44: float = SI_C44,
    *,
    beam: Sequence[float] = (1.0, 1.0, 0.0),
    normal: Sequence[float] = (0.0, 0.0, 1.0),
) -> OrthotropicConstants:
    """Engineering constants along a beam cut from a cubic crystal.

    The compliance tensor of the cubic crystal is rotated into the frame
    (1 = ``beam``, 2 = ``normal × beam``, 3 = ``normal``) and the engineering constants are
    read off its diagonal terms: ``E_ii = 1/S'_iiii``, ``ν_ij = −S'_iijj / S'_iiii``,
    ``G_ij = 1/(4 S'_ijij)``.

    Parameters
    ----------
    C11, C12, C44 : float
        Cubic stiffness constants (Pa). Defaults: silicon, 165.7/63.9/79.6 GPa.
    beam : sequence of 3 floats
        Beam direction in crystal axes (default <110>).
    normal : sequence of 3 floats
        Wafer normal in crystal axes (default [001], a (100) wafer). Must be perpendicular
        to ``beam``.

    Returns
    -------
    OrthotropicConstants

    References
    ----------
    .. [1] J. J. Wortman, R. A. Evans, *J. Appl. Phys.* 36, 153 (1965).
    .. [2] M. A. Hopcroft, W. D. Nix, T. W. Kenny, *J. Microelectromech. Syst.* 19, 229
       (2010).

    Examples
    --------
    >>> c = orthotropic_constants()
    >>> round(c.E11 / 1e9, 1), round(c.nu12, 3), round(c.E33 / 1e9, 1), round(c.G13 / 1e9, 1)
    (169.1, 0.062, 130.1, 79.6)
    """
    for name, value in (("C11", C11), ("C12", C12), ("C44", C44)):
        if not (math.isfinite(value) and value > 0):
            raise InputError("orthotropic_constants", name, "a positive stiffness in Pa", value)
    if not C11 > C12:
        raise InputError("orthotropic_constants", "C11", "C11 > C12 (stable cubic crystal)",
                         (C11, C12))
    e1 = np.asarray(beam, dtype=float)
    e3 = np.asarray(normal, dtype=float)
    if e1.shape != (3,) or e3.shape != (3,) or not np.linalg.norm(e1) > 0 \
            or not np.linalg.norm(e3) > 0:
        raise InputError("orthotropic_constants", "beam/normal", "two non-zero 3-vectors",
                         (tuple(beam), tuple(normal)))
    e1 = e1 / np.linalg.norm(e1)
    e3 = e3 / np.linalg.norm(e3)
    if abs(float(e1 @ e3)) > 1e-9:
        raise InputError("orthotropic_constants", "beam", "a direction perpendicular to normal",
                         tuple(beam))
    e2 = np.cross(e3, e1)
    R = np.stack([e1, e2, e3])  # rows: new axes in crystal coordinates
    S = np.einsum("ai,bj,ck,dl,ijkl->abcd", R, R, R, R, _cubic_compliance(C11, C12, C44))

    def E(i):
        return 1.0 / S[i, i, i, i]

    def nu(i, j):
        return -S[i, i, j, j] / S[i, i, i, i]

    def G(i, j):
        return 1.0 / (4.0 * S[i, j, i, j])

    return OrthotropicConstants(
        E11=float(E(0)), E22=float(E(1)), E33=float(E(2)),
        nu12=float(nu(0, 1)), nu13=float(nu(0, 2)), nu23=float(nu(1, 2)),
        G12=float(G(0, 1)), G13=float(G(0, 2)), G23=float(G(1, 2)),
    )


def _si100_110() -> Material:
    c = orthotropic_constants()
    return Material("si100-110", E=c.E11, nu=c.nu12, E_thickness=c.E33, G13=c.G13)


#: Built-in materials: ``thesis`` (E 160 GPa, ν 0.29, isotropic, the thesis's simulations),
#: ``si100-110`` (orthotropic Si, beam along <110> of a (100) wafer, from C11/C12/C44) and
#: ``si-iso130`` (the common isotropic shortcut 130 GPa / 0.28, for comparison).
MATERIALS: dict[str, Material] = {
    "thesis": Material("thesis", E=160e9, nu=0.29),
    "si100-110": _si100_110(),
    "si-iso130": Material("si-iso130", E=130e9, nu=0.28),
}


def get_material(material: str | Material, source: str = "--material") -> Material:
    """Return a :class:`Material`, looking names up in :data:`MATERIALS`.

    Parameters
    ----------
    material : str or Material
        A name from :data:`MATERIALS` or a :class:`Material` instance.
    source : str
        Option or file name reported in an :class:`InputError`.

    Returns
    -------
    Material

    Examples
    --------
    >>> get_material("thesis").E
    160000000000.0
    """
    if isinstance(material, Material):
        return material
    try:
        return MATERIALS[str(material)]
    except KeyError:
        raise InputError(source, "material", f"one of {sorted(MATERIALS)} or a Material",
                         material) from None


def crack_length_correction(material: str | Material) -> float:
    """Dimensionless orthotropic crack-length offset χ (Williams/Hashemi form).

    ``χ = sqrt(E11/(11 G13) · (3 − 2 (Γ/(1+Γ))²))``, ``Γ = 1.18 sqrt(E11 E22)/G13``, with
    ``E11`` the modulus along the beam and ``E22`` the through-thickness modulus. The crack
    length used in the energy is then ``L + χ tw``. This is the public Williams/Hashemi
    form, implemented in place of the El-Zein & Reifsnider text cited by the thesis (not
    available to us).

    Parameters
    ----------
    material : str or Material

    Returns
    -------
    float
        χ.

    References
    ----------
    .. [1] J. G. Williams, *Compos. Sci. Technol.* 35, 367 (1989).
    .. [2] S. Hashemi, A. J. Kinloch, J. G. Williams, *Proc. R. Soc. Lond. A* 347, 173
       (1989).

    Examples
    --------
    >>> round(crack_length_correction("si100-110"), 3)
    0.63
    """
    m = get_material(material)
    gamma = 1.18 * math.sqrt(m.E * m.E_thickness) / m.G13
    return math.sqrt(m.E / (11.0 * m.G13) * (3.0 - 2.0 * (gamma / (1.0 + gamma)) ** 2))


# ---------------------------------------------------------------------------------------
# Validation helpers
# ---------------------------------------------------------------------------------------


def _positive(value, source: str, field: str, unit: str = "m") -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(source, field, f"a positive number in {unit}", value) from None
    if not (math.isfinite(x) and x > 0):
        raise InputError(source, field, f"a positive number in {unit}", value)
    return x


def _nonnegative(value, source: str, field: str, unit: str = "m") -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(source, field, f"a non-negative number in {unit}", value) from None
    if not (math.isfinite(x) and x >= 0):
        raise InputError(source, field, f"a non-negative number in {unit}", value)
    return x


# ---------------------------------------------------------------------------------------
# Energies
# ---------------------------------------------------------------------------------------


def adhesion_energy(
    L: float,
    tb: float,
    tw: float = 725e-6,
    material: str | Material = "thesis",
    *,
    tw2: float | None = None,
    material2: str | Material | None = None,
    rigid: bool = False,
    correction: bool = False,
) -> float:
    """Adhesion (bonding) energy of a DCB blade test.

    Parameters
    ----------
    L : float
        Unbonded length from the blade's load point to the contact point (m).
    tb : float
        Blade thickness (m); must be smaller than ``L``.
    tw : float
        Thickness of (each) wafer (m).
    material : str or Material
        Material of the wafer(s); ``Ee = E/(1 − ν²)`` is used.
    tw2, material2 : optional
        Second wafer, when different from the first: two-wafer formula (eq. I.3).
    rigid : bool
        One wafer on a rigid one (eq. II.11): ``Ea = 9 D tb² / (2 L⁴)``, ``D = Ee tw³/12``.
    correction : bool
        Apply the orthotropic crack-length correction ``L → L + χ tw`` (Williams/Hashemi
        form, see :func:`crack_length_correction`). Implemented for identical wafers only.

    Returns
    -------
    float
        Energy in J/m² (the thesis's E, i.e. 2γ for a symmetric pair).

    References
    ----------
    .. [1] D. Radisson, thesis (2014), eqs. I.3 and II.11.
    .. [2] W. P. Maszara et al., *J. Appl. Phys.* 64, 4943 (1988).

    Examples
    --------
    >>> round(adhesion_energy(62.5e-3, 310e-6, 725e-6, "thesis") * 1e3, 2)
    78.61
    """
    L = _positive(L, "adhesion_energy", "L")
    tb = _positive(tb, "adhesion_energy", "tb")
    tw = _positive(tw, "adhesion_energy", "tw")
    if tb >= L:
        raise InputError("adhesion_energy", "tb", f"a blade thinner than L = {L!r} m", tb)
    m1 = get_material(material)
    two = tw2 is not None or material2 is not None
    if rigid and two:
        raise InputError("adhesion_energy", "rigid", "either rigid=True or a second wafer",
                         "both")
    if correction and (rigid or two):
        raise InputError("adhesion_energy", "correction",
                         "identical wafers (the correction is implemented for the symmetric "
                         "pair only)", "rigid or two wafers")
    Ee1 = m1.plate_modulus
    if rigid:
        D = Ee1 * tw**3 / 12.0
        return 9.0 * D * tb**2 / (2.0 * L**4)  # eq. II.11
    if two:
        t2 = tw if tw2 is None else _positive(tw2, "adhesion_energy", "tw2")
        m2 = m1 if material2 is None else get_material(material2)
        k1 = Ee1 * tw**3
        k2 = m2.plate_modulus * t2**3
        return 3.0 / 8.0 * k1 * k2 / (k1 + k2) * tb**2 / L**4  # eq. I.3
    Leff = L + crack_length_correction(m1) * tw if correction else L
    return 3.0 * Ee1 * tw**3 * tb**2 / (16.0 * Leff**4)  # identical wafers (I.3, k1 = k2)


def apparent_energy(Ea: float, wc: float, w: float) -> float:
    """Apparent energy of a beam with cavities, ``Eac = Ea · wc / w``.

    Parameters
    ----------
    Ea : float
        Adhesion energy of the bonded material (J/m²).
    wc : float
        Bonded width at the front (m).
    w : float
        Beam width (m); ``0 < wc ≤ w``.

    Returns
    -------
    float
        Eac (J/m²).

    Examples
    --------
    >>> apparent_energy(0.1, 0.01, 0.02)
    0.05
    """
    Ea = _nonnegative(Ea, "apparent_energy", "Ea", "J/m²")
    w = _positive(w, "apparent_energy", "w")
    wc = _positive(wc, "apparent_energy", "wc")
    if wc > w:
        raise InputError("apparent_energy", "wc", f"a bonded width ≤ w = {w!r} m", wc)
    return float(laws.apparent_energy(Ea, wc, w))  # the checked front of the closed form


# ---------------------------------------------------------------------------------------
# Opening profile and fringe offset a
# ---------------------------------------------------------------------------------------


def opening_profile(s, L: float, tb: float, *, chi_h: float = 0.0) -> np.ndarray:
    """Gap between the wafers at distance ``s`` behind the contact point.

    Two Timoshenko/Euler arms clamped at the contact point and opened by ``tb`` at ``L``
    (eq. II.9): ``g(s) = (tb/2) (3 (s/L)² − (s/L)³)`` for ``0 ≤ s ≤ L``, 0 for ``s < 0``
    (bonded) and ``tb`` beyond ``L`` (blade). With the crack-length correction the arms are
    clamped ``chi_h`` inside the bonded area: the cubic is evaluated with ``s + chi_h`` over
    ``L + chi_h``, and the gap then jumps at ``s = 0`` to a small positive value (the root
    rotation of the arms).

    Parameters
    ----------
    s : array_like
        Distance behind the contact point, towards the blade (m).
    L : float
        Unbonded length (m).
    tb : float
        Blade thickness (m).
    chi_h : float
        Crack-length offset ``χ tw`` (m); 0 for the plain clamped profile.

    Returns
    -------
    ndarray
        Gap (m), same shape as ``s``.

    Examples
    --------
    >>> float(opening_profile(0.05, 0.05, 300e-6))
    0.0003
    """
    L = _positive(L, "opening_profile", "L")
    tb = _positive(tb, "opening_profile", "tb")
    chi_h = _nonnegative(chi_h, "opening_profile", "chi_h")
    s = np.asarray(s, dtype=float)
    u = np.clip((s + chi_h) / (L + chi_h), 0.0, 1.0)
    g = 0.5 * tb * (3.0 * u**2 - u**3)  # eq. II.9 (symmetric pair)
    return np.where(s < 0.0, 0.0, g)


def _cubic_fraction(q: float) -> float:
    """Root u in (0, 1] of ``3u² − u³ = q`` (0 < q ≤ 2), from numpy's companion matrix."""
    roots = np.roots([-1.0, 3.0, 0.0, -q])
    real = roots[np.abs(roots.imag) <= 1e-9 * max(1.0, float(np.abs(roots).max()))].real
    inside = real[(real > 0.0) & (real <= 1.0 + 1e-12)]
    u = float(inside.min())
    # one Newton polish step on the exact cubic (companion roots are ~1e-15 relative)
    f = 3.0 * u**2 - u**3 - q
    df = 6.0 * u - 3.0 * u**2
    if df > 0.0:
        u -= f / df
    return min(u, 1.0)


def fringe_offset(
    L: float,
    tb: float,
    wavelength: float = DEFAULT_WAVELENGTH,
    *,
    order: int = 0,
    chi_h: float = 0.0,
) -> float:
    """Distance ``a`` from the contact point to dark fringe ``order`` (default: the first).

    Dark fringe ``k`` sits where the gap is ``(2k + 1) λ/4``. On the opening profile of
    :func:`opening_profile` the cubic ``(tb/2)(3u² − u³) = (2k+1) λ/4`` (``u = s/L``) is
    solved exactly (numpy roots + one Newton step); for small λ/tb, ``a ≈ L sqrt(λ/(6 tb))``.
    With ``chi_h > 0`` (crack-length correction) the cubic is solved on the effective length
    ``L + chi_h`` and ``a = s − chi_h``, clipped at 0 when the root rotation alone already
    opens the gap beyond the fringe.

    Parameters
    ----------
    L : float
        Unbonded length (m).
    tb : float
        Blade thickness (m).
    wavelength : float
        IR wavelength λ (m).
    order : int
        Fringe order k ≥ 0.
    chi_h : float
        Crack-length offset χ tw (m).

    Returns
    -------
    float
        a (m).

    References
    ----------
    .. [1] D. Radisson, thesis (2014), eq. II.9 and section III.3.

    Examples
    --------
    >>> round(fringe_offset(62.5e-3, 310e-6, 1.1e-6) * 1e3, 3)
    1.526
    """
    L = _positive(L, "fringe_offset", "L")
    tb = _positive(tb, "fringe_offset", "tb")
    wavelength = _positive(wavelength, "fringe_offset", "wavelength")
    chi_h = _nonnegative(chi_h, "fringe_offset", "chi_h")
    if tb >= L:
        raise InputError("fringe_offset", "tb", f"a blade thinner than L = {L!r} m", tb)
    if int(order) != order or order < 0:
        raise InputError("fringe_offset", "order", "an integer ≥ 0", order)
    gap = (2 * int(order) + 1) * wavelength / 4.0
    if gap >= tb:
        raise InputError("fringe_offset", "wavelength",
                         f"a fringe gap (2k+1)·λ/4 below the blade thickness {tb!r} m", gap)
    Le = L + chi_h
    s = Le * _cubic_fraction(2.0 * gap / tb)
    return max(s - chi_h, 0.0)


def unbonded_length(
    Lc: float,
    tb: float,
    *,
    b: float = 1e-3,
    a: float | None = None,
    wavelength: float = DEFAULT_WAVELENGTH,
    chi_h: float = 0.0,
) -> tuple[float, float]:
    """Unbonded length ``L = Lc + a + b`` with ``a`` solved self-consistently.

    ``a`` depends on ``L`` through the opening profile (:func:`fringe_offset`); the scalar
    equation ``L − Lc − b − a(L) = 0`` is monotone (``da/dL ≈ sqrt(λ/(6 tb)) ≪ 1``) and is
    solved with Brent's method.

    Parameters
    ----------
    Lc : float
        Visible blade edge to first dark fringe (m).
    tb : float
        Blade thickness (m).
    b : float
        Bevelled blade edge length (m).
    a : float, optional
        Fringe offset (m); computed from the profile when omitted.
    wavelength : float
        IR wavelength (m).
    chi_h : float
        Crack-length offset used for the profile (m).

    Returns
    -------
    L, a : float
        Unbonded length and fringe offset (m).

    Examples
    --------
    >>> L, a = unbonded_length(60e-3, 310e-6, b=1e-3)
    >>> round(L * 1e3, 3), round(a * 1e3, 3)
    (62.527, 1.527)
    """
    Lc = _positive(Lc, "unbonded_length", "Lc")
    tb = _positive(tb, "unbonded_length", "tb")
    b = _nonnegative(b, "unbonded_length", "b")
    wavelength = _positive(wavelength, "unbonded_length", "wavelength")
    if a is not None:
        a = _nonnegative(a, "unbonded_length", "a")
        return Lc + a + b, a
    lo = Lc + b
    if tb >= lo:
        raise InputError("unbonded_length", "tb", f"a blade thinner than Lc + b = {lo!r} m", tb)
    fringe_offset(lo, tb, wavelength, chi_h=chi_h)  # validates λ against tb

    def residual(L):
        return L - lo - fringe_offset(L, tb, wavelength, chi_h=chi_h)

    hi = 2.0 * lo + 2.0 * chi_h
    L = brentq(residual, lo, hi, xtol=1e-15, rtol=1e-14, maxiter=200)
    return float(L), float(L - lo)


# ---------------------------------------------------------------------------------------
# One measurement, and a series
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class EnergyResult:
    """One DCB energy measurement.

    Attributes
    ----------
    energy : float
        Energy (J/m²); ``kind`` says which one.
    kind : str
        ``"Ea"`` (closing: the front came to rest after the blade was pulled back / bonding)
        or ``"Ec"`` (opening: blade pushed in). The formula is the same.
    L, Lc, a, b : float
        Unbonded length and its parts (m); ``Lc`` is NaN when ``L`` was given directly.
    tb, tw : float
        Blade and wafer thickness (m).
    material : Material
    correction : bool
        Whether the crack-length correction was applied.
    energy_apparent : float
        ``Eac = E · wc / w`` (equal to ``energy`` without cavities).
    """

    energy: float
    kind: str
    L: float
    Lc: float
    a: float
    b: float
    tb: float
    tw: float
    material: Material
    correction: bool
    energy_apparent: float

    def as_dict(self) -> dict:
        """Unit-suffixed plain dict (for JSON / tables)."""
        return {
            "kind": self.kind,
            "energy_J_m2": self.energy,
            "energy_apparent_J_m2": self.energy_apparent,
            "L_m": self.L,
            "Lc_m": None if math.isnan(self.Lc) else self.Lc,
            "a_m": self.a,
            "b_m": self.b,
            "tb_m": self.tb,
            "tw_m": self.tw,
            "material": self.material.name,
            "correction": self.correction,
        }


def energy_from_fringes(
    tb: float,
    *,
    L: float | None = None,
    Lc: float | None = None,
    a: float | None = None,
    b: float = 1e-3,
    tw: float = 725e-6,
    material: str | Material = "thesis",
    wavelength: float = DEFAULT_WAVELENGTH,
    correction: bool = False,
    kind: str = "Ea",
    wc: float | None = None,
    w: float | None = None,
) -> EnergyResult:
    """Energy of one blade test from ``L`` or from the visible ``Lc``.

    Give exactly one of ``L`` and ``Lc``. From ``Lc``, ``L = Lc + a + b`` with ``a`` from
    the opening profile solved self-consistently (:func:`unbonded_length`) unless given;
    with ``correction`` the profile is that of arms clamped ``χ tw`` inside the bonded area,
    consistently with the energy.

    A consequence worth knowing: with ``a`` from the profile, the corrected effective length
    ``L + χ tw = Lc + b + s(L + χ tw)`` obeys the same equation as the uncorrected ``L``, so
    the correction cancels *exactly* in the energy; it changes the energy only when ``a`` (or
    ``L``) is measured independently of the profile (``a=`` or ``L=`` given).

    Parameters
    ----------
    tb : float
        Blade thickness (m).
    L, Lc : float, optional
        Unbonded length, or visible blade edge → first fringe (m).
    a, b : float, optional
        Fringe offset and bevel length (m).
    tw : float
        Wafer thickness (m).
    material : str or Material
    wavelength : float
        IR wavelength (m).
    correction : bool
        Orthotropic crack-length correction (Williams/Hashemi form).
    kind : {"Ea", "Ec"}
        Label: closing (Ea) or opening (Ec) measurement.
    wc, w : float, optional
        Bonded width at the front and beam width, for ``Eac = E wc / w``.

    Returns
    -------
    EnergyResult

    Examples
    --------
    >>> r = energy_from_fringes(310e-6, Lc=60e-3, b=1e-3)
    >>> round(r.L * 1e3, 2), round(r.energy * 1e3, 2)
    (62.53, 78.48)
    """
    if (L is None) == (Lc is None):
        raise InputError("--L/--Lc", "L", "exactly one of L and Lc",
                         "both" if L is not None else "neither")
    if kind not in ("Ea", "Ec"):
        raise InputError("--kind", "kind", "'Ea' (closing) or 'Ec' (opening)", kind)
    m = get_material(material)
    tb = _positive(tb, "--tb", "tb")
    tw = _positive(tw, "--tw", "tw")
    chi_h = crack_length_correction(m) * tw if correction else 0.0
    if L is not None:
        L = _positive(L, "--L", "L")
        if tb >= L:
            raise InputError("--tb", "tb", f"a blade thinner than L = {L!r} m", tb)
        Lc_v = math.nan
        a_v = math.nan if a is None else _nonnegative(a, "--a", "a")
        b_v = _nonnegative(b, "--b", "b")
    else:
        Lc_v = _positive(Lc, "--Lc", "Lc")
        b_v = _nonnegative(b, "--b", "b")
        _positive(wavelength, "--wavelength", "wavelength")
        L, a_v = unbonded_length(Lc_v, tb, b=b_v, a=a, wavelength=wavelength, chi_h=chi_h)
    if math.isnan(a_v):
        a_v = fringe_offset(L, tb, wavelength, chi_h=chi_h)
    energy = adhesion_energy(L, tb, tw, m, correction=correction)
    if wc is None and w is None:
        eac = energy
    elif wc is None or w is None:
        raise InputError("--wc/--w", "wc", "both the bonded width wc and the beam width w",
                         (wc, w))
    else:
        eac = apparent_energy(energy, wc, w)
    return EnergyResult(energy=energy, kind=kind, L=float(L), Lc=Lc_v, a=float(a_v), b=b_v,
                        tb=tb, tw=tw, material=m, correction=bool(correction),
                        energy_apparent=eac)


def energy_series(
    t,
    L,
    tb: float,
    *,
    tw: float = 725e-6,
    material: str | Material = "thesis",
    correction: bool = False,
    kind: str = "Ea",
) -> pd.DataFrame:
    """Energy vs time for a long-time run (``L(t) → Ea(t)``).

    Parameters
    ----------
    t : array_like
        Times since bonding (s), strictly increasing.
    L : array_like
        Unbonded length at each time (m).
    tb, tw, material, correction, kind
        As in :func:`energy_from_fringes`.

    Returns
    -------
    pandas.DataFrame
        Columns ``t_s``, ``L_m``, ``energy_J_m2``, ``kind``.

    Examples
    --------
    >>> df = energy_series([10.0, 100.0], [0.07, 0.06], 310e-6)
    >>> list(df.columns)
    ['t_s', 'L_m', 'energy_J_m2', 'kind']
    """
    t = np.asarray(t, dtype=float).ravel()
    L = np.asarray(L, dtype=float).ravel()
    if t.size == 0 or t.shape != L.shape:
        raise InputError("energy_series", "t/L", "two non-empty arrays of the same length",
                         (t.size, L.size))
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise InputError("energy_series", "t", "finite, strictly increasing times in s")
    energies = [adhesion_energy(Li, tb, tw, material, correction=correction) for Li in L]
    return pd.DataFrame({"t_s": t, "L_m": L, "energy_J_m2": np.asarray(energies),
                         "kind": kind})


def plot_energy_series(df: pd.DataFrame, ax=None, *, logx: bool = True, label: str | None = None):
    """Plot ``energy_J_m2`` vs ``t_s`` (log time by default: the S-curve of Ea(t)).

    Parameters
    ----------
    df : pandas.DataFrame
        Output of :func:`energy_series` (columns ``t_s``, ``energy_J_m2``).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure is made when omitted.
    logx : bool
        Logarithmic time axis.
    label : str, optional
        Legend label.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> ax = plot_energy_series(energy_series([1.0, 10.0], [0.07, 0.06], 310e-6))
    """
    import matplotlib.pyplot as plt

    for col in ("t_s", "energy_J_m2"):
        if col not in df.columns:
            raise InputError("plot_energy_series", col, "a column of the energy table")
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    kind = str(df["kind"].iloc[0]) if "kind" in df.columns and len(df) else "E"
    ax.plot(df["t_s"], df["energy_J_m2"] * 1e3, "o-", label=label)
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel("time since bonding (s)")
    ax.set_ylabel(f"{kind} (mJ/m²)")
    ax.grid(True, which="both", alpha=0.3)
    if label is not None:
        ax.legend()
    return ax
