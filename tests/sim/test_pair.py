"""The two-plate model (a deformable bottom wafer, BondingPair1D): the symmetric pair, the
bottom wafer's statics against beam closed forms, a spacer run, the scene keys."""

import numpy as np
import pytest

from bondlab.errors import InputError
from bondlab.params import load_scene
from bondlab.sim.driver import Resolution, run_wave
from bondlab.sim.grid import front_zone_grid
from bondlab.sim.pair import BondingPair1D
from bondlab.sim.run import simulate_1d
from bondlab.sim.trackers import Tracker

BASE = load_scene("thesis_beam_1d")


class _Last(Tracker):
    def handle(self, state):
        self.y, self.problem = state.y.copy(), state.problem


def test_symmetric_pair_is_a_mirror_image_and_a_single_plate_of_half_the_rigidity():
    """Two identical free wafers, no gravity: u_top + u_bottom = z0 (the mid-plane stays
    put), so g = 2 u_top − z0 obeys the one-plate model with D/2 (eq. II.7): its front
    is that of a plate of thickness tw · 2^(−1/3) on a rigid wafer (measured 2e-4)."""
    pair = BASE.with_overrides(["substrate.deformable=true", "substrate.support=free",
                                "gravity.g=0"])
    res = Resolution.for_scene(pair, 1.5)
    last = _Last()
    rp = run_wave(pair, res, t_end=0.6, extra_trackers=(last,))
    g, _, _, ub, _ = last.problem.split(last.y)
    u_top = g + ub
    assert np.max(np.abs(u_top + ub - pair.adhesion.z0)) < 1e-6 * np.max(g)
    single = BASE.with_overrides(["gravity.g=0",
                                  f"plate.thickness={BASE.plate.thickness * 2 ** (-1 / 3)}"])
    rs = run_wave(single, res, t_end=0.6)
    x_pair, x_single = rp.front["x_front_m"].iloc[-1], rs.front["x_front_m"].iloc[-1]
    assert x_pair > 0.01
    assert x_pair == pytest.approx(x_single, rel=2e-3)


def _bottom(overrides, n=801):
    s = BASE.with_overrides(["substrate.deformable=true", *overrides])
    x = np.linspace(0.0, s.plate.length, n)
    from bondlab.sim.grid import Grid1D

    p = BondingPair1D(s, Grid1D(x, x[1], s.plate.length))
    return s, p, p.initial_state().reshape(2, -1, 3)[1, :, 0]


def test_clamped_bottom_wafer_sags_under_its_weight_as_the_closed_form():
    """Clamped–clamped beam under its weight q: w(x) = q x² (L − x)² / (24 D_b)."""
    s, p, ub = _bottom(["substrate.support=clamped", "substrate.thickness=500e-6"])
    q = s.plate.rho * s.gravity.g * 500e-6
    x, L = p.grid.x, s.plate.length
    exact = -q * x**2 * (L - x) ** 2 / (24 * p.D_b)
    np.testing.assert_allclose(ub, exact, atol=1e-4 * np.max(np.abs(exact)))


def test_spacer_lifts_the_clamped_bottom_wafer_as_the_closed_form():
    """Clamped at both ends, held at H at a (no weight): the clamped–clamped beam under
    a point load P at a, P = 3 D L³ H / (a³ b³); left of a, w = P b² x² (3aL − x(3a + b))
    / (6 D L³)."""
    H, a = 200e-6, 0.085
    s, p, ub = _bottom(["substrate.support=spacer", f"substrate.spacer_height={H}",
                        f"substrate.spacer_x={a}", "gravity.g=0"], n=801)
    x, L = p.grid.x, s.plate.length
    a = x[p.k_spacer]  # the node the spacer holds
    b = L - a
    P = 3 * p.D_b * L**3 * H / (a**3 * b**3)
    left = x <= a
    exact = P * b**2 * x[left] ** 2 * (3 * a * L - x[left] * (3 * a + b)) / (6 * p.D_b * L**3)
    assert ub[p.k_spacer] == pytest.approx(H, rel=1e-12)
    np.testing.assert_allclose(ub[left], exact, atol=1e-4 * H)


def test_bonding_over_a_spacer_held_bottom_wafer_is_stable_and_its_audit_closes():
    s = BASE.with_overrides(["substrate.deformable=true", "substrate.support=spacer",
                             "substrate.spacer_height=200e-6", "initial.plate=conformed",
                             "run.t_end=1.0"])
    r = simulate_1d(s, Resolution.for_scene(s, 1.5), error_estimate=False)
    # no negative gap (the stepper refuses such a step) and no stop; at 1 s the front is
    # still leaving its start (2 s: 11.15 mm/s at 1.5 cells, 10.90 at 3, steady)
    assert r.status in ("steady", "unsteady")
    assert r.front["x_front_m"].iloc[-1] > 0.008
    assert r.energy_audit["residual_rel"] < 0.01


def test_pair_grid_keeps_the_stepper_view_of_both_groups():
    p = BondingPair1D(BASE.with_overrides(["substrate.deformable=true"]),
                      front_zone_grid(0.2, 1e-3, 0.05))
    assert p.s.shape == (2 * p.nx,) and np.all(p.s[p.nx:] == -1.0)


