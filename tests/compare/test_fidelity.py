"""Model fidelity: the decision table picks the cheapest adequate available model."""

import math

import numpy as np
import pytest

from bondlab.compare.fidelity import (
    FIDELITY_RULES,
    MODELS,
    choose_model,
    predict_scene,
    rules_table,
    scene_features,
)
from bondlab.errors import InputError
from bondlab.params import load_scene
from bondlab.sim.models import AVAILABLE_MODELS
from bondlab.sim.run import Resolution


def test_flat_beams_never_pay_for_a_simulator():
    for overrides in ([], ["plate.width=0.01"], ["plate.width=0.06"], ["plate.width=inf"]):
        assert choose_model(load_scene("thesis_beam", overrides), available=ALL).model == "law"


def test_table_is_data_cheapest_first():
    assert tuple(r.model for r in FIDELITY_RULES) == MODELS
    costs = [r.cost_s for r in FIDELITY_RULES]
    assert costs == sorted(costs)
    df = rules_table()
    assert list(df["available"]) == [m in AVAILABLE_MODELS for m in MODELS]


def test_flat_beam_takes_the_law():
    c = choose_model(load_scene("thesis_beam"))
    assert (c.model, c.adequate_model, c.fallback, c.forced) == ("law", "law", False, False)
    assert c.predicted_cost_s < 1e-2
    assert c.features["w_over_d"] == pytest.approx(5.2127, rel=1e-4)


def test_wide_plate_takes_the_law_and_transient_takes_1d():
    scene = load_scene("thesis_beam_1d")
    assert choose_model(scene).model == "law"
    c = choose_model(scene, question="transient")
    assert (c.model, c.fallback) == ("1d", False)
    assert 0.1 < c.predicted_cost_s < 2.0  # the scene's (bondlab.sim.cost): ~0.5 s


def test_law_out_of_range_goes_to_1d_when_w_much_larger_than_d():
    scene = load_scene("thesis_beam", ["plate.width=0.5", "adhesion.Ea=0.0001"])
    feats = scene_features(scene)
    assert feats["w_over_d"] > 20
    c = choose_model(scene)
    assert c.model == "1d" and not c.fallback
    assert "w ≫ d" in c.reason


LAW_1D = ("law", "1d")  # a version without the 2D and travelling-wave models
ALL = ("law", "1d", "wave", "2d")


@pytest.mark.parametrize(("overrides", "adequate", "model"), [
    (["substrate.shape='bow'", "substrate.bow=30e-6"], "2d", "law"),
    (["plate.width=inf", "substrate.shape='bow'", "substrate.bow=30e-6"], "1d", "1d"),
])
def test_shaped_substrates(overrides, adequate, model):
    scene = load_scene("thesis_beam", overrides)
    c = choose_model(scene, available=LAW_1D)
    assert (c.adequate_model, c.model) == (adequate, model)
    assert c.fallback == (adequate not in LAW_1D)
    full = choose_model(scene, available=ALL)
    assert (full.model, full.fallback) == (adequate, False)
    default = choose_model(scene)  # this version's AVAILABLE_MODELS
    assert default.fallback == (adequate not in AVAILABLE_MODELS)


def test_full_width_trench_on_finite_beam_is_a_1d_pattern():
    # a full-width trench is 1D at any width: the 1D model, its error the width effect
    # (2D law over v_inf, 1.19 on the 2 cm beam); a flat finite beam still needs w/d >= 20
    scene = load_scene("thesis_beam").with_overrides([]).__class__.from_dict(
        {**load_scene("thesis_beam").to_dict(),
         "cavity": [{"kind": "rect", "x0": 0.05, "x1": 0.06, "depth": 10e-6}]})
    c = choose_model(scene, available=LAW_1D)
    assert scene_features(scene)["cavities"] == "trench"
    assert (c.adequate_model, c.model, c.fallback) == ("1d", "1d", False)
    assert c.predicted_error_rel == pytest.approx(0.2)
    assert choose_model(scene).model == "1d"
    flat = {r.model: r for r in FIDELITY_RULES}["1d"]
    assert any(m.startswith("w/d") for m in
               flat.misfits(scene_features(load_scene("thesis_beam"))))


