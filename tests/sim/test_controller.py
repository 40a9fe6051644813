"""The simulation driver's pieces: controller and events, Richardson, remapper, fine zone,
the adhesion well and the discrete-problem protocol."""

import numpy as np
import pytest
from scipy.integrate import quad

from bondlab.errors import SolverError
from bondlab.params import load_scene
from bondlab.sim.controller import Controller
from bondlab.sim.discrete import AdhesionWell, DiscreteProblem, remap_state
from bondlab.sim.driver import Resolution, fine_zone_policy, run_wave
from bondlab.sim.grid import FineZonePolicy, adhesive_zone_length, front_zone_grid, zone_grid
from bondlab.sim.problem import BondingProblem1D
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.richardson import observed_order, richardson, richardson3
from bondlab.sim.run2d import y_nodes
from bondlab.sim.trackers import (
    Regrid,
    RegridTracker,
    SimState,
    Stop,
    StopTracker,
    Tracker,
    TrackerCollection,
)

BEAM_1D = load_scene("thesis_beam_1d")
BEAM = load_scene("thesis_beam")


# -- Richardson -------------------------------------------------------------------------
@pytest.mark.parametrize(("order", "ratio"), [(2.0, 2.0), (1.0, 2.0), (2.0, 3.0), (1.5, 2.0)])
def test_richardson_recovers_the_limit_of_a_power_law_error(order, ratio):
    # f(h) = 7 + 0.3 h^p: two resolutions give the limit exactly
    h = 0.05
    fine, coarse = 7 + 0.3 * h**order, 7 + 0.3 * (ratio * h) ** order
    est = richardson(fine, coarse, order=order, ratio=ratio)
    assert est.extrapolated == pytest.approx(7.0, rel=1e-13)
    assert est.error_rel == pytest.approx(0.3 * h**order / fine, rel=1e-11)


def test_richardson_of_a_zero_value_has_an_infinite_relative_error():
    assert richardson(0.0, 1e-3).error_rel == np.inf


@pytest.mark.parametrize("order", [0.7, 1.0, 2.0, 3.3])
def test_three_resolutions_show_the_order_of_a_power_law_error(order):
    def f(h):
        return 7 + 0.3 * h**order

    assert observed_order(f(0.1), f(0.15), f(0.2), 1.5, 2.0) == pytest.approx(order,
                                                                               rel=1e-8)


def test_three_resolutions_keep_the_order_within_its_range():
    # error 0.003 h + 0.002 h^4 (0.50 % on h = 1): the companion on 2 h is far from the
    # asymptotic range (observed order 3.7 on 1, 1.5, 2); second order at most
    def f(h):
        return 1.0 + 0.003 * h + 2e-3 * h**4

    two = richardson(f(1), f(2), order=1.0)
    three = richardson3(f(1), f(1.5), f(2), 1.5, 2.0, (1.0, 2.0))
    assert two.error_rel == pytest.approx(0.0328, abs=1e-4)  # 6.6x the error
    assert three.order == 2.0
    assert three.error_rel == pytest.approx(abs(f(1) - f(1.5)) / 1.25 / f(1), rel=1e-12)
    assert 0.005 < three.error_rel < 0.008
    # an order below the range is raised to it: 0.5 shown, first order assumed
    def g(h):
        return 1.0 + 0.01 * h**0.5

    low = richardson3(g(1), g(1.5), g(2), 1.5, 2.0, (1.0, 2.0))
    assert low.order == 1.0
    assert low.error_rel == pytest.approx(abs(g(1) - g(1.5)) / 0.5 / g(1), rel=1e-12)


def test_three_resolutions_that_do_not_converge_monotonically_take_the_larger_estimate():
    fine, mid, coarse = 1.0, 1.004, 0.99  # the differences change sign
    assert observed_order(fine, mid, coarse, 1.5, 2.0) is None
    est = richardson3(fine, mid, coarse, 1.5, 2.0, (1.0, 2.0))
    assert est.order == 1.0
    assert est.error_rel == pytest.approx(max(0.004 / 0.5, 0.01 / 1.0), rel=1e-12)


# -- the remapper -----------------------------------------------------------------------
def test_remap_1d_is_exact_for_a_linear_state_and_keeps_the_ends():
    p_old = BondingProblem1D(BEAM_1D, front_zone_grid(0.2, 1e-3, 0.05))
    p_new = BondingProblem1D(BEAM_1D, zone_grid(0.2, 1e-3, 0.03, 0.09))
    y = np.column_stack([1 + 2 * p_old.grid.x, -3 * p_old.grid.x, 5 + p_old.grid.x]).ravel()
    out = remap_state(y, p_old, p_new).reshape(-1, 3)
    x = p_new.grid.x
    np.testing.assert_allclose(out, np.column_stack([1 + 2 * x, -3 * x, 5 + x]), rtol=1e-12,
                               atol=1e-15)
    same = remap_state(y, p_old, p_old)
    np.testing.assert_array_equal(same, y)  # identity: bit for bit


