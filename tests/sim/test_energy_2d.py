"""The 2D energy audit: the plate operator is the gradient of a discrete bending energy
(symmetric under the cell areas, free edges included), its energy against closed forms,
and the balance of 2D flat, bow and cavity runs closing (docs/physics.md §3)."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from bondlab.cli import app
from bondlab.params import Scene, load_scene
from bondlab.sim.energy import elastic_form, plate_energy
from bondlab.sim.grid import Grid1D
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.run import Resolution
from bondlab.sim.run2d import simulate_2d

BEAM = load_scene("thesis_beam")


def _problem(scene, nx=41, ny=21, symmetric=False, graded=True):
    L, W = scene.plate.length, scene.plate.width
    s = np.linspace(0.0, 1.0, nx)
    x = L * (s**1.3 if graded else s)
    t = np.linspace(0.0, 1.0, ny)
    y = W * (0.5 - 0.5 * np.cos(np.pi * t)) if graded else W * t  # finer at the edges
    if symmetric:
        y = y[y >= 0.5 * W - 1e-15]
    return BondingProblem2D(scene, Grid1D(x, x[1], L), y, symmetric)


@pytest.mark.parametrize("overrides, symmetric", [
    ([], True), ([], False), (["edges.start=clamped"], False),
    (["edges.sides=symmetry"], True), (["edges.far=clamped"], False),
    (["substrate.shape=bow", "substrate.bow=400e-6"], True)])
def test_area_weighted_plate_operator_is_symmetric(overrides, symmetric):
    p = _problem(BEAM.with_overrides(overrides), symmetric=symmetric)
    _, K_pp, _, _ = elastic_form(p)
    asym = abs(K_pp - K_pp.T).max() / abs(K_pp).max()
    assert asym < 1e-12  # was 1.5e-3 at the free–free corners before their half-cell rows


def test_bending_energy_of_a_twist_is_the_closed_form():
    """u = τ x (y − w/2): u_xx = u_yy = 0, u_xy = τ, energy D (1 − ν) τ² per area."""
    p = _problem(BEAM)
    X, Y = np.tile(p.grid.x, p.ny), np.repeat(p.y, p.nx)
    tau = 0.03
    st = np.zeros((p.n, 3))
    st[:, 0] = p.z0 + tau * X * (Y - 0.5 * BEAM.plate.width)
    area = BEAM.plate.length * BEAM.plate.width
    exact = p.D * (1 - p.nu) * tau**2 * area
    assert plate_energy(p, st.ravel())[0] == pytest.approx(exact, rel=1e-9)


def test_bending_energy_of_cylindrical_bending_converges_to_the_closed_form():
    """u = κ x²/2 (not the free edges' shape: their half cells carry the edge moment
    rows), D κ²/2 per area, first order in the cell size."""
    kappa = 0.02
    errors = []
    for n in (21, 41, 81):
        p = _problem(BEAM, nx=n, ny=n // 2 + 1, graded=False)
        st = np.zeros((p.n, 3))
        st[:, 0] = p.z0 + 0.5 * kappa * np.tile(p.grid.x, p.ny) ** 2
        exact = 0.5 * p.D * kappa**2 * BEAM.plate.length * BEAM.plate.width
        errors.append(abs(plate_energy(p, st.ravel())[0] / exact - 1.0))
    assert errors[2] < 0.025
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.05)
    assert errors[1] / errors[2] == pytest.approx(2.0, rel=0.05)


def _cavity_scene(y0, y1):
    d = BEAM.with_overrides(["run.t_end=1.0"]).to_dict()
    d["cavity"] = [{"kind": "rect", "x0": 0.01, "x1": 0.05, "y0": y0, "y1": y1,
                    "depth": 1e-6}]
    return Scene.from_dict(d, name="stripe")


@pytest.mark.parametrize("name, scene, cells, tol", [
    ("flat", BEAM.with_overrides(["run.t_end=1.0"]), 1.5, 0.006),  # measured 2.9e-3
    ("flat", BEAM.with_overrides(["run.t_end=1.0"]), 3.0, 0.003),  # measured 1.1e-3
    ("bow", BEAM.with_overrides(["run.t_end=1.0", "substrate.shape=bow",
                                 "substrate.bow=400e-6"]), 3.0, 0.01),
    ("centred stripe", _cavity_scene(0.008, 0.012), 1.5, 0.005),  # measured 1.7e-3
    ("side stripe (full beam)", _cavity_scene(0.004, 0.008), 1.5, 0.01),
])
def test_2d_energy_audit_closes_with_free_long_edges(name, scene, cells, tol):
    r = simulate_2d(scene, Resolution.for_scene(scene, cells), error_estimate=False)
    a = r.energy_audit
    assert r.status == "steady"
    assert a["adhesion_work_J"] > 0 and a["viscous_dissipation_J"] > 0
    assert a["residual_rel"] <= tol
    assert r.diagnostics["symmetric"] == (name != "side stripe (full beam)")


def test_cli_json_of_a_2d_run_carries_the_audit_in_joules():
    res = CliRunner().invoke(app, [
        "simulate", "thesis_beam", "--model", "2d", "--set", "substrate.shape=bow",
        "--set", "substrate.bow=400e-6", "--set", "initial.plate=conformed", "--set",
        "run.t_end=1.0", "--cells-per-zone", "1.5", "--no-error-estimate", "--json"])
    assert res.exit_code == 0, res.output
    audit = json.loads(res.output)["energy_audit"]
    assert audit["residual_rel"] <= 0.01
    assert audit["residual_rel_largest"] <= audit["residual_rel"]  # A or V the largest
    assert "adhesion_work_J" in audit and "adhesion_work_J_per_m" not in audit
