"""The fidelity table: when each bonding-wave model is adequate, its cost and its error.

One :class:`FidelityRule` per model (law, 1D, travelling wave, 2D time stepping), read by
:func:`bondlab.compare.fidelity.choose_model`; :func:`rules_table` shows the table.
"""

from __future__ import annotations

import math
import sys
from dataclasses import asdict, dataclass

from bondlab.laws import VALIDITY
from bondlab.params import Scene
from bondlab.sim.models import AVAILABLE_MODELS, WAVE_2D_Z0_RANGE_M

__all__ = [
    "CLOSED_FORM_RANGE_WEIGHT",
    "FIDELITY_RULES",
    "MISFIT_WEIGHTS",
    "MODELS",
    "STRIPES_ERROR_REL",
    "TRENCH_WIDTH_ERROR_REL",
    "FidelityRule",
    "rules_table",
]

#: Every model bondlab knows of, cheapest first (not all are in every version).
MODELS = ("law", "1d", "wave", "2d")
_ALL_SUBSTRATES = ("flat", "bow", "sinusoid", "spacer")
#: A deformable bottom wafer: ``free pair`` (flat, free to bend: its gap is one plate, so
#: the travelling wave has it, bondlab.sim.pair_wave), ``chuck`` (lying on a chuck: 1D
#: and 2D time stepping) or ``deformable`` (any other).
_PAIRS = ("deformable", "free pair")
_ALL_CAVITIES = ("none", "trench", "stripes", "pattern")

#: How much a misfit weighs when a fallback must be chosen: a model that cannot answer the
#: question (scenario, transient) is worst; ignoring cavities is worse than ignoring the
#: width or a bow (which the law and the 1D model both approximate); ignoring a deformable
#: bottom wafer (only 1D and 2D time stepping have it) weighs as much as ignoring cavities.
MISFIT_WEIGHTS = {"scenario": 10, "question": 10, "cavities": 3, "deformable": 3,
                  "substrate": 1, "w_over_d": 1, "Ea_J_m2": 1}
#: Weight of each validated range of a closed form the scene leaves (w/d, Ea, z0, ...).
CLOSED_FORM_RANGE_WEIGHT = 5
#: Error the 1D model makes on full-width trenches of a 2 cm beam: the flat parts run at
#: v∞ (IV.2) instead of the 2D law (IV.6), 19 % slower at w/d = 5.6 (trench_S17B1_4cm).
TRENCH_WIDTH_ERROR_REL = 0.2
#: Error of the stripe wave on the full width (bondlab.sim.stripes.AUTO_LAYOUT): twice the
#: largest Richardson estimate over the 15 tournament zones at full width (2.2 %, S8B6
#: zone 3, first order in the x cells; bench/patterns.py --waves --layout full); the wave
#: and 2D time stepping on the same y nodes agree to 1.5 % (bench/pattern_runs.py
#: wave-vs-time). The one period (``stripes="period"``) is off the 2 cm beam by
#: PERIOD_ERROR_REL (34 %).
STRIPES_ERROR_REL = 0.044
#: Largest finite w/d: the 2D time stepper needs a beam of finite width.
_FINITE = sys.float_info.max


