"""``bondlab energy`` and ``bondlab lc``: the DCB (blade) adhesion energy and its budget."""

from __future__ import annotations

from pathlib import Path

import typer

from bondlab._validate import finite_number
from bondlab.cli._app import command, emit
from bondlab.errors import InputError

#: The library's fields (bondlab.energy) → this module's flags.
_ENERGY_FLAGS = {
    "method": "--budget", "material": "--material", "L": "--L", "Lc": "--Lc", "a": "--a",
    "b": "--b", "tw": "--tw", "wavelength": "--wavelength", "tb_u": "--tb-u",
    "tw_u": "--tw-u", "L_u": "--L-u", "Lc_u": "--Lc-u", "a_u": "--a-u", "b_u": "--b-u",
}
_LC_FLAGS = {"material": "--material", "tw": "--tw"}


@command(flags=_ENERGY_FLAGS)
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
    finite_number(wavelength, "--wavelength", "wavelength", positive=True,
                  expected="a positive wavelength in m")
    mat: str | Material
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


_LC_IMAGE_ARG = typer.Argument(..., help="Stopped-front IR picture (tif, png, bmp, jpg).")
_LC_OUT_OPT = typer.Option(None, "--out", help="Folder for the annotated PNG and CSV.")


@command(flags=_LC_FLAGS)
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
    from bondlab._files import atomic_write, ensure_out_dir
    from bondlab.energy import energy_budget
    from bondlab.vision.unbonded import annotate_unbonded, measure_unbonded, read_image

    out_dir = None
    if out is not None:
        out_dir = ensure_out_dir(out, (image,))
        png = out_dir / f"{Path(image).stem}_lc.png"
        csv = out_dir / f"{Path(image).stem}_lc_lines.csv"
        if Path(image).resolve() in (png, csv):
            raise InputError("--out", "DIR", "a folder that does not overwrite the input",
                             str(out))
    img = read_image(image)
    res = measure_unbonded(img, px_mm=px_mm, tb=tb, b_mm=b_mm, b_u_mm=b_u_mm,
                           wavelength=wavelength, lines=lines, blade_side=blade_side,
                           source=str(image))
    bud = energy_budget("rss", tb=tb, tw=tw, L=res.L, L_u=res.L_u, material=material)
    result = res.as_dict()
    result.update({"energy_J_m2": bud.energy, "energy_u_J_m2": bud.u,
                   "energy_u_rel": bud.u_rel, "material": bud.diagnostics["material"]})
    if out_dir is not None:
        annotate_unbonded(img, res, png)
        atomic_write(csv, lambda p: res.lines.to_csv(p, index=False))
        result["files"] = [str(png), str(csv)]
    emit(result, as_json)
