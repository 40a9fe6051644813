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
from bondlab.sim.full_width import _between, width_steps
from bondlab.sim.grid import adhesive_zone_length
from bondlab.sim.moving_frame import WaveProgress
from bondlab.sim.stripes import (
    period_scene,
    stripe_nodes,
    stripe_period,
    stripe_wave,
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
    # (the outer strips kept, periods taken out of the middle, bondlab.sim.full_width.narrower)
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


def test_one_period_equals_two_periods_between_symmetry_lines():
    # two periods (strip centre ... strip centre, 2 mm pitch, 1 mm cavities) with symmetry
    # sides are the one-period cell mirrored: the same wave (measured: < 0.1 %)
    # (the full width from the flat 1D wave's start, no continuation in the width)
    two = _striped(4e-3, [(0.5e-3, 1.5e-3), (2.5e-3, 3.5e-3)], 10e-6, sides="symmetry")
    v_period = _wave(two, "period")
    v_two = _wave(two, "full", solver_2d=_solve_2d_robust)
    assert v_period == pytest.approx(v_two, rel=2e-3)


def test_free_long_edges_speed_the_whole_striped_front():
    # 8 mm beam, two B1 zone-1 stripes (1 mm cavities at pitch 4 mm, 1.5 mm outer strips),
    # 4.8 µm deep, Ea = 0.059. 2D time stepping of the whole beam on the same y nodes
    # (1.5 cells per zone, y spacing one x cell, t_end 0.5 s; 27 s CPU, so recorded here:
    # `python bench/pattern_runs.py wave-vs-time --cases beam8`) runs at 78.13 mm/s (every
    # bonded row within 78.12-78.14 over the last 60 % of its path); the wave 76.97, and one
    # period (no free edge) 36.5: the free edges set the speed of the whole front
    beam = _striped(8e-3, [(1.5e-3, 2.5e-3), (5.5e-3, 6.5e-3)], 4.8e-6, Ea=0.059)
    v_full = _wave(beam, "full")
    assert v_full == pytest.approx(78.13e-3, rel=0.03)
    assert v_full > 2.0 * _wave(beam, "period")


def test_a_close_start_takes_longer_pseudo_time_steps_to_the_same_wave(monkeypatch):
    # the 8 mm two-stripe beam at l/2: the requested cells start from the wave on cells
    # x 2 remapped; from there the first pseudo-time step CLOSE_START_DTAU = 30 times
    # longer reaches the same wave in fewer pseudo-time steps than the far start's ramp,
    # and no more factorisations (7 each here; 103 + 6 against 136 + 9 on S3B1 z1)
    # (at l/1.5 the wave on cells x 2, l/0.75, stalls: the front is lost on the way)
    import bondlab.sim.moving_frame as frame

    beam = _striped(8e-3, [(1.5e-3, 2.5e-3), (5.5e-3, 6.5e-3)], 4.8e-6, Ea=0.059)

    def run():
        return stripe_wave(beam, "full", h_fine=0.75 * _h(beam), y_edge_cells=1.0,
                           error_estimate=False)

    close = run()
    monkeypatch.setattr(frame, "CLOSE_START_DTAU", 1.0)
    ramp = run()
    assert close.diagnostics["started_from"] == "full width, cells x 2"
    assert close.velocity_m_s == pytest.approx(ramp.velocity_m_s, rel=1e-7)  # 3e-8 apart
    assert close.diagnostics["factorisations"] <= ramp.diagnostics["factorisations"]
    assert close.diagnostics["pseudo_steps"] < ramp.diagnostics["pseudo_steps"]


def test_deeper_cavities_and_narrower_strips_are_faster():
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


def test_stripe_wave_agrees_with_2d_time_stepping_on_one_zone():
    # tournament S3B1 zone 1, one period between symmetry lines, both at 1.5 cells per
    # adhesive zone on the same y nodes (the edges midway between two): 2D time stepping
    # of the cell (t_end 1.5 s) against the travelling wave. Measured 36.686 (time, every
    # bonded row within ± 0.003) and 36.156 mm/s (wave): 1.5 % apart
    # (`python bench/pattern_runs.py wave-vs-time --cases period`)
    from bondlab.sim.driver import Resolution
    from bondlab.sim.run2d import simulate_2d

    zone = load_scene("tournament_S3B1_z1", ["run.t_end=1.5"])
    v_wave = _wave(zone, "period")
    cell = period_scene(zone)
    run = simulate_2d(cell, Resolution.for_scene(cell, 1.5), y_edge_cells=1.0,
                      error_estimate=False)
    assert run.status == "steady"
    assert v_wave == pytest.approx(run.velocity_m_s, rel=0.025)


def test_period_coordinate_places_every_row_in_the_one_period_cell():
    # S3B1 z1: 1 mm cavities at pitch 4 mm (cell 2 mm: strip centre 0, edge 1.5, cavity
    # centre 2); S2B5 z1: 2 mm at pitch 8 mm with a half cavity (19-20 mm) at one edge
    from bondlab.sim.full_width import period_coordinate

    z1 = load_scene("tournament_S3B1_z1")  # cavities 1.5-2.5, 5.5-6.5, ... mm
    y = np.array([0.0, 1.0, 1.5, 2.0, 2.5, 4.0, 19.9]) * 1e-3
    q = period_coordinate(z1, y)
    assert q * 1e3 == pytest.approx([0.0, 1.0, 1.5, 2.0, 1.5, 0.0, 0.1], abs=1e-9)
    b5 = load_scene("tournament_S2B5_z1")
    stripes = x_invariant_stripes(b5)
    assert stripes[-1][:2] == pytest.approx((19e-3, 20e-3))  # the half cavity
    q = period_coordinate(b5, np.array([19.5e-3, 19.0e-3, 18.0e-3, 16.0e-3]))
    assert q * 1e3 == pytest.approx([3.5, 3.0, 2.0, 0.0], abs=1e-9)  # cell 4 mm, edge 3


def test_full_width_starts_from_its_one_period_where_the_flat_start_stalls():
    # the first beam of the B6 zone-1 layout (8 mm: 2 mm cavities at pitch 4 mm, 1 mm
    # outer strips; S8B6, 19.5 um deep) on cells 2l/3: from the flat 1D wave its front
    # stalled in the pseudo-time steps; from its one period's wave laid across it it
    # converges (measured 156.83 mm/s, one period 66.62, 4.8 s CPU)
    from bondlab.sim.full_width import FullWidthSolver
    from bondlab.sim.wave import _front_position

    beam = width_steps(load_scene("tournament_S8B6_z1"))[0]
    assert beam.plate.width == pytest.approx(8e-3)
    h = 2.0 * adhesive_zone_length(beam.plate.D, beam.adhesion.beta, beam.adhesion.Ea) / 3
    out = FullWidthSolver().from_period(beam, h, _front_position(beam, None), None, 0.0,
                                        2.0, "open", None)
    assert out is not None and out.diagnostics["started_from"] == "one period"
    assert out.velocity_m_s == pytest.approx(156.83e-3, rel=5e-3)
    assert out.velocity_m_s > 2.0 * out.diagnostics["period_velocity_m_s"]


def test_a_large_stripe_estimate_takes_a_third_resolution():
    # the wave's own driver on a solver whose velocity is 0.1 (1 + 0.003 r + 0.002 r^4),
    # r = h / h0 (error 0.50 % on h0): with cells 2 h0 first order says 3.3 %, above
    # THIRD_LEVEL_ABOVE_REL, so cells 1.5 h0 are solved too; the three show order 3.7,
    # kept at 2: 0.77 %
    from bondlab.sim.wave import THIRD_LEVEL_ABOVE_REL, travelling_wave
    from bondlab.sim.wave2d import Wave2DSolution

    beam = load_scene("tournament_S3B1_z1")
    h0 = _h(beam)
    cells = []

    def solver(scene, h, x_f, ahead, far_curvature, y_edge_cells, cushion, guess=None):
        cells.append(h / h0)
        r = h / h0
        v = 0.1 * (1 + 0.003 * r + 2e-3 * r**4)
        return Wave2DSolution(v, x_f, {"ahead_m": 0.05}, {"x_front_m": [x_f]}, (), ())

    res = travelling_wave(beam, h_fine=h0, solver_2d=solver, progress=False)
    assert cells == pytest.approx([1.0, 2.0, 1.5])
    assert THIRD_LEVEL_ABOVE_REL < 0.0328
    comp = res.diagnostics["companion"]
    assert comp["order"] == 2.0 and comp["mid"]["h_fine_m"] == pytest.approx(1.5 * h0)
    v1, v15 = 0.1 * (1 + 0.005), 0.1 * (1 + 0.0045 + 2e-3 * 1.5**4)
    assert res.error_estimate_rel == pytest.approx(abs(v1 - v15) / 1.25 / v1, rel=1e-9)
    # a small estimate keeps the two resolutions
    cells.clear()

    def smooth(scene, h, *args, **kw):
        return solver(scene, h0 + 0.1 * (h - h0), *args, **kw)  # ten times flatter

    small = travelling_wave(beam, h_fine=h0, solver_2d=smooth, progress=False)
    assert len(cells) == 2 and "mid" not in small.diagnostics["companion"]
    assert small.error_estimate_rel < THIRD_LEVEL_ABOVE_REL

    # a third solve that fails leaves the estimate from cells x 2, and says so
    from bondlab.errors import SolverError

    def fails_on_mid(scene, h, *args, **kw):
        if abs(h / h0 - 1.5) < 1e-9:
            raise SolverError("no convergence on cells x 1.5")
        return solver(scene, h, *args, **kw)

    kept = travelling_wave(beam, h_fine=h0, solver_2d=fails_on_mid, progress=False)
    assert kept.diagnostics["companion"]["mid"]["failed"] == "no convergence on cells x 1.5"
    assert kept.diagnostics["companion"]["order"] == 1.0
    assert kept.error_estimate_rel == pytest.approx(abs(v1 - 0.1 * (1 + 0.006 + 0.032)) / v1,
                                                    rel=1e-9)
