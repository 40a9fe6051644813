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

Errors reported next to a choice are the rule's figures, measured on the base scene on
the project's 2-core machine (BENCHMARKS.md: ``1d`` 0.6 %, ``wave`` 0.2 % in 1D and 0.3 %
in 2D, within 1 % of 2D time stepping, ``2d`` 0.62 %). Costs come from the scene: a 1D or
2D time run's from its own grid and path (:func:`bondlab.sim.cost.
predicted_time_run_cost_s`: nodes, cells per adhesive zone, ``run.t_end``, the pattern's
y nodes, the Richardson companion; CPU seconds on that machine), the wave's from its nodes
(window length, cells per adhesive zone, the y nodes of the stripes or of one period of
them) through the fitted cost model :func:`bondlab.sim.wave.predicted_wave_cost_s`; the
closed forms' and the static blade solves' are the rule's figures.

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
from dataclasses import asdict, dataclass, field, replace

from bondlab._validate import ARGUMENT
from bondlab.compare.rules import (
    CLOSED_FORM_RANGE_WEIGHT,
    FIDELITY_RULES,
    MISFIT_WEIGHTS,
    MODELS,
    FidelityRule,
    rules_table,
)
from bondlab.errors import InputError, SolverError
from bondlab.laws import law_for_scene, law_parameters, reduction_distance
from bondlab.params import Scene
from bondlab.sim.models import AVAILABLE_MODELS, Prediction, predict
from bondlab.sim.pair_wave import is_free_pair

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
        raise InputError(ARGUMENT, "question", "'steady' or 'transient'", question)
    a, p = scene.adhesion, scene.plate
    values = law_parameters(scene)
    d = float(reduction_distance(a.Ea, a.z0, p.D)) if a.Ea > 0 else math.inf
    return {
        "scenario": scene.scenario,
        "substrate": _substrate_kind(scene),
        "cavities": _cavity_kind(scene),
        "question": question,
        **values,
        "w_over_d": math.inf if p.is_1d else values["w_over_d"],
        "d_m": d,
        "law": law_for_scene(scene),
    }


def _substrate_kind(scene: Scene) -> str:
    """The substrate feature: its shape, or for two plates ``free pair``, ``chuck`` (a
    bottom wafer lying on a chuck: time stepping only) or ``deformable``."""
    if scene.substrate.deformable:
        if scene.substrate.support == "chuck":
            return "chuck"
        return "free pair" if is_free_pair(scene) else "deformable"
    return scene.substrate.shape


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


def _cost(rule: FidelityRule, scene: Scene) -> float:
    """Predicted cost of ``rule``'s model on ``scene``, s: from the scene's own grid for
    1D and 2D time runs (:func:`bondlab.sim.cost.predicted_time_run_cost_s`: nodes, cells
    per zone, t_end, pattern), from the wave's nodes for the travelling wave, the rule's
    figure otherwise (closed forms, static blade solves)."""
    if rule.model in ("1d", "2d") and scene.scenario == "wave":
        from bondlab.sim.cost import predicted_pair_run_cost_s, predicted_time_run_cost_s

        if scene.substrate.deformable:  # two plates
            return predicted_pair_run_cost_s(scene, rule.model)
        return predicted_time_run_cost_s(scene, rule.model)
    return rule.predicted_cost_s(scene)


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
    >>> c.model, c.forced, round(c.predicted_cost_s, 1)   # CPU s, bondlab.sim.cost
    ('1d', True, 1.4)
    """
    features = scene_features(scene, question)
    adequate = [r for r in FIDELITY_RULES if not r.misfits(features)]
    if scene.substrate.deformable:  # two plates: time stepping costs 50-100x a rigid run,
        # so the table's order (cheapest first for one plate) gives way to the prediction
        adequate.sort(key=lambda r: _cost(r, scene))
    cheapest = adequate[0] if adequate else _RULES["2d"]
    if model != "auto":
        if model not in available:
            raise InputError(ARGUMENT, "model", "auto or one of " + ", ".join(available),
                             model)
        rule = _RULES[model]
        left = tuple(rule.misfits(features))
        reason = f"model {model} forced (--model)"
        if left:
            reason += f"; it leaves out {', '.join(left)} (adequate: {cheapest.model})"
        return FidelityChoice(model, cheapest.model, bool(left), True, reason, left,
                              _cost(rule, scene), rule.error_for(features),
                              rule.measured, features)
    for rule in adequate:
        if rule.model in available:
            reason = rule.why
            skipped = [r.model for r in adequate[:adequate.index(rule)]]
            if skipped:
                reason += (f" (cheaper adequate model {', '.join(skipped)} not available in "
                           "this version)")
            inadequate = [r for r in FIDELITY_RULES[:FIDELITY_RULES.index(rule)]
                          if r not in adequate and r.model in available]
            if scene.substrate.deformable and len(adequate) > 1:
                reason += (" (two plates: the adequate models "
                           + ", ".join(r.model for r in adequate)
                           + " taken by their predicted cost)")
            if inadequate:
                reason += "; cheaper models left out: " + "; ".join(
                    f"{r.model} ({', '.join(r.misfits(features))})" for r in inadequate)
            return FidelityChoice(rule.model, cheapest.model, False, False, reason, (),
                                  _cost(rule, scene), rule.error_for(features),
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
                          _cost(best, scene), best.error_for(features),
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
