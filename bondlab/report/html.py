"""A self-contained HTML report of a campaign against the models.

Every figure is embedded as a base64 PNG ``data:`` URI, so the report is one file that
opens anywhere (no network, no side files). Sections: summary and failed experiments,
chronographs and x(t)/v(t) of one cycle per sample, velocity vs width with the 2D law and
the models, velocity vs Ea, v/v0 vs w/d, energy budgets, L(t) → Ea(t), the fit of the
free parameters with its residuals, and the model chosen for each scene with its cost.

Examples
--------
>>> html = render_html("t", [("A section", "<p>text</p>")])
>>> html.startswith("<!DOCTYPE html>")
True
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from pathlib import Path

import pandas as pd

from bondlab import __version__
from bondlab._files import atomic_write
from bondlab.params import Scene
from bondlab.report import plots
from bondlab.report.figures import plt

__all__ = ["build_report", "figure_to_data_uri", "png_to_data_uri", "render_html"]

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:2em auto;
max-width:1100px;color:#222;background:#fff;line-height:1.4}
h1{border-bottom:2px solid #357;padding-bottom:.2em}h2{color:#357;margin-top:1.6em}
table{border-collapse:collapse;font-size:.85em;margin:.5em 0}
td,th{border:1px solid #ccc;padding:.25em .5em;text-align:right}
th{background:#eef2f7}td:first-child,th:first-child{text-align:left}
img{max-width:100%;height:auto;border:1px solid #eee;margin:.3em 0}
.fail{color:#a00}.note{color:#555;font-size:.9em}
.grid{display:grid;grid-template-columns:1fr 1fr;gap:.6em}
"""