def test_stripes_over_the_whole_length_are_a_travelling_wave():
    # x-invariant stripes: the 2D travelling wave with its cavities (one steady solve)
    data = load_scene("thesis_beam").to_dict()
    data["cavity"] = [{"kind": "rect", "x0": 0.0, "x1": 0.2, "y0": 0.005, "y1": 0.006}]
    scene = load_scene("thesis_beam").from_dict(data)
    assert scene_features(scene)["cavities"] == "stripes"
    c = choose_model(scene, available=LAW_1D)
    assert (c.adequate_model, c.model, c.fallback) == ("wave", "law", True)
    assert "cavities = stripes" in c.left_out
    assert choose_model(scene, available=ALL).model == "wave"
    # stripes that stop before the far edge vary along x: 2D time stepping
    data["cavity"][0]["x1"] = 0.1
    assert choose_model(load_scene("thesis_beam").from_dict(data)).model == "2d"


def test_travelling_wave_for_wide_flat_plates():
    scene = load_scene("thesis_beam_1d", ["adhesion.Ea=0.0001"])  # outside the law's range
    assert choose_model(scene, available=ALL).model == "1d"  # cheaper than one wave solve
    c = choose_model(scene, available=("law", "wave", "2d"))
    assert (c.model, c.fallback) == ("wave", False)
    assert "cheaper adequate model 1d not available" in c.reason
    # a finite flat beam is a 2D travelling-wave case: one steady solve, not a time run
    narrow = load_scene("thesis_beam", ["adhesion.Ea=0.0001"])
    c = choose_model(narrow, available=("law", "wave", "2d"))
    assert (c.model, c.fallback) == ("wave", False)
    beam = load_scene("thesis_beam")  # one steady solve against a 5 s time run
    assert (choose_model(beam, "wave").predicted_cost_s
            < 0.3 * choose_model(beam, "2d").predicted_cost_s)


def test_forced_model_reports_what_it_leaves_out():
    c = choose_model(load_scene("thesis_beam"), "1d")
    assert c.forced and c.fallback and c.model == "1d" and c.adequate_model == "law"
    assert "forced" in c.reason
    # the library names the argument (the CLI reports it as --model)
    with pytest.raises(InputError, match=r"^argument: model: expected auto or one of law"):
        choose_model(load_scene("thesis_beam"), "2d", available=LAW_1D)


def test_blade_scene_law_and_cost_scaling():
    c = choose_model(load_scene("thesis_blade"))
    assert c.model == "law"
    # a time run's cost is the scene's (bondlab.sim.cost): it follows t_end
    short, long_ = (choose_model(load_scene("thesis_beam_1d", [f"run.t_end={t}"]), "1d")
                    for t in (1.0, 5.0))
    assert 3 < long_.predicted_cost_s / short.predicted_cost_s < 5


def test_predict_scene_runs_the_choice():
    scene = load_scene("thesis_beam_1d", ["run.t_end=1.0"])
    choice, pred = predict_scene(scene, "1d", resolution=Resolution.for_scene(scene, 2.0),
                                 error_estimate=False)
    assert choice.model == pred.model == "1d"
    assert pred.velocity_m_s == pytest.approx(0.0128, rel=0.05)
    choice, pred = predict_scene(load_scene("thesis_beam"))
    assert pred.velocity_m_s == pytest.approx(13.85e-3, rel=1e-3)
    assert math.isfinite(choice.predicted_error_rel)


# -- fallback when a model fails, and answers that are not physical (issue 15) -------------

def test_auto_falls_back_to_the_next_model_when_one_fails(monkeypatch):
    import bondlab.compare.fidelity as fidelity
    from bondlab.errors import SolverError

    real = fidelity.predict

    def failing_law(scene, model, **opts):
        if model == "law":
            raise SolverError("synthetic failure of the law")
        return real(scene, model, **opts)

    monkeypatch.setattr(fidelity, "predict", failing_law)
    scene = load_scene("thesis_beam_1d", ["run.t_end=1.0"])
    res = Resolution.for_scene(scene, 2.0)
    choice, pred = predict_scene(scene, resolution=res, error_estimate=False)
    assert (choice.model, pred.model, choice.fallback, choice.failed) == ("1d", "1d", True,
                                                                          ("law",))
    assert choice.adequate_model == "law" and "law failed (synthetic" in choice.reason
    assert pred.fallback["failed"] == [{"model": "law", "error": "synthetic failure of the law"}]
    assert pred.details["fallback"] is pred.fallback
    assert pred.to_dict()["fallback"]["model"] == "1d"
    assert pred.velocity_m_s == pytest.approx(0.0128, rel=0.05)
    # a forced model's failure is the failure; when every model fails, all are named
    with pytest.raises(SolverError, match="synthetic"):
        predict_scene(scene, "law")
    with pytest.raises(SolverError, match="no model answers this scene: law: synthetic"):
        predict_scene(scene, available=("law",))


