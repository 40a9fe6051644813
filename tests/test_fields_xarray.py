"""SimulationResult.to_xarray and the NetCDF of ``bondlab simulate --out``."""

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from bondlab.cli import app
from bondlab.params import load_scene
from bondlab.sim.result import SimulationResult

xr = pytest.importorskip("xarray")
runner = CliRunner()


def _result(model: str = "1d", lines: bool = False) -> SimulationResult:
    """A result with regridded snapshots (different x nodes at each time), as a run has."""
    rng = np.random.default_rng(7)
    parts = []
    for k, t in enumerate((0.0, 0.5, 1.0)):
        x = np.sort(rng.uniform(0.0, 0.1, 20 + 5 * k))
        parts.append(pd.DataFrame({"t_s": t, "x_m": x, "gap_m": rng.uniform(0, 1e-5, x.size),
                                   "pressure_Pa": rng.uniform(9e4, 1e5, x.size)}))
    front = pd.DataFrame({"t_s": np.linspace(0, 1, 11), "x_front_m": np.linspace(0, 0.05, 11)})
    table = None
    if lines:
        y = np.array([0.0, 0.005, 0.01])
        t = np.array([0.0, 0.5, 1.0])
        table = pd.DataFrame({"t_s": np.repeat(t, y.size), "y_m": np.tile(y, t.size),
                              "x_front_m": rng.uniform(0, 0.05, t.size * y.size)})
    return SimulationResult(load_scene("thesis_beam_1d"), model, "steady", 0.02, 1e-4,
                            (0.2, 0.8), front, pd.concat(parts, ignore_index=True), 1.0,
                            lines=table)


