"""One experiment of a campaign: its ``experiment.toml``, its processing and its saved result.

The file's keys are described in :mod:`bondlab.batch` (and docs/formats.md); their schema
is :data:`_EXPERIMENT_KEYS`, checked by :func:`bondlab._validate.read_keys`.
:func:`process_experiment` runs one experiment (in a worker process of the batch) and saves
its record under ``experiments/<id>/``; :func:`_cached` finds it again when the inputs did
not change (the resumable batch).
"""

from __future__ import annotations

import hashlib
import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bondlab import __version__
from bondlab._deprecated import renamed_fields
from bondlab._files import atomic_write, json_text, write_table
from bondlab._toml import read_toml
from bondlab._validate import Key, read_keys
from bondlab.errors import InputError

__all__ = [
    "EXPERIMENT_FILE",
    "ExperimentConfig",
    "find_experiments",
    "process_experiment",
    "read_experiment",
]

#: Name of the file that marks an experiment folder.
EXPERIMENT_FILE = "experiment.toml"

logger = logging.getLogger(__name__)


@renamed_fields({"px_mm": "mm_per_px"})
@dataclass(frozen=True)
class ExperimentConfig:
    """A parsed ``experiment.toml`` (see the module docstring), SI units.

    Attributes
    ----------
    folder : Path
    sample : str
    cycle : int
    kind : {"wave", "blade"}
    width_m : float or None
    direction : str
    lines : int
    image : Path or None
    tb_m, tb_u_m, b_m, b_u_m : float
    time_s : float or None
    material : str
    tw_m, tw_u_m : float
    mm_per_px : float or None
        Pixel size, mm per pixel (``px_mm``: its deprecated name, one release).
    disk : Path or None
    diameter_mm : float or None
    scene_base : str
    scene_set : tuple of str
        Overrides of the base scene, with ``plate.width`` and ``plate.thickness`` appended.
    """

    folder: Path
    sample: str
    cycle: int = 1
    kind: str = "wave"
    width_m: float | None = None
    direction: str = "+x"
    lines: int = 3
    image: Path | None = None
    tb_m: float = 310e-6
    tb_u_m: float = 5e-6
    b_m: float = 1e-3
    b_u_m: float = 50e-6
    time_s: float | None = None
    material: str = "thesis"
    tw_m: float = 725e-6
    tw_u_m: float = 5e-6
    mm_per_px: float | None = None
    disk: Path | None = None
    diameter_mm: float | None = None
    scene_base: str = "thesis_beam"
    scene_set: tuple = field(default=())


#: The schema of ``experiment.toml`` (module docstring), checked by
#: :func:`bondlab._validate.read_keys`: top level, then the three tables.
_EXPERIMENT_KEYS = (
    Key("sample", "str", required=True, expected="a sample id string"),
    Key("cycle", "int", 1, minimum=0),
    Key("kind", "choice", choices=("wave", "blade"), expected="'wave' or 'blade'"),
    Key("width_m", "positive"),
    Key("direction", "choice", "+x", choices=("+x", "-x", "+y", "-y"),
        expected="+x, -x, +y or -y"),
    Key("lines", "int", 3, minimum=1),
    Key("image", "str", expected="a file name"),
    Key("tb_m", "positive", 310e-6),
    Key("tb_u_m", "positive", 5e-6),
    Key("b_m", "positive", 1e-3),
    Key("b_u_m", "positive", 50e-6),
    Key("time_s", "positive"),
    Key("wafers", "table", {}),
    Key("calibration", "table", {}),
    Key("scene", "table", {}),
)
_WAFER_KEYS = (
    Key("material", "str", "thesis", expected="a material name"),
    Key("thickness_m", "positive", 725e-6),
    Key("thickness_u_m", "positive", 5e-6),
)
_CALIBRATION_KEYS = (
    Key("mm_per_px", "positive"),
    Key("px_mm", "positive"),  # the name of mm_per_px before, accepted for one release
    Key("disk", "str", expected="a file name"),
    Key("diameter_mm", "positive"),
)
_SCENE_KEYS = (
    Key("base", "str", "thesis_beam", expected="a scene TOML file or bundled name"),
    Key("set", "str_list", [], expected='a list of "section.key=value" strings'),
)


