"""Pick the cheapest adequate model for a scene, and say why (model fidelity).

The decision rules are data: :data:`FIDELITY_RULES`, one :class:`FidelityRule` per model,
cheapest first. A rule says which scene features the model represents faithfully; the
first rule whose model is adequate *and* is one of
:data:`bondlab.sim.models.AVAILABLE_MODELS` wins. When the adequate model is not part of
this version, the choice says so plainly and names the fallback (the most faithful
available model) and what it leaves out.

Scene features (:func:`scene_features`):

* ``scenario`` — ``wave`` or ``blade``;
* ``substrate`` — ``flat``, ``bow``, ``sinusoid`` or ``spacer``;
* ``cavities`` — ``none``; ``trench`` (every cavity spans the whole width: a 1D pattern
  across the beam); ``stripes`` (every cavity spans the whole length: parallel to the
  propagation, uniform along x, so a steady travelling wave exists); ``pattern`` (anything
  else, masks included);
* ``w_over_d`` — beam width over the reduction distance d (eq. IV.9), ``inf`` for a 1D
  plate; ``Ea_J_m2`` — adhesion energy; and the other quantities the closed forms' validated
  ranges are stated in (:func:`bondlab.laws.law_parameters`: z0, β, β/z0, η, D, tb, the
  plate's weight): the ``law`` rule is adequate only inside every range of the law that
  answers the scene (:data:`bondlab.laws.VALIDITY`);
* ``question`` — ``steady`` (the steady velocity or equilibrium) or ``transient``
  (initiation, stalls, x(t) itself).

Costs and errors reported next to a choice are the rule's figures, measured on the base
scene on the project's 2-core machine for ``law``, ``1d`` (BENCHMARKS.md: 0.5 s for 5 s
simulated at 0.6 % error), ``wave`` (one steady solve: 0.8 s in 1D at 0.2 % error, 6 s
in 2D on the 2 cm beam at 0.3 %, within 1 % of 2D time stepping) and ``2d``
(~46 s for 5 s simulated on the 2 cm thesis beam with its Richardson companion, 0.62 %
error, 14.03 mm/s against the law's 13.85 mm/s); time-stepping costs scale with
``run.t_end``. The wave's cost is predicted from the scene instead: its nodes (window
length, cells per adhesive zone, the y nodes of the stripes or of one period of them)
through the fitted cost model :func:`bondlab.sim.wave.predicted_wave_cost_s`.

Patterns: cavity stripes over the whole length are x-invariant and go to the wave (the
full width; error :data:`STRIPES_ERROR_REL`; one period in y on request, off the full
width by up to :data:`bondlab.sim.stripes.PERIOD_ERROR_REL`); full-width trenches are a
1D pattern and go to the 1D model at any width (error :data:`TRENCH_WIDTH_ERROR_REL`,
the width effect on the flat parts); zones in sequence, triangles and other masks go to
2D time stepping.

When the chosen model fails on the scene (a :class:`~bondlab.errors.SolverError`, e.g. a
travelling wave that does not converge, or an answer that is not physical),
:func:`predict_scene` falls back to the next adequate available model and says so (the
Prediction's ``fallback``).

Examples
--------
>>> from bondlab.params import load_scene
>>> c = choose_model(load_scene("thesis_beam"))
>>> c.model, c.fallback
('law', False)
>>> bowed = load_scene("thesis_beam", ["substrate.shape='bow'", "substrate.bow=30e-6"])
>>> c = choose_model(bowed, available=("law", "1d"))   # a version without the 2D model
>>> c.adequate_model, c.model, c.fallback
('2d', 'law', True)
>>> choose_model(bowed, available=("law", "1d", "wave", "2d")).model
'2d'
"""

from __future__ import annotations

import math
import sys
from dataclasses import asdict, dataclass, field, replace

from bondlab.errors import InputError, SolverError
from bondlab.laws import VALIDITY, law_for_scene, law_parameters, reduction_distance
from bondlab.params import Scene
from bondlab.sim.models import AVAILABLE_MODELS, Prediction, predict

__all__ = [
    "CLOSED_FORM_RANGE_WEIGHT",
    "FIDELITY_RULES",
    "MISFIT_WEIGHTS",
    "MODELS",
    "FidelityChoice",
    "FidelityRule",
    "choose_model",
    "predict_scene",
    "rules_table",
    "scene_features",
]

