"""aloa.Controller: one step's QP is the one SPEC §1 describes, and its output solves it."""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest

import aloa

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "reference"))
import aloa_reference as reference


def paper_reference(robot, t=0.0):
    start = robot.tip_position(robot.q0)
    return aloa.paths.circle().evaluate(t, start)


def mid_run_state(robot, scene, t=3.0):
    """A state the ALOA controller reaches along the circle, and the reference there."""
    traj = aloa.simulate(robot, scene, path="circle", duration=t, dt=0.01)
    start = robot.tip_position(robot.q0)
    return traj.q[-1], traj.dq[-1], aloa.paths.circle().evaluate(traj.t[-1], start)


def check_solves(qp, x):
    np.testing.assert_allclose(qp["J"] @ x, qp["d"], atol=1e-8)
    assert (qp["A"] @ x <= qp["b"] + 1e-9).all()
    assert (x >= qp["lower"] - 1e-9).all() and (x <= qp["upper"] + 1e-9).all()
    # The same QP through solve_qp gives the same answer.
    again = aloa.solve_qp(**{k: qp[k] for k in ("Q", "p", "J", "d", "A", "b", "lower", "upper")})
    np.testing.assert_allclose(again.x, x, atol=1e-7)


def test_aloa_first_step_builds_the_spec_qp_and_solves_it(pa10, window):
    ctrl = aloa.Controller(pa10, window, scheme="aloa", solver="pc")
    r, dr, ddr = paper_reference(pa10)
    q, dq = pa10.q0, np.zeros(8)
    out = ctrl.step(q, dq, r, dr, ddr)
    assert out.status == "solved" and out.ddq.shape == (8,)
    assert out.active_pairs == 1  # only the forearm is within d_outer of the window at q0
    assert out.min_distance == pytest.approx(0.09, abs=1e-9)
    assert out.tracking_error == pytest.approx(np.linalg.norm(pa10.tip_position(q) - r))
    qp = ctrl.last_qp()
    assert set(qp) >= {"Q", "p", "J", "d", "A", "b", "lower", "upper", "n_ineq"}
    np.testing.assert_allclose(qp["Q"], np.eye(8))
    np.testing.assert_allclose(qp["p"], np.zeros(8))
    np.testing.assert_allclose(qp["J"], pa10.jacobian(q), atol=1e-12)
    # eq. 6 with dq = 0: d = ddr - beta (fk(q) - r).
    np.testing.assert_allclose(qp["d"], ddr - 1.75 * (pa10.tip_position(q) - r), atol=1e-12)
    assert qp["A"].shape == (1, 8) and qp["b"].shape == (1,) and qp["n_ineq"] == 1
    # eq. 13 at rest: the acceleration limits bind.
    np.testing.assert_allclose(qp["upper"], pa10.ddq_max)
    check_solves(qp, out.ddq)


def test_eq13_bounds_past_the_limits_match_the_independent_reference(pa10):
    # Joints inside their margins, over their velocity limits, and one within them: the
    # clamp into [ddq_min, ddq_max] (SPEC §1's deviation) on both sides.
    q = pa10.q0.copy()
    q[1] = pa10.q_max[1] - 0.02
    q[3] = pa10.q_min[3] + 0.05
    dq = np.zeros(8)
    dq[0] = pa10.dq_max[0] + 0.4
    dq[2] = pa10.dq_min[2] - 0.1
    dq[5] = 0.3
    ctrl = aloa.Controller(pa10, aloa.Scene(), scheme="aloa")
    ctrl.step(q, dq, *paper_reference(pa10))
    qp = ctrl.last_qp()
    lo, up = reference.bounds(q, dq)
    np.testing.assert_allclose(qp["lower"], lo, rtol=0, atol=1e-15)
    np.testing.assert_allclose(qp["upper"], up, rtol=0, atol=1e-15)
    assert qp["upper"][1] == qp["lower"][1] == pa10.ddq_min[1]
    assert qp["upper"][0] == qp["lower"][0] == pa10.ddq_min[0]


def test_aloa_mid_run_step_solves_its_qp(pa10, window):
    q, dq, (r, dr, ddr) = mid_run_state(pa10, window)
    ctrl = aloa.Controller(pa10, window, scheme="aloa")
    out = ctrl.step(q, dq, r, dr, ddr)
    qp = ctrl.last_qp()
    assert out.status == "solved" and qp["A"].shape == (out.active_pairs, 8)
    J = pa10.jacobian(q)
    jdot_dq = pa10.bias_acceleration(q, dq)
    d = ddr - jdot_dq - 1.75 * (J @ dq - dr) - 1.75 * (pa10.tip_position(q) - r)
    np.testing.assert_allclose(qp["d"], d, atol=1e-12)
    check_solves(qp, out.ddq)


def test_man_step_is_the_pseudo_inverse_solution(pa10, window):
    ctrl = aloa.Controller(pa10, window, scheme="man")
    r, dr, ddr = paper_reference(pa10, t=2.0)
    dq = np.full(8, 0.05)
    out = ctrl.step(pa10.q0, dq, r, dr, ddr)
    qp = ctrl.last_qp()
    np.testing.assert_allclose(out.ddq, np.linalg.pinv(qp["J"]) @ qp["d"], atol=1e-10)
    assert qp["A"].shape == (0, 8) and out.iterations == 0