def read_experiment(folder: str | Path) -> ExperimentConfig:
    """Parse and check the ``experiment.toml`` of an experiment folder.

    Parameters
    ----------
    folder : str or Path

    Returns
    -------
    ExperimentConfig

    Raises
    ------
    InputError
        One line naming the file, the key and what was expected.
    """
    folder = Path(folder)
    path = folder / EXPERIMENT_FILE
    src = str(path)
    data = read_keys(read_toml(path, "an experiment.toml in the experiment folder"),
                     _EXPERIMENT_KEYS, src)
    # sub-tables: undeclared keys are tolerated (as before the schema)
    wafers = read_keys(data["wafers"], _WAFER_KEYS, src, "wafers.", strict=False)
    cal = read_keys(data["calibration"], _CALIBRATION_KEYS, src, "calibration.", strict=False)
    scene = read_keys(data["scene"], _SCENE_KEYS, src, "scene.", strict=False)
    image, disk = data["image"], cal["disk"]
    kind = data["kind"] or ("blade" if image else "wave")
    if kind == "blade" and not image:
        raise InputError(src, "image", "the stopped-front picture of a blade experiment")
    mm_per_px = _mm_per_px(cal, src)
    if (mm_per_px is None) == (disk is None):
        raise InputError(src, "calibration", "exactly one of mm_per_px (mm per pixel) and "
                         "disk (+ diameter_mm)", "both" if disk is not None else "neither")
    if disk is not None and cal["diameter_mm"] is None:
        raise InputError(src, "calibration.diameter_mm", "the disk diameter in mm")
    width, tw = data["width_m"], wafers["thickness_m"]
    extra = ([f"plate.width={width!r}"] if width is not None else []) + [
        f"plate.thickness={tw!r}"]
    base_file = folder / scene["base"]
    return ExperimentConfig(
        folder=folder, sample=data["sample"], cycle=data["cycle"], kind=kind, width_m=width,
        direction=data["direction"], lines=data["lines"],
        image=folder / image if image else None,
        tb_m=data["tb_m"], tb_u_m=data["tb_u_m"], b_m=data["b_m"], b_u_m=data["b_u_m"],
        time_s=data["time_s"], material=wafers["material"], tw_m=tw,
        tw_u_m=wafers["thickness_u_m"], mm_per_px=mm_per_px,
        disk=folder / disk if disk is not None else None, diameter_mm=cal["diameter_mm"],
        scene_base=str(base_file) if base_file.is_file() else scene["base"],
        scene_set=tuple(scene["set"]) + tuple(extra),
    )


def _mm_per_px(cal: dict, src: str) -> float | None:
    """``calibration.mm_per_px``, or its deprecated name ``px_mm`` (logged)."""
    if cal["px_mm"] is None:
        return cal["mm_per_px"]
    if cal["mm_per_px"] is not None:
        raise InputError(src, "calibration.mm_per_px", "mm_per_px or its deprecated name "
                         "px_mm, not both", "both")
    logger.warning("%s: calibration.px_mm is deprecated and will be removed in the next "
                   "release; write calibration.mm_per_px (the same value, mm per pixel)", src)
    return cal["px_mm"]


def find_experiments(root: str | Path) -> list[Path]:
    """Experiment folders under ``root`` (every folder holding an experiment.toml), sorted."""
    root = Path(root)
    if not root.is_dir():
        raise InputError(str(root), "ROOT", "an existing campaign folder")
    return sorted(p.parent for p in root.rglob(EXPERIMENT_FILE))


