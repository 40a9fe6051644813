"""Figures: no backend chosen at import, ``ax=`` everywhere, honest chronographs and v(t)."""

import json
import math
import os
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from bondlab.io import open_sequence
from bondlab.io.calibration import calibrate_disk_file
from bondlab.params import load_scene
from bondlab.report import plots
from bondlab.report.html import budget_display, styled_table
from bondlab.synth.campaign import render_campaign
from bondlab.vision import plot_chronograph, plot_velocity, track_fronts
from bondlab.vision.track import LineVelocity


def test_importing_the_report_leaves_the_backend_alone():
    code = ("import sys, matplotlib\n"
            "import bondlab.report, bondlab.report.plots, bondlab.report.figures, "
            "bondlab.vision.chronograph\n"
            "print(matplotlib.get_backend(), 'matplotlib.pyplot' in sys.modules)\n")
    env = {**os.environ, "MPLBACKEND": "svg"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True, timeout=120).stdout.split()
    assert out == ["svg", "False"]


@pytest.fixture(scope="module")
def samples():
    rows = []
    for w, Ea, v in ((0.01, 0.04, 0.030), (0.02, 0.04, 0.024), (0.02, 0.06, 0.033)):
        rows.append({"sample": f"W{w}", "kind": "wave", "width_m": w, "Ea_scene_J_m2": Ea,
                     "velocity_m_s": v, "velocity_u_m_s": 5e-4,
                     "scene_set": json.dumps([f"plate.width={w}", f"adhesion.Ea={Ea}"])})
    return pd.DataFrame(rows)


@pytest.mark.parametrize("name", ["plot_velocity_vs_width", "plot_velocity_vs_energy",
                                  "plot_dimensionless"])
def test_campaign_plots_draw_into_the_given_axes(samples, name):
    base = load_scene("thesis_beam")
    fig = Figure()
    ax = fig.subplots()
    out = getattr(plots, name)(samples, base, offset_J_m2=0.024, ax=ax)
    assert out is fig and len(fig.axes) == 1
    assert ax.lines or ax.collections                       # something was drawn there
    own = getattr(plots, name)(samples, base)
    assert isinstance(own, Figure) and own is not fig


def test_two_panel_plot_takes_a_pair_of_axes():
    series = pd.DataFrame({"t_s": [60.0, 600.0, 6000.0], "L_m": [0.072, 0.068, 0.064],
                           "energy_J_m2": [0.045, 0.060, 0.075], "kind": "Ea"})
    fig = Figure()
    axes = fig.subplots(1, 2)
    assert plots.plot_energy_time(series, ax=axes) is fig
    assert np.allclose(axes[0].lines[0].get_ydata(), series["L_m"] * 1e3)
    with pytest.raises(ValueError, match="2 Axes"):
        plots.plot_energy_time(series, ax=axes[0])


def test_budget_table_carries_units():
    budgets = pd.DataFrame({"experiment": ["b/t1"] * 3, "input": ["Ee", "tb", "L"],
                            "value": [174.69e9, 310e-6, 62.5e-3], "u": [1.7469e9, 5e-6, 7e-4],
                            "sensitivity": [2.5e-13, 287.5, -2.47], "contribution_rel":
                            [0.01, 0.032, 0.0448]})
    shown = budget_display(budgets).set_index("input")
    assert list(shown["unit"]) == ["GPa", "µm", "mm"]
    assert shown.loc["Ee", "value"] == pytest.approx(174.69, rel=1e-12)
    assert shown.loc["tb", "u"] == pytest.approx(5.0, rel=1e-12)
    assert shown.loc["L", "u_rel_pct"] == pytest.approx(100 * 7e-4 / 62.5e-3, rel=1e-12)
    # dE/dL = -2.47 J/m² per m = -2.47e-3 J/m² per mm = -2.47 mJ/m² per mm
    assert shown.loc["L", "sensitivity_mJ_m2_per_unit"] == pytest.approx(-2.47, rel=1e-12)
    assert shown.loc["L", "contribution_pct"] == pytest.approx(4.48, rel=1e-12)


def test_styled_table_scales_and_blanks_non_finite():
    df = pd.DataFrame({"velocity_m_s": [0.02431, math.nan], "sample": ["A<1>", "B"]})
    html = styled_table(df, {"sample": ("sample", None, "{}"),
                             "velocity_m_s": ("v (mm/s)", 1e3, "{:.2f}")})
    assert "v (mm/s)" in html and "24.31" in html and "nan" not in html.lower()
    assert "A&lt;1&gt;" in html                            # escaped


@pytest.fixture(scope="module")
def wide_beam(tmp_path_factory):
    root = tmp_path_factory.mktemp("wide")
    render_campaign(root, samples=[(0.04, 0.04)], cycles=1, blade_times_s=(), n_frames=16,
                    seed=5)
    cal = calibrate_disk_file(root / "calibration" / "disk.tif", 8.0)
    with open_sequence(root / "W40-Ea40" / "cycle1", px_per_mm=cal) as seq:
        return track_fronts(seq)


def test_a_40_mm_beam_is_40_mm_wide_in_the_campaign_and_its_chronograph(wide_beam):
    tr = wide_beam
    y = np.sort(tr.lines["y_m"].to_numpy())
    # lines at w/4, w/2, 3w/4: 10 mm apart on a 40 mm beam (to a few pixels of 0.2 mm)
    assert np.diff(y) == pytest.approx([0.010, 0.010], abs=0.6e-3)
    ax = plot_chronograph(tr).axes[0]
    y_lo, y_hi = sorted(ax.get_ylim())
    assert y_hi - y_lo > 40.0                               # mm: the whole beam is shown


def test_local_velocity_uses_only_the_fitted_points():
    # a front at 20 mm/s after a slow start (frames 1-3) and one bubble outlier (frame 9)
    t = np.arange(1, 17) / 12.0
    x = 0.003 + 0.020 * t
    x[:3] = 0.003 + 0.005 * t[:3]
    x[8] += 0.002
    fronts = pd.DataFrame({"frame": np.arange(1, 17), "t_s": t, "line": 0, "x_m": x})
    fitted = tuple(int(f) for f in range(4, 17) if f != 9)
    line = LineVelocity(line=0, y_m=0.01, status="steady", velocity_m_s=0.020,
                        velocity_u_m_s=1e-4, t_start_s=t[3], t_end_s=t[-1],
                        n_points=len(fitted), frames_seen=16, outliers=1,
                        outlier_frames=(9,), frames_fitted=fitted)
    velocity = SimpleNamespace(lines=[line], velocity_m_s=0.020, status="steady")
    fig = plot_velocity(SimpleNamespace(fronts=fronts), velocity)
    ax_x, ax_v = fig.axes
    v_line = ax_v.lines[0]
    keep = np.isin(fronts["frame"], fitted)
    assert np.allclose(v_line.get_xdata(), t[keep])
    assert np.allclose(v_line.get_ydata(), 20.0, rtol=1e-9)   # mm/s: no transient, no spike
    hollow = ax_x.collections[0].get_offsets()
    assert np.allclose(hollow[:, 0], t[~keep]) and len(hollow) == 4
    assert np.allclose(ax_x.lines[0].get_xdata(), t[keep])   # filled: the fitted points
