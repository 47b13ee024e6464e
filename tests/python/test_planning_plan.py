"""Planning with OMPL (`aloa.plan`), judged independently:

* a Panda with its URDF meshes plans past a table and a shelf board; every segment of the
  plan is certified, and coal on the URDF's collision *meshes* finds every densely sampled
  state of every segment at least the clearance from the boxes;
* the trajectory keeps the velocity and acceleration limits at dense samples, stays on the
  waypoints' segments, and its segment durations equal Ruckig's time-optimal
  phase-synchronised ones where Ruckig keeps the straight line;
* a pose goal's plan ends where Pinocchio puts the tip on the goal;
* an impossible problem (an arm threaded through a ring it cannot leave) ends in
  `"timeout"` with a certified partial plan; Ctrl-C raises `aloa.Interrupted` with it;
* bad input — a start or goal in collision, NaN, tolerances <= 0, a bad budget or planner
  name, an unreachable pose — is a clear error.
"""

from __future__ import annotations

import math
import os
import signal
import threading
import time
import warnings

import numpy as np
import pytest

import aloa
from aloa.planning import InvalidGoal, InvalidStart, JointGoal, PoseGoal, PositionGoal
from planning_refs import MeshArm, box, load_arm, rotation_angle

pytest.importorskip("ompl")
pytest.importorskip("coal")

CLEARANCE = 0.01


@pytest.fixture(scope="module")
def panda():
    robot = load_arm("panda")
    return robot, MeshArm("panda", robot)


def clutter():
    """A table top and a vertical shelf board standing between the start and the goal."""
    items = [
        box([0.5, 0.0, 0.12], [0.35, 0.6, 0.02]),
        box([0.45, 0.3, 0.5], [0.2, 0.015, 0.25], yaw=0.0),
    ]
    return aloa.Scene([o for o, _ in items]), [b for _, b in items]


def goal_config(robot):
    q = robot.q0.copy()
    q[0] += 1.4
    return q


def on_polyline(q, waypoints, tol=1e-9):
    """Distance from `q` to the nearest of the segments between the waypoints."""
    best = math.inf
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        d = b - a
        s = 0.0 if not d.any() else float(np.clip(np.dot(q - a, d) / np.dot(d, d), 0, 1))
        best = min(best, float(np.linalg.norm(q - (a + s * d))))
    return best


def test_panda_plan_is_certified_and_clear_by_coal_on_the_meshes(panda):
    robot, mesh = panda
    scene, boxes = clutter()
    start, goal = robot.q0, goal_config(robot)
    p = aloa.plan(robot, scene, start, goal, time_limit=10.0, seed=1, clearance=CLEARANCE)
    assert p.status == "solved" and p.solved, p.summary()
    assert p.planner == "RRTConnect" and p.planner_status == "Exact solution"
    assert np.allclose(p.waypoints[0], start) and np.allclose(p.waypoints[-1], goal)
    assert len(p.certificates) == len(p.waypoints) - 1
    assert all(c.certified and c.distance_bound >= CLEARANCE for c in p.certificates)
    lowest = math.inf
    for a, b in zip(p.waypoints[:-1], p.waypoints[1:]):
        for t in np.linspace(0.0, 1.0, 25):
            lowest = min(lowest, mesh.box_distance(a + t * (b - a), boxes))
    assert lowest >= CLEARANCE - 1e-6, lowest
    assert p.planning_time > 0 and p.total_time >= p.planning_time
    assert p.state_checks > 0 and p.motion_checks > 0

    traj = p.trajectory
    times = np.linspace(0.0, traj.duration, 2001)
    q, dq, ddq = traj.sample_many(times)
    assert np.all(np.abs(dq) <= robot.dq_max * (1 + 1e-9))
    assert np.all(np.abs(ddq) <= robot.ddq_max * (1 + 1e-9))
    assert max(on_polyline(x, traj.waypoints) for x in q[::10]) < 1e-9
    assert np.allclose(q[0], start) and np.allclose(q[-1], goal)
    # sample_into writes into the caller's buffers.
    bufs = [np.zeros(robot.dof) for _ in range(3)]
    traj.sample_into(0.5 * traj.duration, *bufs)
    assert np.allclose(bufs[0], traj.sample(0.5 * traj.duration)[0])