#: Every model bondlab knows of, cheapest first (not all are in every version).
MODELS = ("law", "1d", "wave", "2d")
_ALL_SUBSTRATES = ("flat", "bow", "sinusoid", "spacer")
_ALL_CAVITIES = ("none", "trench", "stripes", "pattern")

#: How much a misfit weighs when a fallback must be chosen: a model that cannot answer the
#: question (scenario, transient) is worst; ignoring cavities is worse than ignoring the
#: width or a bow (which the law and the 1D model both approximate).
MISFIT_WEIGHTS = {"scenario": 10, "question": 10, "cavities": 3, "substrate": 1,
                  "w_over_d": 1, "Ea_J_m2": 1}
#: Weight of each validated range of a closed form the scene leaves (w/d, Ea, z0, ...).
CLOSED_FORM_RANGE_WEIGHT = 5
#: Error the 1D model makes on full-width trenches of a 2 cm beam: the flat parts run at
#: v∞ (IV.2) instead of the 2D law (IV.6), 19 % slower at w/d = 5.6 (trench_S17B1_4cm).
TRENCH_WIDTH_ERROR_REL = 0.2
#: Error of the stripe wave on the full width (bondlab.sim.stripes.AUTO_LAYOUT): the
#: largest Richardson estimate of the stripe waves measured (3.1 %, bench/patterns.py
#: --waves); the one period agrees with 2D time stepping of its cell to 0.03 %. The one
#: period (``stripes="period"``) is off the full width by up to PERIOD_ERROR_REL.
STRIPES_ERROR_REL = 0.03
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
            if key in MISFIT_WEIGHTS and key not in ("w_over_d", "Ea_J_m2"):
                total += MISFIT_WEIGHTS[key]
            elif self.closed_form:
                total += CLOSED_FORM_RANGE_WEIGHT
            else:
                total += MISFIT_WEIGHTS.get(key, 1)
        return total

    def predicted_cost_s(self, scene: Scene) -> float:
        """Predicted wall time for this scene."""
        if self.cost_model == "wave" and scene.scenario == "wave":
            from bondlab.sim.wave import predicted_wave_cost_s

            return predicted_wave_cost_s(scene)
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
        "1d", ("wave", "blade"), _ALL_SUBSTRATES, ("none", "trench"), ("steady", "transient"),
        (20.0, math.inf), (1e-4, 10.0), 0.5, True, 0.006, True,
        "w ≫ d (w/d ≥ 20, d = reduction distance IV.9): the width does not matter and the "
        "1D simulator resolves shaped substrates, trenches and transients; full-width "
        "trenches are a 1D pattern at any width",
        # full-width trenches: the pattern is 1D; the width only scales the flat parts'
        # speed, by the 2D law over v∞ (eq. IV.6 / IV.2): 1.19 at w/d = 5.6 (2 cm beam)
        patterns=(("trench", 0.0, math.inf, TRENCH_WIDTH_ERROR_REL),)),
    FidelityRule(
        "wave", ("wave",), ("flat",), ("none", "stripes"), ("steady",),
        (0.0, math.inf), (1e-4, 10.0), 7.0, False, 0.01, True,
        "steady front on a flat uniform beam, or on cavity stripes over the whole length "
        "(x-invariant): one travelling-wave solve in the co-moving frame (1D for w = inf, "
        "2D on half the beam otherwise, the stripes' cavities in the moving window; within 1 % "
        "of 2D time stepping, 0.3 % Richardson error on flat beams)",
        patterns=(("stripes", 0.0, math.inf, STRIPES_ERROR_REL),), cost_model="wave",
        # 2D wave against 2D time stepping (2 cm beam, 1.5 cells): within 0.8 % for z0 =
        # 25-100 nm, beta = 2-10 nm, Ea = 0.04-0.2 J/m²; at z0 = 5 nm 26 % off (gravity)
        # or no convergence (no gravity)
        ranges=(("z0_m", 2.5e-8, 1e-7),)),
    FidelityRule(
        "2d", ("wave", "blade"), _ALL_SUBSTRATES, _ALL_CAVITIES, ("steady", "transient"),
        (0.0, _FINITE), (1e-4, 10.0), 46.0, True, 0.006, True,
        "cavities, bow, trenches or transients on a beam of finite width: 2D time "
        "stepping"),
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


