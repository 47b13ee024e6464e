"""aloa.reach: plan, execute under cbf, replan — judged by coal on the URDF's collision meshes
(not aloa's hulls), Pinocchio's forward kinematics, and the record itself (the integration
of SPEC §6, the jerk recomputed from the commands)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import aloa
from aloa._run import finite_json
from aloa.planning import JointGoal, PoseGoal, PositionGoal
from planning_refs import MeshArm, box, load_arm, rotation_angle

pytest.importorskip("ompl")
pytest.importorskip("coal")

D_INNER = 0.01  # the barrier's distance (m): below the scenes' gaps


@pytest.fixture(scope="module")
def panda():
    robot = load_arm("panda")
    return robot, MeshArm("panda", robot)


def clutter():
    """A table top, a shelf board between the start and the goal, a box on the table."""
    items = [
        box([0.5, 0.0, 0.12], [0.35, 0.6, 0.02]),
        box([0.45, 0.3, 0.5], [0.2, 0.015, 0.25]),
        box([0.55, -0.25, 0.2], [0.06, 0.06, 0.06], yaw=0.4),
    ]
    return aloa.Scene([o for o, _ in items]), [b for _, b in items]


def goal_config(robot):
    q = robot.q0.copy()
    q[0] += 1.4
    return q


def mesh_distances(mesh, q_rows, boxes_at):
    """coal's smallest distance between the meshes and the boxes at each row."""
    return np.array([mesh.box_distance(q, boxes_at(k)) for k, q in q_rows])


def test_a_pose_goal_through_clutter_is_reached_clear_by_coal_on_the_pose_by_pinocchio(panda):
    robot, mesh = panda
    scene, boxes = clutter()
    target = robot.tip_pose(goal_config(robot))
    goal = PoseGoal.from_matrix(target, position_tolerance=1e-3, angle_tolerance=1e-2)
    res = aloa.reach(robot, scene, goal, seed=3, timeout=10.0, d_inner=D_INNER)
    assert res.status == "reached" and res.reached, res
    assert res.plans[0].reason == "start" and res.plans[0].plan.solved
    # The final pose, by Pinocchio: within the goal's tolerances, the arm at rest.
    final = mesh.tip_pose(res.q[-1])
    assert np.linalg.norm(final[:3, 3] - target[:3, 3]) <= 1e-3
    assert rotation_angle(final[:3, :3], target[:3, :3]) <= 1e-2
    assert abs(res.position_error - np.linalg.norm(final[:3, 3] - target[:3, 3])) < 1e-9
    assert np.max(np.abs(res.dq[-1])) <= 0.01
    # No collision along the recorded q, by coal on the meshes; a mesh lies inside its hull,
    # so coal's distance is never below aloa's.
    rows = list(enumerate(res.q))[::5]
    coal_d = mesh_distances(mesh, rows, lambda k: boxes)
    assert coal_d.min() > 0.0, coal_d.min()
    assert np.all(coal_d >= res.min_distances[::5] - 1e-6)
    assert res.min_distance >= D_INNER
    # The record is the integration of its commands (SPEC §6).
    dt = res.t[1] - res.t[0]
    q_next = res.q[:-1] + res.dq[:-1] * dt + 0.5 * dt * dt * res.ddq[:-1]
    assert np.allclose(res.q[1:], q_next, atol=1e-12)
    assert np.allclose(res.dq[1:], res.dq[:-1] + res.ddq[:-1] * dt, atol=1e-12)
    # The numbers: the jerk from the commands, the path length, the time to reach.
    jerk = np.max(np.abs(np.diff(res.ddq, axis=0)), axis=1) / dt
    assert res.jerk_max == pytest.approx(jerk.max(), rel=1e-9)
    length = np.linalg.norm(np.diff(res.q, axis=0), axis=1).sum()
    assert res.path_length == pytest.approx(length, rel=1e-12)
    assert res.plans[0].started <= res.time_to_reach <= res.duration
    s = res.summary()
    assert s["status"] == "reached" and s["replans"] == 0 and s["limits_respected"]
    assert json.dumps(finite_json(s), allow_nan=False)  # plain data
    assert set(res.phase) <= {"hold", "track", "brake"}
    # The planning hold: the arm held at the start for the plan's wall time.
    held = np.array(res.phase) == "hold"
    assert held.sum() * dt == pytest.approx(res.plans[0].hold_time, abs=1e-9)
    assert res.plans[0].hold_time >= res.plans[0].wall_time
    assert np.max(np.abs(res.q[held] - robot.q0)) < 1e-9
    # The viewer's record of the result: the plans' tip path as its desired path, by the
    # robot's own forward kinematics of the joint reference.
    from aloa.viewer import _record

    rec = _record(res, None, None)
    k = len(res.t) // 2
    assert np.allclose(rec.column("reference")[k], robot.tip_position(res.q_d[k]), atol=1e-12)
    assert "aloa.reach" in rec.title


