"""Simulated fields as an xarray Dataset, and NetCDF output (the ``xarray`` extra).

:func:`simulation_dataset` turns a :class:`bondlab.sim.result.SimulationResult` into an
``xarray.Dataset`` (docs/formats.md, "Simulated fields"):

* ``gap_m``, ``pressure_Pa`` over (``t_s``, ``x_m``): the snapshot profiles (1D: the beam;
  2D: the centre row). The run refines its grid around the front as it moves, so ``x_m``
  is the union of the snapshots' nodes: a snapshot has its own values at its own nodes,
  NaN at the others (every value is the profiles table's, none is interpolated);
* 2D: ``gap_xy_m``, ``pressure_xy_Pa`` over (``t_s``, ``y_m``, ``x_m``): the whole
  snapshots (the ``fields`` table), on the union of their nodes in the same way. A run that
  solved half the beam (a scene symmetric about y = w/2) holds the rows from the centre
  line to the free edge; the other half is their mirror image (attribute ``rows``);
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
          "x_front_lines_m": ("m", "front position on each row across the beam"),
          "gap_xy_m": ("m", "gap between the wafers over the plate"),
          "pressure_xy_Pa": ("Pa", "gas pressure in the gap over the plate")}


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


def _fields(table: pd.DataFrame, t: np.ndarray, y: np.ndarray, x: np.ndarray) -> dict:
    """The ``fields`` long table as (t, y, x) arrays on the given node unions (NaN holes)."""
    idx = (np.searchsorted(t, table["t_s"].to_numpy(float)),
           np.searchsorted(y, table["y_m"].to_numpy(float)),
           np.searchsorted(x, table["x_m"].to_numpy(float)))
    out = {}
    for name, column in (("gap_xy_m", "gap_m"), ("pressure_xy_Pa", "pressure_Pa")):
        grid = np.full((t.size, y.size, x.size), np.nan)
        grid[idx] = table[column].to_numpy(float)
        out[name] = grid
    return out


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
    fields = getattr(result, "fields", None)
    has_fields = fields is not None and len(fields) > 0 and "x_m" in coords
    ys = [fields["y_m"].to_numpy(float)] if has_fields else []
    if result.lines is not None and len(result.lines):
        ys.append(result.lines["y_m"].to_numpy(float))
    if ys:  # one y coordinate: the rows of the lines table and of the fields
        coords["y_m"] = np.unique(np.concatenate(ys))
    if result.lines is not None and len(result.lines):
        lines = result.lines
        t = np.unique(lines["t_s"].to_numpy(float))
        grid = np.full((t.size, coords["y_m"].size), np.nan)
        grid[np.searchsorted(t, lines["t_s"].to_numpy(float)),
             np.searchsorted(coords["y_m"], lines["y_m"].to_numpy(float))] = \
            lines["x_front_m"].to_numpy(float)
        coords["t_lines_s"] = t
        data_vars["x_front_lines_m"] = (("t_lines_s", "y_m"), grid)
    if has_fields:
        for name, grid in _fields(fields, coords["t_s"], coords["y_m"], coords["x_m"]).items():
            data_vars[name] = (("t_s", "y_m", "x_m"), grid)
    ds = xr.Dataset(data_vars, coords=coords, attrs=_attrs(result))
    for name in list(ds.coords) + list(ds.data_vars):
        units, long_name = _UNITS[name]
        ds[name].attrs.update(units=units, long_name=long_name)
    if "gap_m" in ds and result.model == "2d":
        ds["gap_m"].attrs["row"] = "centre row of the beam"
        ds["pressure_Pa"].attrs["row"] = "centre row of the beam"
    if has_fields:
        half = bool(result.diagnostics.get("symmetric", False))
        rows = ("centre line y = w/2 to the free edge (half beam solved; the other half is "
                "its mirror image)" if half else "the whole width")
        for name in ("gap_xy_m", "pressure_xy_Pa"):
            ds[name].attrs["rows"] = rows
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