def _cavity_kind(scene: Scene) -> str:
    if not scene.cavities:
        return "none"
    p = scene.plate
    kinds = set()
    for c in scene.cavities:
        if c.kind != "rect":
            kinds.add("pattern")
        elif c.y0 <= 0.0 and c.y1 >= p.width:
            kinds.add("trench")
        elif c.x0 <= 0.0 and c.x1 >= p.length:
            kinds.add("stripes")
        else:
            kinds.add("pattern")
    return kinds.pop() if len(kinds) == 1 else "pattern"


def scene_features(scene: Scene, question: str = "steady") -> dict:
    """The features the decision table looks at.

    Parameters
    ----------
    scene : Scene
    question : {"steady", "transient"}
        What is asked: the steady velocity (or equilibrium), or the transient itself.

    Returns
    -------
    dict
        ``scenario``, ``substrate``, ``cavities``, ``question``, ``w_over_d``, ``d_m``,
        ``Ea_J_m2``, ``law`` (the closed form that answers the scene,
        :func:`bondlab.laws.law_for_scene`) and the other quantities of
        :func:`bondlab.laws.law_parameters`.
    """
    if question not in ("steady", "transient"):
        raise InputError("--question", "question", "'steady' or 'transient'", question)
    a, p = scene.adhesion, scene.plate
    values = law_parameters(scene)
    d = float(reduction_distance(a.Ea, a.z0, p.D)) if a.Ea > 0 else math.inf
    return {
        "scenario": scene.scenario,
        "substrate": scene.substrate.shape,
        "cavities": _cavity_kind(scene),
        "question": question,
        **values,
        "w_over_d": math.inf if p.is_1d else values["w_over_d"],
        "d_m": d,
        "law": law_for_scene(scene),
    }


@dataclass(frozen=True)
class FidelityChoice:
    """Which model answers a scene, and why.

    Attributes
    ----------
    model : str
        The model that will run.
    adequate_model : str
        The cheapest adequate model (may not be available in this version).
    fallback : bool
        True when ``model`` is not adequate: the adequate one is not available, or the
        models before it failed on the scene (``failed``).
    forced : bool
        True when the model was given by the user (``--model``).
    reason : str
        One plain sentence.
    left_out : tuple of str
        Scene features the chosen model does not represent.
    predicted_cost_s, predicted_error_rel : float
        The rule's figures for the chosen model.
    cost_measured : bool
        Whether those figures are measured or estimates.
    features : dict
        From :func:`scene_features`.
    failed : tuple of str
        Models that failed on the scene before this one (:func:`predict_scene`'s fallback;
        ``fallback`` is then True).
    """

    model: str
    adequate_model: str
    fallback: bool
    forced: bool
    reason: str
    left_out: tuple[str, ...]
    predicted_cost_s: float
    predicted_error_rel: float
    cost_measured: bool
    features: dict = field(default_factory=dict)
    failed: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """JSON-ready dict with unit-suffixed keys."""
        out = asdict(self)
        out["left_out"] = list(self.left_out)
        out["failed"] = list(self.failed)
        return out


_RULES = {r.model: r for r in FIDELITY_RULES}