def reach_past_box(robot, moving, goal, velocity, planning_hold):
    """``aloa.reach`` to the joint goal with ``moving`` (the scene's only obstacle) on a
    line at ``velocity``."""
    return aloa.reach(
        robot,
        aloa.Scene([moving]),
        JointGoal(goal),
        seed=1,
        timeout=30.0,
        d_inner=D_INNER,
        obstacle_trajectories={0: aloa.ObstacleTrajectory.line(velocity)},
        planning_hold=planning_hold,
    )


def box_distances(mesh, res, half):
    """coal's distance between the meshes and the moving box, every 4th recorded step."""
    poses = res.obstacle_poses[0]
    return mesh_distances(mesh, list(enumerate(res.q))[::4], lambda k: [(poses[k], half)])


def test_a_box_crossing_the_path_at_0_2_m_s_is_kept_off_and_the_goal_still_reached(panda):
    robot, mesh = panda
    goal = goal_config(robot)
    mid = robot.q0.copy()
    mid[0] += 0.7
    tip = robot.tip_pose(mid)[:3, 3]  # the middle of the arm's swing
    start = np.array([0.7, tip[1], tip[2]])
    half = np.array([0.05, 0.05, 0.05])
    moving, _ = box(start, half)
    velocity = np.array([-0.2, 0.0, 0.0])  # across the swing, at 0.2 m/s
    res = reach_past_box(robot, moving, goal, velocity, planning_hold=0.3)
    assert res.status == "reached", res
    poses = res.obstacle_poses[0]
    assert poses.shape == (len(res.t), 4, 4)
    assert np.allclose(poses[:, :3, 3], start + res.t[:, None] * velocity, atol=1e-12)
    coal_d = box_distances(mesh, res, half)
    assert coal_d.min() > 0.0, coal_d.min()
    assert np.all(coal_d >= res.min_distances[::4] - 1e-6)
    assert coal_d.min() < 0.1  # the box did come near: the test is not vacuous
    # It was replanned around, or the barrier acted.
    acted = sum(s != "solved" for s in res.step_status)
    assert res.replans >= 1 or acted > 0
    for p in res.plans[1:]:
        assert p.reason in ("invalid", "blocked") and p.t >= res.plans[0].started


def test_a_box_passing_through_the_goal_is_waited_for_not_called_unreachable(panda):
    """The box sits on the goal's hand position at the start and moves off at 0.1 m/s: the
    goal is not a valid state for the first second or so. The attempts that give no plan
    then wait ``retry_wait`` each (not counted as replans), and the goal is reached once
    the box has passed; coal keeps the meshes off the box all along. With
    ``max_replans=5`` and no wait (the behaviour before), the quick retries used up the
    replans and called the goal unreachable within a few simulated milliseconds."""
    robot, mesh = panda
    goal = goal_config(robot)
    tip = robot.tip_pose(goal)[:3, 3]
    half = np.array([0.05, 0.05, 0.05])
    parked, _ = box(tip, half)
    velocity = np.array([0.0, 0.1, 0.0])
    assert not aloa.StateChecker(robot, aloa.Scene([parked])).check(goal).valid
    res = reach_past_box(robot, parked, goal, velocity, planning_hold=0.05)
    assert res.status == "reached", (res.status, res.reason)
    retries = [p for p in res.plans if p.error is not None]
    assert retries, "the goal was never held by the box: the test is vacuous"
    # Each attempt that gave no plan was followed by a wait: the next one is later.
    for before, after in zip(res.plans, res.plans[1:]):
        if before.error is not None:
            assert after.t - before.t >= 0.25 - 1e-9, (before.t, after.t)
    coal_d = box_distances(mesh, res, half)
    assert coal_d.min() > 0.0, coal_d.min()


def test_in_a_still_scene_a_partial_plan_is_searched_again_not_followed():
    # An arm threaded through a ring it cannot leave, its goal beyond: every search stops
    # partway. The arm holds where it is while the next one, with twice the budget,
    # searches again, every second time with the retry planner.
    from test_planning_plan import ring_problem

    robot, scene, start, goal = ring_problem()
    res = aloa.reach(
        robot,
        scene,
        JointGoal(goal),
        q0=start,
        seed=5,
        timeout=10.0,
        plan_time=0.05,
        max_replans=4,
        d_inner=0.005,
        planning_hold=0.05,
    )
    assert res.status == "blocked" and not res.reached, res.reason
    partial = [p for p in res.plans if p.plan is not None and not p.plan.solved]
    assert len(partial) == len(res.plans) == 5
    # The case is what it means to be: searches that went partway and were kept.
    assert any(len(p.plan.waypoints) >= 2 for p in partial), [p.reason for p in res.plans]
    q, t = np.asarray(res.q), np.asarray(res.t)
    for record in res.plans:
        assert record.started is None and record.error.startswith("no plan"), record.error
    # Held, not moved, through every search.
    assert np.abs(q - start).max() < 1e-3
    assert [p.reason for p in res.plans] == ["start"] + ["retry"] * 4
    assert [p.plan.planner for p in res.plans] == ["RRTConnect", "BKPIECE1"] * 2 + ["RRTConnect"]
    assert t[-1] > 0.0


