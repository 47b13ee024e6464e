"""IK for goals (`aloa.solve_ik`) on example-robot-data's Panda, UR5 and xArm7 with their
collision meshes, among boxes:

* every solution's tip pose, by Pinocchio's forward kinematics, meets the goal within its
  tolerances; each lies within the joint limits;
* every solution is clear: coal's distance from the URDF's collision *meshes* of the
  checked links to the boxes is at least the clearance (aloa checks hulls that contain
  them);
* solutions come cheapest first; the current `q`'s own pose is found at distance ~0;
* an out-of-reach goal raises IkUnreachable, a goal inside a box IkInCollision, both with
  the closest pose (checked by Pinocchio); NaN goals and tolerances <= 0 raise ValueError;
  Ctrl-C raises aloa.Interrupted with what was found.
"""

from __future__ import annotations

import os
import signal
import threading

import numpy as np
import pytest

import aloa
from aloa.planning import PoseGoal, PositionGoal
from planning_refs import MeshArm, box, load_arm, rotation_angle

pytest.importorskip("coal")
pytest.importorskip("pinocchio")

CLEARANCE = 0.01


@pytest.fixture(scope="module", params=["panda", "ur5", "xarm7"])
def arm(request):
    robot = load_arm(request.param)
    return request.param, robot, MeshArm(request.param, robot)


def table_and_shelf(robot):
    """A table under the arm's reach and a shelf board beside it."""
    base = robot.tip_pose(robot.q0)[:3, 3]
    items = [
        box([0.0, 0.0, -0.1], [0.8, 0.8, 0.03]),
        box([0.45, -0.45, base[2] * 0.6], [0.25, 0.12, 0.015], yaw=0.4),
    ]
    return aloa.Scene([o for o, _ in items]), [b for _, b in items]


def test_solutions_meet_pose_goals_by_pinocchio_and_clear_by_coal(arm):
    name, robot, mesh = arm
    scene, boxes = table_and_shelf(robot)
    checker = aloa.StateChecker(robot, scene, clearance=CLEARANCE)
    rng = np.random.default_rng(3)
    lo, hi = np.maximum(robot.q_min, -np.pi), np.minimum(robot.q_max, np.pi)
    goals_met = 0
    for _ in range(6):
        # A goal the arm can reach clear of everything: a valid state's pose, by Pinocchio.
        for _ in range(200):
            target = rng.uniform(lo, hi)
            if checker.is_valid(target):
                break
        else:
            pytest.fail(f"{name}: no valid state in 200 draws")
        pose = mesh.tip_pose(target)
        goal = PoseGoal.from_matrix(pose, position_tolerance=1e-3, angle_tolerance=1e-2)
        solutions = aloa.solve_ik(robot, scene, goal, robot.q0, clearance=CLEARANCE)
        assert solutions, name
        goals_met += 1
        costs = [s.cost for s in solutions]
        assert costs == sorted(costs)
        for s in solutions[:3]:
            reached = mesh.tip_pose(s.q)
            assert np.linalg.norm(reached[:3, 3] - pose[:3, 3]) <= 1e-3
            assert rotation_angle(reached[:3, :3], pose[:3, :3]) <= 1e-2
            assert np.all(s.q >= robot.q_min) and np.all(s.q <= robot.q_max)
            assert s.verdict.valid and s.clearance >= CLEARANCE
            assert mesh.box_distance(s.q, boxes) >= CLEARANCE - 1e-6, name
    assert goals_met == 6


def test_position_goals_and_the_current_pose(arm):
    _, robot, mesh = arm
    scene = aloa.Scene([])
    here = mesh.tip_pose(robot.q0)
    # The current pose: the current q itself, at no joint distance.
    best = aloa.solve_ik(robot, scene, PoseGoal.from_matrix(here), robot.q0)[0]
    assert best.joint_distance < 1e-2 and best.seed_index == 0
    goal = PositionGoal(here[:3, 3] + [0.05, -0.05, 0.05], tolerance=5e-4)
    for s in aloa.solve_ik(robot, scene, goal, robot.q0):
        assert np.linalg.norm(mesh.tip_pose(s.q)[:3, 3] - goal.position) <= 5e-4
        assert s.angle_error == 0.0