def test_1d_fields_over_t_and_x():
    res = _result()
    ds = res.to_xarray()
    assert ds["gap_m"].dims == ("t_s", "x_m") and ds["pressure_Pa"].dims == ("t_s", "x_m")
    np.testing.assert_array_equal(ds["t_s"], [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(ds["x_m"], np.unique(res.profiles["x_m"]))
    for t, snap in res.profiles.groupby("t_s"):
        row = ds.sel(t_s=t)
        np.testing.assert_array_equal(row["gap_m"].sel(x_m=snap["x_m"].to_numpy()),
                                      snap["gap_m"])
        np.testing.assert_array_equal(row["pressure_Pa"].sel(x_m=snap["x_m"].to_numpy()),
                                      snap["pressure_Pa"])
        assert int(row["gap_m"].notnull().sum()) == len(snap)  # NaN at other nodes only
    np.testing.assert_array_equal(ds["x_front_m"], res.front["x_front_m"])
    np.testing.assert_array_equal(ds["t_front_s"], res.front["t_s"])
    units = {name: ds[name].attrs["units"] for name in (*ds.coords, *ds.data_vars)}
    assert units == {"t_s": "s", "x_m": "m", "t_front_s": "s", "gap_m": "m",
                     "pressure_Pa": "Pa", "x_front_m": "m"}
    assert ds.attrs["velocity_m_s"] == 0.02 and ds.attrs["model"] == "1d"
    assert ds.attrs["scene"] == res.scene.name
    np.testing.assert_array_equal(ds.attrs["window_s"], [0.2, 0.8])
    assert "stopped_at_m" not in ds.attrs  # None: not an attribute


def test_2d_front_over_t_and_y_and_netcdf_roundtrip(tmp_path):
    from bondlab.io.fields import write_netcdf

    res = _result("2d", lines=True)
    ds = res.to_xarray()
    assert ds["x_front_lines_m"].dims == ("t_lines_s", "y_m")
    assert ds["y_m"].attrs["units"] == "m" and ds["gap_m"].attrs["row"].startswith("centre")
    wide = res.lines.pivot(index="t_s", columns="y_m", values="x_front_m")
    np.testing.assert_array_equal(ds["x_front_lines_m"], wide.to_numpy())
    path = write_netcdf(res, tmp_path / "sim.nc")
    back = xr.open_dataset(path, engine="scipy")
    try:
        xr.testing.assert_identical(back.load(), ds)
    finally:
        back.close()


def test_simulate_out_writes_netcdf(tmp_path):
    out = tmp_path / "out"
    r = runner.invoke(app, ["simulate", "thesis_beam_1d", "--model", "1d",
                            "--no-error-estimate", "--json", "--out", str(out)])
    assert r.exit_code == 0, r.output
    profiles = pd.read_parquet(out / "profiles.parquet")
    front = pd.read_parquet(out / "front.parquet")
    with xr.open_dataset(out / "simulation.nc") as ds:
        assert ds["gap_m"].attrs["units"] == "m" and ds["t_s"].attrs["units"] == "s"
        assert ds.sizes["t_s"] == profiles["t_s"].nunique()
        last = profiles[profiles["t_s"] == profiles["t_s"].max()]
        np.testing.assert_array_equal(
            ds["gap_m"].isel(t_s=-1).sel(x_m=last["x_m"].to_numpy()), last["gap_m"])
        np.testing.assert_array_equal(ds["x_front_m"], front["x_front_m"])


def test_2d_run_keeps_whole_fields_over_t_y_x():
    """A 2D run's snapshots hold every row: the centre row is the profiles table, and the
    front found on each row of the last snapshot is the lines table's front on that row."""
    from bondlab.sim.fronts import gap_front
    from bondlab.sim.run import Resolution
    from bondlab.sim.run2d import simulate_2d

    scene = load_scene("thesis_beam").with_overrides(["run.t_end=0.3"])
    res = simulate_2d(scene, Resolution.for_scene(scene, 1.5), error_estimate=False,
                      snapshot_interval=0.1)
    ds = res.to_xarray()
    assert ds["gap_xy_m"].dims == ("t_s", "y_m", "x_m")
    assert ds["pressure_xy_Pa"].attrs["units"] == "Pa"
    assert ds["gap_xy_m"].attrs["rows"].startswith("centre line")  # symmetric: half beam
    ny = res.fields["y_m"].nunique()
    assert ds.sizes["t_s"] == 4 and ds.sizes["y_m"] == ny > 5
    assert int(ds["gap_xy_m"].notnull().sum()) == len(res.fields)  # NaN at other nodes only
    centre = ds["gap_xy_m"].sel(y_m=scene.plate.width / 2)
    np.testing.assert_array_equal(centre.to_numpy(), ds["gap_m"].to_numpy())
    last = ds.isel(t_s=-1)
    z0 = scene.adhesion.z0
    fronts = [gap_front(ds["x_m"].to_numpy(), last["gap_xy_m"].sel(y_m=y).to_numpy(),
                             z0, 15e-9) for y in ds["y_m"].to_numpy()]
    np.testing.assert_allclose(fronts, ds["x_front_lines_m"].isel(t_lines_s=-1), atol=1e-12)
    assert fronts[-1] > fronts[0]  # the free edge leads the centre line


def test_a_two_plate_2d_run_keeps_its_gap_field():
    """A deformable bottom wafer (BondingPair2D): the fields hold the gap u_top − u_bottom
    on every row; its centre row is the profiles table's gap."""
    from bondlab.sim.run import Resolution
    from bondlab.sim.run2d import simulate_2d

    scene = load_scene("thesis_beam").with_overrides(
        ["run.t_end=0.05", "substrate.deformable=true", "substrate.support=clamped"])
    res = simulate_2d(scene, Resolution.for_scene(scene, 1.5), error_estimate=False,
                      snapshot_interval=0.025)
    ds = res.to_xarray()
    assert ds["gap_xy_m"].dims == ("t_s", "y_m", "x_m") and ds.sizes["t_s"] == 3
    centre = ds["gap_xy_m"].sel(y_m=scene.plate.width / 2)
    np.testing.assert_array_equal(centre.to_numpy(), ds["gap_m"].to_numpy())
    assert float(ds["gap_xy_m"].min()) > 0.0  # no negative gap anywhere
