"""Non-flat wafers: the plate's initial state (straight or conformed) and waviness that
stops the front (docs/physics.md §3, eqs. II.8, II.17, II.18)."""

import numpy as np
import pytest

from bondlab.params import load_scene
from bondlab.sim.grid import Grid1D
from bondlab.sim.problem import BondingProblem1D
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.run import Resolution, simulate_1d
from bondlab.sim.run2d import cross_nodes

BASE = load_scene("thesis_beam_1d")
BEAM = load_scene("thesis_beam")


def _grid(length=0.2, n=401):
    x = np.linspace(0.0, length, n)
    return Grid1D(x, x[1], length)


def _speed_at(front, x0, x1):
    """Mean front velocity between positions x0 and x1, m/s."""
    t, x = front["t_s"].to_numpy(), front["x_front_m"].to_numpy()
    return (x1 - x0) / float(np.interp(x1, x, t) - np.interp(x0, x, t))


@pytest.mark.parametrize("plate", ["straight", "conformed"])
def test_initial_plate_follows_its_definition_on_a_bow(plate):
    s = BASE.with_overrides(["substrate.shape=bow", "substrate.bow=400e-6",
                             f"initial.plate={plate}"])
    p = BondingProblem1D(s, _grid())
    x, R, tb, z0 = p.grid.x, s.plate.R, s.blade.thickness, s.adhesion.z0
    u = p.initial_state().reshape(-1, 3)[:, 0]
    opening = z0 + tb * x**2 / (4 * R**2)
    # dome II.17: s_x(0) = 2b/R is the steepest chord, so the straight plate is its tangent
    base = p.s if plate == "conformed" else 2 * s.substrate.bow / R * x
    np.testing.assert_allclose(u, base + opening, rtol=0, atol=1e-15)
    assert np.all(u - p.s >= z0 - 1e-15)  # both clear the substrate


def test_straight_and_conformed_are_the_same_plate_on_a_flat_substrate():
    a = BASE.with_overrides(["initial.plate=straight"])
    b = BASE.with_overrides(["initial.plate=conformed"])
    grid = _grid()
    assert np.array_equal(BondingProblem1D(a, grid).initial_state(),
                          BondingProblem1D(b, grid).initial_state())
    y, sym = cross_nodes(BEAM, 1e-3)
    a2 = BEAM.with_overrides(["initial.plate=straight"])
    b2 = BEAM.with_overrides(["initial.plate=conformed"])
    assert np.array_equal(BondingProblem2D(a2, grid, y, sym).initial_state(),
                          BondingProblem2D(b2, grid, y, sym).initial_state())
    ra = simulate_1d(a.with_overrides(["run.t_end=1.0"]), Resolution.for_scene(a, 1.5),
                     error_estimate=False)
    rb = simulate_1d(b.with_overrides(["run.t_end=1.0"]), Resolution.for_scene(b, 1.5),
                     error_estimate=False)
    assert ra.velocity_m_s == rb.velocity_m_s  # exactly the same run


@pytest.mark.parametrize("g, spans", [(9.81, ((0.036, 0.046), (0.046, 0.056))),
                                       (0.0, ((0.028, 0.034), (0.034, 0.040)))])
def test_steady_front_on_a_bow_forgets_its_start(g, spans):
    """Past the start transient (the conformed start is 5-15 % fast up to x ~ 25 mm) the
    front's velocity at a given x does not depend on the initial plate (measured: < 3e-4
    relative at 3 cells per zone; the runs' own discretisation error is 0.6 %). With
    gravity the velocity on the dome falls with x (12.4 mm/s at 12 mm, 11.6 at 52 mm), so
    the fits over a time window differ (12.09 straight, 11.81 conformed) because the two
    fronts are at different places, not because the steady fronts differ."""
    fronts = {}
    for plate in ("straight", "conformed"):
        s = BASE.with_overrides(["substrate.shape=bow", "substrate.bow=400e-6",
                                 f"gravity.g={g}", f"initial.plate={plate}",
                                 "run.t_end=5.0"])
        r = simulate_1d(s, error_estimate=False)
        assert r.status in ("steady", "unsteady")
        fronts[plate] = r.front
    for x0, x1 in spans:
        assert fronts["straight"]["x_front_m"].max() > x1
        v_s = _speed_at(fronts["straight"], x0, x1)
        v_c = _speed_at(fronts["conformed"], x0, x1)
        assert v_c == pytest.approx(v_s, rel=2e-3)


def _wavy(amplitude, **extra):
    over = ["gravity.g=0", "substrate.shape=sinusoid", f"substrate.amplitude={amplitude}",
            "substrate.periods=2", "initial.plate=conformed"]
    return BASE.with_overrides(over + [f"{k}={v}" for k, v in extra.items()])


def _first_el_above_ea(scene):
    """Closed form: the first x where El = D a² k⁴ sin²(kx − π)/2 reaches Ea (II.18)."""
    a, D, Ea = scene.substrate.amplitude, scene.plate.D, scene.adhesion.Ea
    k = scene.substrate.periods * np.pi / scene.plate.R
    return float(np.arcsin(np.sqrt(2.0 * Ea / (D * a**2 * k**4))) / k)


@pytest.mark.parametrize("amplitude", [35e-6, 45e-6])
def test_waviness_whose_el_exceeds_ea_stops_the_front_before_the_energy_bound(amplitude):
    """El_max = D a² k⁴/2 is 1.33 Ea (35 µm) and 2.2 Ea (45 µm): the front stops, and the
    run says where. The energy argument (IV.4.4) is an upper bound: the front cannot bond
    where El > Ea, so it stops before the first such x. Measured: 0.61 x* and 0.68 x*
    (El there ≈ Ea/2: the conformed plate springs back and rests on the next hump on an
    air cushion, which holds it off the valley)."""
    from bondlab.design.screen import screen
    from bondlab.design.substrate import substrate_of

    scene = _wavy(amplitude)
    x_star = _first_el_above_ea(scene)
    assert screen(scene, substrate_of(scene)).verdict.stop_x == pytest.approx(x_star, rel=1e-6)
    stops = []
    for cells in (1.5, 3.0):
        r = simulate_1d(scene, Resolution.for_scene(scene, cells), error_estimate=False)
        assert r.status == "stopped" and r.velocity_m_s is None
        assert r.stopped_at_m == pytest.approx(r.front["x_front_m"].iloc[-1], abs=1e-12)
        assert r.front["t_s"].iloc[-1] < scene.run.t_end  # stopped early, no divergence
        stops.append(r.stopped_at_m)
    assert stops[1] == pytest.approx(stops[0], rel=0.01)  # converged in resolution
    assert 0.5 * x_star < stops[1] < x_star


def test_waviness_below_ea_does_not_stop_the_front():
    scene = _wavy(25e-6)  # El_max = 0.68 Ea: the energy argument never stops it
    el_max = scene.plate.D * (25e-6) ** 2 * (2 * np.pi / scene.plate.R) ** 4 / 2
    assert el_max < scene.adhesion.Ea
    r = simulate_1d(scene, Resolution.for_scene(scene, 1.5), error_estimate=False)
    assert r.status != "stopped"
    assert r.front["x_front_m"].iloc[-1] > 0.025  # past the valley (El = El_max at R/4)