def _fingerprint(folder: Path) -> str:
    """Hash of the experiment's inputs: experiment.toml bytes, names/sizes/mtimes of files."""
    h = hashlib.sha256(__version__.encode())
    toml = folder / EXPERIMENT_FILE
    if toml.is_file():
        h.update(toml.read_bytes())
    files = sorted(p for p in folder.iterdir() if p.is_file() and p.name != EXPERIMENT_FILE)
    try:
        cfg = read_experiment(folder)
        if cfg.disk is not None and cfg.disk.is_file():
            files.append(cfg.disk)
    except InputError:
        pass
    for p in files:
        st = p.stat()
        h.update(f"{p.name}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
    return h.hexdigest()[:20]


def _experiment_id(folder: Path, root: Path) -> str:
    rel = folder.resolve().relative_to(root.resolve())
    return rel.as_posix() if rel.parts else folder.name


def _safe(exp_id: str) -> str:
    return exp_id.replace("/", "__")


def _calibration(cfg: ExperimentConfig):
    from bondlab.io.calibration import calibrate_disk_file, manual_calibration

    if cfg.disk is not None:
        assert cfg.diameter_mm is not None  # read_experiment: a disk comes with its diameter
        return calibrate_disk_file(cfg.disk, cfg.diameter_mm)
    assert cfg.mm_per_px is not None  # read_experiment: exactly one of disk and mm_per_px
    return manual_calibration(mm_per_px_x=cfg.mm_per_px,
                              source=f"{cfg.folder / EXPERIMENT_FILE}: calibration.mm_per_px")


def _scale_columns(cal) -> dict:
    """The results table's pixel scale: ``px_per_mm_x``, and ``px_mm_x`` (its name before,
    pixels per mm too) for one release."""
    return {"px_per_mm_x": cal.px_per_mm_x, "px_mm_x": cal.px_per_mm_x}


def _wave(cfg: ExperimentConfig, base: dict, out: Path | None) -> tuple[list, list, dict]:
    from bondlab.io.sequence import open_sequence
    from bondlab.vision.track import front_velocity, track_fronts

    cal = _calibration(cfg)
    with open_sequence(cfg.folder, direction=cfg.direction, px_per_mm=cal) as seq:
        tracked = track_fronts(seq, lines=cfg.lines)
    vel = front_velocity(tracked)
    exp = {"exp_status": vel.status, "exp_velocity_m_s": vel.velocity_m_s,
           "exp_velocity_u_m_s": vel.velocity_u_m_s,
           "velocity_lower_bound_m_s": vel.velocity_lower_bound_m_s,
           **_scale_columns(cal), "calibration_method": cal.method,
           "dropped_frames": len(vel.dropped_frames), "frames_used": vel.frames_used}
    rows = []
    for ln in vel.lines:
        rows.append({**base, **exp, "line": ln.line, "y_m": ln.y_m, "status": ln.status,
                     "velocity_m_s": ln.velocity_m_s, "velocity_u_m_s": ln.velocity_u_m_s,
                     "t_start_s": ln.t_start_s, "t_end_s": ln.t_end_s,
                     "n_points": ln.n_points, "error": None})
    files = {}
    if out is not None:
        from bondlab.vision.chronograph import plot_chronograph, plot_velocity

        write_table(tracked.fronts, out, "fronts")
        files["fronts"] = "fronts.parquet"
        plot_chronograph(tracked, out / "chronograph.png")
        plot_velocity(tracked, vel, out / "velocity.png")
        files.update({"chronograph": "chronograph.png", "velocity": "velocity.png"})
    return rows, [], files


def _blade(cfg: ExperimentConfig, base: dict, out: Path | None) -> tuple[list, list, dict]:
    from bondlab.energy import energy_budget
    from bondlab.vision.unbonded import measure_unbonded, read_image

    cal = _calibration(cfg)
    assert cfg.image is not None  # read_experiment: a blade experiment has its image
    img = read_image(cfg.image)
    res = measure_unbonded(img, mm_per_px=cal.mm_per_px_x, tb=cfg.tb_m, b=cfg.b_m,
                           b_u=cfg.b_u_m, lines=cfg.lines, source=str(cfg.image))
    bud = energy_budget("rss", tb=cfg.tb_m, tb_u=cfg.tb_u_m, tw=cfg.tw_m, tw_u=cfg.tw_u_m,
                        L=res.L, L_u=res.L_u, material=cfg.material)
    exp = {"exp_status": "stopped", "L_m": res.L, "L_u_m": res.L_u, "Lc_m": res.Lc,
           "a_m": res.a, "energy_J_m2": bud.energy, "energy_u_J_m2": bud.u,
           "energy_u_rel": bud.u_rel, **_scale_columns(cal)}
    rows = []
    for rec in res.lines.to_dict("records"):
        rows.append({**base, **exp, "line": int(rec["line"]), "y_m": rec["y_m"],
                     "status": "stopped", "line_L_m": rec["L_m"], "error": None})
    budget = [{"experiment": base["experiment"], "sample": cfg.sample, **r}
              for r in bud.rows()]
    files = {}
    if out is not None:
        from bondlab.vision.unbonded import annotate_unbonded

        annotate_unbonded(img, res, out / "unbonded.png")
        files["unbonded"] = "unbonded.png"
    return rows, budget, files


def process_experiment(folder: str, root: str, out_dir: str | None = None) -> dict:
    """Measure one experiment; never raises for a bad input (runs in a worker).

    Parameters
    ----------
    folder : str
        The experiment folder.
    root : str
        The campaign root (the experiment id is the folder relative to it).
    out_dir : str, optional
        Batch output folder: the record and figures go to ``experiments/<id>/``.

    Returns
    -------
    dict
        ``experiment``, ``status`` (``ok`` or ``failed``), ``error``, ``cacheable``,
        ``rows`` (results rows), ``budget`` (budget rows), ``files``, ``wall_s``,
        ``fingerprint``.
    """
    from bondlab.params import load_scene

    t0 = time.perf_counter()
    folder_p, root_p = Path(folder), Path(root)
    exp_id = _experiment_id(folder_p, root_p)
    fingerprint = _fingerprint(folder_p)
    out = None
    if out_dir is not None:
        out = Path(out_dir) / "experiments" / _safe(exp_id)
        out.mkdir(parents=True, exist_ok=True)
    record: dict[str, Any] = {"experiment": exp_id, "fingerprint": fingerprint, "status": "ok",
              "error": None, "cacheable": True, "rows": [], "budget": [], "files": {}}
    try:
        cfg = read_experiment(folder_p)
        scene = load_scene(cfg.scene_base, cfg.scene_set,
                           origin=f"{cfg.folder / EXPERIMENT_FILE}: scene.set")
        base = {"experiment": exp_id, "sample": cfg.sample, "cycle": cfg.cycle,
                "kind": cfg.kind, "width_m": cfg.width_m, "time_s": cfg.time_s,
                "Ea_scene_J_m2": scene.adhesion.Ea, "scene_digest": scene.digest(),
                "scene_set": json.dumps(list(cfg.scene_set))}
        run = _wave if cfg.kind == "wave" else _blade
        record["rows"], record["budget"], record["files"] = run(cfg, base, out)
    except InputError as exc:
        record.update(status="failed", error=str(exc))
    except Exception as exc:  # an unexpected failure: listed, not cached (retried next time)
        record.update(status="failed", error=f"{type(exc).__name__}: {exc}", cacheable=False)
    if record["status"] == "failed":
        record["rows"] = [{"experiment": exp_id, "status": "failed", "error": record["error"]}]
    record["wall_s"] = time.perf_counter() - t0
    if out is not None and record["cacheable"]:
        text = json_text(record)
        atomic_write(out / "result.json", lambda p: p.write_text(text, encoding="utf-8"))
    return record


def _cached(folder: Path, root: Path, out: Path) -> dict | None:
    exp_id = _experiment_id(folder, root)
    path = out / "experiments" / _safe(exp_id) / "result.json"
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return record if record.get("fingerprint") == _fingerprint(folder) else None
