"""aloa.solve_qp against the clarabel Python package on seeded random feasible QPs."""

from __future__ import annotations

import numpy as np
import pytest

import aloa

clarabel = pytest.importorskip("clarabel")
sparse = pytest.importorskip("scipy.sparse")


def random_feasible_qp(rng: np.random.Generator) -> dict[str, np.ndarray]:
    """A strictly convex QP with a known feasible point x0 (so it is feasible)."""
    n = int(rng.integers(2, 11))
    m = int(rng.integers(0, min(3, n - 1) + 1))
    k = int(rng.integers(0, 7))
    m_half = rng.normal(size=(n, n))
    x0 = rng.normal(size=n)
    J = rng.normal(size=(m, n))
    A = rng.normal(size=(k, n))
    return {
        "Q": m_half @ m_half.T + 0.1 * np.eye(n),
        "p": rng.normal(size=n) * 3,
        "J": J,
        "d": J @ x0,
        "A": A,
        "b": A @ x0 + rng.uniform(0, 0.5, size=k),
        "lower": x0 - rng.uniform(0.05, 1.0, size=n),
        "upper": x0 + rng.uniform(0.05, 1.0, size=n),
    }


def clarabel_solution(qp: dict[str, np.ndarray]) -> np.ndarray:
    """The same QP in Clarabel's conic form: J x + s = d (zero cone), rows and bounds >= 0."""
    n = len(qp["p"])
    eye = np.eye(n)
    a_ineq = np.vstack([qp["A"], eye, -eye])
    b_ineq = np.concatenate([qp["b"], qp["upper"], -qp["lower"]])
    a_all = sparse.csc_matrix(np.vstack([qp["J"], a_ineq]))
    b_all = np.concatenate([qp["d"], b_ineq])
    cones = [clarabel.NonnegativeConeT(len(b_ineq))]
    if len(qp["d"]):
        cones.insert(0, clarabel.ZeroConeT(len(qp["d"])))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = 1e-12
    settings.tol_feas = 1e-12
    settings.max_iter = 400
    P = sparse.csc_matrix(np.triu(qp["Q"]))
    solution = clarabel.DefaultSolver(P, qp["p"], a_all, b_all, cones, settings).solve()
    assert "Solved" in str(solution.status), solution.status
    return np.asarray(solution.x)


@pytest.mark.parametrize("solver", ["pc", "clarabel"])
def test_solve_qp_agrees_with_clarabel_package_on_random_feasible_qps(solver, rng):
    worst = 0.0
    for _ in range(60):
        qp = random_feasible_qp(rng)
        res = aloa.solve_qp(**qp, solver=solver)
        assert res.status == "solved", (res, qp)
        worst = max(worst, np.abs(res.x - clarabel_solution(qp)).max())
        assert res.x.dtype == np.float64 and res.x.shape == qp["p"].shape
    assert worst <= 1e-6


def test_solve_qp_meets_its_kkt_conditions(rng):
    qp = random_feasible_qp(rng)
    res = aloa.solve_qp(**qp, tol=1e-10)
    x = res.x
    assert res.status == "solved" and res.residual <= 1e-10 and res.iterations >= 1
    np.testing.assert_allclose(qp["J"] @ x, qp["d"], atol=1e-8)
    assert (qp["A"] @ x <= qp["b"] + 1e-8).all()
    assert (x >= qp["lower"] - 1e-10).all() and (x <= qp["upper"] + 1e-10).all()
    assert (res.nu >= 0).all() and res.nu.shape == (len(qp["b"]),)
    assert res.mu.shape == (len(qp["d"]),)


def test_unconstrained_qp_is_the_closed_form_minimiser(rng):
    m_half = rng.normal(size=(4, 4))
    Q = m_half @ m_half.T + np.eye(4)
    p = rng.normal(size=4)
    res = aloa.solve_qp(Q, p)
    np.testing.assert_allclose(res.x, np.linalg.solve(Q, -p), atol=1e-8)


def test_infeasible_qp_says_so_instead_of_raising():
    # x1 >= 1 and x1 <= 0: crossed bounds.
    res = aloa.solve_qp(np.eye(2), np.zeros(2), lower=[1.0, -1.0], upper=[0.0, 1.0])
    assert res.status == "infeasible"
    assert np.isfinite(res.x).all()


def test_fortran_ordered_and_integer_inputs_are_accepted(rng):
    qp = random_feasible_qp(rng)
    ref = aloa.solve_qp(**qp)
    qp_f = dict(qp, Q=np.asfortranarray(qp["Q"]), A=np.asfortranarray(qp["A"]))
    np.testing.assert_allclose(aloa.solve_qp(**qp_f).x, ref.x, atol=1e-12)
    res = aloa.solve_qp(np.eye(3, dtype=int), [1, 2, 3], upper=[0, 0, 0])
    np.testing.assert_allclose(res.x, [-1, -2, -3], atol=1e-9)


@pytest.mark.parametrize("solver", ["pc", "clarabel"])
def test_deadline_us_cuts_a_solve_short_and_says_so(rng, solver):
    qp = random_feasible_qp(rng)
    while len(qp["b"]) == 0:
        qp = random_feasible_qp(rng)
    # 1 ns has passed before the first iteration; a generous budget changes nothing.
    short = aloa.solve_qp(**qp, solver=solver, deadline_us=1e-3)
    assert short.status == "max_time" and np.isfinite(short.x).all()
    generous = aloa.solve_qp(**qp, solver=solver, deadline_us=1e9)
    assert generous.status == "solved"
    np.testing.assert_array_equal(generous.x, aloa.solve_qp(**qp, solver=solver).x)
    kept = aloa.QpSolver(len(qp["p"]), len(qp["d"]), len(qp["b"]), deadline_us=1e-3)
    assert kept.solve(**qp).status == "max_time"
    # Infinity is no budget, as for a Controller.
    assert aloa.solve_qp(**qp, solver=solver, deadline_us=np.inf).status == "solved"
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="deadline_us"):
            aloa.solve_qp(**qp, solver=solver, deadline_us=bad)