def test_segment_durations_equal_ruckigs_where_it_keeps_the_line(panda):
    ruckig = pytest.importorskip("ruckig")
    robot, _ = panda
    rng = np.random.default_rng(9)
    n = robot.dof
    v, a, j = 1.5, 4.0, 40.0
    limited = robot.with_limits(dq_max=v, ddq_max=a)
    matched = 0
    for _ in range(20):
        q0 = rng.uniform(robot.q_min, robot.q_max)
        q1 = rng.uniform(robot.q_min, robot.q_max)
        ours = aloa.WaypointTrajectory(limited, [q0, q1], jerk_max=j).duration
        otg = ruckig.Ruckig(n)
        inp = ruckig.InputParameter(n)
        inp.current_position, inp.target_position = list(q0), list(q1)
        inp.current_velocity = inp.current_acceleration = [0.0] * n
        inp.target_velocity = inp.target_acceleration = [0.0] * n
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v] * n, [a] * n, [j] * n
        inp.synchronization = ruckig.Synchronization.Phase
        traj = ruckig.Trajectory(n)
        otg.calculate(inp, traj)
        # Equal limits on every joint: the one moving farthest bounds them all, and the
        # phase-synchronised profile is the time-optimal motion along the straight line.
        assert ours == pytest.approx(traj.duration, rel=1e-6)
        matched += 1
    assert matched == 20


def test_pose_goal_plan_ends_on_the_pose_by_pinocchio(panda):
    robot, mesh = panda
    scene, _ = clutter()
    target = mesh.tip_pose(goal_config(robot))
    goal = PoseGoal.from_matrix(target, position_tolerance=1e-3, angle_tolerance=1e-2)
    p = aloa.plan(robot, scene, robot.q0, goal, time_limit=10.0, seed=2)
    assert p.solved, p.summary()
    end = mesh.tip_pose(p.waypoints[-1])
    assert np.linalg.norm(end[:3, 3] - target[:3, 3]) <= 1e-3
    assert rotation_angle(end[:3, :3], target[:3, :3]) <= 1e-2
    assert p.ik_solutions and len(p.goals) <= 4


RING_URDF = """<?xml version="1.0"?>
<robot name="ring_arm">
  <link name="base"/>
  <link name="l1"><collision><origin xyz="0 0 0.15"/>
    <geometry><cylinder radius="0.02" length="0.2"/></geometry></collision></link>
  <link name="l2"><collision><origin xyz="0.25 0 0" rpy="0 1.5707963 0"/>
    <geometry><cylinder radius="0.02" length="0.4"/></geometry></collision></link>
  <link name="l3">
    <collision><origin xyz="0.2 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.02" length="0.3"/></geometry></collision>
    <collision><origin xyz="0.4 0 0"/><geometry><sphere radius="0.12"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" velocity="2" effort="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" velocity="2" effort="1"/></joint>
</robot>
"""


