"""Error budget of a DCB (blade) adhesion energy.

Three ways to propagate the input uncertainties into ``E = 3 Ee tw³ tb² / (16 L⁴)``
(``L = Lc + a + b``; with the crack-length correction ``L → L + χ tw``), or into the
energy of two different wafers (eq. I.3: inputs ``Ee2``, ``tw2`` of the second wafer
too) or of one wafer on a rigid one (eq. II.11); every model goes through the one
vectorised kernel :func:`bondlab.energy.beams.dcb_energy`:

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

from bondlab._validate import ARGUMENT, finite_number
from bondlab.energy._checks import checked
from bondlab.energy.beams import dcb_energy
from bondlab.energy.materials import Material, crack_length_correction, get_material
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


@dataclass(frozen=True)
class _Inputs:
    """A budget's inputs, assembled and checked: the nominal point of one beam model.

    ``rows`` are (name, value, u, sensitivity ∂E/∂x at the nominal point); ``parts`` the
    length inputs summed into ``L``; ``Ee``, ``chi`` the nominal modulus and crack-length
    offset; ``second`` the names of the second wafer's inputs (``"tw2"``, ``"Ee2"``).
    """

    rows: list[tuple[str, float, float, float]]
    parts: list[str]
    material: Material
    correction: bool
    Ee: float
    chi: float
    E0: float
    L: float
    rigid: bool
    second: tuple[str, ...]

    def energy(self, vals: dict, ee, ch):
        """The energy at input values ``vals`` (arrays or floats), modulus ``ee``, offset
        ``ch``: the one kernel of every beam model."""
        Ls = sum(vals[n] for n in self.parts)
        if self.rigid:
            return dcb_energy(ee, vals["tw"], vals["tb"], Ls, rigid=True)
        if self.second:
            ee2 = vals["Ee2"] if "Ee2" in vals else ee  # one modulus without material2
            return dcb_energy(ee, vals["tw"], vals["tb"], Ls, Ee2=ee2,
                              tw2=vals.get("tw2", vals["tw"]))
        return dcb_energy(ee, vals["tw"], vals["tb"], Ls, chi=ch)


def _with_u(value, u, name: str, *, zero: bool = False) -> tuple[float, float]:
    """A length input and its uncertainty, checked (the error names the argument)."""
    return (checked(value, ARGUMENT, name, zero=zero),
            checked(u, ARGUMENT, f"{name}_u", zero=True, what="uncertainty"))


def _relative(value, name: str) -> float:
    return finite_number(value, ARGUMENT, name, non_negative=True,
                         expected="a relative uncertainty ≥ 0", coerce=True)


def _lengths(L, L_u, Lc, Lc_u, a, a_u, b, b_u) -> list[tuple[str, float, float]]:
    """The length inputs: ``L`` alone, or its three parts ``Lc + a + b``."""
    if L is not None:
        return [("L", *_with_u(L, L_u, "L"))]
    if Lc is None:
        raise InputError(ARGUMENT, "L", "exactly one of L and Lc", "neither")
    return [("Lc", *_with_u(Lc, Lc_u, "Lc")), ("a", *_with_u(a, a_u, "a", zero=True)),
            ("b", *_with_u(b, b_u, "b", zero=True))]


def _check_geometry(rigid: bool, two: bool, correction: bool, models) -> None:
    if rigid and two:
        raise InputError(ARGUMENT, "rigid", "either rigid=True or a second wafer", "both")
    if correction and (rigid or two):
        raise InputError(ARGUMENT, "correction", "identical wafers (the correction is "
                         "implemented for the symmetric pair only)", "rigid or two wafers")
    if models and (rigid or two):
        raise InputError(ARGUMENT, "models", "model choices for the symmetric pair only",
                         "rigid or two wafers")


def _assemble(*, tb, tb_u, tw, tw_u, length_args: tuple, Ee_u_rel, material, correction, rigid,
              tw2, tw2_u, material2, models) -> _Inputs:
    """Input assembly: checked inputs, the nominal energy and the analytic sensitivities."""
    two = tw2 is not None or material2 is not None
    _check_geometry(rigid, two, correction, models)
    m = get_material(material)
    tb, tb_u = _with_u(tb, tb_u, "tb")
    tw, tw_u = _with_u(tw, tw_u, "tw")
    Ee_u_rel = _relative(Ee_u_rel, "Ee_u_rel")
    lengths = _lengths(*length_args)
    Ee = m.plate_modulus
    chi = crack_length_correction(m) if correction else 0.0
    L = sum(v for _, v, _ in lengths) if len(lengths) > 1 else lengths[0][1]
    if tb >= L:
        raise InputError(ARGUMENT, "tb", f"a blade thinner than L = {L!r} m", tb)
    Leff = L + chi * tw
    ee_rows = [("Ee", Ee, Ee_u_rel * Ee)]
    tw_rows = [("tw", tw, tw_u)]
    if two:  # eq. I.3: each wafer's share of the bending stiffness k = Ee tw³
        tw2, tw2_u = _with_u(tw, tw_u, "tw") if tw2 is None else _with_u(tw2, tw2_u, "tw2")
        Ee2 = Ee if material2 is None else get_material(material2).plate_modulus
        k1, k2 = Ee * tw**3, Ee2 * tw2**3
        f1, f2 = k2 / (k1 + k2), k1 / (k1 + k2)
        E0 = float(dcb_energy(Ee, tw, tb, L, Ee2=Ee2, tw2=tw2))
        c_ee = [E0 / Ee] if material2 is None else [E0 * f1 / Ee, E0 * f2 / Ee2]
        if material2 is not None:
            ee_rows.append(("Ee2", Ee2, Ee_u_rel * Ee2))
        tw_rows.append(("tw2", tw2, tw2_u))
        c_tw = [3.0 * E0 * f1 / tw, 3.0 * E0 * f2 / tw2]
    else:
        E0 = float(dcb_energy(Ee, tw, tb, L, chi=chi, rigid=rigid))
        c_ee, c_tw = [E0 / Ee], [E0 * (3.0 / tw - 4.0 * chi / Leff)]
    rows = [(n, v, u, c) for (n, v, u), c in zip(ee_rows + tw_rows, c_ee + c_tw, strict=True)]
    rows.append(("tb", tb, tb_u, 2.0 * E0 / tb))
    rows += [(name, v, u, -4.0 * E0 / Leff) for name, v, u in lengths]
    second = tuple(n for n, *_ in rows if n in ("Ee2", "tw2"))
    return _Inputs(rows, [n for n, *_ in lengths], m, bool(correction), Ee, chi, E0,
                   float(L), bool(rigid), second)


def _linear_rss(inp: _Inputs, method: str, level: float, diagnostics: dict) -> BudgetResult:
    """The linear worst case (thesis III.3.2) or the GUM root-sum-square."""
    E0 = inp.E0
    contrib = [abs(c) * u / E0 for _, _, u, c in inp.rows]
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
            for (n, v, u, c), r in zip(inp.rows, contrib, strict=True)]
    return BudgetResult(method, E0, u_rel * E0, u_rel, interval, lev, inp.L,
                        pd.DataFrame(rows, columns=_COLUMNS), diagnostics)


def _monte_carlo(inp: _Inputs, level: float, draws, seed: int, models,
                 diagnostics: dict) -> BudgetResult:
    """GUM supplement 1: seeded normal draws of every input (and of the model choice)."""
    if int(draws) != draws or draws < 1000:
        raise InputError(ARGUMENT, "draws", "an integer ≥ 1000 (1e5 or more recommended)",
                         draws)
    draws = int(draws)
    rng = np.random.default_rng(seed)
    if models:
        choices = [(get_material(mm), bool(cc)) for mm, cc in models]
    else:
        choices = [(inp.material, inp.correction)]
    Ee_m = np.array([mm.plate_modulus for mm, _ in choices])
    chi_m = np.array([crack_length_correction(mm) if cc else 0.0 for mm, cc in choices])
    pick = rng.integers(len(choices), size=draws) if len(choices) > 1 else np.zeros(draws, int)
    z = {name: rng.standard_normal(draws) for name, *_ in inp.rows}
    nominal = {name: v for name, v, *_ in inp.rows}
    spread = {name: u for name, _, u, _ in inp.rows}
    fields = {"Ee": "Ee_u_rel", "Ee2": "Ee_u_rel", "tw": "tw_u", "tw2": "tw2_u", "tb": "tb_u"}

    def evaluate(active: set[str], with_models: bool) -> np.ndarray:
        vals = {n: nominal[n] + (spread[n] * z[n] if n in active else 0.0) for n in nominal}
        if with_models:
            ee = Ee_m[pick] * (vals["Ee"] / inp.Ee)  # relative Ee uncertainty around each model
            ch = chi_m[pick]
        else:
            ee, ch = vals["Ee"], inp.chi
        for n in ("Ee", "tw", "tb", *inp.second):
            if np.any(np.asarray(vals[n]) <= 0):
                raise InputError(ARGUMENT, fields[n], "an uncertainty small enough that "
                                 "normal draws stay positive", spread[n])
        if np.any(np.asarray(sum(vals[n] for n in inp.parts)) <= np.asarray(vals["tb"])):
            raise InputError(ARGUMENT, "L_u" if inp.parts == ["L"] else "Lc_u",
                             "length uncertainties small enough that drawn L stays above tb",
                             [spread[n] for n in inp.parts])
        return inp.energy(vals, ee, ch)

    samples = evaluate(set(nominal), True)
    lo_q, hi_q = 100.0 * (0.5 - level / 2.0), 100.0 * (0.5 + level / 2.0)
    lo, med, hi = np.percentile(samples, [lo_q, 50.0, hi_q])
    rows = [{"input": name, "value": v, "u": uu, "sensitivity": c,
             "contribution_rel": float(evaluate({name}, False).std(ddof=1)) / inp.E0}
            for name, v, uu, c in inp.rows]
    if len(choices) > 1:
        at_nominal = dcb_energy(Ee_m, nominal["tw"], nominal["tb"], inp.L, chi=chi_m)
        rows.append({"input": "model", "value": math.nan, "u": float(at_nominal.std(ddof=0)),
                     "sensitivity": math.nan,
                     "contribution_rel": float(at_nominal.std(ddof=0)) / inp.E0})
    diagnostics.update({
        "draws": draws, "seed": seed, "median_J_m2": float(med),
        "mean_J_m2": float(samples.mean()),
        "models": [f"{mm.name}/{'corrected' if cc else 'plain'}" for mm, cc in choices],
    })
    u = float(samples.std(ddof=1))
    return BudgetResult("mc", inp.E0, u, u / inp.E0, (float(lo), float(hi)), float(level),
                        inp.L, pd.DataFrame(rows, columns=_COLUMNS), diagnostics)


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
    rigid: bool = False,
    tw2: float | None = None,
    tw2_u: float = 5e-6,
    material2: str | Material | None = None,
) -> BudgetResult:
    """Uncertainty budget of a DCB energy: the symmetric pair, two wafers or a rigid one.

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
        reported as the ``model`` row of the table (symmetric pair only).
    rigid : bool
        One wafer on a rigid one (eq. II.11).
    tw2, tw2_u : float, optional
        Thickness of a second, different wafer and its uncertainty (m): the two-wafer
        energy (eq. I.3), with the two thicknesses independent inputs (with
        ``material2`` alone: ``tw`` and ``tw_u``).
    material2 : str or Material, optional
        Material of a second, different wafer (eq. I.3); its modulus is then an input of
        its own (``Ee2``, the same ``Ee_u_rel``). Without it both wafers share one modulus
        (one ``Ee`` row, fully correlated).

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
    >>> r = energy_budget("linear", tw2=725e-6)  # two wafers, thicknesses independent
    >>> round(100 * r.u_rel, 3), list(r.table["input"])
    (10.775, ['Ee', 'tw', 'tw2', 'tb', 'Lc', 'a', 'b'])
    """
    if method not in BUDGET_METHODS:
        raise InputError(ARGUMENT, "method", f"one of {list(BUDGET_METHODS)}", method)
    if not (isinstance(level, (int, float)) and 0.0 < level < 1.0):
        raise InputError(ARGUMENT, "level", "a coverage probability in (0, 1)", level)
    inp = _assemble(tb=tb, tb_u=tb_u, tw=tw, tw_u=tw_u,
                    length_args=(L, L_u, Lc, Lc_u, a, a_u, b, b_u), Ee_u_rel=Ee_u_rel,
                    material=material, correction=correction, rigid=rigid, tw2=tw2,
                    tw2_u=tw2_u, material2=material2, models=models)
    diagnostics: dict = {"material": inp.material.name, "correction": inp.correction}
    if rigid or inp.second:
        diagnostics["model"] = "rigid" if rigid else "two wafers"
    if method in ("linear", "rss"):
        return _linear_rss(inp, method, level, diagnostics)
    return _monte_carlo(inp, level, draws, seed, models, diagnostics)
