"""A self-contained HTML report of a campaign against the models.

The page is rendered from the jinja2 template ``templates/report.html.j2``; its tables are
pandas Stylers whose headers carry the units. Every figure is embedded as a base64 PNG
``data:`` URI, so the report is one file that opens anywhere (no network, no side files).
Sections: summary and failed experiments, chronographs and x(t)/v(t) of one cycle per
sample, velocity vs width with the 2D law and the models, velocity vs Ea, v/v0 vs w/d,
energy budgets, L(t) → Ea(t), the fit of the free parameters with its residuals, and the
model chosen for each scene with its cost.

Examples
--------
>>> html = render_html("t", [("A section", "<p>text</p>")])
>>> html.startswith("<!DOCTYPE html>")
True
"""

from __future__ import annotations

import base64
import io
import json
import math
from pathlib import Path

import jinja2
import pandas as pd
from markupsafe import Markup

from bondlab import __version__
from bondlab._files import atomic_write
from bondlab.params import Scene
from bondlab.report import plots
from bondlab.report.figures import close_figure

__all__ = ["budget_display", "build_report", "figure_to_data_uri", "png_to_data_uri",
           "render_html", "styled_table"]

_ENV = jinja2.Environment(loader=jinja2.PackageLoader("bondlab.report", "templates"),
                          autoescape=jinja2.select_autoescape(["html", "j2"]),
                          undefined=jinja2.StrictUndefined, trim_blocks=True)

#: Display of the batch's budget inputs: (unit, factor from SI).
_BUDGET_UNITS = {"Ee": ("GPa", 1e-9), "tw": ("µm", 1e6), "tb": ("µm", 1e6),
                 "L": ("mm", 1e3), "Lc": ("mm", 1e3), "a": ("mm", 1e3), "b": ("mm", 1e3)}


