"""The semi-implicit Newton's predictor and refresh rule (D135, D138) on the quick case (one
baffle, coarse mesh).

D135: the midpoint form of the structure equation (D41) leaves the Newmark acceleration a^n
free up to an alternating part: a^n + e changes neither u^{n+1} nor v^{n+1} (it cancels from
the residual) and comes out as a^{n+1} - e. The predictor uses the last step's mean
acceleration (v^n - v^{n-1})/dt, which carries no such part."""

from dataclasses import replace

import numpy as np

from tankfsi.coupling.refresh import CostRefresh
from tankfsi.model import model_state, reset_caches, restore_state
from tankfsi.timeloop import advance, next_time_step


def _step(model, snapshot, perturb=None):
    restore_state(model, {k: np.copy(v) for k, v in snapshot.items()})
    reset_caches(model)
    partner = model.partner
    if perturb is not None:
        partner.state = replace(partner.state, a=partner.state.a + perturb)
    dt = next_time_step(model, model.case.numerics.end_time)
    partner.begin_step(model.fuel.state.t, dt)
    x0 = partner.start()
    advance(model, dt)
    s = partner.state
    return x0, s.u.copy(), s.v.copy(), s.a.copy()


def test_the_acceleration_is_free_up_to_an_alternating_part(quick_model):
    model = quick_model
    snapshot = model_state(model)
    partner = model.partner
    u_n = partner.state.u.copy()
    free = partner.dofs.expand(np.ones(partner.n_equations)) > 0
    rng = np.random.default_rng(3)
    e = np.where(free, rng.standard_normal(u_n.shape), 0.0) * np.abs(partner.state.a).max()
    x_a, u_a, v_a, a_a = _step(model, snapshot)
    x_b, u_b, v_b, a_b = _step(model, snapshot, perturb=e)
    np.testing.assert_array_equal(x_a, x_b)  # the predictor does not see e (D135)
    increment = np.abs(u_a - u_n).max()
    assert np.abs(u_b - u_a).max() <= 1e-7 * increment  # the Newton tolerance is 1e-8
    assert np.abs(v_b - v_a).max() <= 1e-7 * np.abs(v_a).max()
    assert np.abs(a_b + e - a_a).max() <= 1e-6 * np.abs(e).max()
    # and the mean acceleration of the step is what the next predictor uses
    dt = partner.state.t - snapshot["structure_t"]
    np.testing.assert_allclose(partner.mean_acceleration, (v_b - snapshot["structure_v"]) / dt,
                               rtol=0, atol=1e-9 * np.abs(partner.mean_acceleration).max())


def test_cost_refresh_replaces_the_lu_at_the_optimal_cycle():
    """D138: with extra iterations growing by one per step (x_k = k - 1) and a factorization
    worth 10 iterations, the mean cost per step (10 + sum x)/m is least at m = 4-5
    (sqrt(2 * 10)); the rule refactors after the fifth step, where x_5 = 4 reaches
    (10 + 0 + 1 + 2 + 3 + 4) / 5."""
    rule = CostRefresh(cost=10.0)
    decisions = []
    for iterations in range(2, 9):
        decisions.append(rule.at_start())
        if decisions[-1]:
            break
        rule.end_step(iterations)
    assert decisions == [False] * 5 + [True]
    means = [(10 + sum(range(m))) / m for m in range(1, 9)]
    assert int(np.argmin(means)) + 1 in (4, 5)


def test_cost_refresh_in_a_step():
    """Refactor when the iterations still needed at the kept LU's contraction, log(tol/e) /
    log(rho), exceed the factorization plus a fresh LU's iterations, would overrun the limit,
    or when the LU stalls."""
    rule = CostRefresh(cost=10.0, max_iterations=25)
    rule.end_step(2)  # a fresh LU needs 2
    # rho = 0.5 from 2e-4 to 1e-4: 13.3 more iterations to 1e-8
    assert rule.in_step(1, 1e-4, 2e-4, 1e-8)  # 13.3 > 10 + 2
    assert not CostRefresh(cost=20.0).in_step(1, 1e-4, 2e-4, 1e-8)
    assert CostRefresh(cost=20.0).in_step(12, 1e-4, 2e-4, 1e-8)  # 12 + 13.3 > 24
    assert CostRefresh(cost=100.0).in_step(1, 0.95e-4, 1e-4, 1e-8)  # stalled (rho >= 0.9)
