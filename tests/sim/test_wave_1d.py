"""The 1D bonding-wave simulator against the thesis's laws, and its hard cases.

Reference values (docs/physics.md §4-5): Rieutord v1D = 8.09 mm/s, the thesis's infinite-width
simulation v_inf = sqrt(2) v1D = 11.45 mm/s. Our converged value (BENCHMARKS.md) is
11.33 mm/s, 1 % below the (not mesh-converged) COMSOL figure.
"""

import numpy as np
import pytest

from bondlab.errors import SolverError
from bondlab.laws import velocity_infinite
from bondlab.params import Scene, load_scene
from bondlab.sim.run import Resolution, simulate_1d

BASE = load_scene("thesis_beam_1d")
V_INF = float(velocity_infinite(0.04, 50e-9, 1.85e-5, BASE.plate.D))


def _run(overrides=(), t_end=3.0, cells_per_zone=3.0, **kw):
    scene = BASE.with_overrides([*overrides, f"run.t_end={t_end}"])
    return simulate_1d(scene, Resolution.for_scene(scene, cells_per_zone),
                       error_estimate=kw.pop("error_estimate", False), **kw)


@pytest.fixture(scope="module")
def base_run():
    return simulate_1d(BASE)  # 5 s, default resolution, with the Richardson companion


def test_base_case_next_to_thesis_and_reports_its_error(base_run):
    r = base_run
    assert r.status == "steady"
    assert r.velocity_m_s == pytest.approx(V_INF, rel=0.015)
    # its own error estimate is below 1 % and brackets the converged value 11.33 mm/s
    assert 0 < r.error_estimate_rel < 0.01
    assert r.velocity_extrapolated_m_s == pytest.approx(11.33e-3, rel=0.003)
    assert abs(r.velocity_m_s - 11.33e-3) / 11.33e-3 < 2 * r.error_estimate_rel
    d = r.to_dict()
    assert d["diagnostics"]["steps"] > 0 and d["wall_s"] > 0
    assert np.all(np.isfinite(r.front["x_front_m"]))
    assert np.all(np.diff(r.front["x_front_m"].to_numpy()[10:]) > -1e-6)  # no recession


@pytest.mark.parametrize(
    ("key", "values", "exponent"),
    [
        ("adhesion.Ea", (0.03, 0.04, 0.06), 1.25),
        ("adhesion.z0", (25e-9, 50e-9, 100e-9), 0.5),
        ("plate.E", (80e9, 160e9, 320e9), -0.25),  # D is linear in E
        ("fluid.eta", (0.925e-5, 1.85e-5, 3.7e-5), -1.0),
    ],
)
def test_scaling_exponents_of_the_rieutord_law(key, values, exponent):
    # Each run covers the same distance (t_end scaled by the law) so that the outer
    # geometry, which the velocity depends on weakly, is the same at the fit.
    v = []
    for val in values:
        scene = BASE.with_overrides([f"{key}={val}"])
        a, p = scene.adhesion, scene.plate
        v_law = float(velocity_infinite(a.Ea, a.z0, scene.fluid.eta, p.D))
        v.append(_run([f"{key}={val}"], t_end=3.0 * V_INF / v_law).velocity_m_s)
    slope = np.polyfit(np.log(values), np.log(v), 1)[0]
    assert slope == pytest.approx(exponent, abs=0.05)


def test_well_width_independence():
    v = [_run([f"adhesion.beta={b}"]).velocity_m_s for b in (5e-9, 10e-9, 20e-9)]
    assert max(v) / min(v) - 1 < 0.03


def test_initiation_independence_parabolic():
    # tb = 100-300 um agree within 1 %; tb = 50 um is 1 % faster (a smaller initial air
    # volume ahead of the front: an outer-geometry effect, see the issue note).
    v = {tb: _run([f"blade.thickness={tb}"], t_end=5.0).velocity_m_s
         for tb in (50e-6, 100e-6, 300e-6)}
    assert abs(v[100e-6] / v[300e-6] - 1) < 0.01
    assert abs(v[50e-6] / v[300e-6] - 1) < 0.015


def test_initiation_independence_cubic():
    # II.9 starts the front 2R - L from the start edge: it runs in the last 60 mm of the
    # beam, towards the free edge, and is 1.5-2.5 % faster than the parabolic start.
    par = _run(["blade.thickness=300e-6"], t_end=5.0).velocity_m_s
    cub = _run(["blade.thickness=300e-6", "initial.profile=\"cubic\""], t_end=5.0)
    assert cub.front["x_front_m"].iloc[0] > 0.1
    assert cub.velocity_m_s == pytest.approx(par, rel=0.03)