def test_out_of_reach_and_in_collision_goals_raise_with_the_closest_pose(arm):
    _, robot, mesh = arm
    here = mesh.tip_pose(robot.q0)
    far = PositionGoal([3.0, 0.0, 0.5])
    with pytest.raises(aloa.IkUnreachable) as e:
        aloa.solve_ik(robot, aloa.Scene([]), far, robot.q0, random_seeds=8)
    err = e.value
    assert isinstance(err, aloa.IkError) and isinstance(err, aloa.AloaError)
    assert np.allclose(mesh.tip_pose(err.closest_q), err.closest_pose, atol=1e-9)
    assert err.position_error == pytest.approx(
        np.linalg.norm(err.closest_pose[:3, 3] - far.position), abs=1e-9
    )
    assert err.position_error > 1.0
    # A box around the current tip: the pose is reachable only in collision.
    blocker, _ = box(here[:3, 3], [0.06, 0.06, 0.06])
    with pytest.raises(aloa.IkInCollision) as e:
        aloa.solve_ik(robot, aloa.Scene([blocker]), PoseGoal.from_matrix(here), robot.q0)
    assert e.value.verdict.violation == "obstacle"
    assert e.value.position_error <= 1e-3
    assert np.allclose(mesh.tip_pose(e.value.closest_q), e.value.closest_pose, atol=1e-9)


def test_bad_goals_are_value_errors():
    robot = load_arm("panda")
    with pytest.raises(ValueError, match="finite"):
        PoseGoal([np.nan, 0, 0], np.eye(3))
    with pytest.raises(ValueError, match="position_tolerance"):
        PoseGoal([0.3, 0, 0.5], np.eye(3), position_tolerance=0.0)
    with pytest.raises(ValueError, match="angle_tolerance"):
        PoseGoal([0.3, 0, 0.5], np.eye(3), angle_tolerance=-1.0)
    with pytest.raises(ValueError, match="tolerance"):
        PositionGoal([0.3, 0, 0.5], tolerance=float("nan"))
    with pytest.raises(ValueError, match="rotation"):
        PoseGoal([0.3, 0, 0.5], 2 * np.eye(3))
    with pytest.raises(ValueError):
        aloa.solve_ik(robot, aloa.Scene([]), PositionGoal([0.3, 0, 0.5]), [np.nan] * 7)
    with pytest.raises(TypeError):
        aloa.solve_ik(robot, aloa.Scene([]), [0.3, 0, 0.5])


def test_ctrl_c_during_ik_keeps_what_it_found():
    robot = load_arm("panda")
    far = PositionGoal([3.0, 0.0, 0.5])
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(aloa.Interrupted) as e:
            aloa.solve_ik(robot, aloa.Scene([]), far, robot.q0, random_seeds=1_000_000)
    finally:
        timer.cancel()
    assert isinstance(e.value, KeyboardInterrupt)
    assert e.value.solutions == []
    assert e.value.closest_q.shape == (7,) and e.value.position_error > 1.0


def test_when_few_seeds_find_only_colliding_solutions_more_seeds_find_clear_ones():
    """The reach benchmark's xArm7 shelf goal 13: its 30 seeds reach the pose only within
    the margin; the search then runs again with more seeds and finds solutions that the
    checker passes and that Pinocchio puts on the pose. The goal is reachable clear (the
    problem's own q_goal keeps 2 cm, by aloa's distance)."""
    import aloa.problems as problems

    problem = problems.generate("xarm7", "all", 0, n=1, first=13)[0]
    robot = problems.arm("xarm7").aloa_robot()
    scene = problem.scene()
    goal = PoseGoal.from_matrix(np.array(problem.goal), position_tolerance=2e-3,
                                angle_tolerance=0.02)  # fmt: skip
    kept = aloa.StateChecker(robot, scene, clearance=0.02, self_clearance=0.003)
    assert kept.check(np.array(problem.q_goal)).valid
    options = {"clearance": 0.02, "self_clearance": 0.003}
    with pytest.raises(aloa.IkInCollision):
        aloa.solve_ik(robot, scene, goal, np.array(problem.q_start), more_seeds=0, **options)
    solutions = aloa.solve_ik(robot, scene, goal, np.array(problem.q_start), **options)
    body = problems.body_of("xarm7")
    for s in solutions:
        assert kept.check(s.q).valid
        pose = body.hand_pose(s.q)
        assert np.linalg.norm(pose[:3, 3] - goal.position) <= 2e-3
    with pytest.raises(ValueError, match="more_seeds"):
        aloa.solve_ik(robot, scene, goal, more_seeds=-1)