def png_to_data_uri(data: bytes) -> str:
    """A ``data:image/png;base64,...`` URI of PNG bytes."""
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def figure_to_data_uri(fig, dpi: int = 90) -> str:
    """Render a matplotlib figure to a PNG data URI and close it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return png_to_data_uri(buf.getvalue())


def _img(uri: str, alt: str) -> str:
    return f'<img src="{uri}" alt="{html.escape(alt)}">'


def _table(df: pd.DataFrame, columns: list[str], scale: dict | None = None) -> str:
    scale = scale or {}
    cols = [c for c in columns if c in df.columns]
    view = df[cols].copy()
    rename = {}
    for c, (factor, label) in scale.items():
        if c in view.columns:
            view[c] = pd.to_numeric(view[c], errors="coerce") * factor
            rename[c] = label
    view = view.rename(columns=rename)

    def fmt(v):
        if isinstance(v, float):
            return "" if not math.isfinite(v) else f"{v:.4g}"
        return html.escape(str(v))

    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in view.columns)
    body = "".join("<tr>" + "".join(f"<td>{fmt(v)}</td>" for v in row) + "</tr>"
                   for row in view.itertuples(index=False))
    return f"<table><tr>{head}</tr>{body}</table>"


def render_html(title: str, sections: list[tuple[str, str]], note: str = "") -> str:
    """Assemble the page from (heading, HTML body) sections."""
    parts = [f"<h2>{html.escape(h)}</h2>\n{body}" for h, body in sections]
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{html.escape(title)}</h1><p class=\"note\">{html.escape(note)}</p>"
            + "\n".join(parts) + "</body></html>\n")


def _load_batch(batch):
    if hasattr(batch, "results"):
        return batch.results, batch.samples, batch.budgets, batch.metadata, batch.out_dir
    out = Path(batch)
    meta = json.loads((out / "batch.json").read_text(encoding="utf-8"))
    budgets = (pd.read_parquet(out / "budgets.parquet") if (out / "budgets.parquet").is_file()
               else pd.DataFrame())
    return (pd.read_parquet(out / "results.parquet"), pd.read_parquet(out / "samples.parquet"),
            budgets, meta, out)


def _experiment_figures(results, meta, out_dir: Path) -> str:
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
                imgs.append(_img(png_to_data_uri((folder / name).read_bytes()),
                                 f"{exp} {key}"))
        if imgs:
            blocks.append(f"<h3>{html.escape(exp)}</h3><div class=\"grid\">{''.join(imgs)}"
                          "</div>")
    return "".join(blocks) or "<p>No tracked sequence.</p>"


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
    sections = []
    failed = meta.get("failed", [])
    summary = (f"<p>{meta.get('experiments', '?')} experiments, {len(failed)} failed, "
               f"{meta.get('skipped', 0)} taken from an earlier run.</p>")
    summary += _table(samples, ["sample", "kind", "n_cycles", "width_m", "Ea_scene_J_m2",
                                "velocity_m_s", "velocity_u_m_s", "velocity_std_m_s",
                                "energy_J_m2", "energy_u_J_m2"],
                      {"width_m": (1e3, "w (mm)"), "Ea_scene_J_m2": (1e3, "Ea (mJ/m²)"),
                       "velocity_m_s": (1e3, "v (mm/s)"), "velocity_u_m_s": (1e3, "u(v) (mm/s)"),
                       "velocity_std_m_s": (1e3, "spread (mm/s)"),
                       "energy_J_m2": (1e3, "E (mJ/m²)"), "energy_u_J_m2": (1e3, "u(E) (mJ/m²)")})
    if failed:
        summary += "<h3 class=\"fail\">Failed experiments</h3><ul>" + "".join(
            f"<li class=\"fail\"><b>{html.escape(f['experiment'])}</b>: "
            f"{html.escape(str(f['error']))}</li>" for f in failed) + "</ul>"
    sections.append(("Summary", summary))
    sections.append(("Chronographs and x(t), v(t)",
                     _experiment_figures(results, meta, out_dir)))
    sections.append(("Velocity vs width", _img(figure_to_data_uri(
        plots.plot_velocity_vs_width(samples, base, offset_J_m2=offset,
                                     sweep=sweeps.get("plate.width"))), "v vs w")))
    sections.append(("Velocity vs Ea", _img(figure_to_data_uri(
        plots.plot_velocity_vs_energy(samples, base, offset_J_m2=offset)), "v vs Ea")))
    sections.append(("v/v0 vs w/d", _img(figure_to_data_uri(
        plots.plot_dimensionless(samples, base, offset_J_m2=offset)), "v/v0 vs w/d")))
    blade = results[(results["status"] != "failed") & (results["kind"] == "blade")]
    if len(blade):
        exp = blade.drop_duplicates("experiment")
        sections.append(("Energy budgets", _img(figure_to_data_uri(
            plots.plot_budgets(budgets)), "budgets") + _table(
            budgets, ["experiment", "input", "value", "u", "sensitivity",
                      "contribution_rel"])))
        timed = exp[pd.to_numeric(exp["time_s"], errors="coerce").notna()]
        if len(timed):
            series = pd.DataFrame({"t_s": timed["time_s"].astype(float),
                                   "L_m": timed["L_m"].astype(float),
                                   "energy_J_m2": timed["energy_J_m2"].astype(float),
                                   "energy_u_J_m2": timed["energy_u_J_m2"].astype(float),
                                   "kind": "Ea"}).sort_values("t_s")
            sections.append(("L(t) → Ea(t)", _img(figure_to_data_uri(
                plots.plot_energy_time(series)), "L(t) and Ea(t)")))
    if comparison is not None:
        body = ""
        if fit is not None:
            vals = ", ".join(f"{k} = {v:.6g} ± {fit.uncertainties[k]:.2g}"
                             for k, v in fit.values.items())
            body += (f"<p>Fitted: <b>{html.escape(vals)}</b> (SI units; χ²/dof = "
                     f"{fit.chi2_red:.3g}, dof = {fit.dof}).</p>")
            body += _table(fit.residuals, ["experiment", "model", "velocity_m_s",
                                           "velocity_u_m_s", "velocity_nominal_m_s",
                                           "velocity_fit_m_s", "residual_norm"],
                           {"velocity_m_s": (1e3, "v (mm/s)"),
                            "velocity_u_m_s": (1e3, "u (mm/s)"),
                            "velocity_nominal_m_s": (1e3, "model at Ea (mm/s)"),
                            "velocity_fit_m_s": (1e3, "model fitted (mm/s)"),
                            "residual_norm": (1.0, "residual / u")})
        sections.append(("Model against experiment: fit", body or "<p>No free parameter.</p>"))
        sections.append(("Model chosen for each scene", _table(
            comparison.table, ["experiment", "model", "adequate_model", "fallback",
                               "predicted_cost_s", "wall_s", "predicted_error_rel",
                               "reason"])))
    note = f"bondlab {__version__}; batch output {out_dir}"
    if offset_u is not None:
        note += f"; Ea offset {offset * 1e3:.2f} ± {offset_u * 1e3:.2f} mJ/m²"
    text = render_html(title, sections, note)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))
