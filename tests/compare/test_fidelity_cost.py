"""The fidelity table's cost of a time run comes from the scene (bondlab.sim.cost).

These tests never time anything: they check that the cost model's inputs follow the
scene (t_end, cells, width, pattern) and that the table reports the model's figure."""

import pytest

from bondlab.compare.fidelity import choose_model
from bondlab.params import load_scene
from bondlab.sim.cost import predicted_time_run_cost_s, time_run_cost
from bondlab.sim.driver import Resolution

BEAM_1D = load_scene("thesis_beam_1d")


def test_cost_grows_with_t_end_until_the_front_reaches_the_far_edge():
    short, long_ = (time_run_cost(BEAM_1D.with_overrides([f"run.t_end={t}"]), "1d")
                    for t in (1.0, 4.0))
    assert long_.distance_m == pytest.approx(4 * short.distance_m, rel=1e-9)
    assert long_.steps > 3 * short.steps and long_.cpu_s > 3 * short.cpu_s
    # at 11.4 mm/s the 0.2 m beam is crossed in under 20 s: later ends cost nothing more
    a, b = (time_run_cost(BEAM_1D.with_overrides([f"run.t_end={t}"]), "1d")
            for t in (40.0, 400.0))
    assert a.distance_m == b.distance_m < 0.2 and a.cpu_s == b.cpu_s


def test_cost_grows_with_the_cells_and_the_companion_adds_less_than_the_run():
    res3, res6 = (Resolution.for_scene(BEAM_1D, c) for c in (3.0, 6.0))
    c3, c6 = time_run_cost(BEAM_1D, "1d", res3), time_run_cost(BEAM_1D, "1d", res6)
    assert c6.nodes > c3.nodes and c6.steps > 1.8 * c3.steps and c6.cpu_s > 2 * c3.cpu_s
    total = predicted_time_run_cost_s(BEAM_1D, "1d", res3)
    assert c3.cpu_s < total < 2 * c3.cpu_s  # half the steps, fewer nodes
    assert predicted_time_run_cost_s(BEAM_1D, "1d", res3, error_estimate=False) == c3.cpu_s


def test_2d_cost_counts_the_width_and_the_pattern():
    beam = load_scene("thesis_beam")
    flat2, flat1 = time_run_cost(beam, "2d"), time_run_cost(beam, "1d")
    assert flat2.nodes > 10 * flat1.nodes and flat2.cpu_s > 20 * flat1.cpu_s
    wide = time_run_cost(beam.with_overrides(["plate.width=0.06"]), "2d")
    assert wide.nodes > flat2.nodes
    # the triangle: fine y bands at its sides, more nodes than the flat beam
    tri = load_scene("triangle_S13B6")
    t = time_run_cost(tri, "2d")
    plain = time_run_cost(tri.with_overrides([]).__class__.from_dict(
        {**tri.to_dict(), "cavity": []}), "2d")
    assert t.nodes > 1.3 * plain.nodes and t.cpu_s > plain.cpu_s
    assert t.v_scale_m_s == plain.v_scale_m_s  # the speed is the flat beam's closed form


def test_the_table_reports_the_scene_cost_of_time_runs():
    trench = load_scene("trench_S17B1_4cm")
    c = choose_model(trench)
    assert (c.model, c.features["cavities"]) == ("1d", "trench")  # a 1D pattern
    assert c.predicted_cost_s == predicted_time_run_cost_s(trench, "1d")
    tri = load_scene("triangle_S13B6")
    c = choose_model(tri)
    assert c.model == "2d" and c.predicted_cost_s == predicted_time_run_cost_s(tri, "2d")
    longer = choose_model(tri.with_overrides(["run.t_end=2.0"]))
    assert longer.predicted_cost_s < c.predicted_cost_s
