"""Chronograph (thesis Fig. III.5) and x(t), v(t) figures (bondlab.vision.chronograph)."""

import matplotlib.pyplot  # close("all") below; the figures themselves need no pyplot
import numpy as np
import pytest

from bondlab.io import open_sequence
from bondlab.synth import WaveSpec, render_sequence
from bondlab.vision import front_velocity, plot_chronograph, plot_velocity, track_fronts

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def tracked(tmp_path_factory):
    folder = tmp_path_factory.mktemp("chrono") / "seq"
    spec = WaveSpec(shape=(80, 240), n_frames=12, supersample=1, velocity_m_s=0.015,
                    tilt_rad=0.03)
    render_sequence(spec, folder)
    tr = track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x), contour=True)
    return tr, front_velocity(tr)


def test_chronograph_png_with_contours(tracked, tmp_path):
    tr, _ = tracked
    path = plot_chronograph(tr, tmp_path / "chronograph.png")
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert not list(tmp_path.glob(".*"))                 # written atomically, no temp left


def test_chronograph_figure_draws_one_front_per_frame(tracked):
    tr, _ = tracked
    fig = plot_chronograph(tr)
    ax = fig.axes[0]
    n_guides = len(tr.lines)                              # dotted measuring lines
    assert len(ax.lines) == len(tr.frame_numbers) + n_guides   # one contour per time
    assert len(ax.images) == 1                            # over the first frame
    fig_thin = plot_chronograph(tr, max_fronts=4)
    assert len(fig_thin.axes[0].lines) == 4 + n_guides
    matplotlib.pyplot.close("all")


def test_chronograph_without_contours_uses_line_points(tracked):
    tr, _ = tracked
    tr_points = type(tr)(**{**tr.__dict__, "contours": None})
    fig = plot_chronograph(tr_points)
    assert len(fig.axes[0].lines) == len(tr.lines)       # the guides only
    assert len(fig.axes[0].collections) >= 1              # the points on the lines
    matplotlib.pyplot.close("all")


def test_velocity_png_and_content(tracked, tmp_path):
    tr, res = tracked
    path = plot_velocity(tr, res, tmp_path / "velocity.png")
    assert path.read_bytes()[:8] == PNG_MAGIC
    fig = plot_velocity(tr, res)
    ax_x, ax_v = fig.axes
    assert len(ax_x.lines) == 2 * len(tr.lines)          # points + steady fit per line
    steady = ax_v.lines[-1].get_ydata()
    assert np.allclose(steady, res.velocity_m_s * 1e3)
    matplotlib.pyplot.close("all")


def test_velocity_plot_of_a_too_fast_front(tmp_path):
    folder = tmp_path / "fast"
    spec = WaveSpec(shape=(64, 200), n_frames=5, supersample=1, velocity_m_s=0.4)
    render_sequence(spec, folder)
    tr = track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x))
    res = front_velocity(tr)
    assert res.status == "too_fast"
    assert plot_velocity(tr, res, tmp_path / "v.png").is_file()


def test_chronograph_draws_into_the_given_axes(tracked, tmp_path):
    from matplotlib.figure import Figure

    tr, _ = tracked
    fig = Figure()
    ax = fig.subplots()
    out = plot_chronograph(tr, ax=ax, max_fronts=4)
    assert out is fig
    assert len(ax.lines) == 4 + len(tr.lines) and len(ax.images) == 1
    guides = sorted(ln.get_ydata()[0] for ln in ax.lines[-len(tr.lines):])
    assert np.allclose(guides, np.sort(tr.lines["y_m"]) * 1e3, rtol=0, atol=1e-12)  # mm
    path = plot_chronograph(tr, tmp_path / "c.png", ax=fig.add_subplot(2, 1, 2))
    assert path.read_bytes()[:8] == PNG_MAGIC


def test_velocity_draws_into_the_given_pair(tracked, tmp_path):
    from matplotlib.figure import Figure

    tr, res = tracked
    fig = Figure()
    ax_x, ax_v = fig.subplots(1, 2)
    assert plot_velocity(tr, res, ax=(ax_x, ax_v)) is fig
    assert len(ax_x.lines) == 2 * len(tr.lines)
    assert np.allclose(ax_v.lines[-1].get_ydata(), res.velocity_m_s * 1e3, rtol=1e-12, atol=0)
    first = tr.fronts[tr.fronts["line"] == tr.fronts["line"].min()]
    first = first[np.isfinite(first["x_m"])].sort_values("t_s")
    x_line = ax_x.lines[0]                                # the first line's fitted points
    at = np.searchsorted(first["t_s"].to_numpy(), x_line.get_xdata())
    assert len(x_line.get_xdata()) >= 3
    assert np.allclose(x_line.get_xdata(), first["t_s"].to_numpy()[at], rtol=0, atol=1e-12)
    assert np.allclose(x_line.get_ydata(), first["x_m"].to_numpy()[at] * 1e3, rtol=1e-12,
                       atol=0)                            # mm
    assert plot_velocity(tr, res, tmp_path / "v.png", ax=[ax_x, ax_v]).is_file()
    with pytest.raises(ValueError, match="2 Axes"):
        plot_velocity(tr, res, ax=ax_x)