# -- hard cases ------------------------------------------------------------------------

def test_hard_small_cutoff_z0_5nm():
    r = _run(["adhesion.z0=5e-9"])
    assert r.status == "steady"
    assert r.velocity_m_s == pytest.approx(11.45e-3 * np.sqrt(0.1), rel=0.12)


def test_hard_narrow_well_beta_2nm():
    r = _run(["adhesion.beta=2e-9"])
    assert r.status == "steady"
    assert r.velocity_m_s == pytest.approx(_run().velocity_m_s, rel=0.03)


def test_hard_strong_adhesion_Ea_0p2():
    r = _run(["adhesion.Ea=0.2"], t_end=0.8, cells_per_zone=2.0)
    assert r.status == "steady"
    assert r.velocity_m_s == pytest.approx(5**1.25 * 11.45e-3, rel=0.06)


def test_front_reaching_the_free_edge():
    # the cubic start (II.9) with a 50 um blade puts the front 35 mm from the far edge
    r = _run(["blade.thickness=50e-6", "initial.profile=\"cubic\""], t_end=3.0)
    assert r.status == "reached_end"
    assert r.front["x_front_m"].iloc[-1] > 0.195
    assert r.front["t_s"].iloc[-1] < 2.95  # stopped by the tracker, not by t_end
    assert r.velocity_m_s == pytest.approx(V_INF, rel=0.04)


def test_hard_thick_blade_1mm():
    r = _run(["blade.thickness=1e-3"])
    assert r.status == "steady"
    assert r.velocity_m_s == pytest.approx(V_INF, rel=0.03)


def test_hard_watertight_start_edge():
    r = _run(["edges.start_fluid=\"watertight\""])
    assert r.velocity_m_s == pytest.approx(_run().velocity_m_s, rel=0.01)


def test_hard_bow_400um_is_slower_without_gravity():
    # Ea - El = 22.3 mJ/m2 (IV.16). The bow slows the front (8.35 mm/s against 11.71 flat,
    # gravity off) but by less than Ea - El predicts (5.95 mm/s): the plate ahead of the
    # front is not straight, so the curvature jump at the front is smaller than 2b/R^2.
    flat = _run(["gravity.g=0"]).velocity_m_s
    bow = _run(["gravity.g=0", "substrate.shape=\"bow\"", "substrate.bow=400e-6"])
    flat_eff = _run(["gravity.g=0", "adhesion.Ea=0.02225"]).velocity_m_s
    assert bow.status == "steady"
    assert flat_eff < bow.velocity_m_s < 0.8 * flat


def test_hard_bow_beyond_adhesion_stops():
    r = _run(["substrate.shape=\"bow\"", "substrate.bow=900e-6"])  # El = 90 mJ/m2 > Ea
    assert r.status == "stopped"
    assert r.velocity_m_s is None and r.stopped_at_m < 0.01
    assert r.to_dict()["stopped_at_m"] == r.stopped_at_m


def test_forced_solver_failure_is_typed_with_diagnostics():
    with pytest.raises(SolverError) as info:
        _run(solver_options={"max_newton": 1, "dt_min": 1e-6})
    diag = info.value.diagnostics
    assert {"t_s", "dt_s", "steps", "newton_iterations"} <= set(diag)
    assert np.isfinite(diag["t_s"])


def test_trenches_stall_the_front_longer_when_wider():
    # 2R = 4 cm, trenches across the beam (full width: the 1D model holds them), 10 um deep.
    # A 30 um initial opening: with 150 um the short beam cannot bond at all (II.12 > 2R).
    d = BASE.to_dict()
    d["plate"]["length"] = 0.04
    d["blade"] = {"thickness": 30e-6}
    d["run"]["t_end"] = 4.0
    trenches = ((0.008, 100e-6), (0.016, 300e-6), (0.024, 500e-6))
    d["cavity"] = [{"kind": "rect", "x0": x0, "x1": x0 + w, "y0": -np.inf, "y1": np.inf,
                    "depth": 10e-6} for x0, w in trenches]
    scene = Scene.from_dict(d, name="trenches")
    r = simulate_1d(scene, Resolution.for_scene(scene), error_estimate=False)
    assert r.status == "reached_end"  # it goes on after every trench
    t, x = r.front["t_s"].to_numpy(), r.front["x_front_m"].to_numpy()
    v = r.velocity_m_s
    excess = []
    for x0, w in trenches:
        sel = (x > x0 - 0.5e-3) & (x < x0 + w + 0.5e-3)
        excess.append(t[sel].max() - t[sel].min() - (1e-3 + w) / v)
    assert excess[0] < 0.05  # 100 um: bridged without a stall
    assert 0.05 < excess[1] < excess[2]  # 300 um and 500 um: the stall grows with width


