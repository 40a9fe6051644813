"""The 2D simulator (finite width) and the travelling-wave solver.

Converged figures (BENCHMARKS.md): 2D base beam (w = 2 cm) 13.949 mm/s, +0.7 % on the 2D law
(13.85 mm/s) and +1.1 % on the thesis's COMSOL value (13.8 mm/s). Tests here run coarse and
short: they check the model's structure and trends, not its converged figures.
"""

import numpy as np
import pytest
from jacobian_check import assert_same_jacobian, fd_jacobian

from bondlab.errors import InputError
from bondlab.params import Scene, load_scene
from bondlab.sim.grid import zone_grid
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.run import Resolution, blade_equilibrium_1d, simulate_1d
from bondlab.sim.run2d import blade_equilibrium_2d, is_symmetric, simulate_2d, y_nodes
from bondlab.sim.wave import outer_sensitivity, travelling_wave

BEAM = load_scene("thesis_beam")


def _coarse(scene, t_end):
    scene = scene.with_overrides([f"run.t_end={t_end}"])
    return scene, Resolution.for_scene(scene, 1.5)


def _check_jacobian(p, g, rng):
    """The analytic Jacobian of ``p`` against finite differences at a random state near
    bonding (gap 50 ± 20 nm behind x = 5 cm, 10 µm beyond)."""
    Y = p.initial_state().reshape(-1, 3)
    x = np.tile(g.x, p.ny)
    Y[:, 0] = p.s + 50e-9 + rng.uniform(-2, 2, p.n) * 1e-8 + np.where(x > 0.05, 1e-5, 0)
    Y[:, 1] = rng.normal(size=p.n) * 1e-2
    Y[:, 2] = rng.normal(size=p.n) * 10
    y, udot, c = Y.ravel(), rng.normal(size=p.n) * 1e-4, 37.0
    assert_same_jacobian(p.jacobian(y, c).toarray(), fd_jacobian(p, y, udot, c), atol=5e-6)


@pytest.mark.parametrize("overrides", [[], ["edges.sides_fluid=\"watertight\""],
                                       ["edges.far_fluid=\"watertight\"",
                                        "edges.start=\"clamped\""]])
@pytest.mark.parametrize("symmetric", [True, False])
def test_2d_jacobian_matches_finite_differences(overrides, symmetric, rng):
    s = BEAM.with_overrides(overrides)
    g = zone_grid(0.2, 8e-3, 0.02, 0.06)
    p = BondingProblem2D(s, g, y_nodes(s, 2e-3, symmetric, h_max=3e-3), symmetric)
    _check_jacobian(p, g, rng)


def test_2d_jacobian_matches_finite_differences_across_cavity_edges(rng):
    # a stripe 4-6 mm, 5 um deep: the faces across its edges take the harmonic mean of
    # the two half cells' mobilities (HARMONIC_EDGES), its derivatives included
    d = BEAM.to_dict()
    d["cavity"] = [{"kind": "rect", "x0": 0.0, "x1": 0.2, "y0": 0.004, "y1": 0.006,
                    "depth": 5e-6}]
    s = Scene.from_dict(d, name="stripe")
    g = zone_grid(0.2, 8e-3, 0.02, 0.06)
    p = BondingProblem2D(s, g, y_nodes(s, 2e-3, False, h_max=3e-3), False)
    assert p.fjump.any()
    _check_jacobian(p, g, rng)


def test_symmetry_on_both_long_edges_reproduces_1d():
    # the thesis's infinite-width set-up (IV.2): symmetry on both long edges
    s, _ = _coarse(BEAM.with_overrides(["edges.sides=\"symmetry\""]), 0.6)
    res = Resolution.for_scene(s, 1.5, rtol=3e-5)  # tight steps: chord vs full Newton agree
    two = simulate_2d(s, res, error_estimate=False)
    one = simulate_1d(s.with_overrides(["plate.width=inf"]), res, error_estimate=False)
    assert two.velocity_m_s == pytest.approx(one.velocity_m_s, rel=1e-4)  # chord vs full Newton


def test_finite_width_is_faster_and_reports_centre_and_edge():
    s, res = _coarse(BEAM, 0.8)
    two = simulate_2d(s, res, error_estimate=False)
    one = simulate_1d(s.with_overrides(["plate.width=inf"]), res, error_estimate=False)
    # 2D law (IV.6): v(2 cm)/v0 = 1.23; converged simulators: 13.99/11.33 = 1.235
    assert 1.1 < two.velocity_m_s / one.velocity_m_s < 1.4
    d = two.to_dict()
    for key in ("front_center_m", "front_edge_m", "velocity_edge_m_s"):
        assert np.isfinite(d[key])
    assert d["front_edge_m"] > d["front_center_m"]  # air escapes at the free edge
    assert set(two.lines.columns) == {"t_s", "y_m", "x_front_m"}