def choose_model(scene: Scene, model: str = "auto", *, question: str = "steady",
                 available: tuple[str, ...] = AVAILABLE_MODELS) -> FidelityChoice:
    """Choose the cheapest adequate model among the available ones.

    Parameters
    ----------
    scene : Scene
    model : str
        ``"auto"``, or a model name to force (the ``--model`` override): the choice then
        still reports the adequate model and what the forced one leaves out.
    question : {"steady", "transient"}
        See :func:`scene_features`.
    available : tuple of str
        Models that can run (default :data:`~bondlab.sim.models.AVAILABLE_MODELS`).

    Returns
    -------
    FidelityChoice

    Examples
    --------
    >>> from bondlab.params import load_scene
    >>> c = choose_model(load_scene("thesis_beam_1d"), "1d")
    >>> c.model, c.forced, round(c.predicted_cost_s, 1)
    ('1d', True, 0.5)
    """
    features = scene_features(scene, question)
    adequate = [r for r in FIDELITY_RULES if not r.misfits(features)]
    cheapest = adequate[0] if adequate else _RULES["2d"]
    if model != "auto":
        if model not in available:
            raise InputError("--model", "model", "auto or one of " + ", ".join(available),
                             model)
        rule = _RULES[model]
        left = tuple(rule.misfits(features))
        reason = f"model {model} forced (--model)"
        if left:
            reason += f"; it leaves out {', '.join(left)} (adequate: {cheapest.model})"
        return FidelityChoice(model, cheapest.model, bool(left), True, reason, left,
                              rule.predicted_cost_s(scene), rule.error_for(features),
                              rule.measured, features)
    for rule in adequate:
        if rule.model in available:
            reason = rule.why
            skipped = [r.model for r in adequate if r is not rule and
                       FIDELITY_RULES.index(r) < FIDELITY_RULES.index(rule)]
            if skipped:
                reason += (f" (cheaper adequate model {', '.join(skipped)} not available in "
                           "this version)")
            inadequate = [r for r in FIDELITY_RULES[:FIDELITY_RULES.index(rule)]
                          if r not in adequate and r.model in available]
            if inadequate:
                reason += "; cheaper models left out: " + "; ".join(
                    f"{r.model} ({', '.join(r.misfits(features))})" for r in inadequate)
            return FidelityChoice(rule.model, cheapest.model, False, False, reason, (),
                                  rule.predicted_cost_s(scene), rule.error_for(features),
                                  rule.measured, features)
    # No adequate model can run: take the available one that leaves out the least.
    candidates = [r for r in FIDELITY_RULES if r.model in available]
    if not candidates:
        raise InputError("available", "models", "at least one known model", available)
    best = min(candidates, key=lambda r: (r.penalty(features), FIDELITY_RULES.index(r)))
    left = tuple(best.misfits(features))
    if adequate:
        reason = (f"the adequate model ({cheapest.model}: {cheapest.why}) is not available "
                  f"in this version; fallback: {best.model}, which leaves out "
                  f"{', '.join(left)}")
    else:
        reason = (f"no model is adequate for this scene; fallback: {best.model}, which "
                  f"leaves out the least ({', '.join(left)})")
    return FidelityChoice(best.model, cheapest.model, True, False, reason, left,
                          best.predicted_cost_s(scene), best.error_for(features),
                          best.measured, features)


def predict_scene(scene: Scene, model: str = "auto", *, question: str = "steady",
                  available: tuple[str, ...] = AVAILABLE_MODELS,
                  **options) -> tuple[FidelityChoice, Prediction]:
    """Choose a model (:func:`choose_model`) and run it (:func:`bondlab.sim.models.predict`).

    With ``model="auto"``, a model that fails on the scene (a
    :class:`~bondlab.errors.SolverError`: no convergence, an answer that is not physical)
    hands over to the next one :func:`choose_model` picks without it, until one answers;
    the returned choice and the Prediction then say so (``fallback``: the models that
    failed and why). A forced model's failure is raised as is.

    Parameters
    ----------
    scene : Scene
    model : str
        ``"auto"`` or a model to force.
    question : {"steady", "transient"}
    available : tuple of str
        Models that may run (default :data:`~bondlab.sim.models.AVAILABLE_MODELS`).
    **options
        Passed to :func:`~bondlab.sim.models.predict` for simulators (ignored by ``law``);
        each model takes the options it knows (the wave takes ``resolution``'s cells when
        ``h_fine`` is not given).

    Returns
    -------
    (FidelityChoice, Prediction)

    Raises
    ------
    SolverError
        Every model tried failed (the message lists each one's error).

    Examples
    --------
    >>> from bondlab.params import load_scene
    >>> choice, pred = predict_scene(load_scene("thesis_beam"))
    >>> choice.model, round(pred.velocity_m_s * 1e3, 2)
    ('law', 13.85)
    """
    choice = choose_model(scene, model, question=question, available=available)
    first, failed = choice, []
    while True:
        opts = {} if choice.model == "law" else options
        try:
            pred = predict(scene, choice.model, **opts)
            break
        except SolverError as exc:
            if model != "auto":
                raise
            failed.append({"model": choice.model, "error": str(exc)})
        left = tuple(m for m in available if m not in {f["model"] for f in failed})
        if not left:
            raise SolverError("no model answers this scene: " + "; ".join(
                f"{f['model']}: {f['error']}" for f in failed), {"failed": failed})
        choice = choose_model(scene, question=question, available=left)
    if failed:
        tried = "; ".join(f"{f['model']} failed ({f['error']})" for f in failed)
        reason = f"{tried}; fallback: {choice.model} ({choice.reason})"
        choice = replace(choice, reason=reason, fallback=True,
                         adequate_model=first.adequate_model,
                         failed=tuple(f["model"] for f in failed))
        pred.fallback = {"failed": failed, "model": choice.model, "reason": reason}
        pred.details["fallback"] = pred.fallback
    return choice, pred
