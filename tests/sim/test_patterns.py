"""Cavity stripes parallel to the propagation: the 2D travelling wave with its cavities.

Coarse cells (1.5 per adhesive zone ℓ, y spacing one x cell) keep every solve to seconds.
"""

import math

import numpy as np
import pytest

from bondlab.compare.fidelity import choose_model
from bondlab.errors import InputError
from bondlab.masks import load_mask
from bondlab.params import Scene, load_scene
from bondlab.sim.grid import adhesive_zone_length
from bondlab.sim.moving_frame import WaveProgress
from bondlab.sim.stripes import (
    _between,
    period_scene,
    stripe_nodes,
    stripe_period,
    stripe_wave,
    width_steps,
    x_invariant_stripes,
)
from bondlab.sim.wave2d import _solve_2d_robust

BEAM = load_scene("thesis_beam")


def _h(scene):
    p, a = scene.plate, scene.adhesion
    return adhesive_zone_length(p.D, a.beta, a.Ea) / 1.5


def _striped(width, stripes, depth, sides="free", Ea=None):
    d = BEAM.to_dict()
    d["plate"]["width"] = width
    d["edges"]["sides"] = sides
    if Ea is not None:
        d["adhesion"]["Ea"] = Ea
    d["cavity"] = [{"kind": "rect", "x0": 0.0, "x1": BEAM.plate.length, "y0": y0, "y1": y1,
                    "depth": depth} for y0, y1 in stripes]
    return Scene.from_dict(d, name="striped")


def _wave(scene, layout, **kw):
    return stripe_wave(scene, layout, h_fine=_h(scene), y_edge_cells=1.0,
                       error_estimate=False, **kw).velocity_m_s


def test_stripe_nodes_put_every_cavity_edge_midway_between_nodes():
    y = stripe_nodes([1e-3, 1.5e-3], 0.0, 2e-3, 0.3e-3)
    assert y[0] == 0.0 and y[-1] == pytest.approx(2e-3)
    for edge in (1e-3, 1.5e-3):
        k = np.searchsorted(y, edge)
        assert 0.5 * (y[k - 1] + y[k]) == pytest.approx(edge, abs=1e-15)
    assert np.max(np.diff(y)) <= 0.3e-3 + 1e-15


def test_graded_stripe_nodes_are_fine_only_at_cavity_edges():
    h, he = 0.2e-3, 0.05e-3
    y = stripe_nodes([1e-3, 3e-3], 0.0, 4e-3, h, h_edge=he)
    dy = np.diff(y)
    for edge in (1e-3, 3e-3):
        k = np.searchsorted(y, edge)
        assert 0.5 * (y[k - 1] + y[k]) == pytest.approx(edge, abs=1e-15)
        assert y[k] - y[k - 1] == pytest.approx(he, rel=0.05)  # fine across the edge
    assert dy.max() <= h * (1 + 1e-9) and dy.max() > 0.8 * h  # coarse inside the strips
    ratio = dy[1:] / dy[:-1]  # graded by about Y_GROWTH = 1.5 per node
    assert np.all(ratio < 1.7) and np.all(ratio > 1 / 1.7)
    assert y.size < 0.5 * (4e-3 / he)  # far fewer rows than uniform at the edge spacing


def test_tournament_zones_are_x_invariant_and_repeat():
    s = load_scene("tournament_S3B1_z1")  # 5 x 1 mm at pitch 4 mm
    assert len(x_invariant_stripes(s)) == 5
    pitch, cw, depth = stripe_period(s)
    assert (pitch, cw, depth) == pytest.approx((4e-3, 1e-3, 4.8e-6), rel=1e-9)
    cell = period_scene(s)
    assert cell.plate.width == pytest.approx(2e-3) and cell.edges.sides == "symmetry"
    assert cell.cavities[0].y0 == pytest.approx(1.5e-3)  # half a 3 mm strip, then cavity
    assert x_invariant_stripes(load_scene("trench_S17B1_4cm")) is None
    with pytest.raises(InputError, match="evenly spaced"):
        period_scene(_striped(0.02, [(0.005, 0.006)], 10e-6))