def test_weak_adhesion_on_a_beam_is_a_model_limit_then_the_2d_answer():
    # issue 15 item 7: Ea = 10 uJ/m2 on the 2 cm beam. Nothing is adequate (Ea below every
    # checked range); the wave leaves out the least but finds no travelling wave (the front
    # stops): auto says so and hands over to 2D time stepping, which answers "stopped".
    scene = load_scene("thesis_beam", ["adhesion.Ea=1e-5", "run.t_end=1.0"])
    c = choose_model(scene)
    assert (c.model, c.fallback) == ("wave", True) and "no model is adequate" in c.reason
    choice, pred = predict_scene(scene, resolution=Resolution.for_scene(scene, 1.5),
                                 error_estimate=False)
    assert (choice.model, choice.failed, pred.status) == ("2d", ("wave",), "stopped")
    assert pred.velocity_m_s is None and "wave failed" in pred.fallback["reason"]


def test_a_law_outside_its_range_is_the_last_resort():
    # thesis_beam_1d with Ea = 10 uJ/m2: every model is outside its Ea range; the law, a
    # closed form out of its validated range, weighs more than the 1D simulator
    scene = load_scene("thesis_beam_1d", ["adhesion.Ea=1e-5"])
    rules = {r.model: r for r in FIDELITY_RULES}
    feats = scene_features(scene)
    assert rules["law"].penalty(feats) > rules["1d"].penalty(feats)
    assert choose_model(scene).model == "1d"
    # the 2D time stepper needs a finite width: never auto's answer on w = inf
    assert any("finite width" in m for m in rules["2d"].misfits(feats))


@pytest.mark.parametrize(("status", "v", "L", "front_x"), [
    ("reached_end", -2e-3, None, None),      # Ea = 0 used to return this with exit 0
    ("steady", float("nan"), None, None),
    ("steady", 0.0, None, None),
    ("unsteady", None, None, None),
    ("steady", 1e-2, None, [0.01, 0.02, 0.03, 0.04, 0.035, 0.030]),  # goes backwards
    ("equilibrium", None, float("inf"), None),
    ("equilibrium", None, -0.01, None),
])
def test_answers_that_are_not_physical_are_solver_errors(status, v, L, front_x):
    import pandas as pd

    from bondlab.errors import SolverError
    from bondlab.sim.models import Prediction, _check_physical

    front = None if front_x is None else pd.DataFrame(
        {"t_s": np.arange(len(front_x)) * 0.1, "x_front_m": front_x})
    with pytest.raises(SolverError, match="not physical|goes backwards"):
        _check_physical(Prediction("1d", status, v, 0.1, L_m=L, front=front))


def test_physical_answers_pass_the_guard():
    import pandas as pd

    from bondlab.sim.models import Prediction, _check_physical

    front = pd.DataFrame({"t_s": [0.0, 0.1, 0.2, 0.3], "x_front_m": [0.01, 0.02, 0.02, 0.03]})
    for p in (Prediction("1d", "steady", 1e-2, 0.1, front=front),
              Prediction("1d", "stopped", None, 0.1),
              Prediction("1d", "equilibrium", None, 0.1, L_m=0.05)):
        assert _check_physical(p) is p


def test_the_wave_is_not_chosen_outside_the_z0_it_was_checked_on():
    # 2D wave against 2D time stepping: within 0.8 % for z0 = 25-100 nm, 26 % off at 5 nm
    wave = {r.model: r for r in FIDELITY_RULES}["wave"]
    low = scene_features(load_scene("thesis_beam", ["adhesion.z0=5e-9", "adhesion.Ea=2e-3"]))
    assert any(m.startswith("z0_m") for m in wave.misfits(low))
    assert not wave.misfits(scene_features(load_scene("thesis_beam", ["adhesion.Ea=2e-3"])))
    c = choose_model(load_scene("thesis_beam", ["adhesion.z0=5e-9", "adhesion.Ea=2e-3"]))
    assert c.model == "2d" and "z0_m" in c.reason
