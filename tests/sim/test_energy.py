"""The energy audit of 1D runs: the sums against closed forms, and the balance of flat,
bow and trench runs closing as the resolution grows."""

import json
import math

import numpy as np
import pytest

from bondlab.params import Scene, load_scene
from bondlab.sim.energy import EnergyAudit, _step_integral, plate_energy, power_balance
from bondlab.sim.grid import Grid1D
from bondlab.sim.problem import BondingProblem1D
from bondlab.sim.run import Resolution, simulate_1d

BASE = load_scene("thesis_beam_1d")


def _uniform(length=0.1, n=201):
    x = np.linspace(0.0, length, n)
    return Grid1D(x, x[1], length)


def test_plate_energy_of_a_parabola_in_the_well_is_the_closed_form():
    grid = _uniform()
    p = BondingProblem1D(BASE, grid)
    kappa, L, x = 0.02, grid.x[-1], grid.x
    Y = np.zeros((p.n, 3))
    Y[:, 0] = p.z0 + 0.5 * kappa * x**2
    Y[:, 1] = kappa  # the end nodes take the state's curvature
    bending, gravity, well = plate_energy(p, Y.ravel())
    assert bending == pytest.approx(0.5 * p.D * kappa**2 * L, rel=1e-9)
    # trapezoid of a parabola: error h² κ L / 12 on ∫ x²/2
    assert gravity == pytest.approx(-p.G * (p.z0 * L + kappa * L**3 / 6), rel=1e-4)
    Y[:, 0] = p.z0  # bonded everywhere: the full well depth Ea per metre
    assert plate_energy(p, Y.ravel())[2] == pytest.approx(p.Ea * L, rel=1e-12)
    assert well < p.Ea * L  # the parabola leaves the well beyond a few β


def test_dissipation_and_edge_power_of_a_linear_pressure_are_the_closed_form():
    grid = _uniform()
    p = BondingProblem1D(BASE, grid)
    g, p0, L = 2e-6, 30.0, grid.x[-1]
    Y = np.zeros((p.n, 3))
    Y[:, 0] = g  # flat substrate: u = g
    Y[:, 2] = p0 * grid.x / L
    dissipation, edge = power_balance(p, Y.ravel())
    assert dissipation == pytest.approx(g**3 * (p0 / L) ** 2 * L / (12 * p.eta), rel=1e-12)
    assert edge == pytest.approx(p0 * g**3 * p0 / L / (12 * p.eta), rel=1e-12)


def test_step_integral_is_exact_for_powers_of_t():
    assert _step_integral(1e-7, 3e-7, 1 / 1e-7, 1 / 3e-7) == pytest.approx(math.log(3))
    assert _step_integral(1.0, 2.0, 1.0, 4.0) == pytest.approx(7.0 / 3.0, rel=1e-12)
    assert _step_integral(0.0, 2.0, 0.0, 4.0) == pytest.approx(4.0)  # trapezoid fallback


def _audit(overrides, cells, scene=None):
    s = (scene or BASE).with_overrides(overrides)
    r = simulate_1d(s, Resolution.for_scene(s, cells), error_estimate=False)
    return r, r.energy_audit


def _check_closes(overrides, scene=None, default_bound=0.005):
    r3, a3 = _audit(overrides, 3.0, scene)
    _, a6 = _audit(overrides, 6.0, scene)
    # default resolution: the balance closes to well under 1 %; twice the cells (and the
    # step tolerance / 8): the residual falls by more than 2.5 (second order in the steps)
    assert a3["residual_rel"] < default_bound
    assert a6["residual_rel"] < a3["residual_rel"] / 2.5
    assert a3["pressure_work_J_per_m"] == 0.0  # reservoir edges: v = 0 there
    assert a3["viscous_dissipation_J_per_m"] > 0 and a3["adhesion_work_J_per_m"] > 0
    total = (a3["bending_energy_J_per_m"] + a3["gravitational_potential_J_per_m"]
             + a3["viscous_dissipation_J_per_m"] - a3["adhesion_work_J_per_m"])
    assert total == pytest.approx(a3["residual_J_per_m"], rel=1e-9, abs=1e-15)
    json.dumps(r3.to_dict()["energy_audit"], allow_nan=False)
    # |residual| over the largest term: A, or V where the weight coming down adds to it
    largest = max(abs(a3[f"{k}_J_per_m"]) for k in (
        "adhesion_work", "bending_energy", "gravitational_potential",
        "viscous_dissipation", "pressure_work"))
    assert a3["residual_rel_largest"] == pytest.approx(
        abs(a3["residual_J_per_m"]) / largest, rel=1e-12)
    assert a3["residual_rel_largest"] <= a3["residual_rel"]
    return a3


