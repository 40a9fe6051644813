"""`--model auto` stays inside the laws' validated ranges (issue 15, item 3).

Each parameter of the infinitely wide base scene is set a decade below and above its thesis
value (table II.2); auto's answer (:func:`predict_scene`) must agree with the 1D travelling
wave (Richardson-extrapolated, default cells) within the error auto states plus the
reference's own: the law's validity tolerance (:data:`bondlab.laws.VALIDITY`) or the
simulator's Richardson estimate. The blade thickness only shapes the start, which the wave
does not see, and a soft plate (E = 16 GPa) has no travelling wave (its far edge sags onto
the substrate): their reference is the 1D time stepper.
"""

import pytest

from bondlab.compare.fidelity import choose_model, predict_scene
from bondlab.laws import VALIDITY, outside_validity
from bondlab.params import load_scene
from bondlab.sim.models import predict
from bondlab.sim.run import Resolution

#: The wave's velocity at a quarter of the beam against a time run's fit window: the
#: outer geometry moves the speed by up to 1 % (tests/sim/test_model_2d.py, 40-100 mm).
OUTER_REL = 0.01

CASES = [
    # (override, model auto must pick)
    ("adhesion.Ea=0.004", "law"), ("adhesion.Ea=0.4", "law"),
    ("adhesion.z0=5e-9", "law"), ("adhesion.z0=5e-7", "law"),
    ("adhesion.beta=1e-9", "law"), ("adhesion.beta=1e-7", "law"),
    ("fluid.eta=1.85e-6", "law"), ("fluid.eta=1.85e-4", "law"),
    ("plate.E=1.6e10", "law"),  # D = 0.55 J: no travelling wave (the far edge sags down)
    ("plate.E=1.6e12", "law"),
    ("blade.thickness=1.5e-5", "law"), ("blade.thickness=1.5e-3", "law"),
    ("adhesion.z0=1e-10", "1d"),  # the issue's case: law 0.51 mm/s, models 2.4 mm/s
]


def _reference(scene, override):
    if override.startswith(("blade.", "plate.E=1.6e10")):  # the start; or no wave
        s = scene.with_overrides(["run.t_end=3.0"])
        p = predict(s, "1d", resolution=Resolution.for_scene(s, 3.0), error_estimate=True)
        return p.velocity_m_s, p.error_estimate_rel
    p = predict(scene, "wave")
    return p.raw.velocity_extrapolated_m_s, p.error_estimate_rel


@pytest.mark.parametrize(("override", "model"), CASES)
def test_auto_agrees_with_the_1d_models_a_decade_either_side(override, model):
    scene = load_scene("thesis_beam_1d", [override])
    choice, pred = predict_scene(scene, resolution=Resolution.for_scene(scene, 3.0),
                                 error_estimate=True)
    assert (choice.model, pred.model) == (model, model)
    stated = (VALIDITY["velocity_infinite"].tolerance_rel if model == "law"
              else pred.error_estimate_rel)
    assert stated is not None and 0 < stated <= 0.05
    v_ref, ref_err = _reference(scene, override)
    rel = abs(pred.velocity_m_s / v_ref - 1)
    assert rel <= stated + ref_err + OUTER_REL, (override, pred.velocity_m_s, v_ref)


def test_the_issue_case_leaves_the_law_and_says_why():
    scene = load_scene("thesis_beam_1d", ["adhesion.z0=1e-10"])
    out = outside_validity(scene)
    assert any(m.startswith("z0_m") for m in out)
    assert any(m.startswith("beta_over_z0") for m in out)
    c = choose_model(scene)
    assert c.model == "1d" and not c.fallback
    forced = choose_model(scene, "law")
    assert forced.fallback and any("z0_m" in m for m in forced.left_out)


def test_every_law_has_a_range_in_every_quantity_it_depends_on():
    front = {"Ea_J_m2", "z0_m", "beta_m", "beta_over_z0", "eta_Pa_s", "D_J", "tb_m",
             "weight_Pa"}
    for law in ("velocity_1d", "velocity_infinite", "velocity_2d_v0", "velocity_2d"):
        assert front <= set(VALIDITY[law].ranges), law
        assert VALIDITY[law].tolerance_rel == 0.05 and VALIDITY[law].source
    assert "w_over_d" in VALIDITY["velocity_2d"].ranges
    assert {"Ea_J_m2", "z0_m", "beta_m", "D_J", "tb_m", "weight_Pa"} <= set(
        VALIDITY["static_unbonded_length"].ranges)
    from bondlab import laws

    for name in laws.__all__:  # every closed form of the module is covered
        if callable(getattr(laws, name)) and name not in (
                "scene_laws", "law_for_scene", "law_parameters", "outside_validity",
                "Validity"):
            assert name in VALIDITY, name
