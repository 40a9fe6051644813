"""Calibration of declared free parameters: the Ea offset of the thesis (+24 mJ/m²)."""

import numpy as np
import pytest

from bondlab.compare.calibrate import FreeParameter, Measurement, calibrate
from bondlab.compare.comparison import compare, load_comparison
from bondlab.errors import InputError
from bondlab.laws import velocity_2d
from bondlab.params import Scene

OFFSET = 0.024


def _synthetic(rng, rel_noise=0.04):
    out, truth = [], []
    base = Scene()
    for w in (0.01, 0.02, 0.03, 0.05):
        for Ea in (0.03, 0.05, 0.08):
            scene = base.with_overrides([f"plate.width={w}", f"adhesion.Ea={Ea}"])
            v_true = float(velocity_2d(Ea + OFFSET, 50e-9, 1.85e-5, scene.plate.D, w))
            v = v_true * (1 + rel_noise * rng.standard_normal())
            out.append(Measurement(f"w{w}-Ea{Ea}", scene, v, rel_noise * v_true))
            truth.append(v_true)
    return out, np.array(truth)


def test_offset_recovered_within_uncertainty(rng):
    obs, _ = _synthetic(rng)
    fit = calibrate(obs, [FreeParameter("adhesion.Ea", "offset")], model="law")
    off, u = fit.values["adhesion.Ea_offset"], fit.uncertainties["adhesion.Ea_offset"]
    assert fit.success
    assert abs(off - OFFSET) < 3 * u
    assert 1e-4 < u < 3e-3
    assert fit.dof == 11
    assert 0.2 < fit.chi2_red < 3.0
    assert set(fit.residuals.columns) >= {"experiment", "residual_m_s", "residual_norm"}
    assert np.abs(fit.residuals["residual_norm"]).max() < 4


def test_uncertainty_matches_scatter_of_repeated_fits(rng):
    fits = []
    for _ in range(15):
        obs, _ = _synthetic(rng)
        fit = calibrate(obs, [FreeParameter("adhesion.Ea", "offset")], model="law")
        fits.append((fit.values["adhesion.Ea_offset"], fit.uncertainties["adhesion.Ea_offset"]))
    vals, us = np.array(fits).T
    assert vals.mean() == pytest.approx(OFFSET, abs=3 * us.mean() / np.sqrt(15))
    assert vals.std(ddof=1) == pytest.approx(us.mean(), rel=0.5)


def test_two_parameters_and_scale_kind(rng):
    obs, _ = _synthetic(rng, rel_noise=0.01)
    fit = calibrate(obs, [FreeParameter("adhesion.Ea", "offset"),
                          FreeParameter("fluid.eta", "scale")], model="law")
    assert fit.covariance.shape == (2, 2)
    assert abs(fit.values["adhesion.Ea_offset"] - OFFSET) < 4 * fit.uncertainties[
        "adhesion.Ea_offset"]
    assert abs(fit.values["fluid.eta_scale"] - 1) < 4 * fit.uncertainties["fluid.eta_scale"]


def test_refusals():
    s = Scene()
    with pytest.raises(InputError, match="velocity_u_m_s"):
        Measurement("x", s, 0.01, 0.0)
    with pytest.raises(InputError, match="offset, value or scale"):
        FreeParameter("adhesion.Ea", "shift")
    with pytest.raises(InputError, match="more measurements"):
        calibrate([Measurement("x", s, 0.01, 0.001)], [FreeParameter("adhesion.Ea")])


def test_experiments_toml_roundtrip(tmp_path, rng):
    obs, _ = _synthetic(rng)
    lines = ['scene = "thesis_beam"', 'model = "auto"', "",
             "[[free]]", 'key = "adhesion.Ea"', 'kind = "offset"', ""]
    for m in obs:
        lines += ["[[experiment]]", f'id = "{m.experiment}"',
                  f"velocity_m_s = {m.velocity_m_s!r}", f"velocity_u_m_s = {m.velocity_u_m_s!r}",
                  f'set = ["plate.width={m.scene.plate.width}", '
                  f'"adhesion.Ea={m.scene.adhesion.Ea}"]', ""]
    path = tmp_path / "EXPERIMENTS.toml"
    path.write_text("\n".join(lines))
    spec = load_comparison(path)
    comp = compare(spec)
    assert set(comp.table["model"]) == {"law"}
    fit = comp.calibration
    assert abs(fit.values["adhesion.Ea_offset"] - OFFSET) < 3 * fit.uncertainties[
        "adhesion.Ea_offset"]
    out = comp.to_dict()
    assert len(out["experiments"]) == 12 and "fit" in out
    bad = tmp_path / "bad.toml"
    bad.write_text('[[experiment]]\nid = "a"\nvelocity_m_s = "fast"\nvelocity_u_m_s = 1\n')
    with pytest.raises(InputError, match=r"bad.toml: experiment\[0\].velocity_m_s"):
        load_comparison(bad)


def test_calibrate_through_the_1d_simulator():
    from bondlab.sim.models import predict
    from bondlab.sim.run import Resolution

    base = Scene().with_overrides(["plate.width=inf", "run.t_end=0.5"])
    res = Resolution.for_scene(base, 1.5)
    opts = {"resolution": res, "error_estimate": False}
    obs = []
    for Ea in (0.04, 0.07):
        nominal = base.with_overrides([f"adhesion.Ea={Ea}"])
        truth = nominal.with_overrides([f"adhesion.Ea={Ea + 0.01}"])
        v = predict(truth, "1d", **opts).velocity_m_s
        obs.append(Measurement(f"Ea{Ea}", nominal, v, 0.02 * v))
    fit = calibrate(obs, [FreeParameter("adhesion.Ea")], model="1d", options=opts)
    assert set(fit.residuals["model"]) == {"1d"}
    assert fit.values["adhesion.Ea_offset"] == pytest.approx(0.01, abs=5e-4)
    assert fit.metadata["diff_step"] == 1e-2


def test_a_parameter_the_model_ignores_is_not_a_success():
    scenes = [Scene().with_overrides([f"plate.width={w}"]) for w in (0.01, 0.02, 0.04)]
    obs = [Measurement(f"w{i}", s, 0.015, 0.001) for i, s in enumerate(scenes)]
    fit = calibrate(obs, [FreeParameter("gravity.g", "scale")], model="law")
    assert fit.success is False and "not identifiable" in fit.message
    assert np.isnan(fit.uncertainties["gravity.g_scale"])  # never a zero uncertainty


def test_free_parameter_key_is_checked():
    with pytest.raises(InputError, match="free.key: expected a key of"):
        FreeParameter("adhesion.Eaa")
    with pytest.raises(InputError, match="bounds"):
        FreeParameter("adhesion.Ea", bounds=(1.0, 0.0))