def test_clarabel_and_pc_controllers_agree(pa10, window):
    q, dq, (r, dr, ddr) = mid_run_state(pa10, window)
    outs = [
        aloa.Controller(pa10, window, solver=s).step(q, dq, r, dr, ddr) for s in ("pc", "clarabel")
    ]
    assert [o.status for o in outs] == ["solved", "solved"]
    np.testing.assert_allclose(outs[0].ddq, outs[1].ddq, atol=1e-6)


def test_clarabel_controller_honours_tol_and_max_iter(pa10, window):
    q, dq, (r, dr, ddr) = mid_run_state(pa10, window)
    full = aloa.Controller(pa10, window, solver="clarabel").step(q, dq, r, dr, ddr)
    assert full.status == "solved" and full.iterations > 2
    # One interior-point iteration cannot solve the step QP or the relaxed one: the cap
    # reaches Clarabel, and the controller brakes.
    capped = aloa.Controller(pa10, window, solver="clarabel", max_iter=1, on_failure="brake")
    assert capped.step(q, dq, r, dr, ddr).status == "max_iterations"
    assert capped.settings["max_iter"] == 1
    loose = aloa.Controller(pa10, window, solver="clarabel", tol=1e-3)
    out = loose.step(q, dq, r, dr, ddr)
    assert out.status == "solved" and out.iterations < full.iterations
    assert loose.settings["tol"] == 1e-3


@pytest.mark.parametrize("scheme", ["cbf", "aloa"])
def test_a_step_budget_that_ran_out_says_so_and_keeps_the_bounds(pa10, window, scheme):
    q, dq, (r, dr, ddr) = mid_run_state(pa10, window)
    # 1 ns: spent before the solver starts.
    ctrl = aloa.Controller(pa10, window, scheme=scheme, deadline_us=1e-3)
    assert ctrl.settings["deadline_us"] == 1e-3
    out = ctrl.step(q, dq, r, dr, ddr)
    assert out.status == "max_time"
    qp = ctrl.last_qp()
    assert np.all(np.isfinite(out.ddq))
    assert np.all(out.ddq >= qp["lower"] - 1e-12) and np.all(out.ddq <= qp["upper"] + 1e-12)
    # A generous budget changes nothing; infinity is none.
    full = aloa.Controller(pa10, window, scheme=scheme).step(q, dq, r, dr, ddr)
    generous = aloa.Controller(pa10, window, scheme=scheme, deadline_us=1e9)
    assert generous.step(q, dq, r, dr, ddr).ddq.tolist() == full.ddq.tolist()
    assert aloa.Controller(pa10, window, deadline_us=np.inf).settings["deadline_us"] == np.inf
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="deadline_us"):
            aloa.Controller(pa10, window, deadline_us=bad)


def test_settings_are_applied_and_reported(pa10, window):
    assert aloa.Controller(pa10, window).settings["scheme"] == "cbf"  # the default
    ctrl = aloa.Controller(
        pa10,
        window,
        scheme="aloa",  # eq. 6 as the paper states it, checked below
        alpha=2.0,
        beta=3.0,
        kp=20,
        kv=30,
        margin=0.05,
        d_inner=0.04,
        d_outer=0.2,
        tol=1e-8,
        max_iter=500,
        on_failure="brake",
    )
    s = ctrl.settings
    assert (s["alpha"], s["beta"], s["kp"], s["kv"]) == (2.0, 3.0, 20.0, 30.0)
    assert (s["margin"], s["d_inner"], s["d_outer"]) == (0.05, 0.04, 0.2)
    assert (s["tol"], s["max_iter"], s["on_failure"]) == (1e-8, 500, "brake")
    assert (s["scheme"], s["solver"]) == ("aloa", "pc")
    r, dr, ddr = paper_reference(pa10)
    ctrl.step(pa10.q0, np.zeros(8), r, dr, ddr)
    np.testing.assert_allclose(ctrl.last_qp()["d"], ddr - 3.0 * (pa10.tip_position(pa10.q0) - r))
    assert set(aloa.SETTING_NAMES) >= {
        "alpha",
        "beta",
        "kp",
        "kv",
        "margin",
        "d_inner",
        "d_outer",
        "tol",
        "max_iter",
        "on_failure",
    }


def test_moving_the_obstacle_through_the_controller(pa10):
    ctrl = aloa.Controller(pa10, aloa.Scene([aloa.Point([0.0, 0.0, 0.0])]))
    r, dr, ddr = paper_reference(pa10)
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.0, 5.0]
    ctrl.set_obstacle_pose(0, pose)
    assert ctrl.step(pa10.q0, np.zeros(8), r, dr, ddr).active_pairs == 0
    pose[:3, 3] = [-0.318198, 0.05, 0.318198]  # 5 cm from the elbow
    ctrl.set_obstacle_pose(0, pose)
    assert ctrl.scene.obstacles[0].pose[1, 3] == pytest.approx(0.05)
    out = ctrl.step(pa10.q0, np.zeros(8), r, dr, ddr)
    assert out.active_pairs >= 1 and out.min_distance == pytest.approx(0.05, abs=1e-6)
    ctrl.reset()
