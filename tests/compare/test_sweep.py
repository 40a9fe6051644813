"""Sweeps over an executor, cached by scene digest (process pool, in-process, Dask)."""

import json

import pytest

from bondlab.compare.sweep import SWEEP_COLUMNS, sweep
from bondlab.laws import velocity_2d
from bondlab.params import load_scene
from bondlab.sim.run import Resolution

WIDTHS = [0.01, 0.02, 0.04]


def test_law_sweep_matches_iv6(tmp_path):
    scene = load_scene("thesis_beam")
    df = sweep(scene, "plate.width", WIDTHS, model="law", workers=1, cache_dir=tmp_path)
    assert list(df.columns) == SWEEP_COLUMNS
    expect = velocity_2d(0.04, 50e-9, 1.85e-5, scene.plate.D, [0.01, 0.02, 0.04])
    assert df["velocity_m_s"].to_numpy() == pytest.approx(expect, rel=1e-12)
    assert not df["cached"].any()
    assert len(list(tmp_path.glob("*.json"))) == 3
    again = sweep(scene, "plate.width", WIDTHS, model="law", workers=1, cache_dir=tmp_path)
    assert again["cached"].all()
    assert again["velocity_m_s"].tolist() == df["velocity_m_s"].tolist()
    assert df.attrs["metadata"]["parameter"] == "plate.width"


def test_cache_is_keyed_by_digest(tmp_path):
    scene = load_scene("thesis_beam")
    sweep(scene, "adhesion.Ea", [0.04], model="law", workers=1, cache_dir=tmp_path)
    (entry,) = tmp_path.glob("*.json")
    assert entry.name.startswith(scene.digest())  # Ea=0.04 is the base scene itself
    row = json.loads(entry.read_text())
    assert row["model"] == "law"
    no_cache = sweep(scene, "adhesion.Ea", [0.04], model="law", workers=1)
    assert not no_cache["cached"].any()


def test_process_pool_1d_sweep(tmp_path):
    base = load_scene("thesis_beam_1d", ["run.t_end=1.0"])
    res = Resolution.for_scene(base, 2.0)
    df = sweep(base, "adhesion.Ea", [0.04, 0.08], model="1d", workers=2,
               cache_dir=tmp_path, resolution=res, error_estimate=False)
    v = df["velocity_m_s"].to_numpy()
    # v ∝ Ea^(5/4) (IV.1/IV.2): 2^1.25 = 2.38 when converged; this coarse 1 s run
    # (2 cells per zone, still in the initiation transient) gives 2.21
    assert 1.9 < v[1] / v[0] < 2.6
    assert set(df["status"]) == {"steady"}
    inline = sweep(base, "adhesion.Ea", [0.04, 0.08], model="1d", workers=1,
                   resolution=res, error_estimate=False)
    assert inline["velocity_m_s"].tolist() == df["velocity_m_s"].tolist()


def test_dask_local_cluster_same_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    scene = load_scene("thesis_beam")
    local = sweep(scene, "plate.width", WIDTHS, model="law", workers=1)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        on_dask = sweep(scene, "plate.width", WIDTHS, model="law", scheduler=cluster,
                        cache_dir=tmp_path)
        # the --scheduler ADDRESS form: a client opened (and closed) from the address
        by_address = sweep(scene, "plate.width", WIDTHS, model="law",
                           scheduler=cluster.scheduler_address)
    assert by_address["velocity_m_s"].tolist() == local["velocity_m_s"].tolist()
    assert on_dask["velocity_m_s"].tolist() == local["velocity_m_s"].tolist()
    assert on_dask.attrs["metadata"]["scheduler"] is not None
