"""The 60 µm waviness (II.18, El_max = 3.9 Ea) in 2D, conformed start, no gravity: the
front bonds a few mm from the start edge, then peels back, both on the centre line and
on the free edge. That is the plate, not the numerics: through the peel-back the energy
audit closes (to 1e-3 of its largest term), the well loses energy (the adhesion work over
that span is negative, Ea times the area that unbonds) and the plate's bending energy
pays for it and for the air's dissipation. (The audit of the 2 cm beam's run did not
close, residual_rel 12: the regrids' linear remap had put 7.3e-6 J into the plate, and the
adhesion work over the run nets to almost zero, so |residual| / A is not the measure
there; see ``residual_rel_largest`` and tests/sim/test_regrid_energy.py.)

A 1 cm beam (8 s CPU on the 2-core VM): the 2 cm one peels back the same way (centre
front 6.50 mm at 0.20 s, 0.013 mm at 0.60 s; an island bonds at 70.4–71.0 mm; audit
residual 5.4e-4 of the largest term with the cubic remap, residual_rel 0.26) but takes
100 s CPU."""

import numpy as np
import pytest

from bondlab.params import load_scene
from bondlab.sim.driver import Resolution, run_wave
from bondlab.sim.energy import EnergyTracker
from bondlab.sim.grid import dual_cell_widths
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.run2d import cross_nodes
from bondlab.sim.trackers import LinesTracker

T_PEAK = 0.11  # s: the centre front's furthest (measured 5.45 mm at 0.107 s)


@pytest.fixture(scope="module")
def wavy_2d():
    s = load_scene("thesis_beam").with_overrides(
        ["gravity.g=0", "substrate.shape=sinusoid", "substrate.amplitude=60e-6",
         "substrate.periods=2", "initial.plate=conformed", "plate.width=0.01"])
    res = Resolution.for_scene(s, 1.5)
    y, sym = cross_nodes(s, res.h_fine)
    whole, peel, lines = EnergyTracker(), EnergyTracker(t_from=T_PEAK), LinesTracker()
    run = run_wave(s, res, t_end=0.7, make_problem=lambda g: BondingProblem2D(s, g, y, sym),
                   extra_trackers=(whole, peel, lines))
    width = dual_cell_widths(y) * (2.0 if sym else 1.0)  # each row's share of the beam
    return s, run, whole.audit, peel.audit, lines, width


def test_the_2d_waviness_run_stops_and_its_audit_closes(wavy_2d):
    _, run, whole, _, _, _ = wavy_2d
    assert run.reason == "stopped"
    assert whole.residual_rel_largest < 2e-3  # measured 1.07e-3
    # |residual| / A is no measure here: A nets to 2.5e-3 of the dissipation (measured
    # residual_rel 0.43), the plate's bending energy is what the air dissipates
    assert abs(whole.adhesion_work) < 5e-3 * whole.viscous_dissipation  # measured 2.5e-3
    assert whole.residual_rel > 0.1
    assert -whole.bending_energy == pytest.approx(whole.viscous_dissipation, rel=6e-3)
    # measured +3.6e-3: the net unbonding (2.5e-3) and the residual (1.1e-3)
    assert -whole.bending_energy == pytest.approx(
        whole.viscous_dissipation - whole.adhesion_work, rel=2e-3)  # measured 1.1e-3


def test_the_peel_back_is_paid_by_the_plate_and_costs_ea_per_unbonded_area(wavy_2d):
    """From the centre front's furthest (5.4 mm) to the stop (0.8 mm): the well loses Ea
    times the area that unbonds (rows' fronts × their widths, 10 %), the bending energy
    released covers it and the dissipation, and the span's balance closes."""
    s, _, _, peel, lines, width = wavy_2d
    t = np.asarray(lines.t)
    fronts = np.array(lines.rows)
    centre = fronts[:, 0]
    assert centre.max() > 5e-3 and centre[-1] < 1.5e-3  # it peels back (measured 0.76 mm)
    # the half beam's rows, centre line (y = w/2) to free edge (y = w)
    assert lines.ys[-1][[0, -1]] == pytest.approx([0.5 * s.plate.width, s.plate.width])
    edge = fronts[:, -1]  # so does the free edge: measured 11.9 mm at 0.026 s, 1.60 mm
    assert edge.max() > 1e-2 and edge[-1] < 2.5e-3
    k0 = int(np.searchsorted(t, peel.t_start_s))
    unbonded = float(np.sum((fronts[k0] - fronts[-1]) * width))
    assert unbonded > 0
    assert peel.adhesion_work < 0
    assert -peel.adhesion_work == pytest.approx(s.adhesion.Ea * unbonded, rel=0.1)
    assert -peel.bending_energy > -peel.adhesion_work + peel.viscous_dissipation * 0.99
    assert peel.residual_rel_largest < 5e-3