def test_parallel_cavities_speed_the_front_and_deeper_is_faster():
    base = BEAM.with_overrides(["plate.width=0.01"])
    v = {}
    for depth in (0.0, 1e-6, 10e-6):
        d = base.to_dict()
        if depth:
            d["cavity"] = [{"kind": "rect", "x0": 0.0, "x1": 0.2, "y0": 0.004, "y1": 0.006,
                            "depth": depth}]
        s, res = _coarse(Scene.from_dict(d), 0.5)
        assert is_symmetric(s)
        v[depth] = simulate_2d(s, res, error_estimate=False).velocity_m_s
    assert v[1e-6] > 1.2 * v[0.0]
    assert v[10e-6] > 1.2 * v[1e-6]


def test_hard_one_millimetre_wide_beam():
    s, res = _coarse(BEAM.with_overrides(["plate.width=1e-3"]), 0.15)
    r = simulate_2d(s, res, error_estimate=False)
    assert r.status == "steady"
    assert r.velocity_m_s == pytest.approx(0.2204, rel=0.1)  # 2D law at w = 1 mm


def test_2d_refuses_infinite_width():
    with pytest.raises(InputError, match="plate.width"):
        simulate_2d(load_scene("thesis_beam_1d"))


def test_blade_free_edge_stops_short():
    s = load_scene("thesis_blade")
    two = blade_equilibrium_2d(s, Resolution.for_scene(s, 1.5))
    one = blade_equilibrium_1d(s, error_estimate=False)
    d = two.to_dict()
    # centre line within 1.5 % of the infinitely wide plate; the free edge bonds further
    assert d["L_m"] == pytest.approx(one.unbonded_length_m, rel=0.015)
    assert d["L_front_edge_m"] < d["L_front_center_m"] - 0.5e-3


def test_travelling_wave_agrees_with_time_stepping():
    scene = load_scene("thesis_beam_1d")
    run = simulate_1d(scene, error_estimate=False)
    t, x = run.front["t_s"].to_numpy(), run.front["x_front_m"].to_numpy()
    for xf in (0.04, 0.05):
        sel = np.abs(x - xf) < 3e-3
        v_time = np.polyfit(t[sel], x[sel], 1)[0]
        wave = travelling_wave(scene, front_m=xf, error_estimate=False)
        assert wave.velocity_m_s == pytest.approx(v_time, rel=0.01)
        assert wave.diagnostics["steady_residual"] < 1e-6


def test_travelling_wave_error_and_outer_geometry():
    scene = load_scene("thesis_beam_1d")
    w = travelling_wave(scene, front_m=0.05)
    assert 0 < w.error_estimate_rel < 0.005
    assert w.velocity_extrapolated_m_s == pytest.approx(11.35e-3, rel=0.005)
    sens = outer_sensitivity(scene, fronts_m=[0.04, 0.1])
    assert 0.001 < sens["spread_rel"] < 0.03  # 1 % from 40 to 100 mm of the beam bonded
    with pytest.raises(InputError):
        travelling_wave(scene.with_overrides(["substrate.shape=\"bow\"",
                                              "substrate.bow=1e-4"]))


def _crossing_time(front, x0, width, margin=0.5e-3):
    """Time the front takes from x0 − margin to x0 + width + margin."""
    t, x = front["t_s"].to_numpy(), front["x_front_m"].to_numpy()
    t_in = np.interp(x0 - margin, np.maximum.accumulate(x), t)
    return t[np.nonzero(x > x0 + width + margin)[0][0]] - t_in


def test_trenches_stall_the_front_longer_when_wider_2d():
    # 2R = 4 cm, w = 2 cm, trenches 10 um deep across the whole width (free edges with
    # the air escaping sideways); stall = crossing time minus that of the flat beam.
    trenches = ((0.008, 100e-6), (0.016, 300e-6), (0.024, 500e-6))
    d = BEAM.to_dict()
    d["plate"]["length"] = 0.04
    d["blade"] = {"thickness": 30e-6}
    d["run"]["t_end"] = 4.0
    flat = Scene.from_dict(d, name="flat")
    d["cavity"] = [{"kind": "rect", "x0": x0, "x1": x0 + w, "y0": -np.inf, "y1": np.inf,
                    "depth": 10e-6} for x0, w in trenches]
    runs = [simulate_2d(s, Resolution.for_scene(s), error_estimate=False)
            for s in (flat, Scene.from_dict(d, name="trenches"))]
    assert [r.status for r in runs] == ["reached_end", "reached_end"]  # it goes on
    stall = [_crossing_time(runs[1].front, x0, w) - _crossing_time(runs[0].front, x0, w)
             for x0, w in trenches]
    # BENCHMARKS.md: -0.024, +0.011 and +0.123 s at 3 cells per zone
    assert abs(stall[0]) < 0.05  # 100 um is bridged
    assert stall[0] < stall[1] < stall[2] and stall[2] > 0.05


