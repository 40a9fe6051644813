"""``bondlab energy`` and ``bondlab lc``: the DCB (blade) adhesion energy and its budget."""

from __future__ import annotations

from pathlib import Path

import typer

from bondlab._validate import finite_number
from bondlab.cli._app import command, emit, renamed_option
from bondlab.errors import InputError

#: The library's fields (bondlab.energy) → this module's flags.
_ENERGY_FLAGS = {
    "method": "--budget", "material": "--material", "L": "--length", "Lc": "--lc",
    "a": "--a", "b": "--b", "tw": "--tw", "wavelength": "--wavelength", "tb_u": "--tb-u",
    "tw_u": "--tw-u", "L_u": "--length-u", "Lc_u": "--lc-u", "a_u": "--a-u", "b_u": "--b-u",
}
#: ``lc``: the fields of bondlab.vision.unbonded and bondlab.energy → its flags.
_LC_FLAGS = {"material": "--material", "tw": "--tw", "b": "--b", "b_u": "--b-u",
             "mm_per_px": "--mm-per-px", "wavelength": "--wavelength"}


def _old(flag: str, new_flag: str):
    """A hidden option: the deprecated spelling of ``new_flag``, kept for one release."""
    return typer.Option(None, flag, hidden=True, help=f"Deprecated spelling of {new_flag}.")