def test_width_continuation_multiplies_the_periods_and_splits_a_failed_step():
    # S3B1 z1: 5 stripes at pitch 4 mm, from 2 of them; z3: 20 at pitch 1 mm, from 4 mm
    # (the outer strips kept, periods taken out of the middle, bondlab.sim.stripes.narrower)
    z1, z3 = load_scene("tournament_S3B1_z1"), load_scene("tournament_S3B1_z3")
    mm = [round(b.plate.width * 1e3, 9) for b in width_steps(z1)]
    assert mm == [8.0, 12.0, 16.0, 20.0]
    mm = [round(b.plate.width * 1e3, 9) for b in width_steps(z3)]
    assert mm == [4.0, 6.0, 9.0, 13.0, 19.0, 20.0]  # from 4 mm, x 1.5 interior periods
    assert _between(z3, 4e-3, 9e-3).plate.width == pytest.approx(6e-3, rel=1e-12)
    assert _between(z1, 8e-3, 12e-3) is None  # one period apart: nothing to split
    half = _between(z1, 8e-3, 16e-3)
    assert half.plate.width == pytest.approx(12e-3, rel=1e-12)
    assert len(half.cavities) == 3


@pytest.fixture
def coarse_edges(monkeypatch):
    """Cavity edges at half an x cell instead of an eighth: fewer rows, for the tests
    whose claim does not depend on the edge resolution (an equality, a direction)."""
    import bondlab.sim.wave2d as wave

    monkeypatch.setattr(wave, "STRIPE_EDGE_CELLS", 0.5)


def test_one_period_equals_two_periods_between_symmetry_lines(coarse_edges):
    # two periods (strip centre ... strip centre, 2 mm pitch, 1 mm cavities) with symmetry
    # sides are the one-period cell mirrored: the same wave (measured: < 0.1 %)
    # (the full width from the flat 1D wave's start, no continuation in the width)
    two = _striped(4e-3, [(0.5e-3, 1.5e-3), (2.5e-3, 3.5e-3)], 10e-6, sides="symmetry")
    v_period = _wave(two, "period")
    v_two = _wave(two, "full", solver_2d=_solve_2d_robust)
    assert v_period == pytest.approx(v_two, rel=2e-3)


def test_free_long_edges_speed_the_whole_striped_front(monkeypatch):
    # 8 mm beam, two B1 zone-1 stripes (1 mm cavities at pitch 4 mm, 1.5 mm outer strips),
    # 4.8 µm deep, Ea = 0.059. 2D time stepping of the whole beam (1.5 cells per zone,
    # y spacing one x cell, t_end 0.5 s, 34 s CPU, so recorded here, not rerun) runs at
    # 88.7 mm/s (88.85 ... 88.68 over the last 60 % of its path); the wave on y nodes of
    # that class (uniform, one x cell, as the time stepper's) gives 86.0 mm/s, and one
    # period (no free edge) 38.6: the free edges set the speed of the whole front
    import bondlab.sim.wave2d as wave

    monkeypatch.setattr(wave, "STRIPE_EDGE_CELLS", 1.0)
    beam = _striped(8e-3, [(1.5e-3, 2.5e-3), (5.5e-3, 6.5e-3)], 4.8e-6, Ea=0.059)
    v_full = _wave(beam, "full")
    assert v_full == pytest.approx(88.7e-3, rel=0.05)
    assert v_full > 2.0 * _wave(beam, "period")


