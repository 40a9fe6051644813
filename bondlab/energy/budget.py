"""Error budget of a DCB (blade) adhesion energy.

Three ways to propagate the input uncertainties into ``E = 3 Ee tw³ tb² / (16 L⁴)``
(``L = Lc + a + b``; with the crack-length correction ``L → L + χ tw``):

* ``"linear"`` — the thesis's linear worst case (section III.3.2):
  ``ΔE/E = ΔEe/Ee + 3 Δtw/tw + 2 Δtb/tb + 4 ΔL/L`` with ``ΔL = ΔLc + Δa + Δb``.
  The uncertainties are read as bounds and added with absolute values.
* ``"rss"`` — GUM first-order propagation: ``u(E)² = Σ (c_i u_i)²`` with sensitivity
  coefficients ``c_i = ∂E/∂x_i`` (analytic), inputs independent, the ``u_i`` read as
  standard uncertainties; the interval is ``E ± k u`` with ``k`` the normal quantile of
  ``level``.
* ``"mc"`` — Monte Carlo (GUM supplement 1): seeded normal draws of every input
  (vectorised numpy, ≥ 1e5 draws by default), percentile interval. It can also draw the
  *model* (material, correction on/off) uniformly from a list of choices, which then acts as
  a systematic term of the budget.

Each budget has a table with one row per input: ``input``, ``value``, ``u``,
``sensitivity`` (``∂E/∂x``, J/m² per unit of x) and ``contribution_rel``
(``|c_i| u_i / E``; for ``"mc"`` the relative standard deviation of E when only that input
is drawn).

References
----------
.. [1] D. Radisson, *Direct bonding of patterned surfaces*, thesis, Université de Grenoble
   (2014), section III.3.2.
.. [2] JCGM 100:2008, *Guide to the expression of uncertainty in measurement* (GUM);
   JCGM 101:2008, supplement 1 (Monte Carlo).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.stats import norm

from bondlab.energy.dcb import Material, crack_length_correction, get_material
from bondlab.errors import InputError

__all__ = ["BUDGET_METHODS", "BudgetResult", "energy_budget"]

BUDGET_METHODS = ("linear", "rss", "mc")

_COLUMNS = ["input", "value", "u", "sensitivity", "contribution_rel"]


@dataclass(frozen=True)
class BudgetResult:
    """An energy with its uncertainty and per-input budget.

    Attributes
    ----------
    method : str
        ``"linear"``, ``"rss"`` or ``"mc"``.
    energy : float
        Nominal energy (J/m²), the model at the nominal inputs.
    u : float
        ``linear``: worst-case bound; ``rss``: combined standard uncertainty;
        ``mc``: standard deviation of the draws (J/m²).
    u_rel : float
        ``u / energy``.
    interval : tuple of float
        ``linear``: ``energy (1 ± u_rel)``; ``rss``: ``energy ± k u``; ``mc``: percentile
        interval at ``level`` (J/m²).
    level : float
        Coverage probability of ``interval`` (NaN for ``linear``).
    L : float
        Nominal unbonded length (m).
    table : pandas.DataFrame
        Columns ``input``, ``value``, ``u``, ``sensitivity``, ``contribution_rel``.
    diagnostics : dict
        Method details (draws, seed, median, models).
    """

    method: str
    energy: float
    u: float
    u_rel: float
    interval: tuple[float, float]
    level: float
    L: float
    table: pd.DataFrame
    diagnostics: dict = field(default_factory=dict)

    def rows(self) -> list[dict]:
        """The budget table as a list of dicts, with ``None`` where a cell is undefined."""
        out = []
        for rec in self.table.to_dict("records"):
            out.append({k: (None if isinstance(v, float) and math.isnan(v) else v)
                        for k, v in rec.items()})
        return out


def _energy(Ee, tw, tb, L, chi):
    """Symmetric-pair DCB energy, vectorised (identical wafers; L → L + χ tw)."""
    return 3.0 * Ee * tw**3 * tb**2 / (16.0 * (L + chi * tw) ** 4)


def _check(value, u, name: str, unit: str = "m", allow_zero: bool = False
           ) -> tuple[float, float]:
    try:
        v = float(value)
        uu = float(u)
    except (TypeError, ValueError):
        raise InputError(f"--{name}", name, f"a number in {unit}", value) from None
    if not (math.isfinite(v) and (v >= 0 if allow_zero else v > 0)):
        what = "non-negative" if allow_zero else "positive"
        raise InputError(f"--{name}", name, f"a {what} number in {unit}", value)
    if not (math.isfinite(uu) and uu >= 0):
        raise InputError(f"--{name}-u", f"{name}_u", f"a non-negative uncertainty in {unit}", u)
    return v, uu


def energy_budget(
    method: str = "linear",
    *,
    tb: float = 310e-6,
    tb_u: float = 5e-6,
    tw: float = 725e-6,
    tw_u: float = 5e-6,
    Lc: float | None = 60e-3,
    Lc_u: float = 0.5e-3,
    a: float = 1.5e-3,
    a_u: float = 0.15e-3,
    b: float = 1e-3,
    b_u: float = 0.05e-3,
    L: float | None = None,
    L_u: float = 0.7e-3,
    Ee_u_rel: float = 0.01,
    material: str | Material = "thesis",
    correction: bool = False,
    level: float = 0.95,
    draws: int = 200_000,
    seed: int = 0,
    models: Sequence[tuple[str | Material, bool]] | None = None,
) -> BudgetResult:
    """Uncertainty budget of a symmetric-pair DCB energy.

    The defaults are the thesis's inputs (section III.3.2): ΔEe/Ee = 1 %,
    tw = 725 ± 5 µm, tb = 310 ± 5 µm, Lc = 60 ± 0.5 mm, a = 1.5 ± 0.15 mm,
    b = 1 ± 0.05 mm. With ``method="linear"`` they give
    ``0.01 + 15/725 + 10/310 + 2.8/62.5 = 10.775 %``, printed as 10.7 % in the thesis.

    Parameters
    ----------
    method : {"linear", "rss", "mc"}
        Propagation method (see the module docstring).
    tb, tb_u : float
        Blade thickness and its uncertainty (m).
    tw, tw_u : float
        Wafer thickness and its uncertainty (m).
    Lc, Lc_u, a, a_u, b, b_u : float
        Parts of ``L = Lc + a + b`` and their uncertainties (m). Ignored when ``L`` is given.
    L, L_u : float, optional
        Unbonded length and its uncertainty (m), instead of ``Lc + a + b``.
    Ee_u_rel : float
        Relative uncertainty of the plate modulus.
    material : str or Material
        Nominal material.
    correction : bool
        Nominal choice of the orthotropic crack-length correction.
    level : float
        Coverage probability of the interval (``rss`` and ``mc``).
    draws : int
        Monte Carlo draws (≥ 1000; default 2e5).
    seed : int
        Monte Carlo seed.
    models : sequence of (material, correction), optional
        Monte Carlo only: model choices drawn uniformly per draw, a systematic term
        reported as the ``model`` row of the table.

    Returns
    -------
    BudgetResult

    References
    ----------
    .. [1] D. Radisson, thesis (2014), section III.3.2.
    .. [2] JCGM 100:2008 (GUM) and JCGM 101:2008 (Monte Carlo).

    Examples
    --------
    >>> r = energy_budget("linear")
    >>> round(100 * r.u_rel, 3)
    10.775
    >>> r = energy_budget("rss")
    >>> round(100 * r.u_rel, 2)
    5.19
    """
    if method not in BUDGET_METHODS:
        raise InputError("--budget", "method", f"one of {list(BUDGET_METHODS)}", method)
    if not (isinstance(level, (int, float)) and 0.0 < level < 1.0):
        raise InputError("--level", "level", "a coverage probability in (0, 1)", level)
    m = get_material(material)
    tb, tb_u = _check(tb, tb_u, "tb")
    tw, tw_u = _check(tw, tw_u, "tw")
    try:
        Ee_u_rel = float(Ee_u_rel)
    except (TypeError, ValueError):
        raise InputError("--Ee-u-rel", "Ee_u_rel", "a relative uncertainty ≥ 0", Ee_u_rel) \
            from None
    if not (math.isfinite(Ee_u_rel) and Ee_u_rel >= 0):
        raise InputError("--Ee-u-rel", "Ee_u_rel", "a relative uncertainty ≥ 0", Ee_u_rel)
    Ee = m.plate_modulus
    chi = crack_length_correction(m) if correction else 0.0

    # length inputs: either L alone or its three parts
    if L is not None:
        L, L_u = _check(L, L_u, "L")
        parts = [("L", L, L_u)]
    else:
        if Lc is None:
            raise InputError("--L/--Lc", "L", "exactly one of L and Lc", "neither")
        Lc, Lc_u = _check(Lc, Lc_u, "Lc")
        a, a_u = _check(a, a_u, "a", allow_zero=True)
        b, b_u = _check(b, b_u, "b", allow_zero=True)
        parts = [("Lc", Lc, Lc_u), ("a", a, a_u), ("b", b, b_u)]
        L = Lc + a + b
    if tb >= L:
        raise InputError("--tb", "tb", f"a blade thinner than L = {L!r} m", tb)
    Leff = L + chi * tw
    E0 = float(_energy(Ee, tw, tb, L, chi))

    # analytic sensitivity coefficients c_i = dE/dx_i at the nominal point
    inputs = [("Ee", Ee, Ee_u_rel * Ee, E0 / Ee),
              ("tw", tw, tw_u, E0 * (3.0 / tw - 4.0 * chi / Leff)),
              ("tb", tb, tb_u, 2.0 * E0 / tb)]
    inputs += [(name, v, u, -4.0 * E0 / Leff) for name, v, u in parts]
    diagnostics: dict = {"material": m.name, "correction": bool(correction)}

    if method in ("linear", "rss"):
        contrib = [abs(c) * u / E0 for _, _, u, c in inputs]
        if method == "linear":
            u_rel = float(sum(contrib))  # thesis III.3.2, linear worst case
            interval = (E0 * (1.0 - u_rel), E0 * (1.0 + u_rel))
            lev = math.nan
        else:
            u_rel = float(math.sqrt(sum(c * c for c in contrib)))  # GUM eq. (10)
            k = float(norm.ppf(0.5 + level / 2.0))
            interval = (E0 * (1.0 - k * u_rel), E0 * (1.0 + k * u_rel))
            lev = float(level)
            diagnostics["coverage_factor"] = k
        rows = [{"input": n, "value": v, "u": u, "sensitivity": c, "contribution_rel": r}
                for (n, v, u, c), r in zip(inputs, contrib, strict=True)]
        return BudgetResult(method, E0, u_rel * E0, u_rel, interval, lev, float(L),
                            pd.DataFrame(rows, columns=_COLUMNS), diagnostics)

    # ---- Monte Carlo ------------------------------------------------------------------
    if int(draws) != draws or draws < 1000:
        raise InputError("--draws", "draws", "an integer ≥ 1000 (1e5 or more recommended)",
                         draws)
    draws = int(draws)
    rng = np.random.default_rng(seed)
    if models:
        choices = [(get_material(mm), bool(cc)) for mm, cc in models]
    else:
        choices = [(m, bool(correction))]
    Ee_m = np.array([mm.plate_modulus for mm, _ in choices])
    chi_m = np.array([crack_length_correction(mm) if cc else 0.0 for mm, cc in choices])
    pick = rng.integers(len(choices), size=draws) if len(choices) > 1 else np.zeros(draws, int)
    z = {name: rng.standard_normal(draws) for name, *_ in inputs}
    nominal = {name: v for name, v, *_ in inputs}
    spread = {name: u for name, _, u, _ in inputs}

    def evaluate(active: set[str], with_models: bool) -> np.ndarray:
        vals = {n: nominal[n] + (spread[n] * z[n] if n in active else 0.0) for n in nominal}
        if with_models:
            ee = Ee_m[pick] * (vals["Ee"] / Ee)  # relative Ee uncertainty around each model
            ch = chi_m[pick]
        else:
            ee, ch = vals["Ee"], chi
        Ls = sum(vals[n] for n, *_ in parts)
        for n in ("Ee", "tw", "tb"):
            if np.any(np.asarray(vals[n]) <= 0):
                raise InputError(f"--{n}-u", f"{n}_u", "an uncertainty small enough that "
                                 "normal draws stay positive", spread[n])
        if np.any(np.asarray(Ls) <= np.asarray(vals["tb"])):
            raise InputError("--Lc-u", "L_u", "length uncertainties small enough that drawn "
                             "L stays above tb", [spread[n] for n, *_ in parts])
        return _energy(ee, vals["tw"], vals["tb"], Ls, ch)

    all_inputs = set(nominal)
    samples = evaluate(all_inputs, True)
    lo_q, hi_q = 100.0 * (0.5 - level / 2.0), 100.0 * (0.5 + level / 2.0)
    lo, med, hi = np.percentile(samples, [lo_q, 50.0, hi_q])
    u = float(samples.std(ddof=1))
    rows = []
    for name, v, uu, c in inputs:
        s = evaluate({name}, False)
        rows.append({"input": name, "value": v, "u": uu, "sensitivity": c,
                     "contribution_rel": float(s.std(ddof=1)) / E0})
    if len(choices) > 1:
        at_nominal = _energy(Ee_m, tw, tb, L, chi_m)
        rows.append({"input": "model", "value": math.nan, "u": float(at_nominal.std(ddof=0)),
                     "sensitivity": math.nan,
                     "contribution_rel": float(at_nominal.std(ddof=0)) / E0})
    diagnostics.update({
        "draws": draws, "seed": seed, "median_J_m2": float(med),
        "mean_J_m2": float(samples.mean()),
        "models": [f"{mm.name}/{'corrected' if cc else 'plain'}" for mm, cc in choices],
    })
    return BudgetResult("mc", E0, u, u / E0, (float(lo), float(hi)), float(level), float(L),
                        pd.DataFrame(rows, columns=_COLUMNS), diagnostics)
