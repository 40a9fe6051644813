"""Simulated fields as an xarray Dataset, and NetCDF output (the ``xarray`` extra).

:func:`simulation_dataset` turns a :class:`bondlab.sim.result.SimulationResult` into an
``xarray.Dataset`` (docs/formats.md, "Simulated fields"):

* ``gap_m``, ``pressure_Pa`` over (``t_s``, ``x_m``): the snapshot profiles (1D: the beam;
  2D: the centre row, the row the 2D run keeps — it does not keep whole (x, y) fields).
  The run refines its grid around the front as it moves, so ``x_m`` is the union of the
  snapshots' nodes: a snapshot has its own values at its own nodes, NaN at the others
  (every value is the profiles table's, none is interpolated);
* ``x_front_m`` over ``t_front_s``: the front at every accepted step (the ``front`` table);
* 2D: ``x_front_lines_m`` over (``t_lines_s``, ``y_m``): the front across the beam (the
  ``lines`` table).

Coordinates and variables carry ``units`` and ``long_name`` attributes; the dataset's
attributes hold the scene, model, status, velocity and fit window (SI units; ``None``
values are left out, NetCDF has no null attribute).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["netcdf_engine", "simulation_dataset", "write_netcdf"]

_UNITS = {"t_s": ("s", "time"), "x_m": ("m", "position along the plate"),
          "y_m": ("m", "position across the beam"), "t_front_s": ("s", "time of a step"),
          "t_lines_s": ("s", "time of a front line"),
          "gap_m": ("m", "gap between the wafers"),
          "pressure_Pa": ("Pa", "gas pressure in the gap"),
          "x_front_m": ("m", "front position (centre row)"),
          "x_front_lines_m": ("m", "front position on each row across the beam")}


def _xarray():
    try:
        import xarray
    except ImportError:
        raise ImportError("SimulationResult.to_xarray needs xarray: "
                          "pip install 'bondlab[xarray]'") from None
    return xarray


def _grid(table: pd.DataFrame, row: str, col: str, values: list[str]):
    """A long table as 2D arrays over its unique ``row`` × ``col`` values (NaN holes)."""
    rows, r_idx = np.unique(table[row].to_numpy(float), return_inverse=True)
    cols, c_idx = np.unique(table[col].to_numpy(float), return_inverse=True)
    out = {}
    for name in values:
        grid = np.full((rows.size, cols.size), np.nan)
        grid[r_idx, c_idx] = table[name].to_numpy(float)
        out[name] = grid
    return rows, cols, out


def _attrs(result) -> dict:
    attrs = {"scene": result.scene.name, "model": result.model, "status": result.status,
             "velocity_m_s": result.velocity_m_s, "velocity_u_m_s": result.velocity_u_m_s,
             "window_s": list(result.window_s), "error_estimate_rel": result.error_estimate_rel,
             "stopped_at_m": result.stopped_at_m, "source": "bondlab simulate",
             "Conventions": "CF-1.8"}
    out = {}
    for key, value in attrs.items():
        if value is None or (isinstance(value, float) and not np.isfinite(value)):
            continue
        out[key] = np.asarray(value, dtype=float) if key == "window_s" else value
    return out


def simulation_dataset(result):
    """The fields of a simulation as an ``xarray.Dataset`` (see the module docstring).

    Parameters
    ----------
    result : SimulationResult

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    ImportError
        xarray is not installed (``pip install 'bondlab[xarray]'``).
    """
    xr = _xarray()
    data_vars, coords = {}, {}
    profiles = result.profiles
    if profiles is not None and len(profiles):
        t, x, grids = _grid(profiles, "t_s", "x_m", ["gap_m", "pressure_Pa"])
        coords.update(t_s=t, x_m=x)
        for name, grid in grids.items():
            data_vars[name] = (("t_s", "x_m"), grid)
    front = result.front
    coords["t_front_s"] = front["t_s"].to_numpy(float)
    data_vars["x_front_m"] = (("t_front_s",), front["x_front_m"].to_numpy(float))
    if result.lines is not None and len(result.lines):
        t, y, grids = _grid(result.lines, "t_s", "y_m", ["x_front_m"])
        coords.update(t_lines_s=t, y_m=y)
        data_vars["x_front_lines_m"] = (("t_lines_s", "y_m"), grids["x_front_m"])
    ds = xr.Dataset(data_vars, coords=coords, attrs=_attrs(result))
    for name in list(ds.coords) + list(ds.data_vars):
        units, long_name = _UNITS[name]
        ds[name].attrs.update(units=units, long_name=long_name)
    if "gap_m" in ds and result.model == "2d":
        ds["gap_m"].attrs["row"] = "centre row of the beam"
        ds["pressure_Pa"].attrs["row"] = "centre row of the beam"
    return ds


def netcdf_engine() -> str | None:
    """The NetCDF writer available: ``netcdf4``, else ``scipy`` (NetCDF3), else None
    (also None without xarray)."""
    try:
        import xarray  # noqa: F401
    except ImportError:
        return None
    for module, engine in (("netCDF4", "netcdf4"), ("scipy.io", "scipy")):
        try:
            __import__(module)
        except ImportError:
            continue
        return engine
    return None  # pragma: no cover - scipy is a dependency


def write_netcdf(result, path: str | Path) -> Path | None:
    """Write :func:`simulation_dataset` to ``path`` atomically; None without xarray."""
    from bondlab._files import atomic_write

    engine = netcdf_engine()
    if engine is None:
        return None
    ds = simulation_dataset(result)
    return atomic_write(Path(path), lambda p: ds.to_netcdf(p, engine=engine))
