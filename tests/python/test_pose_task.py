"""task="pose": the controller's six tracking rows are the tip's position and angular
Jacobians, the pose task turns the tip to a path's orientation under every scheme, and the
position task (the paper's) leaves the orientation alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

import aloa


def _rot(axis, angle):
    """Rodrigues' formula, independent of aloa's rotation code."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def _angle(r1, r2):
    return math.acos(np.clip((np.trace(r1 @ r2.T) - 1) / 2, -1, 1))


def test_pose_rows_are_the_position_and_angular_jacobians():
    robot = aloa.Robot.pa10()
    rng = np.random.default_rng(0)
    q = robot.q0 + rng.uniform(-0.3, 0.3, robot.dof)
    dq = rng.uniform(-0.2, 0.2, robot.dof)
    ctrl = aloa.Controller(robot, aloa.Scene([]), scheme="man", task="pose")
    assert ctrl.settings["task"] == "pose"
    r0 = robot.tip_pose(q)[:3, :3]
    goal = _rot([0, 1, 0], 0.3) @ r0
    out = ctrl.step(q, dq, robot.tip_position(q), np.zeros(3), np.zeros(3), goal)
    qp = ctrl.last_qp()
    assert qp["J"].shape == (6, robot.dof)
    np.testing.assert_allclose(qp["J"][:3], robot.jacobian(q), atol=1e-12)
    np.testing.assert_allclose(qp["J"][3:], robot.angular_jacobian(q), atol=1e-12)
    # MAN meets all six rows.
    np.testing.assert_allclose(qp["J"] @ out.ddq, qp["d"], atol=1e-9)
    assert out.orientation_error == pytest.approx(0.3, abs=1e-9)
    # Under the paper's position task there are three rows and no orientation error.
    pos = aloa.Controller(robot, aloa.Scene([]), scheme="man")
    out = pos.step(q, dq, robot.tip_position(q), np.zeros(3), np.zeros(3), goal)
    assert pos.last_qp()["J"].shape == (3, robot.dof) and out.orientation_error == 0.0


def test_step_refuses_rates_without_an_orientation_and_bad_rotations():
    robot = aloa.Robot.pa10()
    ctrl = aloa.Controller(robot, aloa.Scene([]), task="pose")
    q, z = robot.q0, np.zeros(3)
    tip = robot.tip_position(q)
    with pytest.raises(ValueError, match="orientation"):
        ctrl.step(q, np.zeros(robot.dof), tip, z, z, omega=z)
    with pytest.raises(ValueError, match="orientation"):
        ctrl.step(q, np.zeros(robot.dof), tip, z, z, 2 * np.eye(3))
    with pytest.raises(ValueError, match="task"):
        aloa.Controller(robot, aloa.Scene([]), task="orientation")


@pytest.mark.parametrize("scheme", ["man", "aloa", "cbf"])
def test_simulate_turns_the_tip_to_the_paths_orientation(scheme):
    robot = aloa.Robot.pa10()
    r0 = robot.tip_pose(robot.q0)[:3, :3]
    goal = _rot([0.3, -0.35, 0.2], 0.5) @ r0
    # The PA10's joints accelerate at most 0.3 rad/s²: a slow turn, then a hold.
    path = aloa.Path.hold(10.0).with_orientations([6.0], goal[None])
    tr = aloa.simulate(robot, aloa.Scene([]), path, scheme=scheme, dt=0.01, task="pose")
    assert tr.orientation_error.shape == (len(tr),)
    assert tr.orientation_error[0] == pytest.approx(0.0, abs=1e-12)
    end = robot.tip_pose(tr.q[-1])[:3, :3]
    assert _angle(end, goal) < 1e-4
    assert tr.orientation_error[-1] < 1e-4
    assert tr.error.max() < 1e-3
    # The position task does not turn the tip.
    held = aloa.simulate(robot, aloa.Scene([]), path, scheme=scheme, dt=0.01)
    assert held.orientation_error.shape == (0,)
    assert _angle(robot.tip_pose(held.q[-1])[:3, :3], r0) < 0.05
