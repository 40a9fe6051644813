"""The two-plate run's predicted cost (bondlab.sim.cost.predicted_pair_run_cost_s) and
its place in the dynamic tier's model choice."""

from __future__ import annotations

import pytest

from bondlab.design.dynamic import DYNAMIC_BUDGET_S, choose_dynamic
from bondlab.laws import velocity_infinite
from bondlab.params import load_scene
from bondlab.sim.cost import (
    COST_CONSTANTS,
    PAIR_1D_CONSTANTS,
    STEPS_START,
    predicted_pair_run_cost_s,
    predicted_time_run_cost_s,
)
from bondlab.sim.driver import Resolution, _initial_front
from bondlab.sim.grid import adhesive_zone_length

PAIR = ["substrate.deformable=true", "substrate.support=clamped"]


def _pair(name, t_end, *more):
    return load_scene(name).with_overrides([f"run.t_end={t_end}", *PAIR, *more])


def test_1d_pair_cost_is_the_step_count_times_the_pair_step():
    """Equal wafers: D_pair = D/2, so v = v∞(D/2) = 2^(1/4) v∞(D) (IV.2); the distance
    v t_end over h_fine, plus the start, times 0.96 s per 10⁴ nodes of both plates."""
    sc = _pair("thesis_beam_1d", 2.0)
    res = Resolution.for_scene(sc, 1.5)
    p, a = sc.plate, sc.adhesion
    v = float(velocity_infinite(a.Ea, a.z0, sc.fluid.eta, p.D / 2))
    assert v == pytest.approx(2**0.25 * float(velocity_infinite(a.Ea, a.z0, sc.fluid.eta,
                                                                  p.D)), rel=1e-12)
    x0 = _initial_front(sc, res.h_fine)
    distance = min(v * 2.0, p.length - x0 - max(5 * adhesive_zone_length(p.D, a.beta, a.Ea),
                                                1e-3))
    steps = distance / res.h_fine + STEPS_START
    got = predicted_pair_run_cost_s(sc, "1d", res, error_estimate=False)
    per_step = got / steps
    nodes = (per_step - PAIR_1D_CONSTANTS[0]) / PAIR_1D_CONSTANTS[1] * 1e4
    assert 2 * 150 < nodes < 2 * 400  # both plates' nodes of the 1D grid (297 a plate)


def test_pair_cost_exceeds_the_rigid_cost_and_adds_the_companion():
    for name, model in (("thesis_beam_1d", "1d"), ("thesis_beam", "2d")):
        sc = _pair(name, 0.3)
        res = Resolution.for_scene(sc, 1.5)
        one = predicted_pair_run_cost_s(sc, model, res, error_estimate=False)
        both = predicted_pair_run_cost_s(sc, model, res)
        assert both > one > predicted_time_run_cost_s(sc, model, res, error_estimate=False)
        assert both - one == pytest.approx(predicted_pair_run_cost_s(
            sc, model, res.coarser(), error_estimate=False), rel=1e-12)
    with pytest.raises(ValueError):
        predicted_pair_run_cost_s(sc, "wave")
    assert set(COST_CONSTANTS) == {"1d", "2d"}


def test_auto_budgets_the_two_plate_run():
    """Flat 20 cm beam, 2 s: the rigid 2D run is predicted within the budget, the
    two-plate one (both plates, the coupled LU) over it: auto takes 1d and says why."""
    sc = _pair("thesis_beam", 2.0)
    assert predicted_time_run_cost_s(sc, "2d") < DYNAMIC_BUDGET_S
    assert predicted_pair_run_cost_s(sc, "2d") > DYNAMIC_BUDGET_S
    name, why = choose_dynamic(sc, t_end=2.0)
    assert name == "1d" and "(two plates)" in why and "budget" in why
    assert choose_dynamic(sc, t_end=0.05)[0] == "2d"  # short enough for two plates


@pytest.mark.slow  # one 2D two-plate run of 0.05 s, ~6 s CPU
def test_the_2d_tier_runs_two_plates_on_a_deformable_bottom():
    """The 2D tier builds BondingPair2D: both plates' unknowns, 2 · nx · ny nodes."""
    from bondlab.design.dynamic import run_dynamic
    from bondlab.sim.driver import fine_zone_policy

    sc = load_scene("thesis_beam").with_overrides(PAIR)
    dyn = run_dynamic(sc, model="2d", cells_per_zone=1.5, t_end=0.05)
    res = Resolution.for_scene(sc, 1.5)
    run = sc.with_overrides(["run.t_end=0.05"])
    nx = fine_zone_policy(run, res.h_fine, 0.05).initial(_initial_front(run, res.h_fine)).n
    d = dyn.diagnostics
    assert dyn.model == "2d" and d["regrids"] == 0
    assert d["nodes"] == 2 * nx * d["ny"]  # a rigid bottom: nx · ny
    assert dyn.x_final > float(dyn.front["x_front_m"].iloc[0])
