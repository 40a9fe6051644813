"""Wafer materials for the DCB beam: the plate modulus, orthotropic silicon from its cubic
constants, the built-in :data:`MATERIALS`, and the Williams/Hashemi crack-length offset χ
(the model and references: :mod:`bondlab.energy.dcb`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np

from bondlab._validate import ARGUMENT, finite_number
from bondlab.errors import InputError

__all__ = ["MATERIALS", "SI_C11", "SI_C12", "SI_C44", "Material", "OrthotropicConstants",
           "crack_length_correction", "get_material", "orthotropic_constants"]

#: Cubic elastic constants of silicon (Pa), as given in docs/physics.md §2.
SI_C11 = 165.7e9
SI_C12 = 63.9e9
SI_C44 = 79.6e9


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
            if value is not None:
                finite_number(value, f"material {self.name!r}", field, positive=True,
                              expected="a positive modulus in Pa")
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
        finite_number(value, "orthotropic_constants", name, positive=True,
                      expected="a positive stiffness in Pa")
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


def get_material(material: str | Material, source: str = ARGUMENT) -> Material:
    """Return a :class:`Material`, looking names up in :data:`MATERIALS`.

    Parameters
    ----------
    material : str or Material
        A name from :data:`MATERIALS` or a :class:`Material` instance.
    source : str
        Where the name came from, for an :class:`InputError` (default: a keyword argument,
        :data:`bondlab._validate.ARGUMENT`; the CLI reports its ``--material``).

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
    E33, G13 = cast(float, m.E_thickness), cast(float, m.G13)  # set by __post_init__
    gamma = 1.18 * math.sqrt(m.E * E33) / G13
    return math.sqrt(m.E / (11.0 * G13) * (3.0 - 2.0 * (gamma / (1.0 + gamma)) ** 2))
