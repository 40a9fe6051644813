"""bondlab.report: figures and the self-contained HTML report.

* :mod:`~bondlab.report.figures` — saving figures (PNG, atomically), simulation figure;
* :mod:`~bondlab.report.plots` — campaign-vs-model figures (v vs w, v vs Ea, v/v0 vs w/d,
  budgets, L(t) → Ea(t));
* :mod:`~bondlab.report.html` — :func:`build_report` (figures embedded as base64 PNG).

The ``bondlab demo`` pipeline lives in :mod:`bondlab.demo` (it uses the batch and compare
layers, which sit above the report).
"""

from bondlab.report.html import build_report, figure_to_data_uri, png_to_data_uri, render_html

__all__ = ["build_report", "figure_to_data_uri", "png_to_data_uri", "render_html"]