@dataclass(frozen=True)
class FidelityRule:
    """When one model is adequate, what it costs and how accurate it is.

    Attributes
    ----------
    model : str
    scenarios, substrates, cavities, questions : tuple of str
        Feature values the model represents faithfully.
    w_over_d : (float, float)
        Validated range of w/d (eq. IV.9), inclusive (a closed form's own ranges replace
        it and ``Ea_J_m2``: ``closed_form``).
    Ea_J_m2 : (float, float)
        Validated range of the adhesion energy.
    cost_s : float
        Wall time of one prediction (for 5 s simulated, for time steppers).
    cost_scales_with_t_end : bool
        Cost proportional to ``run.t_end`` / 5 s.
    error_rel : float
        Expected relative error of the answer.
    measured : bool
        Cost and error measured (True) or an order-of-magnitude estimate (False).
    why : str
        The reason given when the rule is chosen.
    closed_form : bool
        The model is a closed form: adequate only inside every validated range
        (:data:`bondlab.laws.VALIDITY`) of the law that answers the scene
        (``features["law"]``).
    ranges : tuple of (str, float, float)
        Further ranges (feature, lo, hi) the model was checked on, for a simulator.
    patterns : tuple of (str, float, float, float)
        Per cavity kind (``trench``, ``stripes``): the w/d range that replaces
        ``w_over_d`` for it and the relative error measured on it.
    cost_model : str
        ``"wave"``: the cost is predicted from the scene's nodes
        (:func:`bondlab.sim.wave.predicted_wave_cost_s`) instead of ``cost_s``.
    """

    model: str
    scenarios: tuple[str, ...]
    substrates: tuple[str, ...]
    cavities: tuple[str, ...]
    questions: tuple[str, ...]
    w_over_d: tuple[float, float]
    Ea_J_m2: tuple[float, float]
    cost_s: float
    cost_scales_with_t_end: bool
    error_rel: float
    measured: bool
    why: str
    closed_form: bool = False
    ranges: tuple[tuple[str, float, float], ...] = ()
    patterns: tuple[tuple[str, float, float, float], ...] = ()
    cost_model: str = ""

    def _pattern(self, features: dict):
        """The ``patterns`` entry (kind, w/d lo, w/d hi, error) of the scene's cavities."""
        for entry in self.patterns:
            if entry[0] == features.get("cavities"):
                return entry
        return None

    def error_for(self, features: dict) -> float:
        """Expected relative error on this scene: the pattern's measured one, if stated."""
        entry = self._pattern(features)
        return self.error_rel if entry is None else entry[3]

    def misfits(self, features: dict) -> list[str]:
        """The features this rule does not cover (empty: the model is adequate)."""
        out = []
        for key, allowed in (("scenario", self.scenarios), ("substrate", self.substrates),
                             ("cavities", self.cavities), ("question", self.questions)):
            if features[key] not in allowed:
                out.append(f"{key} = {features[key]}")
        if self.closed_form and "law" in features:  # every range of the law, w/d and Ea too
            return out + VALIDITY[features["law"]].outside(features)
        entry = self._pattern(features)
        lo, hi = self.w_over_d if entry is None else entry[1:3]
        if hi == _FINITE and math.isinf(features["w_over_d"]):
            out.append("w/d = inf (this model needs a beam of finite width)")
        elif not lo <= features["w_over_d"] <= hi:
            out.append(f"w/d = {features['w_over_d']:.3g} outside [{lo:g}, {hi:g}]")
        lo, hi = self.Ea_J_m2
        if not lo <= features["Ea_J_m2"] <= hi:
            out.append(f"Ea = {features['Ea_J_m2']:.3g} J/m² outside [{lo:g}, {hi:g}]")
        for key, lo, hi in self.ranges:
            if key in features and not lo <= features[key] <= hi:
                out.append(f"{key} = {features[key]:.3g} outside [{lo:g}, {hi:g}] (checked "
                           f"range of the {self.model} model)")
        return out

    def penalty(self, features: dict) -> int:
        """Weighted count of misfits (:data:`MISFIT_WEIGHTS`): how much the model leaves out.

        A closed form outside one of its validated ranges counts
        :data:`CLOSED_FORM_RANGE_WEIGHT` (a law there is simply wrong, while a simulator
        outside the range it was checked on still solves the model).
        """
        total = 0
        for m in self.misfits(features):
            key = m.split(" ", 1)[0].replace("w/d", "w_over_d")
            key = "Ea_J_m2" if key == "Ea" else key
            if m in ("substrate = deformable", "substrate = free pair",
                     "substrate = chuck"):  # the bottom wafer left out
                total += MISFIT_WEIGHTS["deformable"]
            elif key in MISFIT_WEIGHTS and key not in ("w_over_d", "Ea_J_m2"):
                total += MISFIT_WEIGHTS[key]
            elif self.closed_form:
                total += CLOSED_FORM_RANGE_WEIGHT
            else:
                total += MISFIT_WEIGHTS.get(key, 1)
        return total

    def predicted_cost_s(self, scene: Scene) -> float:
        """Predicted wall time for this scene."""
        if self.cost_model == "wave" and scene.scenario == "wave":
            from bondlab.sim.pair_wave import equivalent_plate, is_free_pair
            from bondlab.sim.wave import predicted_wave_cost_s

            return predicted_wave_cost_s(equivalent_plate(scene) if is_free_pair(scene)
                                         else scene)
        if self.cost_scales_with_t_end and scene.scenario == "wave":
            return self.cost_s * scene.run.t_end / 5.0
        return self.cost_s