def ring_problem():
    """An arm whose middle link threads a square ring; its end ball cannot pass the hole."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", aloa.UrdfWarning)
        robot = aloa.Robot.from_urdf_string(RING_URDF, collision="urdf").with_limits(ddq_max=5.0)
    x, z, hole, wall = 0.25, 0.3, 0.06, 0.3
    parts = [
        box([x, 0.0, z + hole + wall / 2], [0.01, hole + wall, wall / 2]),
        box([x, 0.0, z - hole - wall / 2], [0.01, hole + wall, wall / 2]),
        box([x, hole + wall / 2, z], [0.01, wall / 2, hole]),
        box([x, -hole - wall / 2, z], [0.01, wall / 2, hole]),
    ]
    scene = aloa.Scene([o for o, _ in parts])
    return robot, scene, np.zeros(3), np.array([1.5, 0.0, 0.0])


def test_an_impossible_problem_times_out_with_a_certified_partial_plan():
    robot, scene, start, goal = ring_problem()
    checker = aloa.StateChecker(robot, scene)
    assert checker.check(start).valid and checker.check(goal).valid
    t = time.perf_counter()
    p = aloa.plan(robot, scene, start, goal, time_limit=0.5, seed=3)
    assert time.perf_counter() - t < 5.0
    assert p.status == "timeout" and not p.solved
    assert p.goal_distance > 0.1
    assert np.allclose(p.waypoints[0], start)
    assert all(c.certified for c in p.certificates)
    assert p.trajectory is not None


def test_ctrl_c_during_planning_keeps_the_partial_plan():
    robot, scene, start, goal = ring_problem()
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    t = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(aloa.Interrupted) as e:
            aloa.plan(robot, scene, start, goal, time_limit=60.0)
    finally:
        timer.cancel()
    assert time.perf_counter() - t < 10.0
    p = e.value.plan
    assert p.status == "interrupted" and not p.solved
    assert all(c.certified for c in p.certificates)
    # The handler is back: a later Ctrl-C is a KeyboardInterrupt again.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


# Every listed planner on the ring problem, then Ctrl-C during a PRM search, in a process of
# its own: a search that never ends (the PRM planners evaluate the termination condition on
# a thread of their own, and a Python condition deadlocked there) fails here, not hangs.
EVERY_PLANNER = r"""
import os, signal, sys, threading, time
sys.path.insert(0, sys.argv[1])
import aloa
from aloa.planning import PLANNERS
import test_planning_plan as t
robot, scene, start, goal = t.ring_problem()
for name in PLANNERS:
    t0 = time.perf_counter()
    p = aloa.plan(robot, scene, start, goal, name, time_limit=0.2, seed=1)
    print(name, p.status, time.perf_counter() - t0, flush=True)
timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
timer.start()
t0 = time.perf_counter()
try:
    aloa.plan(robot, scene, start, goal, "PRM", time_limit=60.0)
    print("ctrl-c missed", flush=True)
except aloa.Interrupted as e:
    print("ctrl-c", e.plan.status, time.perf_counter() - t0, flush=True)
