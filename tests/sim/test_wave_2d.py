"""The 2D travelling-wave solver (a beam of finite width in the frame moving with the front).

Reference figures (BENCHMARKS.md, 1.5 cells per adhesive zone, time runs at rtol 3e-6):
the time-stepped 2 cm beam's centre front moves at 14.167 mm/s at 50 mm, the wave gives
14.228 mm/s (+0.43 %); without gravity 14.439 against 14.394 mm/s (−0.31 %).
"""

import numpy as np
import pytest
import scipy.sparse as sp
from jacobian_check import assert_same_jacobian

from bondlab.errors import InputError
from bondlab.params import load_scene
from bondlab.sim.grid import zone_grid
from bondlab.sim.moving_frame import _WaveSystem, _x_derivative
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.run import Resolution
from bondlab.sim.run2d import simulate_2d, y_nodes
from bondlab.sim.wave import outer_sensitivity, travelling_wave

BEAM = load_scene("thesis_beam")


def _coarse():
    return Resolution.for_scene(BEAM, 1.5).h_fine


def _local_velocity(scene, res, at_m):
    """Velocity of a 2D time run's centre front as it passes ``at_m`` (± 3 mm)."""
    front = simulate_2d(scene, res, error_estimate=False).front
    t, x = front["t_s"].to_numpy(), front["x_front_m"].to_numpy()
    sel = np.abs(x - at_m) < 3e-3
    assert sel.sum() > 10
    return np.polyfit(t[sel], x[sel], 1)[0]


def _small_wave_system(h_x, rng, lo):
    """The moving-frame system of a coarse 2D window of the thesis beam and a state of
    it: gaps of 50 nm + U(lo, 2) · 10 nm, open (+10 µm) beyond x = 5 cm."""
    g = zone_grid(0.1, h_x, 0.02, 0.05)
    p = BondingProblem2D(BEAM, g, y_nodes(BEAM, 2e-3, True, h_max=3e-3), True,
                         far_curvature=0.3)
    Dx = sp.kron(sp.identity(p.ny), _x_derivative(g.x), format="csr")
    system = _WaveSystem(p, Dx, p._reynolds_rows, pin=3)
    Y = p.initial_state().reshape(-1, 3)
    x = np.tile(g.x, p.ny)
    Y[:, 0] = p.s + 50e-9 + rng.uniform(lo, 2, p.n) * 1e-8 + np.where(x > 0.05, 1e-5, 0)
    return system, p, Y


@pytest.mark.parametrize("dtau", [np.inf, 0.05])
def test_moving_frame_jacobian_matches_finite_differences(dtau, rng):
    system, p, Y = _small_wave_system(8e-3, rng, -2)
    Y[:, 1] = rng.normal(size=p.n) * 1e-2
    Y[:, 2] = rng.normal(size=p.n) * 10
    y, c = Y.ravel(), 0.014
    system.dtau, system.u_old = dtau, Y[:, 0] + 1e-7
    z = np.concatenate([y, [c]])
    num = np.zeros((z.size, z.size))
    for j in range(z.size):
        step = (1e-12, 1e-8, 1e-4)[j % 3] if j < y.size else 1e-7
        zp, zm = z.copy(), z.copy()
        zp[j] += step
        zm[j] -= step
        num[:, j] = (system.residual(zp[:-1], zp[-1])
                     - system.residual(zm[:-1], zm[-1])) / (2 * step)
    assert_same_jacobian(system.jacobian(y, c).toarray(), num, atol=5e-6)


def test_agrees_with_time_stepping_on_the_thesis_beam():
    # the centre front of a 2D time run (coarse cells, tight steps) at 40 mm
    h = _coarse()
    v_time = _local_velocity(BEAM.with_overrides(["run.t_end=3.0"]), Resolution(h, 3e-5),
                             at_m=0.04)
    wave = travelling_wave(BEAM, front_m=0.04, h_fine=h, error_estimate=False)
    assert wave.velocity_m_s == pytest.approx(v_time, rel=0.01)
    d = wave.diagnostics
    assert d["steady_residual"] < 1e-6 and d["cut"]  # gravity: the window is cut ahead
    assert 0.05 < d["ahead_m"] < 0.12
    out = wave.to_dict()
    assert out["front_edge_m"] > out["front_center_m"] + 1e-3  # the free edge leads
    assert out["velocity_edge_m_s"] == out["velocity_m_s"]
    shape = d["front_shape_m"]
    assert np.all(np.diff(shape["x_front_m"]) > -1e-5)  # centre to edge, leading outwards


def test_without_gravity_keeps_the_whole_plate():
    h = _coarse()
    flat = travelling_wave(BEAM.with_overrides(["gravity.g=0"]), h_fine=h,
                           error_estimate=False)
    assert not flat.diagnostics["cut"]
    assert flat.diagnostics["ahead_m"] == pytest.approx(0.15)
    # time-stepped at the same cells (BENCHMARKS.md): 14.439 mm/s
    assert flat.velocity_m_s == pytest.approx(14.439e-3, rel=0.01)


def test_default_resolution_error_estimate():
    w = travelling_wave(BEAM)
    assert 0 < w.error_estimate_rel < 0.01
    # converged 2D time stepping (bench/sim2d.py convergence): 13.949 mm/s
    assert w.velocity_extrapolated_m_s == pytest.approx(13.949e-3, rel=0.015)