def test_residual_rel_largest_is_the_residual_over_the_largest_term_and_strict_json():
    """A = 0 (a plate springing back, the well's work netting to zero): residual_rel is
    infinite (null in the JSON), residual_rel_largest is |ΔB + ΔΓ + V| / |ΔB|; no terms at all:
    both null."""
    a = EnergyAudit(adhesion_work=0.0, bending_energy=-2.0, gravitational_potential=0.5,
                    viscous_dissipation=1.4, pressure_work=0.0)
    assert a.residual == pytest.approx(-0.1, rel=1e-12)
    assert a.residual_rel_largest == pytest.approx(0.05, rel=1e-12)
    d = json.loads(json.dumps(a.to_dict(), allow_nan=False))
    assert d["residual_rel"] is None
    assert d["residual_rel_largest"] == pytest.approx(0.05, rel=1e-12)
    none = json.loads(json.dumps(EnergyAudit(0.0, 0.0, 0.0, 0.0, 0.0).to_dict(),
                                 allow_nan=False))
    assert none["residual_rel"] is None and none["residual_rel_largest"] is None


def test_flat_run_balance_closes_and_the_weight_comes_down():
    a = _check_closes(["run.t_end=1.0"], default_bound=0.002)
    # most of the adhesion work is dissipated in the air; the plate's weight comes down
    assert a["gravitational_potential_J_per_m"] < 0
    assert 0.9 < a["viscous_dissipation_J_per_m"] / a["adhesion_work_J_per_m"] < 1.15


def test_bow_run_balance_closes_and_pays_the_bending_of_the_dome():
    a = _check_closes(["run.t_end=1.0", "gravity.g=0", "substrate.shape=\"bow\"",
                       "substrate.bow=400e-6"])
    assert a["gravitational_potential_J_per_m"] == 0.0
    # IV.16: bending the plate onto the dome costs El = 2 D b²/R⁴ = 0.44 Ea per bonded
    # area; over the run (start included) a third of the adhesion work goes there
    share = a["bending_energy_J_per_m"] / a["adhesion_work_J_per_m"]
    D, b, R = BASE.plate.D, 400e-6, BASE.plate.R
    assert 0.6 < share / (2 * D * b**2 / R**4 / BASE.adhesion.Ea) < 1.0


def test_trench_run_balance_closes():
    d = BASE.to_dict()
    d["plate"]["length"] = 0.04
    d["blade"] = {"thickness": 30e-6}
    d["cavity"] = [{"kind": "rect", "x0": x0, "x1": x0 + w, "y0": -np.inf, "y1": np.inf,
                    "depth": 10e-6} for x0, w in ((0.008, 100e-6), (0.016, 300e-6))]
    scene = Scene.from_dict(d, name="trenches")
    _check_closes(["run.t_end=3.0"], scene)


def test_steady_part_audit_pays_ea_and_el_per_bonded_area():
    """Audited from t = 1 s (EnergyTracker(t_from)), per metre bonded: the adhesion work
    is Ea and, without gravity on a 400 µm bow, the bending stored is El = 2 D b²/R⁴
    (IV.16) — the steady front bends the plate onto the dome as it goes."""
    from bondlab.sim.driver import run_wave
    from bondlab.sim.energy import EnergyTracker

    s = BASE.with_overrides(["gravity.g=0", "substrate.shape=bow", "substrate.bow=400e-6",
                             "run.t_end=3.0"])
    steady = EnergyTracker(t_from=1.0)
    run = run_wave(s, Resolution.for_scene(s), t_end=3.0, extra_trackers=(steady,))
    a = steady.audit
    assert a.t_start_s >= 1.0
    t, x = run.front["t_s"].to_numpy(), run.front["x_front_m"].to_numpy()
    bonded = np.interp(a.t_end_s, t, x) - np.interp(a.t_start_s, t, x)
    D, b, R = s.plate.D, 400e-6, s.plate.R
    assert a.adhesion_work / bonded == pytest.approx(s.adhesion.Ea, rel=0.005)
    assert a.bending_energy / bonded == pytest.approx(2 * D * b**2 / R**4, rel=0.01)
    assert a.residual_rel < 0.005