def png_to_data_uri(data: bytes) -> str:
    """A ``data:image/png;base64,...`` URI of PNG bytes."""
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def figure_to_data_uri(fig, dpi: int = 90) -> str:
    """Render a matplotlib figure to a PNG data URI and release it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    close_figure(fig)
    return png_to_data_uri(buf.getvalue())


def _image(fig, alt: str) -> dict:
    return {"kind": "image", "uri": figure_to_data_uri(fig), "alt": alt}


def _html(text: str) -> dict:
    return {"kind": "html", "html": Markup(text)}


def styled_table(df: pd.DataFrame, columns: dict[str, tuple[str, float | None, str]],
                 name: str = "t") -> str:
    """An HTML table of chosen columns, with units in the headers (pandas Styler).

    Parameters
    ----------
    df : DataFrame
    columns : dict
        Column → (header with its unit, factor from SI or None for a non-numeric column,
        format such as ``"{:.2f}"``). Columns missing from ``df`` are left out.
    name : str
        Id prefix of the table in the page.

    Returns
    -------
    str
        The table's HTML (empty cells where a value is missing or not finite).

    Examples
    --------
    >>> df = pd.DataFrame({"width_m": [0.02], "sample": ["W20"]})
    >>> "w (mm)" in styled_table(df, {"sample": ("sample", None, "{}"),
    ...                               "width_m": ("w (mm)", 1e3, "{:.0f}")})
    True
    """
    cols = [c for c in columns if c in df.columns]
    view = pd.DataFrame(index=range(len(df)))
    formats = {}
    for c in cols:
        label, factor, fmt = columns[c]
        values = df[c].reset_index(drop=True)
        if factor is not None:
            values = pd.to_numeric(values, errors="coerce").astype(float) * factor
            values = values.where(values.map(math.isfinite))
        view[label] = values
        formats[label] = fmt
    styler = (view.style.format(formats, na_rep="", escape="html")
              .hide(axis="index").set_uuid(name))
    return styler.to_html()


def render_html(title: str, sections: list[tuple[str, str]], note: str = "") -> str:
    """The page from (heading, HTML body) sections, through the report template.

    Parameters
    ----------
    title : str
    sections : list of (str, str)
        Heading (escaped) and a trusted HTML body.
    note : str
        Line under the title (escaped).

    Returns
    -------
    str
    """
    blocks = [{"heading": h, "blocks": [_html(body)]} for h, body in sections]
    return _render(title, blocks, note)


def _render(title: str, sections: list[dict], note: str) -> str:
    return _ENV.get_template("report.html.j2").render(title=title, sections=sections,
                                                      note=note) + "\n"


def _load_batch(batch):
    if hasattr(batch, "results"):
        return batch.results, batch.samples, batch.budgets, batch.metadata, batch.out_dir
    out = Path(batch)
    meta = json.loads((out / "batch.json").read_text(encoding="utf-8"))
    budgets = (pd.read_parquet(out / "budgets.parquet") if (out / "budgets.parquet").is_file()
               else pd.DataFrame())
    return (pd.read_parquet(out / "results.parquet"), pd.read_parquet(out / "samples.parquet"),
            budgets, meta, out)


def _experiment_figures(results, meta, out_dir: Path) -> list[dict]:
    blocks = []
    ok = results[(results["status"] != "failed") & (results["kind"] == "wave")]
    firsts = ok.sort_values(["sample", "cycle"]).drop_duplicates("sample")
    for exp in firsts["experiment"]:
        files = meta.get("files", {}).get(exp, {})
        folder = out_dir / "experiments" / exp.replace("/", "__")
        imgs = []
        for key in ("chronograph", "velocity"):
            name = files.get(key)
            if name and (folder / name).is_file():
                imgs.append({"uri": png_to_data_uri((folder / name).read_bytes()),
                             "alt": f"{exp} {key}"})
        if imgs:
            blocks.append({"kind": "figures", "title": exp, "images": imgs})
    return blocks or [{"kind": "text", "text": "No tracked sequence."}]


def _summary(samples: pd.DataFrame, meta: dict) -> list[dict]:
    failed = meta.get("failed", [])
    blocks = [{"kind": "text", "text": f"{meta.get('experiments', '?')} experiments, "
               f"{len(failed)} failed, {meta.get('skipped', 0)} taken from an earlier run."},
              _html(styled_table(samples, {
                  "sample": ("sample", None, "{}"), "kind": ("kind", None, "{}"),
                  "n_cycles": ("cycles", None, "{}"),
                  "width_m": ("w (mm)", 1e3, "{:.3g}"),
                  "Ea_scene_J_m2": ("Ea (mJ/m²)", 1e3, "{:.3g}"),
                  "velocity_m_s": ("v (mm/s)", 1e3, "{:.4g}"),
                  "velocity_u_m_s": ("u(v) (mm/s)", 1e3, "{:.2g}"),
                  "velocity_std_m_s": ("spread (mm/s)", 1e3, "{:.2g}"),
                  "energy_J_m2": ("E (mJ/m²)", 1e3, "{:.4g}"),
                  "energy_u_J_m2": ("u(E) (mJ/m²)", 1e3, "{:.2g}")}, "summary"))]
    if failed:
        blocks.append({"kind": "failed", "failures": [
            {"experiment": f["experiment"], "error": str(f["error"])} for f in failed]})
    return blocks


def budget_display(budgets: pd.DataFrame) -> pd.DataFrame:
    """The budget table in display units: every input with its own unit.

    Parameters
    ----------
    budgets : DataFrame
        The batch's budgets (``experiment``, ``input``, ``value``, ``u``, ``sensitivity``
        ∂E/∂x in J/m² per SI unit of the input, ``contribution_rel``).

    Returns
    -------
    DataFrame
        ``experiment``, ``input``, ``unit``, ``value`` and ``u`` in that unit,
        ``sensitivity_mJ_m2_per_unit`` (∂E/∂x in mJ/m² per that unit), ``u_rel_pct``
        (u/x in %) and ``contribution_pct`` (the input's share of u(E)/E, in %).
    """
    rows = []
    for rec in budgets.to_dict("records"):
        unit, factor = _BUDGET_UNITS.get(str(rec["input"]), ("SI", 1.0))
        value, u = float(rec["value"]), float(rec["u"])
        rows.append({"experiment": rec["experiment"], "input": rec["input"], "unit": unit,
                     "value": value * factor, "u": u * factor,
                     "sensitivity_mJ_m2_per_unit": float(rec["sensitivity"]) * 1e3 / factor,
                     "u_rel_pct": 100.0 * u / value if value else math.nan,
                     "contribution_pct": 100.0 * float(rec["contribution_rel"])})
    return pd.DataFrame(rows)


def _budgets(budgets: pd.DataFrame) -> list[dict]:
    table = styled_table(budget_display(budgets), {
        "experiment": ("experiment", None, "{}"), "input": ("input", None, "{}"),
        "unit": ("unit", None, "{}"), "value": ("value (unit)", 1.0, "{:.4g}"),
        "u": ("u (unit)", 1.0, "{:.2g}"), "u_rel_pct": ("u / value (%)", 1.0, "{:.2f}"),
        "sensitivity_mJ_m2_per_unit": ("∂E/∂x (mJ/m² per unit)", 1.0, "{:.4g}"),
        "contribution_pct": ("contribution to u(E)/E (%)", 1.0, "{:.2f}")}, "budgets")
    return [_image(plots.plot_budgets(budgets), "budgets"), _html(table)]


def _energy_time(results: pd.DataFrame) -> list[dict] | None:
    blade = results[(results["status"] != "failed") & (results["kind"] == "blade")]
    exp = blade.drop_duplicates("experiment")
    timed = exp[pd.to_numeric(exp["time_s"], errors="coerce").notna()]
    if not len(timed):
        return None
    series = pd.DataFrame({"t_s": timed["time_s"].astype(float),
                           "L_m": timed["L_m"].astype(float),
                           "energy_J_m2": timed["energy_J_m2"].astype(float),
                           "energy_u_J_m2": timed["energy_u_J_m2"].astype(float),
                           "kind": "Ea"}).sort_values("t_s")
    return [_image(plots.plot_energy_time(series), "L(t) and Ea(t)")]


def _comparison(comparison, fit) -> list[tuple[str, list[dict]]]:
    blocks = []
    if fit is not None:
        vals = ", ".join(f"{k} = {v:.6g} ± {fit.uncertainties[k]:.2g}"
                         for k, v in fit.values.items())
        blocks.append({"kind": "fit", "fitted": vals, "chi2_red": fit.chi2_red,
                       "dof": fit.dof})
        blocks.append(_html(styled_table(fit.residuals, {
            "experiment": ("experiment", None, "{}"), "model": ("model", None, "{}"),
            "velocity_m_s": ("v (mm/s)", 1e3, "{:.4g}"),
            "velocity_u_m_s": ("u (mm/s)", 1e3, "{:.2g}"),
            "velocity_nominal_m_s": ("model at Ea (mm/s)", 1e3, "{:.4g}"),
            "velocity_fit_m_s": ("model fitted (mm/s)", 1e3, "{:.4g}"),
            "residual_norm": ("residual / u", 1.0, "{:.2f}")}, "fit")))
    chosen = styled_table(comparison.table, {
        "experiment": ("experiment", None, "{}"), "model": ("model", None, "{}"),
        "adequate_model": ("adequate model", None, "{}"), "fallback": ("fallback", None, "{}"),
        "predicted_cost_s": ("predicted cost (s)", 1.0, "{:.3g}"),
        "wall_s": ("wall (s)", 1.0, "{:.3g}"),
        "predicted_error_rel": ("predicted error (%)", 100.0, "{:.2g}"),
        "reason": ("reason", None, "{}")}, "models")
    return [("Model against experiment: fit",
             blocks or [{"kind": "text", "text": "No free parameter."}]),
            ("Model chosen for each scene", [_html(chosen)])]


def build_report(batch, path: str | Path, *, comparison=None, sweeps: dict | None = None,
                 base: Scene | None = None, title: str = "bondlab campaign report") -> Path:
    """Write the HTML report of a batch (and a comparison) to ``path``.

    Parameters
    ----------
    batch : BatchResult or str or Path
        A :func:`bondlab.batch.run_batch` result, or its output folder.
    path : str or Path
        HTML file to write (atomically).
    comparison : Comparison, optional
        From :func:`bondlab.compare.comparison.compare`: the fit, residuals and the model
        chosen for each experiment.
    sweeps : dict of str → DataFrame, optional
        Sweep tables by parameter (``"plate.width"`` is drawn on v vs w).
    base : Scene, optional
        Scene of the laws (default: the thesis beam).
    title : str

    Returns
    -------
    Path
    """
    base = base or Scene()
    sweeps = sweeps or {}
    results, samples, budgets, meta, out_dir = _load_batch(batch)
    offset, offset_u = 0.0, None
    fit = getattr(comparison, "calibration", None)
    if fit is not None and "adhesion.Ea_offset" in fit.values:
        offset = fit.values["adhesion.Ea_offset"]
        offset_u = fit.uncertainties["adhesion.Ea_offset"]
    sections = [
        ("Summary", _summary(samples, meta)),
        ("Chronographs and x(t), v(t)", _experiment_figures(results, meta, out_dir)),
        ("Velocity vs width", [_image(plots.plot_velocity_vs_width(
            samples, base, offset_J_m2=offset, sweep=sweeps.get("plate.width")), "v vs w")]),
        ("Velocity vs Ea", [_image(plots.plot_velocity_vs_energy(
            samples, base, offset_J_m2=offset), "v vs Ea")]),
        ("v/v0 vs w/d", [_image(plots.plot_dimensionless(samples, base, offset_J_m2=offset),
                                "v/v0 vs w/d")]),
    ]
    if len(budgets):
        sections.append(("Energy budgets", _budgets(budgets)))
    energy_time = _energy_time(results)
    if energy_time is not None:
        sections.append(("L(t) → Ea(t)", energy_time))
    if comparison is not None:
        sections += _comparison(comparison, fit)
    note = f"bondlab {__version__}; batch output {out_dir}"
    if offset_u is not None:
        note += f"; Ea offset {offset * 1e3:.2f} ± {offset_u * 1e3:.2f} mJ/m²"
    text = _render(title, [{"heading": h, "blocks": b} for h, b in sections], note)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))
