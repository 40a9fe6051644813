"""Model against experiment: the ``bondlab compare EXPERIMENTS.toml`` pipeline.

EXPERIMENTS.toml (paths relative to the file)::

    scene = "thesis_beam"          # base scene: a TOML file or a bundled name (optional)
    model = "auto"                 # or law, 1d, ... (the --model override)
    set = ["fluid.eta=1.85e-5"]    # overrides of the base scene (optional)
    results = "out/samples.csv"    # optional: measured velocities of a batch (samples table)

    [[free]]                       # declared free parameters (optional; none: no fit)
    key = "adhesion.Ea"
    kind = "offset"                # offset | value | scale
    initial = 0.0

    [[experiment]]                 # any number, in addition to the results table
    id = "B1-w10"
    velocity_m_s = 0.0201
    velocity_u_m_s = 0.0008
    set = ["plate.width=0.01", "adhesion.Ea=0.040"]

:func:`compare` chooses the model of every experiment
(:func:`~bondlab.compare.fidelity.choose_model`), predicts it at the nominal scene, fits the
free parameters (:func:`~bondlab.compare.calibrate.calibrate`) and returns a
:class:`Comparison` with residuals, the fitted offset and each model's cost.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from bondlab._toml import read_toml
from bondlab._validate import Key, is_number, read_keys
from bondlab.compare.calibrate import CalibrationResult, FreeParameter, Measurement, calibrate
from bondlab.compare.fidelity import predict_scene
from bondlab.errors import InputError
from bondlab.params import Scene, load_scene, scene_key

__all__ = ["Comparison", "ComparisonSpec", "compare", "load_comparison",
           "measurements_from_samples"]


@dataclass
class ComparisonSpec:
    """A parsed EXPERIMENTS.toml.

    Attributes
    ----------
    base : Scene
    measurements : list of Measurement
    free : list of FreeParameter
    model : str
    source : str
    """

    base: Scene
    measurements: list
    free: list
    model: str = "auto"
    source: str = "<comparison>"


@dataclass
class Comparison:
    """Result of :func:`compare`.

    Attributes
    ----------
    table : DataFrame
        One row per experiment: ``experiment``, measured ``velocity_m_s`` ±
        ``velocity_u_m_s``, ``model``, ``adequate_model``, ``fallback``, ``reason``,
        ``velocity_model_m_s`` (nominal scene), ``predicted_cost_s``, ``wall_s``,
        ``predicted_error_rel``, ``error_estimate_rel``, ``width_m``, ``Ea_J_m2``,
        ``d_m`` and — after a fit — ``velocity_fit_m_s``, ``residual_m_s``,
        ``residual_norm``.
    calibration : CalibrationResult or None
    metadata : dict
    """

    table: pd.DataFrame
    calibration: CalibrationResult | None
    metadata: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready dict: experiments, fit and metadata (SI units)."""
        out: dict[str, Any] = {"experiments": [_clean(r) for r in self.table.to_dict("records")],
               "metadata": self.metadata}
        if self.calibration is not None:
            out["fit"] = self.calibration.to_dict()
            out["fit"].pop("residuals")
        return out


def _clean(record: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in record.items()}


def _str_list(value, source: str, key: str) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InputError(source, key, "a list of \"section.key=value\" strings", value)
    return list(value)


def measurements_from_samples(samples: pd.DataFrame, base: Scene,
                              source: str = "samples") -> list[Measurement]:
    """Measurements from a batch's ``samples`` table (velocity averaged over cycles).

    Rows without a velocity are skipped. The scene of each row is the base scene with the
    row's ``scene_set`` overrides (a JSON list).
    """
    need = ("sample", "velocity_m_s", "velocity_u_m_s", "scene_set")
    for col in need:
        if col not in samples.columns:
            raise InputError(source, col, "a column of the batch samples table")
    out = []
    for row in samples.itertuples(index=False):
        v, u = row.velocity_m_s, row.velocity_u_m_s
        if not (isinstance(v, float) and math.isfinite(v) and math.isfinite(u) and u > 0):
            continue
        try:
            overrides = json.loads(row.scene_set) if isinstance(row.scene_set, str) else []
        except ValueError:
            overrides = None
        if not (isinstance(overrides, list) and all(isinstance(o, str) for o in overrides)):
            raise InputError(source, f"sample {row.sample}: scene_set",
                             'a JSON list of "section.key=value" strings', row.scene_set)
        scene = base.with_overrides(overrides, origin=f"{source}: sample {row.sample}")
        out.append(Measurement(str(row.sample), scene, float(v), float(u)))
    return out


#: The schema of EXPERIMENTS.toml (module docstring), checked by
#: :func:`bondlab._validate.read_keys`: the top level, a [[free]] and an [[experiment]].
_COMPARISON_KEYS = (
    Key("scene", "str", "thesis_beam", expected="a string"),
    Key("model", "str", expected="a string"),
    Key("set", "any"),
    Key("results", "str", expected="a string"),
    Key("free", "tables", []),
    Key("experiment", "tables", []),
)
_FREE_KEYS = (
    Key("key", "str", required=True, expected='a table with key = "section.key"'),
    Key("kind", "choice", "offset", choices=("offset", "value", "scale"),
        expected="offset, value or scale"),
    Key("initial", "number"),
    Key("bounds", "any", [-math.inf, math.inf]),
)
_MEASURED_KEYS = (
    Key("id", "any"),
    Key("velocity_m_s", "positive", required=True, expected="a finite number > 0 in m/s"),
    Key("velocity_u_m_s", "positive", required=True, expected="a finite number > 0 in m/s"),
    Key("set", "any"),
)