def test_goals_out_of_reach_or_in_collision_are_statuses_with_the_typed_error(panda):
    robot, _ = panda
    scene, _ = clutter()
    far = aloa.reach(robot, scene, PositionGoal([3.0, 0.0, 0.5]), d_inner=D_INNER)
    assert far.status == "unreachable" and isinstance(far.error, aloa.IkUnreachable)
    assert far.error.position_error > 1.0
    in_table = aloa.reach(robot, scene, PositionGoal([0.5, 0.0, 0.12]), d_inner=D_INNER)
    assert in_table.status == "unreachable" and isinstance(in_table.error, aloa.IkInCollision)
    q_bad = np.array([0.0, 1.5, 0.0, -0.5, 0.0, 1.5, 0.0])
    assert aloa.StateChecker(robot, scene).check(q_bad).violation == "obstacle"
    joint = aloa.reach(robot, scene, JointGoal(q_bad), d_inner=D_INNER)
    assert joint.status == "unreachable"
    assert isinstance(joint.error, aloa.planning.InvalidGoal)
    for r in (far, in_table, joint):
        assert not r.reached and r.time_to_reach is None and r.reason


def test_a_start_in_collision_is_invalid_start(panda):
    robot, _ = panda
    inside = aloa.Box(robot.tip_pose(robot.q0)[:3, 3], [0.05, 0.05, 0.05])
    res = aloa.reach(robot, aloa.Scene([inside]), JointGoal(goal_config(robot)), d_inner=D_INNER)
    assert res.status == "invalid_start"
    assert isinstance(res.error, aloa.planning.InvalidStart)
    assert res.error.verdict.min_distance < 0


def test_bad_input_is_a_value_error(panda):
    robot, _ = panda
    scene = aloa.Scene([])
    tip = robot.tip_pose(robot.q0)
    with pytest.raises(ValueError, match="position"):
        aloa.reach(robot, scene, PoseGoal([0.4, 0.0, math.nan], np.eye(3)))
    with pytest.raises(ValueError, match="finite"):
        aloa.reach(robot, scene, np.full(robot.dof, math.nan))
    for tol in (0.0, -1e-3, math.nan):
        with pytest.raises(ValueError, match="tolerance"):
            aloa.reach(robot, scene, PositionGoal(tip[:3, 3], tolerance=tol))
    with pytest.raises(ValueError, match="joint_tolerance"):
        aloa.reach(robot, scene, JointGoal(robot.q0), joint_tolerance=0.0)
    with pytest.raises(ValueError, match="angle_tolerance"):
        aloa.reach(robot, scene, PoseGoal.from_matrix(tip, angle_tolerance=-0.1))
    with pytest.raises(ValueError, match="goal"):
        aloa.reach(robot, scene, np.zeros(3))
    with pytest.raises(ValueError, match="q0"):
        aloa.reach(robot, scene, JointGoal(robot.q0), q0=np.zeros(3))
    with pytest.raises(ValueError, match="dt"):
        aloa.reach(robot, scene, JointGoal(robot.q0), dt=0.0)
    with pytest.raises(ValueError, match="max_replans"):
        aloa.reach(robot, scene, JointGoal(robot.q0), max_replans=-1)
    with pytest.raises(ValueError, match="obstacle_trajectories"):
        aloa.reach(
            robot,
            scene,
            JointGoal(robot.q0),
            obstacle_trajectories={0: aloa.ObstacleTrajectory.line([0, 0, 0])},
        )