def test_hard_narrow_deep_cavity_stripe():
    # a 0.25 mm wide, 20 um deep stripe along the centre of a 5 mm beam: the stripe's edge
    # lies midway between two rows (the y nodes of the stripe wave), the mobility jumps
    # by (20 um / 50 nm)^3 across it
    d = BEAM.with_overrides(["plate.width=0.005"]).to_dict()
    d["cavity"] = [{"kind": "rect", "x0": 0.0, "x1": 0.2, "y0": 0.002375, "y1": 0.002625,
                    "depth": 20e-6}]
    s, res = _coarse(Scene.from_dict(d, name="stripe"), 0.2)
    r = simulate_2d(s, res, error_estimate=False)
    assert r.status == "steady"
    y = np.unique(r.lines["y_m"])  # the upper half, from the centre line
    k = int(np.searchsorted(y, 0.002625))
    assert 0.5 * (y[k - 1] + y[k]) == pytest.approx(0.002625, abs=1e-12) and k >= 2
    # the flat 5 mm beam runs at 27 mm/s (travelling wave); the stripe vents the air
    assert 1.3 * 27e-3 < r.velocity_m_s < 4 * 27e-3
    assert np.all(np.isfinite(r.lines["x_front_m"]))


@pytest.mark.parametrize(("override", "v_law"), [
    ("adhesion.z0=5e-9", 4.05e-3),      # 2D law at w = 1 cm, z0 = 5 nm
    ("adhesion.beta=2e-9", 17.25e-3),   # a narrow well (5x finer cells)
    ("adhesion.Ea=0.2", 111.4e-3),      # strong adhesion, fast front
    ("blade.thickness=1e-3", 17.25e-3),
    ('edges.start_fluid="watertight"', 17.25e-3),
])
def test_hard_cases_of_1d_in_2d(override, v_law):
    # the 1D hard cases on a 1 cm beam: steady, within 10 % of the 2D law (IV.6)
    s, res = _coarse(BEAM.with_overrides([override, "plate.width=0.01"]), 0.4)
    r = simulate_2d(s, res, error_estimate=False)
    assert r.status == "steady"
    assert r.velocity_m_s == pytest.approx(v_law, rel=0.1)


def _strip_velocity(result, scene, x_range):
    """Mean velocity of the fronts on the bonded strips (rows outside every cavity)."""
    from bondlab.masks import cavity_depth

    lines = result.lines
    ys = np.sort(lines["y_m"].unique())
    bonded = cavity_depth(scene, np.array([np.mean(x_range)]), ys)[:, 0] == 0
    v = []
    for y in ys[bonded]:
        sel = lines[np.isclose(lines["y_m"], y)]
        m = (sel["x_front_m"] > x_range[0]) & (sel["x_front_m"] < x_range[1])
        v.append(np.polyfit(sel["t_s"][m], sel["x_front_m"][m], 1)[0])
    return float(np.mean(v))


def test_tournament_zone_1_deeper_is_faster():
    # zone 1 of the B1 mask (5 stripes parallel to the propagation), moved to the start
    # edge so that a short run crosses it (strips at 12-22 mm: 27 and 57 mm/s);
    # BENCHMARKS.md (the zone in place, 4.5 s, strips at 25-55 mm): flat 14.27, 1 um 26.06,
    # 10 um 45.84 mm/s
    from bondlab.masks import load_mask

    v = {}
    for depth in (1e-6, 10e-6):
        d = BEAM.to_dict()
        d["cavity"] = [{"kind": "rect", "x0": a - 0.02, "x1": b - 0.02, "y0": c, "y1": e,
                        "depth": depth} for a, b, c, e in load_mask("tournament_B1").rects
                       if a == 0.02]
        s, res = _coarse(Scene.from_dict(d, name="B1"), 0.6)
        v[depth] = _strip_velocity(simulate_2d(s, res, error_estimate=False), s,
                                   (0.012, 0.022))
    assert v[1e-6] > 1.5 * 14.27e-3  # faster than the flat beam
    assert v[10e-6] > 1.5 * v[1e-6]  # deeper is faster
