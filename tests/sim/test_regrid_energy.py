"""A regrid must not put bending energy into the plate. The linear remap left a kink at
every old node; moved onto a finer grid its curvature sits on one new cell, and the
discrete bending energy of a smooth plate grows by about H/h there. In the 2D waviness
run (2 cm beam, a = 60 µm, conformed start, 1.5 cells) the regrids put 7.3e-6 J into the
plate, which the audit found as its residual (2.5 % of its largest term, the
dissipation; residual_rel 12.6, the adhesion work netting to −5.8e-7 J). The controller
now moves the gap as a cubic spline (:func:`bondlab.sim.discrete.remap_state`,
``along="cubic"``): the same run's residual is −1.5e-7 J (5.4e-4 of the largest term),
its path and end state unchanged (the same island, 70.41–70.99 mm)."""

import numpy as np
import pytest

from bondlab.params import load_scene
from bondlab.sim.discrete import remap_state
from bondlab.sim.energy import plate_energy
from bondlab.sim.grid import Grid1D
from bondlab.sim.problem import BondingProblem1D
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.run2d import cross_nodes

A_M, K = 20e-6, 2 * np.pi / 0.1  # a gap wave of two periods on the 0.2 m beam


def _gap_wave(problem):
    """u = s + z0 + A (1 − cos kx) (the gap itself curved, as a plate springing back)."""
    x = np.tile(problem.grid.x, problem.ny)
    y = np.zeros((problem.n, 3))
    y[:, 0] = problem.s + problem.z0 + A_M * (1.0 - np.cos(K * x))
    return y.ravel()


@pytest.mark.parametrize("shape", ["flat", "sinusoid"])
def test_a_cubic_remap_keeps_the_bending_energy_and_a_linear_one_does_not(shape):
    """From 2 mm cells onto 0.2 mm cells, 1D: the bending energy of the moved plate is the
    fine grid's own energy of the same plate to 1e-3 with the cubic spline (and that is
    the closed form D/2 ∫ u_xx² on a flat substrate, to the end half cells' 2 %); the
    linear remap inflates it by more than half (the kinks' H/h = 10)."""
    s = load_scene("thesis_beam_1d").with_overrides(
        [f"substrate.shape={shape}", "substrate.amplitude=60e-6", "substrate.periods=2"])
    L = s.plate.length
    coarse, fine = np.linspace(0.0, L, 101), np.linspace(0.0, L, 1001)
    old = BondingProblem1D(s, Grid1D(coarse, coarse[1], L))
    new = BondingProblem1D(s, Grid1D(fine, fine[1], L))
    exact = plate_energy(new, _gap_wave(new))[0]
    if shape == "flat":  # ∫ D/2 (A k² cos kx)² over two whole periods
        assert exact == pytest.approx(0.5 * s.plate.D * (A_M * K**2) ** 2 * L / 2, rel=3e-3)
    y = _gap_wave(old)
    cubic = plate_energy(new, remap_state(y, old, new, along="cubic"))[0]
    linear = plate_energy(new, remap_state(y, old, new))[0]
    assert cubic == pytest.approx(exact, rel=1e-3)
    assert linear - exact > 0.5 * exact  # measured +3.3 (flat), +0.88 (on the sinusoid)
    gap = remap_state(y, old, new, along="cubic").reshape(-1, 3)[:, 0] - new.s
    assert np.min(gap) >= s.adhesion.z0 - 1e-15  # no undershoot below the old gaps


def test_the_cubic_remap_keeps_the_2d_bending_energy():
    """The same on the 2D beam (free long edges, half beam): the moved plate's quadratic
    form energy (energy.elastic_form) is the fine grid's own to 2e-3, the linear remap's
    is off by more than 3×."""
    s = load_scene("thesis_beam")
    L = s.plate.length
    y_nodes, sym = cross_nodes(s, 1e-3)
    coarse, fine = np.linspace(0.0, L, 101), np.linspace(0.0, L, 801)
    old = BondingProblem2D(s, Grid1D(coarse, coarse[1], L), y_nodes, sym)
    new = BondingProblem2D(s, Grid1D(fine, fine[1], L), y_nodes, sym)
    direct = plate_energy(new, _gap_wave(new))[0]
    y = _gap_wave(old)
    cubic = plate_energy(new, remap_state(y, old, new, along="cubic"))[0]
    linear = plate_energy(new, remap_state(y, old, new))[0]
    assert cubic == pytest.approx(direct, rel=2e-3)
    assert linear > 3.0 * direct


def test_remap_refuses_an_unknown_interpolation():
    s = load_scene("thesis_beam_1d")
    x = np.linspace(0.0, s.plate.length, 11)
    p = BondingProblem1D(s, Grid1D(x, x[1], s.plate.length))
    with pytest.raises(ValueError, match="linear"):
        remap_state(np.zeros(3 * p.n), p, p, along="quadratic")