#: The decision table, cheapest first.
FIDELITY_RULES: tuple[FidelityRule, ...] = (
    FidelityRule(
        "law", ("wave", "blade"), ("flat",), ("none",), ("steady",),
        VALIDITY["velocity_2d"].ranges["w_over_d"], VALIDITY["velocity_2d"].ranges["Ea_J_m2"],
        1e-4, False, VALIDITY["velocity_2d"].tolerance_rel, True,
        "flat uniform beam inside every validated range of the closed form (2D law IV.6, "
        "v∞ IV.2 at w = inf, II.12 on a blade: Ea, z0, β, β/z0, η, D, tb, weight, w/d; "
        "bondlab.laws.VALIDITY); error = the law's tolerance there against the converged "
        "simulators, not a discretisation error", closed_form=True),
    FidelityRule(
        "1d", ("wave", "blade"), (*_ALL_SUBSTRATES, *_PAIRS, "chuck"), ("none", "trench"),
        ("steady", "transient"),
        (20.0, math.inf), (1e-4, 10.0), 0.5, True, 0.006, True,
        "w ≫ d (w/d ≥ 20, d = reduction distance IV.9): the width does not matter and the "
        "1D simulator resolves shaped substrates, trenches and transients; full-width "
        "trenches are a 1D pattern at any width; a deformable bottom wafer (the two-plate "
        "model) is 1D or 2D time stepping",
        # full-width trenches: the pattern is 1D; the width only scales the flat parts'
        # speed, by the 2D law over v∞ (eq. IV.6 / IV.2): 1.19 at w/d = 5.6 (2 cm beam)
        patterns=(("trench", 0.0, math.inf, TRENCH_WIDTH_ERROR_REL),)),
    FidelityRule(
        "wave", ("wave",), ("flat", "free pair"), ("none", "stripes"), ("steady",),
        (0.0, math.inf), (1e-4, 10.0), 7.0, False, 0.01, True,
        "steady front on a flat uniform beam, or on cavity stripes over the whole length "
        "(x-invariant): one travelling-wave solve in the co-moving frame (1D for w = inf, "
        "2D on half the beam otherwise, the stripes' cavities in the moving window; within 1 % "
        "of 2D time stepping, 0.3 % Richardson error on flat beams); two free plates on a "
        "flat bottom wafer as one plate of rigidity D D_b/(D + D_b) (bondlab.sim.pair_wave)",
        patterns=(("stripes", 0.0, math.inf, STRIPES_ERROR_REL),), cost_model="wave",
        # 2D wave against 2D time stepping (2 cm beam, 1.5 cells): within 0.8 % for z0 =
        # 25-100 nm, beta = 2-10 nm, Ea = 0.04-0.2 J/m²; at z0 = 5 nm 26 % off (gravity)
        # or no convergence (no gravity)
        ranges=(("z0_m", *WAVE_2D_Z0_RANGE_M),)),
    FidelityRule(
        "2d", ("wave", "blade"), (*_ALL_SUBSTRATES, *_PAIRS, "chuck"), _ALL_CAVITIES,
        ("steady", "transient"),
        (0.0, _FINITE), (1e-4, 10.0), 46.0, True, 0.006, True,
        "cavities, bow, trenches or transients on a beam of finite width: 2D time "
        "stepping; a deformable bottom wafer (the two-plate model, bondlab.sim.pair2d, "
        "also lying on a chuck) in time runs"),
)


def rules_table():
    """The decision table as a DataFrame (one row per model), for reports and docs.

    Returns
    -------
    pandas.DataFrame
        Columns of :class:`FidelityRule` plus ``available``.

    Examples
    --------
    >>> list(rules_table()["model"])
    ['law', '1d', 'wave', '2d']
    """
    import pandas as pd

    rows = []
    for rule in FIDELITY_RULES:
        row = asdict(rule)
        for key in ("scenarios", "substrates", "cavities", "questions"):
            row[key] = ", ".join(row[key])
        hi = "finite" if rule.w_over_d[1] == _FINITE else f"{rule.w_over_d[1]:g}"
        row["w_over_d"] = f"{rule.w_over_d[0]:g} … {hi}"
        row["Ea_J_m2"] = f"{rule.Ea_J_m2[0]:g} … {rule.Ea_J_m2[1]:g}"
        row["available"] = rule.model in AVAILABLE_MODELS
        rows.append(row)
    return pd.DataFrame(rows)
