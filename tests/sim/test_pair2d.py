"""The two-plate model in 2D time stepping (BondingPair2D): the symmetric pair, the stiff
bottom wafer, the bottom wafer's statics against beam closed forms, the energy audit."""

import numpy as np
import pytest

from bondlab.errors import InputError
from bondlab.params import load_scene
from bondlab.sim.driver import Resolution, run_wave
from bondlab.sim.energy import EnergyTracker
from bondlab.sim.grid import Grid1D
from bondlab.sim.pair2d import BondingPair2D
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.run2d import cross_nodes
from bondlab.sim.trackers import Tracker

BASE = load_scene("thesis_beam")
T_END = 0.2


class _Last(Tracker):
    def handle(self, state):
        self.y, self.problem = state.y.copy(), state.problem


def _run(scene, kind, res):
    y, sym = cross_nodes(scene, res.h_fine)
    last, audit = _Last(), EnergyTracker()
    run = run_wave(scene, res, t_end=T_END, make_problem=lambda g: kind(scene, g, y, sym),
                   extra_trackers=(last, audit))
    return run, last, audit.audit


def test_symmetric_pair_of_free_wafers_is_a_mirror_image_and_a_plate_of_half_the_rigidity():
    """Two identical free wafers, no gravity (2D, free long edges): the gap is shared
    mirror-wise, u_top + u_b = z0 on every row (measured 2e-14 m against a 90 µm
    opening), so g obeys the one-plate model with D/2: the front of a plate of thickness
    tw 2^(−1/3) on a rigid wafer (measured 4e-5 apart at 0.3 s). Both audits close."""
    pair = BASE.with_overrides(["substrate.deformable=true", "substrate.support=free",
                                "gravity.g=0"])
    single = BASE.with_overrides(["gravity.g=0",
                                  f"plate.thickness={BASE.plate.thickness * 2 ** (-1 / 3)}"])
    res = Resolution.for_scene(single, 1.5)
    rp, last, audit = _run(pair, BondingPair2D, res)
    g, _, _, ub, _ = last.problem.split(last.y)
    assert np.max(np.abs(g + 2 * ub - pair.adhesion.z0)) < 1e-6 * np.max(g)
    assert audit.residual_rel < 0.01 and audit.unit == "J"
    assert audit.bending_energy > 0 and audit.viscous_dissipation > 0
    rs, _, audit_s = _run(single, BondingProblem2D, res)
    x_pair, x_single = rp.front["x_front_m"].iloc[-1], rs.front["x_front_m"].iloc[-1]
    assert x_pair > 0.008
    assert x_pair == pytest.approx(x_single, rel=1e-3)
    assert audit.adhesion_work == pytest.approx(audit_s.adhesion_work, rel=5e-3)


def test_a_very_stiff_clamped_bottom_wafer_is_the_rigid_bottom():
    """E_b = 1e15 Pa: the 2D pair's front is the rigid-bottom 2D run's, gravity on; the
    audit (both plates' bending) closes. Measured −1.05e-4 apart (8.6439 against
    8.6448 mm): the pair regrids once and the rigid run not at all (−8.4e-5 with the
    linear remap before the cubic one; 1.5 cells)."""
    stiff = BASE.with_overrides(["substrate.deformable=true", "substrate.support=clamped",
                                 "substrate.E=1e15"])
    res = Resolution.for_scene(BASE, 1.5)
    rp, last, audit = _run(stiff, BondingPair2D, res)
    rr, _, _ = _run(BASE, BondingProblem2D, res)
    assert rp.front["x_front_m"].iloc[-1] == pytest.approx(rr.front["x_front_m"].iloc[-1],
                                                           rel=2e-4)
    assert np.max(np.abs(last.problem.split(last.y)[3])) < 0.2 * BASE.adhesion.z0
    assert audit.residual_rel < 0.01


def _bottom(overrides, n=201):
    s = BASE.with_overrides(["substrate.deformable=true", *overrides])
    L = s.plate.length
    x = np.linspace(0.0, L, n)
    y, sym = cross_nodes(s, 1e-3)
    p = BondingPair2D(s, Grid1D(x, x[1], L), y, sym)
    Y = p.bottom_at_rest(np.zeros(6 * p.N)).reshape(2, p.top.ny, p.nx, 3)
    return s, p, x, Y[1, :, :, 0]


def test_clamped_bottom_wafer_sags_between_the_plate_and_the_beam_closed_forms():
    """Clamped on x = 0 and x = L, free long edges, its own weight q: the clamped–clamped
    beam w = q x² (L − x)² / (24 D'), with D' = E t³/12 on the free edge at mid-span
    (uniaxial stress) and between that and the plate's D_b = D'/(1 − ν²) inside."""
    s, p, x, ub = _bottom(["substrate.support=clamped", "substrate.thickness=500e-6"])
    q = s.plate.rho * s.gravity.g * 500e-6
    plate_form = -q * x**2 * (s.plate.length - x) ** 2 / (24 * p.D_b)
    beam_form = plate_form / (1 - s.plate.nu**2)
    mid = p.nx // 2
    assert ub[-1, mid] == pytest.approx(beam_form[mid], rel=2e-4)  # measured 7e-5
    assert np.all(ub[:, mid] / plate_form[mid] > 1.0)
    assert np.all(ub[:, mid] / beam_form[mid] < 1.0 + 2e-4)
    # the far line's clamp (this module's rows) mirrors the start line's
    assert np.max(np.abs(ub - ub[:, ::-1])) < 1e-4 * np.max(np.abs(ub))


