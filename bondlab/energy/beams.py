"""The DCB beam formulas: identical wafers, two different wafers (eq. I.3) and one wafer on a
rigid one (eq. II.11), as one vectorised kernel (:func:`dcb_energy`, shared with the
Monte Carlo of :mod:`bondlab.energy.budget`) and its checked front :func:`adhesion_energy`
(the model and references: :mod:`bondlab.energy.dcb`).
"""

from __future__ import annotations

from bondlab import laws
from bondlab.energy._checks import checked
from bondlab.energy.materials import Material, crack_length_correction, get_material
from bondlab.errors import InputError

__all__ = ["adhesion_energy", "apparent_energy", "dcb_energy"]


def dcb_energy(Ee, tw, tb, L, *, chi=0.0, Ee2=None, tw2=None, rigid: bool = False):
    """DCB energy of one of the three beam models, vectorised (numpy broadcasting).

    * identical wafers (eq. I.3 with ``k1 = k2``; crack length ``L + χ tw``):
      ``E = 3 Ee tw³ tb² / (16 (L + χ tw)⁴)``;
    * two wafers (``Ee2`` or ``tw2`` given, eq. I.3):
      ``E = (3/8) k1 k2 / (k1 + k2) · tb² / L⁴`` with ``k = Ee tw³``;
    * one wafer on a rigid one (``rigid``, eq. II.11): ``E = 9 D tb² / (2 L⁴)``,
      ``D = Ee tw³ / 12``.

    Parameters
    ----------
    Ee, tw : float or ndarray
        Plate modulus (Pa) and thickness (m) of the (first) wafer.
    tb, L : float or ndarray
        Blade thickness and unbonded length (m).
    chi : float or ndarray
        Crack-length offset χ (identical wafers only; 0: none).
    Ee2, tw2 : float or ndarray, optional
        The second wafer, where it differs (each defaults to the first's).
    rigid : bool
        The first wafer on a rigid one.

    Returns
    -------
    float or ndarray
        Energy (J/m²). Nothing is checked: see :func:`adhesion_energy`.

    Examples
    --------
    >>> Ee, tw, tb, L = 160e9 / (1 - 0.29**2), 725e-6, 310e-6, 62.5e-3
    >>> sym, two = dcb_energy(Ee, tw, tb, L), dcb_energy(Ee, tw, tb, L, tw2=tw)
    >>> round(sym * 1e3, 2), bool(abs(two / sym - 1) < 1e-15)
    (78.61, True)
    >>> round(dcb_energy(Ee, tw, tb, L, rigid=True) / sym, 12)  # II.11 over I.3: 2
    2.0
    """
    if rigid:
        D = Ee * tw**3 / 12.0
        return 9.0 * D * tb**2 / (2.0 * L**4)  # eq. II.11
    if Ee2 is not None or tw2 is not None:
        k1 = Ee * tw**3
        k2 = (Ee if Ee2 is None else Ee2) * (tw if tw2 is None else tw2) ** 3
        return 3.0 / 8.0 * k1 * k2 / (k1 + k2) * tb**2 / L**4  # eq. I.3
    return 3.0 * Ee * tw**3 * tb**2 / (16.0 * (L + chi * tw) ** 4)  # I.3, k1 = k2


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
    L = checked(L, "adhesion_energy", "L")
    tb = checked(tb, "adhesion_energy", "tb")
    tw = checked(tw, "adhesion_energy", "tw")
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
        return float(dcb_energy(Ee1, tw, tb, L, rigid=True))  # eq. II.11
    if two:
        t2 = tw if tw2 is None else checked(tw2, "adhesion_energy", "tw2")
        m2 = m1 if material2 is None else get_material(material2)
        return float(dcb_energy(Ee1, tw, tb, L, Ee2=m2.plate_modulus, tw2=t2))  # eq. I.3
    chi = crack_length_correction(m1) if correction else 0.0
    return float(dcb_energy(Ee1, tw, tb, L, chi=chi))  # identical wafers (I.3, k1 = k2)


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
    Ea = checked(Ea, "apparent_energy", "Ea", "J/m²", zero=True)
    w = checked(w, "apparent_energy", "w")
    wc = checked(wc, "apparent_energy", "wc")
    if wc > w:
        raise InputError("apparent_energy", "wc", f"a bonded width ≤ w = {w!r} m", wc)
    return float(laws.apparent_energy(Ea, wc, w))  # the checked front of the closed form
