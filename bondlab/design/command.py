"""``bondlab design SCENE_OR_MASK``: will this pattern bond, where does it stop, what margin?

Two tiers ("model only what a scene needs"): the static energy screen
(:mod:`bondlab.design.screen`, well under a second) and the dynamic tier
(:mod:`bondlab.design.dynamic`: one time run of the fidelity table's model) for the time
to bond, the velocities, the trench crossings and the simulated stop. ``screen_only``
(``--screen-only``) skips the second. A margin (``--margin``) is bisected on the screen
and, with the dynamic tier, confirmed by one run on each side (:mod:`bondlab.design.confirm`).
When the two tiers disagree the record gives both verdicts and the cause
(:func:`bondlab.design.record.disagreement`). :func:`design` is the command's body as a
plain function; the CLI registers it.

The argument is a scene (a TOML file or a bundled scene name) or a mask (a mask TOML file
or a bundled mask name): a mask is laid on the thesis beam (table II.2, the mask's own
width), with the thesis's cavity depth p = 10 µm — the screen depends on it only for
cavities a few tens of nm deep (:mod:`bondlab.design.floor`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

from bondlab._toml import read_toml
from bondlab._validate import finite_number
from bondlab.design.confirm import confirm_margin
from bondlab.design.dynamic import CELLS_PER_ZONE, has_pattern, run_dynamic
from bondlab.design.floor import bonded_path
from bondlab.design.margin import margin as margin_of
from bondlab.design.path import BeamPath
from bondlab.design.record import add_dynamic, add_failed_dynamic, design_record
from bondlab.design.screen import screen
from bondlab.design.substrate import Substrate, substrate_of
from bondlab.errors import InputError, SolverError
from bondlab.masks import list_masks, load_mask
from bondlab.params import Cavity, Plate, Scene, load_scene, model_dir

__all__ = ["design", "design_scene", "load_target", "parse_waviness", "with_substrate"]

#: The screen on a deformable bottom wafer (bondlab.design.substrate: two plates).
DEFORMABLE_NOTE = ("substrate.deformable: the screen charges the two-plate cost, the rigid "
                   "bottom's El times D_b/(D + D_b), where the bottom wafer is free to bend "
                   "(support 'free'), and the front's cost on the clamped two-plate beam "
                   "(bondlab.design.clamped: from the free pair's at the start edge to "
                   "(1 + D/D_b) times the rigid bottom's at the far clamp) where its ends "
                   "are clamped; both without the plates' weight, which scales it as on a "
                   "rigid bottom; on a chuck (support 'chuck') the rigid bottom's El, not a "
                   "bound (the wafer can lift off); the dynamic tier runs the two-plate model "
                   "(bondlab.sim.pair.BondingPair1D, bondlab.sim.pair2d.BondingPair2D), its "
                   "cost predicted by bondlab.sim.cost.predicted_pair_run_cost_s")
_MASK_KEYS = {"rect", "polygon", "stripes"}
_SCENE_KEYS = {"scenario", "plate", "fluid", "adhesion", "blade", "initial", "substrate",
               "edges", "gravity", "run", "cavity"}


def _mask_scene(path: Path) -> Scene:
    """The mask laid on the thesis beam (table II.2 with the mask's width)."""
    mask = load_mask(path)
    cav = Cavity(kind="mask", file=str(path), depth=Cavity().depth)
    return Scene(name=mask.name, plate=dataclasses.replace(Plate(), width=mask.width),
                 cavities=(cav,), source=str(path))


def load_target(target: str) -> Scene:
    """A scene from a scene file or name, or the thesis beam carrying a mask file or name.

    Raises
    ------
    InputError
        Neither an existing scene/mask file nor a bundled name.
    """
    p = Path(target)
    if p.is_file():
        data = read_toml(p, "a scene or mask TOML file")
        if _MASK_KEYS & set(data) and not _SCENE_KEYS & set(data):
            return _mask_scene(p)
        return load_scene(p)
    if p.parent == Path("."):
        scene = model_dir() / "scenes" / f"{p.stem}.toml"
        if scene.exists():
            return load_scene(scene)
        mask = model_dir() / "masks" / f"{p.stem}.toml"
        if mask.exists():
            return _mask_scene(mask)
    raise InputError(target, "SCENE_OR_MASK", "a scene or mask TOML file, or a bundled "
                     "name (masks: " + ", ".join(list_masks()) + ")")


def parse_waviness(text: str) -> tuple[float, int]:
    """``"A,N"`` → (amplitude a in m, periods n) of the sinusoid (eq. II.18)."""
    try:
        a_txt, n_txt = text.split(",")
        a, n = float(a_txt), int(n_txt)
    except ValueError:
        raise InputError("--waviness", "A,N", "an amplitude in m and an integer number of "
                         "half periods, e.g. 5e-6,2", text) from None
    if not (math.isfinite(a) and a >= 0.0 and n >= 1):
        raise InputError("--waviness", "A,N", "A >= 0 (m) and N >= 1", text)
    return a, n


def with_substrate(scene: Scene, bow: float | None, waviness: str | None,
                   Ea: float | None) -> Scene:
    """The scene with the command's ``--bow``, ``--waviness`` and ``--Ea`` applied.

    ``--bow`` sets the bow height b: a ``spacer`` substrate keeps its spacer, any other
    becomes a ``bow`` (eq. II.17). ``--waviness A,N`` makes it a sinusoid (eq. II.18). A
    scene has one substrate shape, so the two cannot be combined.
    """
    if bow is not None and waviness is not None:
        raise InputError("--bow/--waviness", "substrate", "one of them: a scene has one "
                         "substrate shape")
    sub = scene.substrate
    if bow is not None:
        finite_number(bow, "--bow", "B", non_negative=True, expected="a bow height >= 0, m")
        shape = "spacer" if sub.shape == "spacer" else "bow"
        sub = dataclasses.replace(sub, shape=shape, bow=float(bow))
    if waviness is not None:
        a, n = parse_waviness(waviness)
        sub = dataclasses.replace(sub, shape="sinusoid", amplitude=a, periods=n)
    adhesion = scene.adhesion
    if Ea is not None:
        finite_number(Ea, "--ea", "E", positive=True, expected="an adhesion energy > 0, J/m²")
        adhesion = dataclasses.replace(adhesion, Ea=float(Ea))
    return dataclasses.replace(scene, substrate=sub, adhesion=adhesion)


def design(scene_or_mask: str, bow: float | None = None, waviness: str | None = None,
           Ea: float | None = None, margin: str | None = None, as_json: bool = False,
           out: str | Path | None = None, substrate: Substrate | None = None, *,
           screen_only: bool = False, dynamic: str = "auto",
           cells_per_zone: float = CELLS_PER_ZONE, t_end: float | None = None) -> dict:
    """Screen a scene or mask, then simulate it: bonds fully? where, why, how fast, margin?

    Parameters
    ----------
    scene_or_mask : str
        Scene or mask file, or bundled name.
    bow : float, optional
        Bow height b, m (``--bow``).
    waviness : str, optional
        ``"A,N"``: sinusoid amplitude (m) and half periods (``--waviness``).
    Ea : float, optional
        Adhesion energy, J m⁻² (``--Ea``; default: the scene's).
    margin : str, optional
        ``bow``, ``Ea`` or ``depth`` (``--margin``).
    as_json : bool
        Accepted for the CLI's signature; the record is the same either way.
    out : str or Path, optional
        Folder for ``design.png`` and the ``path``/``zones``/``features`` (and, with the
        dynamic tier, ``front``) tables.
    substrate : Substrate, optional
        A substrate the scene cannot express (e.g. Fig. IV.31's clamped-both-ends
        spacer beam); default the scene's.
    screen_only : bool
        Skip the dynamic tier (``--screen-only``).
    dynamic : str
        ``auto`` (the fidelity table's model), ``1d`` or ``2d`` (``--dynamic``).
    cells_per_zone : float
        Cells across the adhesive zone of the dynamic run (``--cells``; 3 is the
        simulator's default, 1.5 a coarse run).
    t_end : float, optional
        Simulated time of the dynamic run, s (default
        :func:`bondlab.design.dynamic.sensible_t_end`).

    Returns
    -------
    dict
        The record of :mod:`bondlab.design.record`.
    """
    del as_json  # the CLI prints; the record is the same
    t0, c0 = time.perf_counter(), time.process_time()
    scene = with_substrate(load_target(scene_or_mask), bow, waviness, Ea)
    out_dir = None
    if out is not None:
        from bondlab._files import ensure_out_dir

        out_dir = ensure_out_dir(out, (scene_or_mask,))
    record = design_scene(scene, substrate, margin=margin, screen_only=screen_only,
                          dynamic=dynamic, cells_per_zone=cells_per_zone, t_end=t_end,
                          out_dir=out_dir)
    record["wall_s"] = time.perf_counter() - t0
    record["cpu_s"] = time.process_time() - c0
    return record


def design_scene(scene: Scene, substrate: Substrate | None = None, *,
                 margin: str | None = None, screen_only: bool = False, dynamic: str = "auto",
                 cells_per_zone: float = CELLS_PER_ZONE, t_end: float | None = None,
                 out_dir: Path | None = None) -> dict:
    """:func:`design` on a scene object (its ``--bow``/``--waviness``/``--Ea`` applied).

    Returns
    -------
    dict
        The record (``wall_s``, ``cpu_s``: this call's).
    """
    t0, c0 = time.perf_counter(), time.process_time()
    sub = substrate_of(scene) if substrate is None else substrate
    path = bonded_path(scene, sub)
    res = screen(scene, sub, path=path)
    # the simulator's view: Matt = 0 in every cavity at any depth (bondlab.design.floor)
    model_path = BeamPath(scene) if res.shut else path
    marg = None if margin is None else margin_of(margin, scene, sub, scene.adhesion.Ea, path)
    record = design_record(res, scene.name, marg)
    record["screen_wall_s"] = time.perf_counter() - t0
    if scene.substrate.deformable:
        record["notes"].append(DEFORMABLE_NOTE)
    dyn = None
    if not screen_only:
        try:
            dyn = run_dynamic(scene, sub, model=dynamic, cells_per_zone=cells_per_zone,
                              t_end=t_end, path=model_path)
        except SolverError as exc:  # reported as such: the screen's verdict, unconfirmed
            add_failed_dynamic(record, res, exc, dynamic)
        else:
            add_dynamic(record, res, dyn, dyn.model == "1d" and has_pattern(model_path))
        if marg is not None and margin is not None:
            fixed = None if margin == "depth" or res.shut else path  # else per value
            marg["confirmation"] = confirm_margin(margin, scene, sub, marg, model=dynamic,
                                                  cells_per_zone=cells_per_zone, path=fixed)
    if out_dir is not None:
        from bondlab.design.figures import write_design_outputs

        record["files"] = [str(p) for p in write_design_outputs(res, scene, record, out_dir,
                                                                dyn)]
    record["wall_s"] = time.perf_counter() - t0
    record["cpu_s"] = time.process_time() - c0
    return record