"""


def test_every_listed_planner_ends_within_its_budget_and_on_ctrl_c():
    import subprocess
    import sys

    here = os.path.dirname(os.path.abspath(__file__))
    out = subprocess.run(
        [sys.executable, "-c", EVERY_PLANNER, here],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    lines = [line.split() for line in out.stdout.splitlines()]
    ended = {name: (status, float(t)) for name, status, t in lines[:-1]}
    assert set(ended) == set(aloa.planning.PLANNERS), out.stdout
    for name, (status, elapsed) in ended.items():
        # The ring cannot be left: every search ends by its 0.2 s budget.
        assert status == "timeout" and elapsed < 5.0, (name, status, elapsed)
    assert lines[-1][:2] == ["ctrl-c", "interrupted"] and float(lines[-1][2]) < 10.0, lines[-1]


def test_bad_input_is_a_clear_error(panda):
    robot, _ = panda
    scene, _ = clutter()
    q0 = robot.q0
    inside, _ = box(robot.tip_pose(q0)[:3, 3], [0.05, 0.05, 0.05])
    with pytest.raises(InvalidStart, match="obstacle") as e:
        aloa.plan(robot, aloa.Scene([inside]), q0, goal_config(robot))
    assert e.value.verdict.violation == "obstacle"
    with pytest.raises(InvalidGoal, match="obstacle"):
        aloa.plan(robot, aloa.Scene([inside]), goal_config(robot), q0)
    out_of_limits = q0.copy()
    out_of_limits[3] = robot.q_max[3] + 0.2
    with pytest.raises(InvalidGoal, match="joint_limit"):
        aloa.plan(robot, scene, q0, out_of_limits)
    with pytest.raises(ValueError, match="finite"):
        aloa.plan(robot, scene, q0, [np.nan] * 7)
    with pytest.raises(ValueError, match="finite"):
        aloa.plan(robot, scene, q0, PositionGoal([np.nan, 0.0, 0.5]))
    with pytest.raises(ValueError, match="tolerance"):
        aloa.plan(robot, scene, q0, PositionGoal([0.4, 0.0, 0.5], tolerance=0.0))
    with pytest.raises(ValueError, match="time_limit"):
        aloa.plan(robot, scene, q0, goal_config(robot), time_limit=0.0)
    with pytest.raises(ValueError, match="planner"):
        aloa.plan(robot, scene, q0, goal_config(robot), planner="NoSuchPlanner")
    with pytest.raises(ValueError, match="shape"):
        aloa.plan(robot, scene, q0[:3], goal_config(robot))
    with pytest.raises(aloa.IkUnreachable):
        aloa.plan(robot, scene, q0, PositionGoal([3.0, 0.0, 0.5]), ik={"random_seeds": 4})
    assert JointGoal(q0).q.shape == (7,)


def test_a_simplification_cut_short_keeps_the_planners_checked_path(panda):
    """KPIECE1's long path, simplified for 10 ms: the simplifier's closing check runs past
    its deadline, where every motion is refused, and OMPL moves the path's states to
    "repair" it. The plan is then the planner's own path of checked motions, certified,
    and the meshes keep off the boxes along it (measured here, by the judge's meshes)."""
    robot, mesh = panda
    scene, boxes = clutter()
    for seed in (4, 5):
        p = aloa.plan(robot, scene, robot.q0, goal_config(robot), "KPIECE1", time_limit=10.0,
                      seed=seed, simplify_time=0.01)
        if p.status == "timeout":  # KPIECE1 found no way in time: nothing to simplify
            continue
        assert p.status == "solved", p.summary()
        assert all(c.certified for c in p.certificates)
        lowest = min(
            mesh.box_distance(a + s * (b - a), boxes)
            for a, b in zip(p.waypoints[:-1], p.waypoints[1:])
            for s in np.linspace(0.0, 1.0, 25)
        )
        assert lowest > 0.0, lowest


@pytest.mark.parametrize("planner", ["RRT", "KPIECE1"])
def test_other_planners_by_name(panda, planner):
    robot, _ = panda
    scene, _ = clutter()
    p = aloa.plan(robot, scene, robot.q0, goal_config(robot), planner, time_limit=10.0, seed=4)
    assert p.solved and p.planner == planner, p.summary()
    assert all(c.certified for c in p.certificates)


def test_a_certificate_without_explanation_decides_the_same(panda):
    """``certify(..., explain=False)``, the shortcuts' call, and ``check_motion``, the
    planner's, give the status that the explained certificate gives; only the explained
    one measures the state it found in collision (the other names its violation, NaN
    distances). Random segments from the start, half of them into the shelf board."""
    robot, _ = panda
    scene, _ = clutter()
    checker = aloa.StateChecker(robot, scene, clearance=CLEARANCE)
    validator = aloa.MotionValidator(checker)
    rng = np.random.default_rng(3)
    seen = set()
    for _ in range(40):
        a = robot.q0 + rng.uniform(-0.3, 0.3, robot.dof)
        b = goal_config(robot) + rng.uniform(-0.8, 0.8, robot.dof)
        if not checker.is_valid(a):
            continue
        explained = validator.certify(a, b)
        quick = aloa.MotionValidator(checker).certify(a, b, explain=False)
        assert quick.status == explained.status
        assert aloa.MotionValidator(checker).check_motion(a, b) == explained.certified
        if explained.status == "collision":
            assert quick.at == explained.at
            assert quick.verdict.violation == explained.verdict.violation
            assert np.isfinite(explained.verdict.min_distance)
            assert math.isnan(quick.verdict.min_distance)
            assert checker.check(a + quick.at * (b - a)).valid is False
        seen.add(explained.status)
    assert {"certified", "collision"} <= seen, seen
