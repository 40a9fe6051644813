"""2D time stepping over patterns: the fine zone travels with the front, fine y nodes sit
on the cavity edges that cross it (bondlab.sim.pattern_grid)."""

import numpy as np
import pytest

from bondlab.masks import cavity_depth
from bondlab.params import Scene, load_scene
from bondlab.sim.driver import Resolution
from bondlab.sim.grid import banded_nodes, dual_cell_widths
from bondlab.sim.pattern_grid import (
    cavity_edges_y,
    cavity_spacing_y,
    pattern_cross_nodes,
    travels_over_patterns,
)
from bondlab.sim.run2d import simulate_2d


def _sequence(width=0.008, length=0.08, t_end=0.6, x0=0.015, stripes=(1.5e-3, 5.5e-3)):
    """Stripes 1 mm wide, 5 um deep, from x0 to the far edge: a zone in sequence."""
    d = load_scene("thesis_beam", [f"plate.width={width}", f"plate.length={length}",
                                   "adhesion.Ea=0.059", f"run.t_end={t_end}"]).to_dict()
    d["cavity"] = [{"kind": "rect", "x0": x0, "x1": length, "y0": y0, "y1": y0 + 1e-3,
                    "depth": 5e-6} for y0 in stripes]
    return Scene.from_dict(d, name="sequence")


def test_banded_nodes_keep_the_lattice_and_grade_smoothly():
    bands = [(0.013, 0.014, 1e-4, 0.01355)]
    y = banded_nodes(0.01, 0.02, bands, growth=1.2, h_max=1.6e-3, h_ends=(1.6e-3, 2e-4))
    h = np.diff(y)
    assert y[0] == 0.01 and y[-1] == 0.02 and np.all(h > 0)
    lattice = 0.01355 + 1e-4 * np.arange(-5, 5)
    for z in lattice[(lattice >= 0.013) & (lattice <= 0.014)]:
        assert np.min(np.abs(y - z)) < 1e-15  # the lattice nodes themselves
    assert h.max() <= 1.6e-3 * 1.0001 and h[-1] <= 2e-4 * 1.25
    assert np.all(h[1:] / h[:-1] < 1.35) and np.all(h[:-1] / h[1:] < 1.35)


def test_fine_y_nodes_land_on_straight_cavity_edges():
    scene = _sequence()
    h = Resolution.for_scene(scene).h_fine
    h_cav = cavity_spacing_y(scene, h)
    assert h_cav == pytest.approx(2 * h)  # 1 mm features: the edge spacing, 2 x cells
    y = pattern_cross_nodes(scene, h, 0.01, 0.03, symmetric=True)
    assert y[0] == pytest.approx(0.004) and y[-1] == pytest.approx(0.008)
    for edge in (5.5e-3, 6.5e-3):  # the upper half's edges: a face on each edge
        below, above = y[y < edge].max(), y[y > edge].min()
        assert edge - below == pytest.approx(0.5 * h_cav, rel=1e-9)
        assert above - edge == pytest.approx(0.5 * h_cav, rel=1e-9)
    # the point-sampled cavity covers its dual cells: exactly the 1 mm stripe
    inside = cavity_depth(scene, np.array([0.02]), y)[:, 0] > 0
    assert np.sum(dual_cell_widths(y)[inside]) == pytest.approx(1e-3, rel=1e-9)
    # before the stripes begin the window has no cavity edge: no fine band
    assert cavity_edges_y(scene, 0.0, 0.012) == ([], [])
    y0 = pattern_cross_nodes(scene, h, 0.0, 0.012, symmetric=True)
    assert y0.size < y.size and np.diff(y0)[:-3].min() > 1.5 * h_cav