def test_the_reactive_mode_runs_the_goal_without_a_plan(panda):
    robot, mesh = panda
    tip = robot.tip_pose(robot.q0)
    target = tip.copy()
    target[:3, 3] += [0.0, 0.1, -0.1]
    goal = PoseGoal.from_matrix(target, position_tolerance=1e-3, angle_tolerance=1e-2)
    res = aloa.reach(robot, aloa.Scene([]), goal, planner=None, d_inner=D_INNER, timeout=5.0)
    assert res.status == "reached" and res.mode == "reactive" and res.plans == []
    final = mesh.tip_pose(res.q[-1])
    assert np.linalg.norm(final[:3, 3] - target[:3, 3]) <= 1e-3
    assert rotation_angle(final[:3, :3], target[:3, :3]) <= 1e-2
    assert res.planning_time == 0 and res.time_to_reach is not None
    # A wall in the way: the reactive run says it is blocked, and keeps off the wall.
    wall, wall_box = box(tip[:3, 3] + [0.0, 0.2, 0.0], [0.3, 0.01, 0.3])
    far = PositionGoal(tip[:3, 3] + [0.0, 0.4, 0.0])
    blocked = aloa.reach(robot, aloa.Scene([wall]), far, planner=None, d_inner=D_INNER, timeout=5.0)
    assert blocked.status == "blocked", blocked
    coal_d = mesh_distances(mesh, list(enumerate(blocked.q))[::10], lambda k: [wall_box])
    assert coal_d.min() > 0.0


def test_ctrl_c_keeps_the_partial_record(panda):
    robot, _ = panda
    scene, _ = clutter()

    def progress(done, total):
        if done == 300:
            raise KeyboardInterrupt

    with pytest.raises(aloa.Interrupted) as e:
        aloa.reach(
            robot,
            scene,
            JointGoal(goal_config(robot)),
            seed=1,
            d_inner=D_INNER,
            planning_hold=0.1,
            progress=progress,
        )
    part = e.value.result
    assert part.interrupted and len(part.t) == 300 and part.q.shape == (300, robot.dof)
    assert len(part.plans) == 1 and part.plans[0].plan.solved
    assert part.summary()["steps"] == 300
    # Another exception from progress is re-raised, carrying the partial result too.

    def failing(done, total):
        if done == 50:
            raise RuntimeError("stop")

    with pytest.raises(RuntimeError) as e2:
        aloa.reach(robot, scene, JointGoal(goal_config(robot)), d_inner=D_INNER, progress=failing)
    assert len(e2.value.result.t) == 50


def test_the_cli_reaches_writes_its_record_and_says_so_in_its_exit_code(tmp_path, capsys):
    import csv

    from aloa import cli
    from conftest import example_robot_data

    robot = load_arm("panda")
    scene, boxes = clutter()
    scene.save(tmp_path / "scene.json")
    erd = example_robot_data()
    arm = [
        "--robot",
        str(erd / "panda_description/urdf/panda.urdf"),
        "--package-dir",
        str(erd.parent.parent),
        "--ddq-max",
        "5",
        "--home",
        ",".join(str(v) for v in robot.q0),
        "--scene",
        str(tmp_path / "scene.json"),
        "--d-inner",
        str(D_INNER),
        "--seed",
        "1",
    ]
    goal = robot.tip_pose(goal_config(robot))
    rpy = [
        math.atan2(goal[2, 1], goal[2, 2]),
        -math.asin(goal[2, 0]),
        math.atan2(goal[1, 0], goal[0, 0]),
    ]
    out = tmp_path / "run"
    # Fixed-point numbers: argparse takes "-1e-17" for an option.
    pose = ["--goal", *(f"{v:.12f}" for v in goal[:3, 3]), "--rpy", *(f"{v:.12f}" for v in rpy)]
    code = cli.main(["reach", *arm, *pose, "--out", str(out)])
    printed = capsys.readouterr().out
    assert code == 0 and printed.startswith("reached: "), printed
    record = json.loads((out / "summary.json").read_text())
    s = record["summary"]
    assert s["status"] == "reached" and record["goal_kind"] == "PoseGoal"
    assert record["files"] == ["reach.csv", "summary.json"]
    with open(out / "reach.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == s["steps"]
    q_last = np.array([float(rows[-1][f"q{i + 1}"]) for i in range(robot.dof)])
    # The orientation of --rpy is the goal's: the last row's tip pose, by Pinocchio.
    ref = MeshArm("panda", robot)
    final = ref.tip_pose(q_last)
    assert np.linalg.norm(final[:3, 3] - goal[:3, 3]) <= 1e-3
    assert rotation_angle(final[:3, :3], goal[:3, :3]) <= 1e-2
    assert ref.box_distance(q_last, boxes) > 0
    # Out of reach: a status, a record, and exit code 1; a zero quaternion: exit code 2.
    far = tmp_path / "far"
    code = cli.main(["reach", *arm, "--goal", "3", "0", "0.5", "--out", str(far)])
    assert code == 1 and capsys.readouterr().out.startswith("unreachable: ")
    assert json.loads((far / "summary.json").read_text())["summary"]["status"] == "unreachable"
    bad = ["reach", *arm, "--goal", "0.3", "0", "0.5", "--quat", "0", "0", "0", "0"]
    assert cli.main([*bad, "--out", str(far)]) == 2
