"""S17B3 (thesis V.5) simulated: why the dynamic tier cannot confirm the screen there.

The bench geometry (:data:`bondlab.design.spacer.BENCH`: spacer at 85 mm, the bottom beam
clamped at 85 ∓ 90 mm, flat beyond 175 mm). With the simulator's straight start the
front never starts (tests/design/test_agreement.py). Started on the substrate
(``[initial] plate = "conformed"``) the plate holds the hump's bending at t = 0: where it
is free it springs back and its far edge slaps down on the flat end, a bonded island the
leading-front tracker took for the wave reaching the far edge ("bonds fully" in 0.015 s);
and where it runs, its front does not pay the El that the screen charges. Both are
reported as such: never a confirmation.
"""

from __future__ import annotations

import dataclasses

import pytest

from bondlab.design.command import design_scene
from bondlab.design.record import STOP_AGREE_M
from bondlab.design.spacer import BENCH
from bondlab.errors import SolverError
from bondlab.params import load_scene


def _conformed(H: float, b: float):
    base = load_scene("S17B3_H200")
    geo = dataclasses.replace(BENCH, R=base.plate.R, bow=b)
    sc = dataclasses.replace(base, initial=dataclasses.replace(base.initial,
                                                               plate="conformed"))
    return sc, geo


@pytest.mark.slow  # one coarse 1D run, ~1 s CPU
def test_an_island_at_the_far_edge_is_not_bonding_fully():
    """H = b = 350 µm: the screen finds no start (El = 186 mJ/m² at the clamp > Ea); the
    run ends at once on the far edge bonded ahead of the wave: undecided, said why."""
    sc, geo = _conformed(350e-6, 350e-6)
    rec = design_scene(sc, geo, dynamic="1d", cells_per_zone=1.5)
    dyn = rec["dynamic"]
    assert rec["screen"]["bonds_fully"] is False and rec["screen"]["stop_x_m"] == 0.0
    assert dyn["status"] == "island" and dyn["bonds_fully"] is None
    assert dyn["time_to_bond_s"] is None and rec["time_to_bond_s"] is None
    assert rec["bonds_fully"] is False  # the screen's verdict stands, unconfirmed
    assert not rec["verdicts_agree"] and "island" in rec["disagreement"]
    assert "unconfirmed" in rec["disagreement"] and "'conformed'" in rec["disagreement"]


@pytest.mark.slow  # one coarse 1D run, ~3 s CPU
def test_a_conformed_start_stop_far_from_the_screens_is_a_disagreement():
    """H = 500 µm, b = H/3: the screen finds no start; the conformed plate, bent to the
    hump at t = 0, runs to ~80 mm and stops: both 'stop', 80 mm apart — reported."""
    sc, geo = _conformed(500e-6, 500e-6 / 3)
    rec = design_scene(sc, geo, dynamic="1d", cells_per_zone=1.5)
    assert rec["screen"]["stop_x_m"] == 0.0 and rec["dynamic"]["status"] == "stopped"
    assert rec["dynamic"]["stop_x_m"] > rec["screen"]["stop_x_m"] + 10 * STOP_AGREE_M
    assert not rec["verdicts_agree"] and "more than 5 mm apart" in rec["disagreement"]
    assert "not the screen's premise" in rec["disagreement"]


def test_a_numerical_failure_is_reported_never_a_verdict(monkeypatch):
    """A SolverError in the dynamic tier (e.g. a negative gap): the record says the run
    failed and keeps the screen's verdict, unconfirmed; no simulated result."""
    import bondlab.design.command as command

    def fail(*args, **kwargs):
        raise SolverError("negative gap at t = 0.5 s", {"t": 0.5})

    monkeypatch.setattr(command, "run_dynamic", fail)
    sc, geo = _conformed(500e-6, 500e-6)
    rec = design_scene(sc, geo, dynamic="1d", cells_per_zone=1.5)
    assert rec["dynamic"]["status"] == "failed" and rec["dynamic"]["bonds_fully"] is None
    assert rec["dynamic"]["failed_at_t_s"] == 0.5 and "negative gap" in rec["dynamic"]["error"]
    assert rec["model_used"] == "screen" and rec["bonds_fully"] is rec["screen"]["bonds_fully"]
    assert not rec["verdicts_agree"] and "failed numerically" in rec["disagreement"]