@pytest.mark.parametrize("symmetric", [True, False])
def test_remap_2d_across_other_rows_and_width_is_exact_for_a_linear_state(symmetric):
    g_old, g_new = zone_grid(0.2, 4e-3, 0.02, 0.06), zone_grid(0.2, 4e-3, 0.04, 0.1)
    narrow = BEAM.with_overrides(["plate.width=0.01"])
    old = BondingProblem2D(BEAM, g_old, y_nodes(BEAM, 1e-3, symmetric), symmetric)
    new = BondingProblem2D(narrow, g_new, y_nodes(narrow, 7e-4, symmetric), symmetric)
    assert old.ny != new.ny

    def fraction(p):  # rows by their fraction of the modelled width
        w = p.scene.plate.width
        return (p.y - 0.5 * w) / (0.5 * w) if symmetric else p.y / w

    def state(p):
        X, F = np.meshgrid(p.grid.x, fraction(p))
        return np.stack([X + 2 * F, F, 0.5 - X], axis=-1).ravel()

    out = remap_state(state(old), old, new)
    np.testing.assert_allclose(out, state(new), rtol=1e-12, atol=1e-14)


# -- the fine-zone policy ---------------------------------------------------------------
def test_moving_fine_zone_follows_the_front():
    pol = FineZonePolicy(0.2, 1e-4, margin=2e-3, moving=True, behind=4e-3, ahead=15e-3)
    g = pol.initial(0.03)
    assert g.x_fine_start == pytest.approx(0.026, abs=1e-4)
    assert g.x_fine == pytest.approx(0.045, abs=1e-4)
    assert not pol.due(g, 0.042) and pol.due(g, 0.0435)
    g2 = pol.next(g, 0.0435)
    assert g2.x_fine_start == pytest.approx(0.0395, abs=1e-4)
    assert g2.x_fine == pytest.approx(0.0585, abs=1e-4)
    assert np.all(np.diff(g2.x) > 0) and g2.x[0] == 0 and g2.x[-1] == pytest.approx(0.2)


def test_fixed_fine_zone_covers_the_predicted_path_and_is_extended():
    pol = FineZonePolicy(0.2, 1e-4, margin=2e-3, moving=False, v_scale=0.01, t_end=2.0)
    g = pol.initial(0.01)
    assert g.x_fine_start == 0.0
    assert g.x_fine == pytest.approx(0.01 + 1.3 * 0.01 * 2.0 + 4e-3, abs=1e-4)
    g2 = pol.next(g, g.x_fine - 1e-3)
    assert g2.x_fine == pytest.approx(g.x_fine + 0.06, abs=1e-4)
    full = pol.grid(0.2)
    assert full.fully_fine and not pol.due(full, 0.199)


def test_policy_of_a_scene_moves_only_on_a_flat_beam_without_cavities():
    h = Resolution.for_scene(BEAM_1D).h_fine
    ell = adhesive_zone_length(BEAM_1D.plate.D, BEAM_1D.adhesion.beta, BEAM_1D.adhesion.Ea)
    flat = fine_zone_policy(BEAM_1D, h, 1.0)
    assert flat.moving and flat.margin == pytest.approx(max(10 * ell, 2e-3))
    bow = fine_zone_policy(BEAM_1D.with_overrides(['substrate.shape="bow"']), h, 1.0)
    assert not bow.moving


# -- controller and events --------------------------------------------------------------
class _Problem:
    n, s = 1, np.zeros(1)

    def __init__(self, tag=0):
        self.tag = tag


class _Stepper:
    """A stepper with steps of 0.1 s and a state y = [t]; may fail at a given time."""

    def __init__(self, fail_at=np.inf):
        self.t, self.y, self.problem, self.fail_at = 0.0, np.zeros(3), _Problem(), fail_at
        self.remapped = 0

    def step(self, t_limit):
        if self.t + 0.1 > self.fail_at:
            raise SolverError("synthetic failure", {})
        self.t = min(self.t + 0.1, t_limit)
        self.y = np.full(3, self.t)

    def remap(self, mapping):
        self.remapped += 1


class _At(Tracker):
    """Returns ``event`` once, at the first step at or after ``t``; logs every call."""

    def __init__(self, t, event):
        super().__init__()
        self.t, self.event, self.calls, self.done = t, event, [], False
        self.finalized = None

    def handle(self, state):
        self.calls.append(state.t)
        if state.t >= self.t - 1e-12 and not self.done:
            self.done = True
            return self.event
        return None

    def finalize(self, state):
        self.finalized = state.t