def test_spacer_holds_the_bottom_wafer_at_h_on_its_line_and_lifts_it_as_a_beam():
    """Clamped at both ends, held at H on the spacer's line (no weight): u_b = H there
    on every row, and every row follows the clamped–clamped beam under a point load
    at a (w = P b² x² (3aL − x(3a + b)) / (6 D' L³) left of a, P from w(a) = H), which
    does not depend on the rigidity."""
    H = 200e-6
    s, p, x, ub = _bottom(["substrate.support=spacer", f"substrate.spacer_height={H}",
                           "gravity.g=0"], n=401)
    np.testing.assert_allclose(ub[:, p.k_spacer], H, rtol=1e-8)
    a = x[p.k_spacer]
    L = s.plate.length
    b = L - a
    left = x <= a
    xl = x[left]
    shape = b**2 * xl**2 * (3 * a * L - xl * (3 * a + b))
    exact = H * shape / shape[-1]
    np.testing.assert_allclose(ub[0, left], exact, atol=2e-3 * H)  # measured 1.2e-3
    np.testing.assert_allclose(ub[-1, left], exact, atol=1e-2 * H)  # the free edge: 5e-3


def _dome_on_chuck(nu, ny):
    """A 400 µm dome (eq. II.17) at rest on the flat chuck under its own weight q
    (half beam, ``ny`` uniform rows): its sag below the chord through its ends over the
    plate's simply supported 5 q L⁴/(384 D_b), per row, and its altitude."""
    s = BASE.with_overrides(["substrate.deformable=true", "substrate.support=chuck",
                             "substrate.shape=bow", "substrate.bow=400e-6",
                             f"plate.nu={nu}"])
    L = s.plate.length
    x = np.linspace(0.0, L, 201)
    p = BondingPair2D(s, Grid1D(x, x[1], L), np.linspace(0, s.plate.width / 2, ny), True)
    ub = p.bottom_at_rest(np.zeros(6 * p.N)).reshape(2, p.top.ny, p.nx, 3)[1, :, :, 0]
    q = s.plate.rho * s.gravity.g * s.substrate.thickness
    sag = 0.5 * (ub[:, 0] + ub[:, -1]) - ub[:, p.nx // 2]
    return sag / (5 * q * L**4 / (384 * p.D_b)), p.s_nat.reshape(p.top.ny, p.nx) + ub


def test_a_bowed_wafer_lying_on_the_chuck_sags_as_a_beam_on_two_supports():
    """ν = 0: the 2D dome on the chuck touches it at its two ends and sags exactly as the
    simply supported beam (measured 2e-5); pressed on the chuck on the start line,
    resting in the contact ramp on the far one."""
    ratio, z = _dome_on_chuck(0.0, 7)
    np.testing.assert_allclose(ratio, 1.0, rtol=1e-4)
    assert np.max(np.abs(z[:, 0])) < 1e-12
    assert np.all((z[:, -1] < 0.0) & (z[:, -1] > -2e-6))


def test_with_poisson_the_free_edged_dome_on_the_chuck_sags_between_plate_and_beam():
    """ν = 0.29, free long edges: the rigidity lies between the plate's D_b and the
    beam's D_b (1 − ν²). The free-edge closure is first order in the row spacing
    (measured 1.1052 / 1.0974 / 1.0935 on the centre line at 9 / 17 / 33 rows), so the
    bound holds for the extrapolation of 17 and 33 rows: 1.0896 on the centre line, 1.0931
    on the free edge (0.12 % above the beam's 1.0918: the extrapolation's own error)."""
    coarse, _ = _dome_on_chuck(0.29, 17)
    fine, _ = _dome_on_chuck(0.29, 33)
    limit = 2.0 * fine[::2] - coarse  # the rows the two grids share
    assert np.all(limit > 1.0)
    assert limit[0] < 1.0 / (1.0 - 0.29**2)
    assert np.all(limit < 1.002 / (1.0 - 0.29**2))


def test_a_wafer_on_the_chuck_in_2d_peels_off_it_near_the_front():
    """A flat bottom wafer lying on the chuck (2D, gravity on): lifted near the front
    (measured 0.47 µm), on the chuck far ahead; its front runs between the rigid wafer's
    and the free pair's (8.954 mm after 0.2 s against 8.645 and 9.126), as in 1D; the
    audit, the chuck's contact potential included, closes (2.6e-4)."""
    chuck = BASE.with_overrides(["substrate.deformable=true", "substrate.support=chuck"])
    free = BASE.with_overrides(["substrate.deformable=true", "substrate.support=free"])
    res = Resolution.for_scene(BASE, 1.5)
    rc, last, audit = _run(chuck, BondingPair2D, res)
    rr, _, _ = _run(BASE, BondingProblem2D, res)
    rf, _, _ = _run(free, BondingPair2D, res)
    x_c, x_r, x_f = (r.front["x_front_m"].iloc[-1] for r in (rc, rr, rf))
    assert 1.02 * x_r < x_c < x_f
    p = last.problem
    z = (p.s_nat + p.split(last.y)[3]).reshape(p.top.ny, p.nx)
    assert np.all(np.interp(x_c, p.grid.x, z[0]) > 0.3e-6)
    assert abs(np.interp(0.18, p.grid.x, z[0])) < 5e-8
    assert audit.residual_rel < 0.01


def test_a_weightless_wafer_cannot_lie_on_the_chuck_in_2d():
    s = BASE.with_overrides(["substrate.deformable=true", "substrate.support=chuck",
                             "gravity.g=0"])
    x = np.linspace(0.0, s.plate.length, 21)
    with pytest.raises(InputError, match="gravity.g"):
        BondingPair2D(s, Grid1D(x, x[1], s.plate.length), np.linspace(0, s.plate.width, 5),
                      False)