def _free_parameter(item, source: str, where: str) -> FreeParameter:
    """One ``[[free]]`` table, checked (key names a numeric scene key)."""
    if not isinstance(item, dict):
        raise InputError(source, f"{where}.key", 'a table with key = "section.key"', item)
    item = read_keys(item, _FREE_KEYS, source, f"{where}.")
    scene_key(item["key"], source, f"{where}.key")
    kind, initial, bounds = item["kind"], item["initial"], item["bounds"]
    if not (isinstance(bounds, list) and len(bounds) == 2 and all(map(is_number, bounds))
            and not any(map(math.isnan, bounds)) and bounds[0] < bounds[1]):
        raise InputError(source, f"{where}.bounds", "[low, high] numbers with low < high",
                         bounds)
    return FreeParameter(item["key"], kind, None if initial is None else float(initial),
                         (float(bounds[0]), float(bounds[1])), source=source)


def load_comparison(path: str | Path, model: str | None = None) -> ComparisonSpec:
    """Read an EXPERIMENTS.toml (see the module docstring).

    Parameters
    ----------
    path : str or Path
    model : str, optional
        Overrides the file's ``model`` (the ``--model`` option).

    Returns
    -------
    ComparisonSpec
    """
    path = Path(path)
    src = str(path)
    data = read_keys(read_toml(path, "an existing EXPERIMENTS.toml"), _COMPARISON_KEYS, src)
    scene_arg = data["scene"]
    scene_file = path.parent / scene_arg
    base = load_scene(scene_file if scene_file.is_file() else scene_arg,
                      _str_list(data.get("set"), src, "set"), origin=f"{src}: set")
    free = [_free_parameter(item, src, f"free[{i}]")
            for i, item in enumerate(data["free"])]
    measurements: list[Measurement] = []
    if data["results"] is not None:
        rpath = path.parent / str(data["results"])
        if not rpath.is_file():
            raise InputError(src, "results", "an existing batch samples table (csv/parquet)",
                             str(rpath))
        table = (pd.read_parquet(rpath) if rpath.suffix == ".parquet"
                 else pd.read_csv(rpath))
        measurements += measurements_from_samples(table, base, str(rpath))
    for i, item in enumerate(data["experiment"]):
        where = f"experiment[{i}]"
        if not isinstance(item, dict):
            raise InputError(src, where, "a table [[experiment]]", item)
        item = read_keys(item, _MEASURED_KEYS, src, f"{where}.", strict=False)
        scene = base.with_overrides(_str_list(item["set"], src, f"{where}.set"),
                                    origin=f"{src}: {where}.set")
        measurements.append(Measurement(where if item["id"] is None else str(item["id"]), scene,
                                        item["velocity_m_s"], item["velocity_u_m_s"]))
    if not measurements:
        raise InputError(src, "experiment", "at least one measured velocity "
                         "([[experiment]] or results =)")
    if free and len(measurements) <= len(free):
        raise InputError(src, "experiment", f"more measured velocities than [[free]] "
                         f"parameters ({len(free)}) to fit them", len(measurements))
    return ComparisonSpec(base, measurements, free, model or data["model"] or "auto", src)


def compare(spec: ComparisonSpec, **options) -> Comparison:
    """Predict every experiment with its cheapest adequate model and fit the free parameters.

    Parameters
    ----------
    spec : ComparisonSpec
        From :func:`load_comparison` (or built directly).
    **options
        Simulator options.

    Returns
    -------
    Comparison

    Examples
    --------
    >>> from bondlab.params import Scene
    >>> m = [Measurement(f"w{w}", Scene().with_overrides([f"plate.width={w}"]), v, 1e-3)
    ...      for w, v in ((0.01, 0.0270), (0.02, 0.0215), (0.04, 0.0190))]
    >>> c = compare(ComparisonSpec(Scene(), m, [FreeParameter("adhesion.Ea")]))
    >>> list(c.table["model"]), round(c.calibration.values["adhesion.Ea_offset"] * 1e3)
    (['law', 'law', 'law'], 18)
    """
    rows = []
    for m in spec.measurements:
        choice, pred = predict_scene(m.scene, spec.model, **options)
        rows.append({
            "experiment": m.experiment, "velocity_m_s": m.velocity_m_s,
            "velocity_u_m_s": m.velocity_u_m_s, "model": choice.model,
            "adequate_model": choice.adequate_model, "fallback": choice.fallback,
            "reason": choice.reason,
            "velocity_model_m_s": math.nan if pred.velocity_m_s is None else pred.velocity_m_s,
            "predicted_cost_s": choice.predicted_cost_s, "wall_s": pred.wall_s,
            "predicted_error_rel": choice.predicted_error_rel,
            "error_estimate_rel": (math.nan if pred.error_estimate_rel is None
                                   else pred.error_estimate_rel),
            "width_m": m.scene.plate.width, "Ea_J_m2": m.scene.adhesion.Ea,
            "d_m": choice.features["d_m"],
        })
    table = pd.DataFrame(rows)
    fit = None
    if spec.free:
        fit = calibrate(spec.measurements, spec.free, model=spec.model, options=options)
        table = table.merge(fit.residuals[["experiment", "velocity_fit_m_s", "residual_m_s",
                                           "residual_norm"]], on="experiment", how="left")
    meta = {"source": spec.source, "base_scene": spec.base.name,
            "base_digest": spec.base.digest(), "model": spec.model,
            "n_experiments": len(spec.measurements),
            "free": [p.name for p in spec.free]}
    return Comparison(table, fit, meta)