def test_narrow_beam_by_continuation_in_width():
    h = _coarse()
    w = travelling_wave(BEAM.with_overrides(["plate.width=0.005"]), h_fine=h,
                        error_estimate=False)
    assert len(w.diagnostics["continuation_widths_m"]) > 2
    wide = travelling_wave(BEAM.with_overrides(["plate.width=0.01"]), h_fine=h,
                           error_estimate=False)
    # the 2D law (IV.6): 26.6 and 17.3 mm/s at 5 and 10 mm
    assert w.velocity_m_s == pytest.approx(26.56e-3, rel=0.05)
    assert wide.velocity_m_s == pytest.approx(17.25e-3, rel=0.05)
    assert w.velocity_m_s > 1.4 * wide.velocity_m_s


def test_outer_sensitivity_and_a_plate_bent_down_has_no_wave():
    h = _coarse()
    sens = outer_sensitivity(BEAM, h_fine=h)
    rows = sens["rows"]
    assert {r["cushion"] for r in rows} == {"open", "closed"}
    ok = [r["velocity_m_s"] for r in rows if r["velocity_m_s"] is not None]
    assert len(ok) >= 4
    assert 0.002 < sens["spread_rel"] < 0.03
    # a cut bent down hard onto the substrate: a typed error, not an answer
    from bondlab.errors import SolverError

    with pytest.raises(SolverError, match="no travelling wave|did not converge"):
        travelling_wave(BEAM, h_fine=h, error_estimate=False, far_curvature=-0.02)
    with pytest.raises(InputError, match="cushion"):
        travelling_wave(BEAM, cushion="sealed")


#: 2D time stepping of the 2 cm thesis beam at 1.5 cells per adhesive zone (default time
#: tolerance): the centre front's local velocity as it passes 50 mm (± 3 mm), mm/s
#: (measured for issue 15; ``bondlab simulate thesis_beam --model 2d`` fits 14.23 mm/s for
#: beta = 5 nm). The wave is pinned at 50 mm on the same cells.
TIME_STEPPED_2D_AT_50MM = {
    "adhesion.beta=5e-9": 14.2216,  # the case: the wave used to stall
    "adhesion.Ea=0.2": 100.0597,
    "adhesion.beta=2e-9": 14.1507,
    "adhesion.z0=2.5e-8": 9.5534,
    "adhesion.z0=1e-7": 21.9897,
    # not here: z0 = 5 nm, where the wave (5.45 mm/s) is 26 % above time stepping
    # (4.34 mm/s): outside the wave's checked z0 range in bondlab.compare.fidelity
}


@pytest.mark.parametrize("override", list(TIME_STEPPED_2D_AT_50MM))
def test_hard_cases_against_2d_time_stepping(override):
    scene = BEAM.with_overrides([override])
    h = Resolution.for_scene(scene, 1.5).h_fine
    w = travelling_wave(scene, front_m=0.05, h_fine=h, error_estimate=False)
    assert w.velocity_m_s == pytest.approx(TIME_STEPPED_2D_AT_50MM[override] * 1e-3, rel=0.01)
    assert w.diagnostics["steady_residual"] < 1e-6


def test_continuation_in_the_adhesion_reaches_the_direct_2d_wave():
    # the 2D continuation (the fallback when the direct solve fails) from the thesis's
    # adhesion to beta = 5 nm: the same wave as the direct solve (14.199 mm/s)
    from bondlab.sim.wave2d import _solve_2d_continued

    scene = BEAM.with_overrides(["adhesion.beta=5e-9"])
    h = Resolution.for_scene(scene, 1.5).h_fine
    direct = travelling_wave(scene, front_m=0.05, h_fine=h, error_estimate=False)
    out = _solve_2d_continued(scene, h, 0.05, None, 0.0, 2.0, "open")
    assert out[2]["continuation_adhesion_steps"] == 3
    assert out[0] == pytest.approx(direct.velocity_m_s, rel=1e-4)


def test_krylov_step_is_the_newton_step(rng, monkeypatch):
    # GMRES preconditioned with the factorisation of another pseudo-time step's Jacobian
    # (dtau 0.06 against 0.05, another state) gives the exact Newton step at this one
    from scipy.sparse.linalg import spsolve

    import bondlab.sim.moving_frame as mf
    from bondlab.sim.moving_frame import _factor, _krylov_step

    monkeypatch.setattr(mf, "KRYLOV_RTOL", 1e-11)  # to compare with the direct solve

    system, _, Y = _small_wave_system(4e-3, rng, 0)
    y, c = Y.ravel(), 0.014
    system.u_old = Y[:, 0] + 1e-7
    system.dtau = 0.06
    lu = _factor(system, y * (1 + 1e-3 * rng.standard_normal(y.size)), 1.1 * c)
    system.dtau = 0.05
    R = system.residual(y, c)
    d = _krylov_step(system, y, c, R, lu)
    exact = spsolve(system.jacobian(y, c).tocsc(), -R)
    assert d is not None
    du, du_exact = d[:-1:3], exact[:-1:3]
    assert np.max(np.abs(du - du_exact)) < 1e-5 * np.max(np.abs(du_exact))
    assert d[-1] == pytest.approx(exact[-1], rel=1e-5)


def test_exact_newton_steps_give_the_chord_wave(monkeypatch):
    import bondlab.sim.moving_frame as mf

    h = _coarse()
    chord = travelling_wave(BEAM, h_fine=h, error_estimate=False)
    monkeypatch.setattr(mf, "KRYLOV_MIN_UNKNOWNS", 0)  # every system by GMRES steps
    exact = travelling_wave(BEAM, h_fine=h, error_estimate=False)
    assert exact.velocity_m_s == pytest.approx(chord.velocity_m_s, rel=1e-7)
    assert exact.diagnostics["factorisations"] < chord.diagnostics["factorisations"]