def test_oblique_edges_get_a_band_on_a_fixed_lattice():
    scene = load_scene("triangle_S13B6")  # sides from (30, 10) mm to (170, 1 / 19) mm
    h = Resolution.for_scene(scene).h_fine
    straight, oblique = cavity_edges_y(scene, 0.06, 0.08)
    assert straight == []
    upper = max(oblique)
    wc = lambda x: 0.01 + 0.009 * (x - 0.03) / 0.14  # noqa: E731
    assert upper == pytest.approx((wc(0.06), wc(0.08)), rel=1e-12)
    a = pattern_cross_nodes(scene, h, 0.06, 0.08, symmetric=True)
    b = pattern_cross_nodes(scene, h, 0.065, 0.085, symmetric=True)
    band = a[(a > upper[0]) & (a < upper[1])]
    assert np.diff(band).max() <= 2 * h * (1 + 1e-9)
    # the zone moved 5 mm: the nodes both bands cover are the same nodes
    lo, hi = wc(0.065), wc(0.08)
    shared_a, shared_b = a[(a > lo) & (a < hi)], b[(b > lo) & (b < hi)]
    np.testing.assert_allclose(shared_a, shared_b, rtol=0, atol=1e-15)


def test_travelling_zone_over_a_pattern_agrees_with_the_whole_path_zone():
    # one centred 1 mm stripe from x = 12 mm on a 4 mm beam, coarse cells: the zone that
    # travels with the front against the zone over the whole path (same y nodes)
    scene = _sequence(width=0.004, length=0.06, t_end=0.6, x0=0.012, stripes=(1.5e-3,))
    assert travels_over_patterns(scene)
    res = Resolution.for_scene(scene, 1.0)
    moving = simulate_2d(scene, res, error_estimate=False)
    path = simulate_2d(scene, res, error_estimate=False, zone="path")
    assert moving.diagnostics["moving_zone"] and not path.diagnostics["moving_zone"]
    assert moving.diagnostics["regrids"] >= 2
    assert moving.diagnostics["nodes_max"] < 0.8 * path.diagnostics["nodes_max"]

    def v(r):
        f = r.front
        m = (f["x_front_m"] > 0.02) & (f["x_front_m"] < 0.05)
        return np.polyfit(f["t_s"][m], f["x_front_m"][m], 1)[0]

    assert v(moving) == pytest.approx(v(path), rel=5e-3)
    # the rows of every step are recorded; the centre line and the free edge always
    lines = moving.lines
    assert set(np.round(lines["y_m"].unique(), 12)) >= {0.002, 0.004}


@pytest.mark.parametrize("name, y_mm", [
    ("triangle_S13B6", 19.5),      # the cavity's 18 mm base leaves the band 19 ... 20 mm
    ("tournament_S3B1_z1", 12.0),  # a cavity on the centre line: the strip 10.5 ... 13.5 mm
    ("tournament_S8B6_z3", 10.0),  # a bonded strip on the centre line
    ("trench_S17B1_4cm", 10.0),    # every row crosses a trench: the centre line
    ("thesis_beam", 10.0),
])
def test_reported_row_is_the_bonded_band_nearest_the_centre_line(name, y_mm):
    from bondlab.sim.run2d import is_symmetric, reference_row

    scene = load_scene(name)
    assert reference_row(scene, is_symmetric(scene)) == pytest.approx(y_mm * 1e-3, abs=2e-5)


def test_a_run_reports_the_front_of_a_bonded_row_not_of_the_plate_over_a_cavity():
    # a 1 mm stripe on the centre line of a 4 mm beam from x = 12 mm: the reported row is
    # the middle of the strip 2.5 ... 4 mm, its front is the one recorded on that row
    # (60 mm: on a 50 mm beam the 150 um blade's opening is near its Maszara length at
    # Ea = 0.059 J/m² and the front does not advance)
    scene = _sequence(width=0.004, length=0.06, t_end=0.4, x0=0.012, stripes=(1.5e-3,))
    r = simulate_2d(scene, Resolution.for_scene(scene, 1.0), error_estimate=False)
    y_ref = r.extra["y_reference_m"]
    assert y_ref == pytest.approx(3.25e-3, abs=2e-5)
    last = r.lines[r.lines["t_s"] == r.lines["t_s"].max()]
    near = last.iloc[int(np.argmin(np.abs(last["y_m"].to_numpy() - y_ref)))]
    assert r.extra["front_reference_m"] == pytest.approx(float(near["x_front_m"]), abs=1e-12)
    assert r.front["x_front_m"].iloc[-1] == r.extra["front_reference_m"]
    assert r.velocity_m_s is not None and r.velocity_m_s > 0
