"""Parameter sweeps (v vs w, v vs Ea, ...) over an executor, cached by scene digest.

:func:`sweep` builds one scene per value (``section.key=value`` overrides of a base scene),
runs every point on a ``concurrent.futures`` executor (:func:`~bondlab.compare.executor.
open_executor`: a process pool by default, a Dask cluster with ``scheduler=``), and returns a
long table, one row per point. A point's result is cached as one small JSON file in
``cache_dir``, named by the scene digest (:meth:`bondlab.params.Scene.digest`), the model and
the options: a second sweep over the same scenes reads them back instead of recomputing.
There is no global state: no cache folder, no cache.

Examples
--------
>>> from bondlab.params import load_scene
>>> df = sweep(load_scene("thesis_beam"), "plate.width", [0.01, 0.02], model="law",
...            workers=1)
>>> [round(v * 1e3, 2) for v in df["velocity_m_s"]]
[17.25, 13.85]
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

from bondlab._files import atomic_write, json_text
from bondlab.compare.executor import open_executor
from bondlab.compare.fidelity import choose_model
from bondlab.errors import InputError
from bondlab.params import Scene

__all__ = ["SWEEP_COLUMNS", "cache_key", "run_point", "sweep"]

#: Columns of a sweep table, in order.
SWEEP_COLUMNS = ["parameter", "value", "scene_digest", "model", "adequate_model", "fallback",
                 "status", "velocity_m_s", "L_m", "error_estimate_rel", "wall_s",
                 "predicted_cost_s", "cached"]


def _options_text(options: dict) -> str:
    return repr(sorted(options.items()))


def cache_key(scene: Scene, model: str, options: dict) -> str:
    """Cache file stem of one point: scene digest, model and a hash of the options.

    Examples
    --------
    >>> cache_key(Scene(), "law", {}).startswith(Scene().digest() + "-law-")
    True
    """
    opt = hashlib.sha256(_options_text(options).encode()).hexdigest()[:8]
    return f"{scene.digest()}-{model}-{opt}"


def run_point(scene_toml: str, model: str, options: dict, cache_dir: str | None) -> dict:
    """Run one sweep point (in a worker process): choose the model, predict, cache.

    Parameters
    ----------
    scene_toml : str
        The scene as TOML text (:meth:`Scene.to_toml`: small and picklable).
    model : str
        ``"auto"`` or a model name.
    options : dict
        Passed to :func:`bondlab.sim.models.predict` for simulators.
    cache_dir : str or None
        Cache folder (None: no cache).

    Returns
    -------
    dict
        One row of the sweep table (without ``parameter``/``value``).
    """
    import tomllib

    from bondlab.sim.models import predict

    scene = Scene.from_dict(tomllib.loads(scene_toml), source="sweep")
    choice = choose_model(scene, model)
    opts = {} if choice.model == "law" else dict(options)
    key = cache_key(scene, choice.model, opts)
    path = Path(cache_dir) / f"{key}.json" if cache_dir else None
    if path is not None and path.is_file():
        try:
            row = json.loads(path.read_text(encoding="utf-8"))
            row["cached"] = True
            return row
        except (OSError, ValueError):
            pass  # unreadable cache entry: recompute and overwrite it
    t0 = time.perf_counter()
    pred = predict(scene, choice.model, **opts)
    row = {
        "scene_digest": scene.digest(), "model": choice.model,
        "adequate_model": choice.adequate_model, "fallback": choice.fallback,
        "status": pred.status, "velocity_m_s": pred.velocity_m_s, "L_m": pred.L_m,
        "error_estimate_rel": pred.error_estimate_rel,
        "wall_s": max(pred.wall_s, time.perf_counter() - t0) if choice.model != "law"
        else pred.wall_s,
        "predicted_cost_s": choice.predicted_cost_s, "cached": False,
    }
    if path is not None:
        text = json_text(row)
        atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))
    return row


def _format_value(value) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    value = float(value)
    if np.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(value)


def sweep(scene: Scene, parameter: str, values, *, model: str = "auto",
          cache_dir: str | Path | None = None, workers: int | None = None,
          scheduler=None, executor=None, **options) -> pd.DataFrame:
    """Predict a quantity over a range of one scene parameter, in parallel.

    Parameters
    ----------
    scene : Scene
        Base scene.
    parameter : str
        ``section.key`` to vary (``plate.width``, ``adhesion.Ea``, ...).
    values : sequence
        Values (SI units).
    model : str
        ``"auto"`` (:func:`~bondlab.compare.fidelity.choose_model` per point) or a model.
    cache_dir : str or Path, optional
        Folder for cached points (created).
    workers : int, optional
        Local processes (1: in this process).
    scheduler : str or distributed.Client, optional
        Dask scheduler address or client (``bondlab[dask]``).
    executor : concurrent.futures.Executor, optional
        Use this executor instead of opening one.
    **options
        Passed to the simulator (``resolution=``, ``error_estimate=``, ...).

    Returns
    -------
    pandas.DataFrame
        :data:`SWEEP_COLUMNS`; ``attrs["metadata"]`` records every parameter used.
    """
    values = list(values)
    if not values:
        raise InputError("sweep", "values", "at least one value")
    scenes = [scene.with_overrides([f"{parameter}={_format_value(v)}"]) for v in values]
    cache = None
    if cache_dir is not None:
        Path(cache_dir).mkdir(parents=True, exist_ok=True)
        cache = str(cache_dir)
    args = [(s.to_toml(), model, options, cache) for s in scenes]
    t0 = time.perf_counter()
    if executor is not None:
        rows = list(executor.map(run_point, *zip(*args, strict=True)))
    else:
        with open_executor(workers, scheduler) as ex:
            rows = list(ex.map(run_point, *zip(*args, strict=True)))
    df = pd.DataFrame(rows)
    df.insert(0, "value", [float(v) if not isinstance(v, str) else v for v in values])
    df.insert(0, "parameter", parameter)
    df = df[SWEEP_COLUMNS]
    df.attrs["metadata"] = {
        "base_scene": scene.name, "base_digest": scene.digest(), "parameter": parameter,
        "model": model, "options": _options_text(options), "cache_dir": cache,
        "workers": workers, "scheduler": None if scheduler is None else str(scheduler),
        "wall_s": time.perf_counter() - t0,
    }
    return df