@pytest.mark.parametrize("override, field", [
    ("substrate.support=glued", "substrate.support"),
    ('substrate.deformable="yes"', "substrate.deformable"),
    ("substrate.thickness=0", "substrate.thickness"),
    ("substrate.spacer_height=-1e-6", "substrate.spacer_height"),
])
def test_bad_deformable_keys_are_one_line_errors(override, field):
    with pytest.raises(InputError) as exc:
        BASE.with_overrides([override])
    assert exc.value.field == field


def test_models_without_the_two_plate_model_refuse_a_deformable_bottom():
    from bondlab.sim.blade import blade_equilibrium_1d
    from bondlab.sim.run2d import blade_equilibrium_2d

    beam = load_scene("thesis_blade", ["substrate.deformable=true"])
    with pytest.raises(InputError, match="substrate.deformable"):
        blade_equilibrium_2d(beam)
    blade = load_scene("thesis_blade", ["substrate.deformable=true", "plate.width=inf"])
    with pytest.raises(InputError, match="substrate.deformable"):
        blade_equilibrium_1d(blade)


def test_a_bowed_wafer_lying_on_the_chuck_sags_as_a_simply_supported_beam():
    """A dome (eq. II.17) on the flat chuck touches it at its two ends; its weight bends
    it as a beam on two supports, 5 q L⁴/(384 D_b) at the centre below the chord through
    its ends (measured 1e-6; the far end sinks 1.4 µm into the chuck under its reaction)."""
    s, p, ub = _bottom(["substrate.support=chuck", "substrate.shape=bow",
                        "substrate.bow=400e-6"])
    q = s.plate.rho * s.gravity.g * s.substrate.thickness
    L = s.plate.length
    sag = 0.5 * (ub[0] + ub[-1]) - ub[len(ub) // 2]
    assert sag == pytest.approx(5 * q * L**4 / (384 * p.D_b), rel=1e-4)
    z = p.s_nat + ub
    assert abs(z[0]) < 1e-12 and -2e-6 < z[-1] < 0.0  # pressed at the start, resting


def test_a_flat_wafer_lying_on_the_chuck_sinks_into_its_ramp_only():
    """Under its weight q alone it rests in the C¹ ramp: k d²/(2ε) = q, d = √(2εq/k)
    (beyond the start edge's boundary layer: it is pressed on the chuck there)."""
    from bondlab.sim.pair import CHUCK_SMOOTHING, CHUCK_STIFFNESS

    s, p, ub = _bottom(["substrate.support=chuck"])
    q = s.plate.rho * s.gravity.g * s.substrate.thickness
    d = np.sqrt(2 * CHUCK_SMOOTHING * q / CHUCK_STIFFNESS)
    x = p.grid.x
    np.testing.assert_allclose(-ub[(x > 0.07) & (x < 0.19)], d, rtol=5e-3)


def test_a_wafer_on_the_chuck_peels_off_it_near_the_front():
    """Held down by its weight only (16.6 Pa), the bottom wafer is lifted by the pair
    near the front and stays on the chuck far ahead: the front runs faster than on a
    rigid wafer, nearly as fast as on a free pair (12.20, 13.28, 13.46 mm after 0.6 s)."""
    pair = BASE.with_overrides(["substrate.deformable=true", "substrate.support=chuck"])
    res = Resolution.for_scene(pair, 1.5)
    last = _Last()
    x_chuck = run_wave(pair, res, t_end=0.6, extra_trackers=(last,)).front[
        "x_front_m"].iloc[-1]
    x_rigid = run_wave(BASE, res, t_end=0.6).front["x_front_m"].iloc[-1]
    free = BASE.with_overrides(["substrate.deformable=true", "substrate.support=free"])
    x_free = run_wave(free, res, t_end=0.6).front["x_front_m"].iloc[-1]
    assert x_rigid * 1.05 < x_chuck < x_free * 1.005
    g, _, _, ub, _ = last.problem.split(last.y)
    x, z = last.problem.grid.x, last.problem.s_nat + ub
    assert np.interp(x_chuck, x, z) > 0.3e-6  # lifted off at the front
    assert abs(np.interp(0.18, x, z)) < 5e-8  # on the chuck far ahead
    assert np.min(g) > 0.0


def test_the_audit_of_a_run_on_the_chuck_closes():
    """A 100 µm dome pressed flat onto the chuck by the top wafer's weight (through the
    air) while the front starts: residual 1.9e-3 at 3 cells (5.4e-2 at 1.5, where the
    coarse cells ahead do not resolve the 4.8 mm contact edge)."""
    s = BASE.with_overrides(["substrate.deformable=true", "substrate.support=chuck",
                             "substrate.shape=bow", "substrate.bow=100e-6", "run.t_end=0.6"])
    r = simulate_1d(s, Resolution.for_scene(s, 3.0), error_estimate=False)
    assert r.front["x_front_m"].iloc[-1] > 0.008
    assert r.energy_audit["residual_rel"] < 0.01


def test_a_weightless_wafer_cannot_lie_on_the_chuck():
    s = BASE.with_overrides(["substrate.deformable=true", "substrate.support=chuck",
                             "gravity.g=0"])
    with pytest.raises(InputError, match="gravity.g"):
        simulate_1d(s, Resolution.for_scene(s, 1.5), error_estimate=False)
