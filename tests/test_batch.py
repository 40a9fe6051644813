"""Batch campaigns: known-truth campaign → velocities, energies, the Ea offset; failures,
resuming, process pool and Dask."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from bondlab.batch import find_experiments, read_experiment, run_batch, summarise_samples
from bondlab.compare import FreeParameter, Measurement, calibrate, measurements_from_samples
from bondlab.errors import InputError
from bondlab.params import Scene, load_scene
from bondlab.synth.campaign import THESIS_OFFSET_J_M2, render_campaign


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    root = tmp_path_factory.mktemp("campaign")
    truth = render_campaign(root, corrupted=True, blade_times_s=(60.0, 6000.0), seed=2014)
    out = tmp_path_factory.mktemp("out")
    result = run_batch(root, out, workers=1, progress=False)
    return root, truth, result


def test_outputs_and_the_failed_experiment(campaign):
    _root, truth, res = campaign
    for stem in ("results", "samples", "budgets"):
        assert (res.out_dir / f"{stem}.parquet").is_file()
        assert (res.out_dir / f"{stem}.csv").is_file()
    meta = json.loads((res.out_dir / "batch.json").read_text())
    assert meta["experiments"] == len(truth["experiments"]) == 18
    assert [f["experiment"] for f in res.failed] == ["BROKEN/cycle1"]
    assert "wave000001.tif" in res.failed[0]["error"]
    table = pd.read_parquet(res.out_dir / "results.parquet")
    broken = table[table["experiment"] == "BROKEN/cycle1"]
    assert list(broken["status"]) == ["failed"]
    # one row per experiment and line: 3 lines on every good experiment
    good = table[table["status"] != "failed"]
    assert good.groupby("experiment").size().eq(3).all()
    w20 = table[table["sample"] == "W20-Ea40"]
    assert w20["sample_velocity_m_s"].nunique() == 1
    assert w20["sample_velocity_m_s"].iloc[0] == pytest.approx(
        w20.drop_duplicates("experiment")["exp_velocity_m_s"].mean(), rel=1e-12)
    assert (res.out_dir / "experiments" / "W20-Ea40__cycle1" / "chronograph.png").is_file()


def test_velocities_within_their_uncertainties(campaign):
    _, truth, res = campaign
    exp = res.results.drop_duplicates("experiment").set_index("experiment")
    for name, t in truth["experiments"].items():
        if t["kind"] != "wave" or t.get("corrupted"):
            continue
        v = exp.loc[name, "exp_velocity_m_s"]
        assert exp.loc[name, "exp_status"] == "steady"
        assert v == pytest.approx(t["velocity_m_s"], rel=0.025)  # tracking, one sequence
    samples = res.samples.set_index("sample")
    pulls = []
    for sample, s in truth["samples"].items():
        cycles = [t["velocity_m_s"] for t in truth["experiments"].values()
                  if t["sample"] == sample]
        row = samples.loc[sample]
        assert row["n_cycles"] == 3
        # the sample mean against the mean of its true cycle velocities
        assert abs(row["velocity_m_s"] - np.mean(cycles)) < 3 * row["velocity_u_m_s"]
        pulls.append((row["velocity_m_s"] - s["velocity_law_m_s"]) / row["velocity_u_m_s"])
    # against the law (the population mean): χ²/5 of the pulls; 3.0 is its 1 % tail
    assert np.mean(np.square(pulls)) < 3.0
    assert 0.02 < samples["velocity_spread_rel_pooled"].iloc[0] < 0.06  # true 4 %


def test_energies_and_budgets(campaign):
    _, truth, res = campaign
    exp = res.results.drop_duplicates("experiment").set_index("experiment")
    for name in ("blade/t1", "blade/t2"):
        t = truth["experiments"][name]
        assert abs(exp.loc[name, "L_m"] - t["L_m"]) < 3 * exp.loc[name, "L_u_m"]
        assert abs(exp.loc[name, "energy_J_m2"] - t["energy_J_m2"]) < 3 * exp.loc[
            name, "energy_u_J_m2"]
    assert set(res.budgets["experiment"]) == {"blade/t1", "blade/t2"}
    assert {"input", "contribution_rel"} <= set(res.budgets.columns)
    # the pixel scale column in pixels per mm: mm_per_px = 0.05 on the blades, the disk
    # calibration on the waves; px_mm_x, its name before, for one release
    good = res.results[res.results["status"] != "failed"]
    assert (good["px_per_mm_x"] == good["px_mm_x"]).all()
    assert exp.loc["blade/t1", "px_per_mm_x"] == pytest.approx(20.0, rel=1e-12)
    waves = exp[exp["kind"] == "wave"]["px_per_mm_x"].dropna()
    assert len(waves) == 15
    assert np.allclose(waves, truth["px_per_mm"], rtol=0.01)


def test_fitted_offset_matches_truth(campaign):
    _, truth, res = campaign
    base = load_scene("thesis_beam")
    fit = calibrate(measurements_from_samples(res.samples, base),
                    [FreeParameter("adhesion.Ea", "offset")])
    off = fit.values["adhesion.Ea_offset"]
    u = fit.uncertainties["adhesion.Ea_offset"]
    assert abs(off - THESIS_OFFSET_J_M2) < 3 * u
    assert 2e-4 < u < 1.5e-3
    # the same fit on the true cycle velocities: tracking and calibration add no bias
    obs = []
    for sample, s in truth["samples"].items():
        row = res.samples.set_index("sample").loc[sample]
        cycles = [t["velocity_m_s"] for t in truth["experiments"].values()
                  if t["sample"] == sample]
        scene = base.with_overrides([f"plate.width={s['width_m']}",
                                     f"adhesion.Ea={s['Ea_J_m2']}"])
        obs.append(Measurement(sample, scene, float(np.mean(cycles)),
                               float(row["velocity_u_m_s"])))
    ref = calibrate(obs, [FreeParameter("adhesion.Ea", "offset")])
    assert abs(off - ref.values["adhesion.Ea_offset"]) < 0.3 * u


def _small(root, n=2):
    return render_campaign(root, samples=[(0.02, 0.04)], cycles=n, blade_times_s=(),
                           n_frames=10, seed=7)


def test_resume_skips_unchanged_and_reruns_changed(tmp_path):
    root = tmp_path / "c"
    _small(root)
    first = run_batch(root, tmp_path / "o", workers=1, progress=False)
    assert (first.metadata["ran"], first.skipped) == (2, 0)
    again = run_batch(root, tmp_path / "o", workers=1, progress=False)
    assert (again.metadata["ran"], again.skipped) == (0, 2)
    pd.testing.assert_frame_equal(first.results, again.results)
    toml = root / "W20-Ea40" / "cycle2" / "experiment.toml"
    toml.write_text(toml.read_text().replace("cycle = 2", "cycle = 5"))
    third = run_batch(root, tmp_path / "o", workers=1, progress=False)
    assert (third.metadata["ran"], third.skipped) == (1, 1)
    assert sorted(third.results.drop_duplicates("experiment")["cycle"]) == [1, 5]


def test_process_pool_same_as_inline(tmp_path):
    root = tmp_path / "c"
    _small(root)
    inline = run_batch(root, tmp_path / "a", workers=1, progress=False)
    pool = run_batch(root, tmp_path / "b", workers=2, progress=False)
    cols = ["experiment", "line", "velocity_m_s", "velocity_u_m_s"]
    pd.testing.assert_frame_equal(inline.results[cols], pool.results[cols])


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    root = tmp_path / "c"
    _small(root, n=1)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        res = run_batch(root, tmp_path / "o", scheduler=cluster, progress=False)
    assert res.failed == []
    assert res.samples["velocity_m_s"].iloc[0] == pytest.approx(0.024, rel=0.1)


@pytest.mark.parametrize(("text", "match"), [
    ('cycle = 1\n[calibration]\nmm_per_px = 0.2\n', "sample: expected a sample id"),
    ('sample = "a"\n', "calibration: expected exactly one of mm_per_px"),
    ('sample = "a"\ncolour = 1\n[calibration]\nmm_per_px = 0.2\n', "colour: expected one of"),
    ('sample = "a"\nwidth_m = "2 cm"\n[calibration]\nmm_per_px = 0.2\n',
     "width_m: expected a finite number > 0"),
    ('sample = "a"\nkind = "blade"\n[calibration]\nmm_per_px = 0.2\n', "image: expected"),
    ('sample = "a"\n[calibration]\ndisk = "d.tif"\n', "diameter_mm: expected"),
    ('sample = \n', "syntax: expected valid TOML"),
    # not a string: refused by the schema (was a TypeError traceback before)
    ('sample = "a"\n[calibration]\ndisk = 3\ndiameter_mm = 8.0\n',
     "calibration.disk: expected a file name, got 3"),
    ('sample = "a"\n[calibration]\nmm_per_px = 0.2\n[scene]\nbase = 1\n',
     "scene.base: expected a scene TOML file or bundled name, got 1"),
])
def test_experiment_toml_refusals(tmp_path, text, match):
    (tmp_path / "experiment.toml").write_text(text)
    with pytest.raises(InputError, match=match):
        read_experiment(tmp_path)


def test_bad_toml_is_listed_not_raised(tmp_path):
    root = tmp_path / "c"
    _small(root, n=1)
    bad = root / "bad"
    bad.mkdir()
    (bad / "experiment.toml").write_text('sample = "x"\n')
    res = run_batch(root, tmp_path / "o", workers=1, progress=False)
    assert [f["experiment"] for f in res.failed] == ["bad"]
    assert "experiment.toml: calibration" in res.failed[0]["error"]
    assert len(find_experiments(root)) == 2
    with pytest.raises(InputError, match="campaign folder"):
        find_experiments(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="at least one experiment folder"):
        run_batch(tmp_path / "empty", tmp_path / "o2")


def test_summary_single_cycle_has_no_spread():
    df = pd.DataFrame({"experiment": ["a"], "sample": ["s"], "kind": ["wave"],
                       "status": ["steady"], "exp_velocity_m_s": [0.02],
                       "exp_velocity_u_m_s": [1e-4], "width_m": [0.02],
                       "Ea_scene_J_m2": [0.04], "scene_set": ["[]"]})
    s = summarise_samples(df)
    assert s["velocity_u_m_s"].iloc[0] == pytest.approx(1e-4)
    assert math.isnan(s["velocity_std_m_s"].iloc[0])
    assert Scene().adhesion.Ea == 0.04
