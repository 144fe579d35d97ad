"""When the semi-implicit Newton refactors its block Jacobian, and that a kept LU only changes
how fast it converges, not to what (D187, D188).

- Anderson mixing (`coupling.schemes.Anderson`) is the least-squares combination of the last
  iterates' residuals, and on a linear problem with a perturbed LU it converges to the exact
  solution in fewer iterations than the plain modified Newton;
- an LU factored at another time step (the Newmark mass term M/(beta dt^2) and c/dt of the
  fuel rows change with dt) still converges to the solution of a fresh LU within the Newton
  tolerance (quick case);
- the one-baffle paper case's first 15 ms (150 steps at max_dt) refactor at most 30 times: the
  rules of D89 refactored 99 times there (nearly every step from step ~70), the cost rule with
  Anderson mixing 18 times (deterministic counts: one BLAS thread, as in the time loop)."""

from dataclasses import replace

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from threadpoolctl import threadpool_limits

from tankfsi.case import load_case
from tankfsi.coupling.schemes import Anderson
from tankfsi.model import build_model, model_state, reset_caches, restore_state
from tankfsi.timeloop import advance, next_time_step


def test_anderson_mix_is_the_least_squares_combination():
    rng = np.random.default_rng(1)
    n, depth = 50, 3
    weight = rng.random(n) + 0.5
    mixer, seen = Anderson(depth, weight, n), []
    for _ in range(6):
        z, r = rng.standard_normal(n), rng.standard_normal(n)
        mixed_z, mixed_r = mixer.mix(z, r)
        if seen:
            last = seen[-depth:]
            dZ = np.column_stack([z - q for q, _ in last])
            dR = np.column_stack([r - q for _, q in last])
            g = np.linalg.lstsq(dR * weight[:, None], r * weight, rcond=None)[0]
            np.testing.assert_allclose(mixed_z, z - dZ @ g, atol=1e-8)
            np.testing.assert_allclose(mixed_r, r - dR @ g, atol=1e-8)
        seen.append((z, r))


def _iterations(J, J_kept, b, depth, tolerance=1e-10):
    lu = spla.splu(sp.csc_matrix(J_kept))
    mixer = Anderson(depth, np.ones(len(b)), len(b))
    z = np.zeros(len(b))
    for it in range(200):
        r = J @ z - b
        if np.linalg.norm(r) <= tolerance * np.linalg.norm(b):
            return it, z
        z, r = mixer.mix(z, r)
        z = z + lu.solve(-r)
    raise AssertionError("no convergence")


def test_anderson_converges_to_the_solution_with_a_stale_lu():
    """A 1D Laplacian (the pressure block's kind) whose kept LU is 30% off on a tenth of its
    cells, as the fuel's cells in a baffle's jet."""
    n = 400
    rng = np.random.default_rng(2)
    k = np.ones(n + 1)
    k_kept = k.copy()
    k_kept[rng.choice(n + 1, n // 10, replace=False)] *= 1.3
    def laplacian(k):
        return sp.diags([-k[1:-1], k[:-1] + k[1:], -k[1:-1]], [-1, 0, 1]).tocsc()
    J, J_kept = laplacian(k), laplacian(k_kept)
    b = rng.standard_normal(n)
    exact = spla.spsolve(J, b)
    plain, z_plain = _iterations(J, J_kept, b, 0)
    mixed, z_mixed = _iterations(J, J_kept, b, 3)
    assert mixed < plain
    for z in (z_plain, z_mixed):
        assert np.abs(z - exact).max() <= 1e-8 * np.abs(exact).max()


def test_an_lu_of_another_time_step_converges_to_the_same_solution(quick_model):
    model = quick_model
    snapshot = model_state(model)
    dt = next_time_step(model, model.case.numerics.end_time)

    def step(dt, keep_lu):
        restore_state(model, {k: np.copy(v) for k, v in snapshot.items()})
        if not keep_lu:
            reset_caches(model)
        before = model.scheme.factorizations
        advance(model, dt)
        return (model.partner.state.u.copy(), model.fuel.state.p.copy(),
                model.scheme.factorizations - before)

    step(dt, keep_lu=False)  # leaves the LU of dt
    scheme = model.scheme
    rule = scheme._rule
    scheme._rule = replace(rule, cost=1e9)  # never refactor: the kept LU must do
    scheme._rule.refreshed()
    try:
        u_kept, p_kept, refactored = step(0.8 * dt, keep_lu=True)
    finally:
        scheme._rule = rule
    u_fresh, p_fresh, _ = step(0.8 * dt, keep_lu=False)
    assert refactored == 0
    u_n = snapshot["structure_u"]
    assert np.abs(u_kept - u_fresh).max() <= 1e-7 * np.abs(u_fresh - u_n).max()
    assert np.abs(p_kept - p_fresh).max() <= 1e-7 * np.abs(p_fresh).max()


def test_the_one_baffle_case_does_not_refactor_every_step(request):
    case = load_case(request.config.rootpath / "cases" / "paper" / "one_baffle.toml",
                     ["numerics.end_time=0.015"])
    model = build_model(case)
    steps = 0
    with threadpool_limits(1):
        while model.fuel.state.t < case.numerics.end_time * (1 - 1e-12):
            advance(model, next_time_step(model, case.numerics.end_time))
            steps += 1
    assert steps == 150
    assert model.scheme.factorizations <= 30
