"""bondlab.report: figures, the self-contained HTML report and the demo pipeline.

* :mod:`~bondlab.report.figures` — saving figures (PNG, atomically), simulation figure;
* :mod:`~bondlab.report.plots` — campaign-vs-model figures (v vs w, v vs Ea, v/v0 vs w/d,
  budgets, L(t) → Ea(t));
* :mod:`~bondlab.report.html` — :func:`build_report` (figures embedded as base64 PNG);
* :mod:`~bondlab.report.demo` — :func:`run_demo`, the ``bondlab demo`` pipeline.
"""

from bondlab.report.html import build_report, figure_to_data_uri, png_to_data_uri, render_html

__all__ = ["build_report", "figure_to_data_uri", "png_to_data_uri", "render_html"]