@command(flags=_ENERGY_FLAGS)
def energy(
    tb: float = typer.Option(..., "--tb", help="Blade thickness (m)."),
    L: float | None = typer.Option(None, "--length", help="Unbonded length L (m)."),
    Lc: float | None = typer.Option(
        None, "--lc", help="Visible blade edge → first dark fringe, Lc (m); L = Lc + a + b."),
    a: float | None = typer.Option(
        None, "--a", help="First fringe → contact point (m); default: from the opening profile."),
    b: float = typer.Option(1e-3, "--b", help="Bevelled blade edge length (m)."),
    tw: float = typer.Option(725e-6, "--tw", help="Wafer thickness (m)."),
    material: str = typer.Option(
        "thesis", "--material", help="thesis | si100-110 | si-iso130 | custom (--modulus, "
        "--nu)."),
    E_custom: float | None = typer.Option(
        None, "--modulus", help="Custom material: Young's modulus E (Pa)."),
    nu_custom: float | None = typer.Option(None, "--nu", help="Custom material: ν."),
    correction: bool = typer.Option(
        False, "--correction/--no-correction",
        help="Orthotropic crack-length correction L → L + χ tw (Williams/Hashemi form)."),
    wavelength: float = typer.Option(1.1e-6, "--wavelength", help="IR wavelength (m)."),
    kind: str = typer.Option("Ea", "--kind", help="Ea (closing) or Ec (opening): a label."),
    budget: str = typer.Option("linear", "--budget", help="linear | rss | mc."),
    tb_u: float = typer.Option(5e-6, "--tb-u", help="Uncertainty of tb (m)."),
    tw_u: float = typer.Option(5e-6, "--tw-u", help="Uncertainty of tw (m)."),
    L_u: float | None = typer.Option(
        None, "--length-u", help="Uncertainty of L (m), with --length (default 0.7e-3)."),
    Lc_u: float | None = typer.Option(
        None, "--lc-u", help="Uncertainty of Lc (m) (default 0.5e-3)."),
    a_u: float | None = typer.Option(None, "--a-u", help="Uncertainty of a (m); default 10 %."),
    b_u: float = typer.Option(0.05e-3, "--b-u", help="Uncertainty of b (m)."),
    Ee_u_rel: float | None = typer.Option(
        None, "--ee-u-rel", help="Relative uncertainty of the effective modulus Ee "
        "(default 0.01)."),
    draws: int = typer.Option(200_000, "--draws", help="Monte Carlo draws."),
    seed: int = typer.Option(0, "--seed", help="Monte Carlo seed."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
    L_old: float | None = _old("--L", "--length"),
    Lc_old: float | None = _old("--Lc", "--lc"),
    E_old: float | None = _old("--E", "--modulus"),
    L_u_old: float | None = _old("--L-u", "--length-u"),
    Lc_u_old: float | None = _old("--Lc-u", "--lc-u"),
    Ee_u_rel_old: float | None = _old("--Ee-u-rel", "--ee-u-rel"),
):
    """DCB (blade) adhesion energy with its error budget (I.3, II.11, III.3.2)."""
    from bondlab.energy import Material, energy_budget, energy_from_fringes

    L, _ = renamed_option("--length", L, "--L", L_old, "L")
    Lc, _ = renamed_option("--lc", Lc, "--Lc", Lc_old, "Lc")
    E_custom, _ = renamed_option("--modulus", E_custom, "--E", E_old, "E")
    L_u = _default(renamed_option("--length-u", L_u, "--L-u", L_u_old, "L_u")[0], 0.7e-3)
    Lc_u = _default(renamed_option("--lc-u", Lc_u, "--Lc-u", Lc_u_old, "Lc_u")[0], 0.5e-3)
    Ee_u_rel = _default(renamed_option("--ee-u-rel", Ee_u_rel, "--Ee-u-rel", Ee_u_rel_old,
                                       "Ee_u_rel")[0], 0.01)
    if (L is None) == (Lc is None):
        raise InputError("--length/--lc", "L", "exactly one of --length and --lc",
                         "both" if L is not None else "neither")
    finite_number(wavelength, "--wavelength", "wavelength", positive=True,
                  expected="a positive wavelength in m")
    mat: str | Material
    if material == "custom":
        if E_custom is None or nu_custom is None:
            raise InputError("--material", "custom",
                             "--modulus and --nu with --material custom")
        mat = Material("custom", E=E_custom, nu=nu_custom)
    elif E_custom is not None or nu_custom is not None:
        raise InputError("--modulus/--nu", "material",
                         "--modulus and --nu only with --material custom", material)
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
    mm_per_px: float | None = typer.Option(
        None, "--mm-per-px", help="Pixel size, mm per pixel (required; as for `bondlab "
        "track`)."),
    tb: float = typer.Option(..., "--tb", help="Blade thickness (m)."),
    b: float | None = typer.Option(
        None, "--b", help="Bevelled blade edge length b (m) (default 1e-3)."),
    b_u: float | None = typer.Option(
        None, "--b-u", help="Uncertainty of b (m) (default 0.05e-3)."),
    wavelength: float = typer.Option(1.1e-6, "--wavelength", help="IR wavelength (m)."),
    lines: int = typer.Option(3, "--lines", help="Measurement lines across the beam."),
    blade_side: str = typer.Option("auto", "--blade-side", help="auto | right | left."),
    tw: float = typer.Option(725e-6, "--tw", help="Wafer thickness (m)."),
    material: str = typer.Option("thesis", "--material", help="thesis | si100-110 | si-iso130."),
    out: Path | None = _LC_OUT_OPT,
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units)."),
    px_mm: float | None = _old("--px-mm", "--mm-per-px"),
    b_mm: float | None = _old("--b-mm", "--b (in m)"),
    b_u_mm: float | None = _old("--b-u-mm", "--b-u (in m)"),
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
    mm_per_px, b, b_u = _lc_lengths(mm_per_px, px_mm, b, b_mm, b_u, b_u_mm)
    img = read_image(image)
    res = measure_unbonded(img, mm_per_px=mm_per_px, tb=tb, b=b, b_u=b_u,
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


def _default(value, default):
    return default if value is None else value


def _lc_lengths(mm_per_px, px_mm, b, b_mm, b_u, b_u_mm) -> tuple[float, float, float]:
    """``lc``'s pixel size (mm per pixel), b and u(b) (m), from their flags or their
    deprecated spellings (``--b-mm`` and ``--b-u-mm``: mm)."""
    mm_per_px, flag = renamed_option("--mm-per-px", mm_per_px, "--px-mm", px_mm, "mm_per_px")
    if mm_per_px is None:
        raise InputError("--mm-per-px", "mm_per_px", "the pixel size in mm per pixel "
                         "(missing option)")
    mm_per_px = finite_number(mm_per_px, flag, "mm_per_px", positive=True,
                              expected="a positive pixel size in mm per pixel")
    b, b_flag = renamed_option("--b", b, "--b-mm", None if b_mm is None else b_mm * 1e-3, "b")
    b_u, u_flag = renamed_option("--b-u", b_u, "--b-u-mm",
                                 None if b_u_mm is None else b_u_mm * 1e-3, "b_u")
    b = finite_number(_default(b, 1e-3), b_flag, "b", non_negative=True,
                      expected="a bevel length >= 0 in m")
    b_u = finite_number(_default(b_u, 0.05e-3), u_flag, "b_u", non_negative=True,
                        expected="an uncertainty >= 0 in m")
    return mm_per_px, b, b_u
