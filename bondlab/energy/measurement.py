"""One DCB measurement (``L`` or the visible ``Lc`` → the energy) and a series over time
(the model: :mod:`bondlab.energy.dcb`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from bondlab._validate import ARGUMENT
from bondlab.energy._checks import checked
from bondlab.energy.beams import adhesion_energy, apparent_energy
from bondlab.energy.materials import Material, crack_length_correction, get_material
from bondlab.energy.profile import DEFAULT_WAVELENGTH, fringe_offset, unbonded_length
from bondlab.errors import InputError

__all__ = ["EnergyResult", "energy_from_fringes", "energy_series", "plot_energy_series"]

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
        raise InputError(ARGUMENT, "L", "exactly one of L and Lc",
                         "both" if L is not None else "neither")
    if kind not in ("Ea", "Ec"):
        raise InputError(ARGUMENT, "kind", "'Ea' (closing) or 'Ec' (opening)", kind)
    m = get_material(material)
    tb = checked(tb, ARGUMENT, "tb")
    tw = checked(tw, ARGUMENT, "tw")
    chi_h = crack_length_correction(m) * tw if correction else 0.0
    if L is not None:
        L = checked(L, ARGUMENT, "L")
        if tb >= L:
            raise InputError(ARGUMENT, "tb", f"a blade thinner than L = {L!r} m", tb)
        Lc_v = math.nan
        a_v = math.nan if a is None else checked(a, ARGUMENT, "a", zero=True)
        b_v = checked(b, ARGUMENT, "b", zero=True)
    else:
        Lc_v = checked(Lc, ARGUMENT, "Lc")
        b_v = checked(b, ARGUMENT, "b", zero=True)
        checked(wavelength, ARGUMENT, "wavelength")
        L, a_v = unbonded_length(Lc_v, tb, b=b_v, a=a, wavelength=wavelength, chi_h=chi_h)
    if math.isnan(a_v):
        a_v = fringe_offset(L, tb, wavelength, chi_h=chi_h)
    energy = adhesion_energy(L, tb, tw, m, correction=correction)
    if wc is None and w is None:
        eac = energy
    elif wc is None or w is None:
        raise InputError(ARGUMENT, "wc", "both the bonded width wc and the beam width w",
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
        Axes to draw into; a new pyplot-free :class:`~matplotlib.figure.Figure` is made when
        omitted (no backend chosen, no pyplot state: show it with ``display(ax.figure)``).
    logx : bool
        Logarithmic time axis.
    label : str, optional
        Legend label.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on (``ax.figure`` is their Figure).

    Examples
    --------
    >>> ax = plot_energy_series(energy_series([1.0, 10.0], [0.07, 0.06], 310e-6))
    >>> ax.lines[0].get_ydata().round(1).tolist()  # mJ/m², L = 70 and 60 mm
    [50.0, 92.6]
    """
    from bondlab._figures import axes_or_new

    for col in ("t_s", "energy_J_m2"):
        if col not in df.columns:
            raise InputError("plot_energy_series", col, "a column of the energy table")
    _, ax = axes_or_new(ax, figsize=(6, 4))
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
