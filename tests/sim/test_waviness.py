"""A large waviness (II.18, a = 60 µm, El_max = 3.9 Ea): the plate springs back off the
first valley and touches down on a crest far ahead. That used to crash with a negative gap:
the regrid moved the altitude u by linear interpolation, and the chord of u under the
crest cut through the well of the bonded node (gap 7e-10 m instead of z0 = 5e-8 m), below
which nothing holds the plate up. The state is now moved as the gap u − s."""

import numpy as np
import pytest

from bondlab.params import load_scene
from bondlab.sim.discrete import remap_state
from bondlab.sim.driver import Resolution, run_wave
from bondlab.sim.fronts import bonded_spans
from bondlab.sim.grid import Grid1D
from bondlab.sim.problem import BondingProblem1D
from bondlab.sim.run import simulate_1d
from bondlab.sim.trackers import Tracker

A_M = 60e-6


def _wavy(plate="conformed", g=0.0):
    return load_scene("thesis_beam_1d").with_overrides(
        [f"gravity.g={g}", "substrate.shape=sinusoid", f"substrate.amplitude={A_M}",
         "substrate.periods=2", f"initial.plate={plate}"])


def test_remap_moves_the_gap_so_a_bonded_crest_stays_in_the_well():
    """A plate bonded everywhere (g = z0) on the sinusoid, moved from a 2 mm grid onto a
    finer one: the gap stays z0 to rounding (a chord of u would sag by a k² h²/8 ≈ 1e-7 m
    at the crest, twice z0, out of the well)."""
    s = _wavy()
    L = s.plate.length
    coarse = np.linspace(0.0, L, 101)
    fine = np.linspace(0.0, L, 1001)
    old = BondingProblem1D(s, Grid1D(coarse, coarse[1], L))
    new = BondingProblem1D(s, Grid1D(fine, fine[1], L))
    y = np.zeros((old.n, 3))
    y[:, 0] = old.s + s.adhesion.z0
    moved = remap_state(y.ravel(), old, new).reshape(-1, 3)
    np.testing.assert_allclose(moved[:, 0] - new.s, s.adhesion.z0, rtol=0, atol=1e-18)
    chord = np.interp(fine, coarse, y[:, 0]) - new.s  # what the altitude's chord gives
    assert np.min(chord) < s.adhesion.z0 - 3 * s.adhesion.beta


def test_bonded_spans_bridge_cavities_and_find_islands():
    x = np.arange(11) / 10.0
    z0 = 1.0
    gap = np.array([1, 1, 5, 1, 1, 9, 9, 9, 1, 9, 9], float)
    adhesive = np.array([1, 1, 0, 1, 1, 1, 1, 1, 1, 1, 0])
    assert bonded_spans(x, gap, z0, 0.1, adhesive) == [(x[0], x[4]), (x[8], x[8])]
    assert bonded_spans(x, gap, z0, 0.1) == [(x[0], x[1]), (x[3], x[4]), (x[8], x[8])]


class _MinGap(Tracker):
    def initialize(self, state):
        self.min_gap = np.inf

    def handle(self, state):
        g = state.y.reshape(-1, 3)[:, 0] - state.problem.s
        self.min_gap = min(self.min_gap, float(g.min()))


@pytest.mark.parametrize("g", [0.0, 9.81])
def test_a_60um_waviness_stops_the_wave_before_x_star_with_an_island_and_no_crash(g):
    """El_max = D a² k⁴/2 = 3.9 Ea: the front from the start edge stops before the first x
    where El > Ea (x* = 8.46 mm, eq. II.18); measured 5.39 mm = 0.64 x* (as 35 and 45 µm
    do, 0.61–0.68 x*). The plate touches down on the second crest (x = 175 mm) and bonds
    there: an island, reported in ``islands_m``; the run is ``stopped``, the stop is the
    wave's x (not the island's), and no state with a gap ≤ 0 is ever accepted."""
    s = _wavy(g=g)
    a, D, Ea = A_M, s.plate.D, s.adhesion.Ea
    k = 2 * np.pi / s.plate.R
    x_star = float(np.arcsin(np.sqrt(2 * Ea / (D * a**2 * k**4))) / k)
    assert x_star == pytest.approx(8.4617e-3, rel=1e-4)
    r = simulate_1d(s, Resolution.for_scene(s, 1.5), error_estimate=False)
    assert r.status == "stopped" and r.velocity_m_s is None
    assert 0.5 * x_star < r.stopped_at_m < x_star
    islands = r.diagnostics["islands_m"]
    assert len(islands) == 1
    assert 0.165 < islands[0][0] <= islands[0][1] < 0.18  # on the crest at 175 mm
    assert r.front["x_front_m"].iloc[-1] == pytest.approx(islands[0][1], abs=1e-3)
    low = _MinGap()
    run_wave(s, Resolution.for_scene(s, 1.5), t_end=0.6, extra_trackers=(low,))
    assert 0.5 * s.adhesion.z0 < low.min_gap


def test_the_straight_start_on_a_60um_waviness_stops_at_the_start_edge():
    """The stress-free straight plate clears the crest at 75 mm: bending it into the first
    valley costs more than Ea everywhere, so the wave never leaves the start edge."""
    s = _wavy(plate="straight")
    r = simulate_1d(s, Resolution.for_scene(s, 1.5), error_estimate=False)
    assert r.status == "stopped"
    assert r.stopped_at_m < 1e-4


def test_the_contact_below_the_well_is_zero_above_it_c1_and_holds_any_load():
    """Below g_c = z0 − 3β the substrate pushes back (p = P0 (g_c − g)²/(g g_c)): zero
    at and above g_c (a run that stays above is unchanged), its derivative and potential
    consistent (central differences, 1e-6), and unbounded as g → 0."""
    p = BondingProblem1D(_wavy(), Grid1D(np.linspace(0, 0.2, 3), 0.1, 0.2))
    z0, beta = p.z0, p.beta
    gc = z0 - 3 * beta
    p.adhesive = np.ones(1)
    above = np.array([gc, z0, 2 * z0])
    for f in p._contact(above):
        assert np.all(f == 0.0)
    g = np.linspace(0.05 * gc, 0.95 * gc, 7)
    h = 1e-6 * gc
    pr, dp, _ = p._contact(g)
    p_hi, _, phi_hi = p._contact(g + h)
    p_lo, _, phi_lo = p._contact(g - h)
    np.testing.assert_allclose(dp, (p_hi - p_lo) / (2 * h), rtol=1e-6)
    np.testing.assert_allclose(-pr, (phi_hi - phi_lo) / (2 * h), rtol=1e-6)
    assert np.all(pr > 0) and np.all(np.diff(pr) < 0)
    matt, _ = p.attraction(np.array([1e-3 * gc]))
    assert matt[0] > 100 * 2 * p.Ea / beta  # 100× the well's scale near contact
