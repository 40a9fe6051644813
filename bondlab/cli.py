"""The ``bondlab`` command line (Typer).

Every command takes ``--json`` (one JSON object on stdout, SI units, unit-suffixed keys)
and, where it writes files, ``--out DIR``. Bad input is one line on stderr and exit code 2;
a numerical failure of a model is one line on stderr and exit code 3.
"""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path

import numpy as np
import typer

from bondlab.errors import InputError, SolverError

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    help="bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator.",
)


@app.callback()
def _root() -> None:
    """bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator."""


def _jsonable(obj):
    """Convert numpy scalars/arrays and paths so ``json.dumps`` accepts them; refuse NaN."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and math.isnan(obj):
        raise ValueError("NaN in a result: refusing to print it")
    return obj


def emit(result: dict, as_json: bool) -> None:
    """Print a result: one JSON object (``--json``) or ``key: value`` lines."""
    clean = _jsonable(result)
    if as_json:
        typer.echo(json.dumps(clean, allow_nan=True))
        return
    for key, value in clean.items():
        if isinstance(value, (list, dict)):
            value = json.dumps(value)
        typer.echo(f"{key}: {value}")


def command(func):
    """Wrap a command: InputError → one line + exit 2, SolverError → one line + exit 3."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except InputError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(code=2) from None
        except SolverError as exc:
            typer.echo(f"solver error: {exc}", err=True)
            raise typer.Exit(code=3) from None

    return wrapper


# ---------------------------------------------------------------------------------------
# Commands. Each one is a thin layer: parse options, call one library function, emit().
# ---------------------------------------------------------------------------------------

SceneArg = typer.Argument(..., help="Scene TOML file, or a bundled scene name (thesis_beam).")
SetOpt = typer.Option(None, "--set", help="Override a scene key: section.key=value (repeatable).")
JsonOpt = typer.Option(False, "--json", help="Print one JSON object (SI units).")


@app.command()
@command
def laws(
    scene: str = SceneArg,
    set_: list[str] = SetOpt,
    as_json: bool = JsonOpt,
):
    """Closed-form predictions for a scene (IV.1, IV.2, IV.6, IV.9, II.12, IV.16)."""
    from bondlab.laws import scene_laws
    from bondlab.params import load_scene

    emit(scene_laws(load_scene(scene, set_ or ())), as_json)