def test_1d_refuses_stripes_it_cannot_represent():
    from bondlab.errors import InputError

    for cav in ({"kind": "mask", "file": "tournament_B1", "depth": 1e-5},
                {"kind": "rect", "x0": 0.01, "x1": 0.02, "y0": 0.0, "y1": 0.005}):
        scene = Scene.from_dict({"plate": {"width": np.inf}, "cavity": [cav]})
        with pytest.raises(InputError, match=r"cavity\[0\]"):
            simulate_1d(scene)


# -- the travelling wave (moving frame) on the 1D hard cases ---------------------------------

#: The 1D time stepper at 1.5 cells per adhesive zone, default time tolerance: the local
#: velocity of the front as it passes 50 mm (± 3 mm), in mm/s (measured for issue 15; the
#: wave is pinned there at the same cells). The wave does not see the blade or the start
#: edge's fluid condition (its window starts bonded, watertight): those are the base wave.
TIME_STEPPED_1D_AT_50MM = {
    "": 11.607,
    "adhesion.z0=5e-9": 4.0362,
    "adhesion.beta=2e-9": 11.4223,
    "adhesion.beta=5e-9": 11.5186,
    "adhesion.Ea=0.2": 87.2074,
    "blade.thickness=1e-3": 11.6324,
    'edges.start_fluid="watertight"': 11.6022,
}


@pytest.mark.parametrize("override", list(TIME_STEPPED_1D_AT_50MM))
def test_travelling_wave_on_the_hard_cases(override):
    from bondlab.sim.wave import travelling_wave

    scene = BASE.with_overrides([override] if override else [])
    h = Resolution.for_scene(scene, 1.5).h_fine
    w = travelling_wave(scene, front_m=0.05, h_fine=h, error_estimate=False)
    # 1.5 cells: the time stepper's own error (steps and cells) is ~1 %
    assert w.velocity_m_s == pytest.approx(TIME_STEPPED_1D_AT_50MM[override] * 1e-3, rel=0.02)
    assert w.diagnostics["steady_residual"] < 1e-6


def test_travelling_wave_continuation_in_the_adhesion_reaches_the_same_wave():
    # the continuation (used when the direct solve fails) from the thesis's adhesion to
    # beta = 5 nm, z0 = 25 nm, Ea = 0.08 finds the wave the direct solve finds
    from bondlab.sim.wave1d import _adhesion_path, _solve, _solve_continued

    scene = BASE.with_overrides(["adhesion.beta=5e-9", "adhesion.z0=25e-9",
                                 "adhesion.Ea=0.08"])
    path = _adhesion_path(scene)
    assert len(path) == 3 and path[-1].adhesion == scene.adhesion
    assert path[0].adhesion.beta == pytest.approx(10e-9)
    h = Resolution.for_scene(scene, 1.5).h_fine
    direct = _solve(scene, h, 0.05, 0.0)
    cont = _solve_continued(scene, h, 0.05, 0.0)
    assert cont[2]["continuation_adhesion_steps"] == 3
    assert cont[0] == pytest.approx(direct[0], rel=1e-6)


def test_travelling_wave_stalling_and_too_long_windows_are_model_limits():
    from bondlab.errors import InputError
    from bondlab.sim.wave import travelling_wave

    # Ea = 10 uJ/m2: the time steppers stop; the adhesive zone needs 9 cm behind the front
    with pytest.raises(SolverError):
        travelling_wave(BASE.with_overrides(["adhesion.Ea=1e-5"]), error_estimate=False)
    # a window that cannot fit on the plate at all: a limit of the model, not bad input
    with pytest.raises(SolverError, match="does not fit"):
        travelling_wave(BASE.with_overrides(["adhesion.Ea=1e-7"]), error_estimate=False)
    # a front the user put too close to the start edge is bad input, named as such
    with pytest.raises(InputError, match="front_m"):
        travelling_wave(BASE, front_m=0.005, error_estimate=False)
