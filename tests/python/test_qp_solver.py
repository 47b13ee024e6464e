"""aloa.QpSolver: warm-started solves of a control run's QPs give the same answers as cold
ones (and as the controller), with less work; bad sizes raise ValueError."""

from __future__ import annotations

import numpy as np
import pytest

import aloa

ARGS = ("Q", "p", "J", "d", "A", "b", "lower", "upper")


@pytest.fixture(scope="module")
def run_qps(pa10, window):
    """The QPs (and commands) of the first 3 s of fig3 at dt = 10 ms, replayed in order."""
    traj = aloa.simulate(pa10, window, path="circle", duration=3.0, dt=0.01)
    start = pa10.tip_position(pa10.q0)
    r, dr, ddr = aloa.paths.circle().sample(traj.t, start)
    ctrl = aloa.Controller(pa10, window)
    out = []
    for k in range(len(traj)):
        step = ctrl.step(traj.q[k], traj.dq[k], r[k], dr[k], ddr[k])
        out.append((ctrl.last_qp(), step.ddq))
    assert any(qp["n_ineq"] > 0 for qp, _ in out), "no obstacle row in the sequence"
    return out


def test_last_qp_names_rows_by_pair(run_qps):
    for qp, _ in run_qps:
        keys = qp["row_keys"]
        assert len(keys) == qp["n_ineq"] == len(qp["b"])
        assert len(set(keys)) == len(keys)


def test_warm_solves_match_cold_solves_and_the_controller_with_less_work(pa10, run_qps):
    warm = aloa.QpSolver(pa10.dof, 3, 4 * 1)
    cold_iters = warm_iters = 0
    worst_cold = worst_ctrl = 0.0
    for qp, ddq in run_qps:
        args = {k: qp[k] for k in ARGS}
        w = warm.solve(**args, row_keys=qp["row_keys"])
        c = aloa.solve_qp(**args)
        assert w.status == c.status == "solved"
        assert w.residual <= 1e-9 and w.nu.shape == (qp["n_ineq"],) and w.mu.shape == (3,)
        worst_cold = max(worst_cold, np.abs(w.x - c.x).max())
        worst_ctrl = max(worst_ctrl, np.abs(w.x - ddq).max())
        warm_iters += w.iterations
        cold_iters += c.iterations
    assert worst_cold <= 1e-8 and worst_ctrl <= 1e-8, (worst_cold, worst_ctrl)
    assert warm_iters < cold_iters, (warm_iters, cold_iters)


def test_clarabel_kind_solves_the_same_qps(pa10, run_qps):
    s = aloa.QpSolver(pa10.dof, 3, 4, solver="clarabel")
    assert s.solver == "clarabel" and (s.n, s.m_eq, s.max_ineq) == (8, 3, 4)
    for qp, ddq in run_qps[::20]:
        res = s.solve(**{k: qp[k] for k in ARGS})
        assert res.status == "solved" and res.solver == "clarabel"
        np.testing.assert_allclose(res.x, ddq, atol=1e-7)


def test_reset_forgets_the_warm_start(pa10, run_qps):
    qp = next(qp for qp, _ in run_qps if qp["n_ineq"] > 0)
    args = {k: qp[k] for k in ARGS}
    s = aloa.QpSolver(pa10.dof, 3, 4)
    first = s.solve(**args)
    s.reset()
    again = s.solve(**args)
    assert again.iterations == first.iterations
    np.testing.assert_array_equal(again.x, first.x)


def test_sizes_are_checked_against_the_solver(pa10, run_qps):
    qp = next(qp for qp, _ in run_qps if qp["n_ineq"] > 0)
    args = {k: qp[k] for k in ARGS}
    s = aloa.QpSolver(pa10.dof, 3, 1)
    with pytest.raises(ValueError, match="row_keys"):
        s.solve(**args, row_keys=[1, 2])
    with pytest.raises(ValueError, match=r"^A: expected at most 0 rows"):
        aloa.QpSolver(pa10.dof, 3, 0).solve(**args)
    with pytest.raises(ValueError, match=r"^J: expected 2 rows"):
        aloa.QpSolver(pa10.dof, 2, 1).solve(**args)
    with pytest.raises(ValueError, match=r"^Q: expected 7 rows"):
        aloa.QpSolver(7, 3, 1).solve(**args)
    with pytest.raises(ValueError, match="tol"):
        aloa.QpSolver(8, 3, 1, tol=-1.0)
    with pytest.raises(ValueError, match="solver"):
        aloa.QpSolver(8, 3, 1, solver="osqp")