@app.command("energy")
@command
def energy(
    tb: float = typer.Option(..., "--tb", help="Blade thickness (m)."),
    L: float | None = typer.Option(None, "--L", help="Unbonded length L (m)."),
    Lc: float | None = typer.Option(
        None, "--Lc", help="Visible blade edge → first dark fringe (m); L = Lc + a + b."),
    a: float | None = typer.Option(
        None, "--a", help="First fringe → contact point (m); default: from the opening profile."),
    b: float = typer.Option(1e-3, "--b", help="Bevelled blade edge length (m)."),
    tw: float = typer.Option(725e-6, "--tw", help="Wafer thickness (m)."),
    material: str = typer.Option(
        "thesis", "--material", help="thesis | si100-110 | si-iso130 | custom (--E, --nu)."),
    E_custom: float | None = typer.Option(None, "--E", help="Custom material: E (Pa)."),
    nu_custom: float | None = typer.Option(None, "--nu", help="Custom material: ν."),
    correction: bool = typer.Option(
        False, "--correction/--no-correction",
        help="Orthotropic crack-length correction L → L + χ tw (Williams/Hashemi form)."),
    wavelength: float = typer.Option(1.1e-6, "--wavelength", help="IR wavelength (m)."),
    kind: str = typer.Option("Ea", "--kind", help="Ea (closing) or Ec (opening): a label."),
    budget: str = typer.Option("linear", "--budget", help="linear | rss | mc."),
    tb_u: float = typer.Option(5e-6, "--tb-u", help="Uncertainty of tb (m)."),
    tw_u: float = typer.Option(5e-6, "--tw-u", help="Uncertainty of tw (m)."),
    L_u: float = typer.Option(0.7e-3, "--L-u", help="Uncertainty of L (m), with --L."),
    Lc_u: float = typer.Option(0.5e-3, "--Lc-u", help="Uncertainty of Lc (m)."),
    a_u: float | None = typer.Option(None, "--a-u", help="Uncertainty of a (m); default 10 %."),
    b_u: float = typer.Option(0.05e-3, "--b-u", help="Uncertainty of b (m)."),
    Ee_u_rel: float = typer.Option(0.01, "--Ee-u-rel", help="Relative uncertainty of Ee."),
    draws: int = typer.Option(200_000, "--draws", help="Monte Carlo draws."),
    seed: int = typer.Option(0, "--seed", help="Monte Carlo seed."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
):
    """DCB (blade) adhesion energy with its error budget (I.3, II.11, III.3.2)."""
    from bondlab.energy import Material, energy_budget, energy_from_fringes

    if (L is None) == (Lc is None):
        raise InputError("--L/--Lc", "L", "exactly one of --L and --Lc",
                         "both" if L is not None else "neither")
    if not (math.isfinite(wavelength) and wavelength > 0):
        raise InputError("--wavelength", "wavelength", "a positive wavelength in m", wavelength)
    if material == "custom":
        if E_custom is None or nu_custom is None:
            raise InputError("--material", "custom", "--E and --nu with --material custom")
        mat = Material("custom", E=E_custom, nu=nu_custom)
    elif E_custom is not None or nu_custom is not None:
        raise InputError("--E/--nu", "material", "--E and --nu only with --material custom",
                         material)
    else:
        mat = material
    res = energy_from_fringes(tb, L=L, Lc=Lc, a=a, b=b, tw=tw, material=mat,
                              wavelength=wavelength, correction=correction, kind=kind)
    if L is not None:
        bud = energy_budget(budget, tb=tb, tb_u=tb_u, tw=tw, tw_u=tw_u, L=res.L, L_u=L_u,
                            Ee_u_rel=Ee_u_rel, material=res.material, correction=correction,
                            draws=draws, seed=seed)
    else:
        bud = energy_budget(budget, tb=tb, tb_u=tb_u, tw=tw, tw_u=tw_u, Lc=res.Lc, Lc_u=Lc_u,
                            a=res.a, a_u=0.1 * res.a if a_u is None else a_u, b=res.b,
                            b_u=b_u, Ee_u_rel=Ee_u_rel, material=res.material,
                            correction=correction, draws=draws, seed=seed)
    out = res.as_dict()
    out.update({
        "energy_J_m2": bud.energy,
        "energy_u_J_m2": bud.u,
        "energy_u_rel": bud.u_rel,
        "energy_interval_J_m2": list(bud.interval),
        "budget_method": bud.method,
        "budget": bud.rows(),
    })
    emit(out, as_json)


@app.command()
@command
def info(
    seq: Path = typer.Argument(..., help="Sequence folder, multi-page TIFF or AVI."),
    fps: float = typer.Option(None, "--fps", help="Frame rate when there is no timestamp file."),
    as_json: bool = typer.Option(False, "--json", help="One JSON object on stdout."),
) -> None:
    """Frames, dropped frames, fps, duration, shape and dtype of a sequence."""
    from bondlab.io.sequence import open_sequence

    with open_sequence(seq, fps=fps) as sequence:
        emit(sequence.info(), as_json)


_LC_IMAGE_ARG = typer.Argument(..., help="Stopped-front IR picture (tif, png, bmp, jpg).")
_LC_OUT_OPT = typer.Option(None, "--out", help="Folder for the annotated PNG and CSV.")


@app.command("lc")
@command
def lc(
    image: Path = _LC_IMAGE_ARG,
    px_mm: float = typer.Option(..., "--px-mm", help="Pixel size (mm)."),
    tb: float = typer.Option(..., "--tb", help="Blade thickness (m)."),
    b_mm: float = typer.Option(1.0, "--b-mm", help="Bevelled blade edge length b (mm)."),
    b_u_mm: float = typer.Option(0.05, "--b-u-mm", help="Uncertainty of b (mm)."),
    wavelength: float = typer.Option(1.1e-6, "--wavelength", help="IR wavelength (m)."),
    lines: int = typer.Option(3, "--lines", help="Measurement lines across the beam."),
    blade_side: str = typer.Option("auto", "--blade-side", help="auto | right | left."),
    tw: float = typer.Option(725e-6, "--tw", help="Wafer thickness (m)."),
    material: str = typer.Option("thesis", "--material", help="thesis | si100-110 | si-iso130."),
    out: Path | None = _LC_OUT_OPT,
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
):
    """Unbonded length L = Lc + a + b of a stopped front, and its DCB energy (III.3)."""
    import os
    import tempfile

    from bondlab.energy import energy_budget
    from bondlab.vision.unbonded import annotate_unbonded, measure_unbonded, read_image

    img = read_image(image)
    res = measure_unbonded(img, px_mm=px_mm, tb=tb, b_mm=b_mm, b_u_mm=b_u_mm,
                           wavelength=wavelength, lines=lines, blade_side=blade_side,
                           source=str(image))
    bud = energy_budget("rss", tb=tb, tw=tw, L=res.L, L_u=res.L_u, material=material)
    result = res.as_dict()
    result.update({"energy_J_m2": bud.energy, "energy_u_J_m2": bud.u,
                   "energy_u_rel": bud.u_rel, "material": bud.diagnostics["material"]})
    if out is not None:
        out = Path(out)
        if out.exists() and not out.is_dir():
            raise InputError("--out", "out", "a folder", str(out))
        out.mkdir(parents=True, exist_ok=True)
        png = out / f"{Path(image).stem}_lc.png"
        csv = out / f"{Path(image).stem}_lc_lines.csv"
        if Path(image).resolve() in (png.resolve(), csv.resolve()):
            raise InputError("--out", "out", "a folder that does not overwrite the input",
                             str(out))
        annotate_unbonded(img, res, png)
        fd, tmp = tempfile.mkstemp(suffix=".csv", prefix=".tmp_", dir=out)
        os.close(fd)
        res.lines.to_csv(tmp, index=False)
        os.replace(tmp, csv)
        result["files"] = [str(png), str(csv)]
    emit(result, as_json)


# -- commands end --


def main() -> None:
    """Console-script entry point."""
    app(prog_name="bondlab")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