def test_a_close_start_takes_longer_pseudo_time_steps_to_the_same_wave(monkeypatch):
    # the 8 mm two-stripe beam at l/1.5: the requested cells start from the wave on
    # cells x 2 remapped; from there the first pseudo-time step CLOSE_START_DTAU = 30
    # times longer reaches the same wave (measured: c equal to 2e-12) with fewer
    # factorisations (6 against 10) than the far start's ramp
    import bondlab.sim.moving_frame as frame
    import bondlab.sim.wave2d as wave

    monkeypatch.setattr(wave, "STRIPE_EDGE_CELLS", 1.0)
    beam = _striped(8e-3, [(1.5e-3, 2.5e-3), (5.5e-3, 6.5e-3)], 4.8e-6, Ea=0.059)

    def run():
        return stripe_wave(beam, "full", h_fine=_h(beam), y_edge_cells=1.0,
                           error_estimate=False)

    close = run()
    monkeypatch.setattr(frame, "CLOSE_START_DTAU", 1.0)
    ramp = run()
    assert close.diagnostics["started_from"] == "full width, cells x 2"
    assert close.velocity_m_s == pytest.approx(ramp.velocity_m_s, rel=1e-9)
    assert close.diagnostics["factorisations"] < ramp.diagnostics["factorisations"]
    assert close.diagnostics["pseudo_steps"] < ramp.diagnostics["pseudo_steps"]


def test_deeper_cavities_and_narrower_strips_are_faster(coarse_edges):
    # B1 zone 1 (5 x 1 mm, 3 mm strips) and zone 2 (10 x 0.5 mm, 1.5 mm strips), one period
    mask = load_mask("tournament_B1")
    z1, z2 = mask.zone(1).stripes, mask.zone(2).stripes
    shallow, deep = (_wave(_striped(0.02, z1, d, Ea=0.059), "period") for d in (2e-6, 10e-6))
    narrow = _wave(_striped(0.02, z2, 10e-6, Ea=0.059), "period")
    assert deep > 1.05 * shallow
    assert narrow > 1.05 * deep


def test_fidelity_sends_stripes_to_the_wave_and_trenches_to_1d():
    c = choose_model(load_scene("tournament_S8B6_z3"))
    assert (c.model, c.fallback) == ("wave", False)
    assert c.features["cavities"] == "stripes" and c.predicted_error_rel <= 0.05
    assert math.isfinite(c.predicted_cost_s) and c.predicted_cost_s > 0
    t = choose_model(load_scene("trench_S17B1_4cm"))
    assert (t.model, t.features["cavities"]) == ("1d", "trench")
    # zones in sequence (not x-invariant) go to 2D time stepping
    assert choose_model(load_scene("triangle_S13B6")).model == "2d"


def test_progress_shows_simulated_time_front_and_wall_time():
    from types import SimpleNamespace

    from bondlab.sim.trackers import ProgressTracker

    tr = ProgressTracker(5.0, enabled=True)
    state = SimpleNamespace(t=1.25, front=0.0321)
    assert tr.describe(state) == "t   1.2500 / 5 s · front   32.10 mm"
    tr.initialize(state)
    assert tr.handle(state) is None
    tr.finalize(state)
    assert tr._progress is None
    assert ProgressTracker(5.0, enabled=False).handle(state) is None  # quiet (--json)


def test_wave_progress_shows_step_newton_change_speed_and_wall_time():
    bar = WaveProgress(enabled=False)  # quiet: no terminal in the tests
    bar.stage = "wave, cells 87 µm"
    line = bar.describe(7, 31, 2.5e-5, 0.0386)
    assert line.startswith("wave, cells 87 µm: pseudo step   7 · Newton   31 · change "
                           "2.50e-05 · c   38.600 mm/s · wall ")
    assert line.endswith(" s")
    with bar:
        bar.report(1, 2, 1.0, 0.01)  # nothing shown, nothing raised
    assert bar._status is None


def test_stripe_wave_agrees_with_2d_time_stepping_on_one_zone(monkeypatch):
    # tournament S3B1 zone 1, one period: 2D time stepping of that cell at 1.5 cells per
    # adhesive zone (t_end 1.5 s; a 270 s run on the shared 2-core VM, so its figure is
    # kept here, not rerun) reports 38.627 mm/s steady (38.25 mm/s while its front crosses
    # 47-53 mm, still slowing); the wave, same x cells, y spacing one x cell (the class of
    # the time stepper's y nodes; the default refines the cavity edges, 36.9 mm/s): 38.637
    import bondlab.sim.wave2d as wave

    monkeypatch.setattr(wave, "STRIPE_EDGE_CELLS", 1.0)
    v = _wave(load_scene("tournament_S3B1_z1"), "period")
    assert v == pytest.approx(38.627e-3, rel=0.01)