def test_a_stop_event_ends_the_run_after_every_tracker_saw_the_step():
    stop, watch = _At(0.3, Stop("stopped")), _At(np.inf, None)
    run = Controller(_Stepper(), TrackerCollection([stop, watch])).run(1.0)
    assert run.reason == "stopped" and run.t_s == pytest.approx(0.3)
    assert watch.calls[-1] == pytest.approx(0.3) and watch.finalized == pytest.approx(0.3)


def test_a_regrid_event_swaps_the_problem_and_remaps_the_state():
    made = []

    def regrid(old, event):
        made.append(event.front_m)
        return _Problem(old.tag + 1)

    stepper = _Stepper()
    run = Controller(stepper, TrackerCollection([_At(0.2, Regrid(0.05)),
                                                 _At(0.5, Regrid(0.08))]), regrid).run(1.0)
    assert run.stop is None and run.t_s == pytest.approx(1.0)
    assert made == [0.05, 0.08] and run.regrids == 2 and stepper.remapped == 2
    assert run.problem.tag == 2 and stepper.problem is run.problem


def test_stop_wins_over_regrid_in_the_same_step_and_regrid_needs_a_callback():
    run = Controller(_Stepper(), TrackerCollection([_At(0.2, Regrid(0.05)),
                                                    _At(0.2, Stop("reached_end"))]),
                     regrid=lambda old, ev: pytest.fail("no regrid after a stop")).run(1.0)
    assert run.reason == "reached_end" and run.regrids == 0
    with pytest.raises(SolverError, match="regrid"):
        Controller(_Stepper(), TrackerCollection([_At(0.2, Regrid(0.05))])).run(1.0)


def test_trackers_are_finalised_when_the_stepper_fails():
    watch = _At(np.inf, None)
    with pytest.raises(SolverError, match="synthetic"):
        Controller(_Stepper(fail_at=0.45), TrackerCollection([watch])).run(1.0)
    assert watch.finalized == pytest.approx(0.4)


def test_stop_events_carry_a_known_reason():
    with pytest.raises(ValueError, match="stop reason"):
        Stop("regrid")


def test_stop_and_regrid_trackers_return_typed_events():
    p = BondingProblem1D(BEAM_1D, front_zone_grid(0.2, 1e-3, 0.05))
    y = p.initial_state()
    state = SimState(0.0, y, p, _front=0.199)
    assert StopTracker(0.2, margin=2e-3, v_scale=0.01).handle(state) == Stop("reached_end")
    pol = FineZonePolicy(0.2, 1e-3, margin=5e-3, moving=False)
    assert RegridTracker(pol).handle(SimState(0.0, y, p, _front=0.047)) == Regrid(0.047)
    assert RegridTracker(pol).handle(SimState(0.0, y, p, _front=0.04)) is None


def test_a_1d_run_regrids_with_the_front_and_the_front_stays_continuous():
    scene = BEAM_1D.with_overrides(["run.t_end=1.5"])
    res = Resolution.for_scene(scene, 1.5)
    run = run_wave(scene, res, t_end=1.5)
    assert run.reason is None and run.diagnostics["regrids"] >= 1
    x = run.front["x_front_m"].to_numpy()
    assert np.max(np.abs(np.diff(x[10:]))) < 3 * res.h_fine  # no jump at a regrid


# -- the adhesion well and the protocol -------------------------------------------------
def test_adhesion_well_integrates_to_minus_ea_and_has_its_derivative():
    # eq. II.6: the work of Matt from z0 to far away is the adhesion energy, −Ea
    well = AdhesionWell()
    well.Ea, well.z0, well.beta, well.adhesive = 0.04, 50e-9, 10e-9, np.ones(1)
    work, _ = quad(lambda g: well.attraction(np.array([g]))[0][0], 50e-9, 1e-6, points=[60e-9],
                   epsabs=0.0, epsrel=1e-12, limit=200)
    assert work == pytest.approx(-0.04, rel=1e-9)
    g = np.linspace(30e-9, 90e-9, 13)
    fd = (well.attraction(g + 1e-13)[0] - well.attraction(g - 1e-13)[0]) / 2e-13
    np.testing.assert_allclose(well.attraction(g)[1], fd, rtol=1e-5, atol=1e2)
    well.adhesive = np.zeros(1)  # over a cavity
    assert np.all(well.attraction(g)[0] == 0)


def test_both_problems_implement_the_protocol_and_share_the_well():
    g = zone_grid(0.2, 4e-3, 0.02, 0.06)
    one = BondingProblem1D(BEAM_1D, g)
    two = BondingProblem2D(BEAM, g, y_nodes(BEAM, 1e-3, True), True)
    assert isinstance(one, DiscreteProblem) and isinstance(two, DiscreteProblem)
    assert (one.nx, one.ny) == (one.n, 1) and two.nx * two.ny == two.n
    assert type(two).attraction is type(one).attraction is AdhesionWell.attraction
    gap = one.initial_state().reshape(-1, 3)[:, 0] - one.s
    assert one.row_fronts(gap) == pytest.approx([one.leading_front(gap)])
