"""aloa on the benchmark: today's pose task along a straight line, and the slots for what
issue 27 builds (``aloa.reach`` with planning, and its reactive-only goal mode).

``aloa_line`` is what a user does with today's API (issue 27's trial): the pose task along
``Path.line`` from the hand's start to the goal pose (the orientation slerped on the way),
under the default ``cbf`` scheme, on the arm's URDF collision geometry (``collision="urdf"``,
self pairs on), at dt = 10 ms: ``LINE_TIME`` for the line, then ``HOLD_TIME`` holding the
goal. ``SETTINGS``: ``d_inner`` = 1 cm, below the problems' 2 cm clearance -- with the
default 5 cm no goal that keeps 2 cm from a shelf board is admissible, and the floor 3 cm
under the base would be a standing violation. Today's aloa knows no links beyond the tip:
the Panda's fingers are not part of its robot (the judge checks them).

``aloa_reach`` runs ``aloa.reach`` (plan with OMPL's RRT-Connect, follow the plan under
``cbf``, replan when blocked), ``aloa_reactive`` the same call with ``planner=None`` (the
core's goal run, no plan); both through :func:`reach_execution`.
"""

from __future__ import annotations

import functools
import time
from typing import Any

import numpy as np
from harness import Execution, Unavailable

import aloa
import aloa.problems as problems

DT = 0.01
LINE_TIME = 4.0
HOLD_TIME = 2.0
SETTINGS = {"d_inner": 0.01, "d_outer": 0.05}


@functools.lru_cache(maxsize=8)
def robot_of(name: str) -> aloa.Robot:
    return problems.arm(name).aloa_robot()


def aloa_line(problem: problems.Problem) -> Execution:
    robot = robot_of(problem.arm)
    q0 = np.array(problem.q_start)
    start = robot.tip_pose(q0)
    to = problem.goal_position - start[:3, 3]
    r_goal = problem.goal_rotation
    path = aloa.Path.moves([to, to], [LINE_TIME, HOLD_TIME], orientations=[r_goal, r_goal])
    wall = time.perf_counter()
    traj = aloa.simulate(robot, problem.scene(), path, task="pose", dt=DT, q0=q0, **SETTINGS)
    wall = time.perf_counter() - wall
    statuses = traj.summary()["status_counts"]
    return Execution(
        t=np.array(traj.t),
        q=np.array(traj.q),
        ddq=np.array(traj.ddq),
        plan_time=None,
        status="completed" if not traj.interrupted else "interrupted",
        wall_time=wall,
        info={
            "status_counts": statuses,
            "aloa_min_distance": float(np.min(traj.min_distance)) if len(traj) else None,
            # aloa's tip and Pinocchio's hand must agree, or the two measure different frames.
            "tip_offset_from_pinocchio": float(
                np.linalg.norm(start[:3, 3] - problem.start_position)
            ),
        },
    )


#: The goal's tolerances for aloa.reach: within the judge's (1 cm, 0.1 rad), so that a
#: reach that says "reached" is one the judge agrees with.
REACH_TOLERANCES = {"position_tolerance": 0.002, "angle_tolerance": 0.02}
#: The plan keeps d_inner + barrier_margin + this from the obstacles: the problems' goals
#: keep 2 cm, so the default 1 cm would leave no IK goal.
REACH_PLAN_MARGIN = 0.005
REACH_TIMEOUT = 20.0
#: Two links closer than d_self count as a self-collision, and reach refuses such a start
#: (invalid_start): some of the problems' starts have two Panda links 4 mm apart.
REACH_SETTINGS = {"d_self": 0.003}


def run_reach(problem: problems.Problem, scene: Any = None, **options: Any) -> tuple[Any, float]:
    """Runs ``aloa.reach`` (issue 27) on the problem: the goal pose with
    :data:`REACH_TOLERANCES`, from the problem's start, at ``DT``, with ``SETTINGS``, among
    ``scene`` (default: the problem's obstacles). Returns the result and its wall time."""
    reach = getattr(aloa, "reach", None)
    if reach is None:
        raise Unavailable("aloa.reach is not in this aloa (issue 27 builds it)")
    from aloa.planning import PoseGoal

    robot = robot_of(problem.arm)
    goal = PoseGoal.from_matrix(np.array(problem.goal), **REACH_TOLERANCES)
    wall = time.perf_counter()
    result = reach(
        robot,
        problem.scene() if scene is None else scene,
        goal,
        q0=np.array(problem.q_start),
        dt=DT,
        timeout=REACH_TIMEOUT,
        plan_margin=REACH_PLAN_MARGIN,
        **{**SETTINGS, **REACH_SETTINGS, **options},
    )
    return result, time.perf_counter() - wall


def reach_execution(problem: problems.Problem, **options: Any) -> Execution:
    """:func:`run_reach`'s record as the execution, its planning wall time (all plans) the
    plan time (none without a planner)."""
    result, wall = run_reach(problem, **options)
    return execution_of(result, wall, reactive=options.get("planner", "") is None)


def execution_of(result: Any, wall: float, reactive: bool = False) -> Execution:
    """An ``aloa.reach`` result as the harness's execution."""
    s = result.summary()
    return Execution(
        t=np.array(result.t),
        q=np.array(result.q),
        ddq=np.array(result.ddq),
        plan_time=None if reactive else float(result.planning_time),
        status=result.status,
        wall_time=wall,
        info={
            "reason": result.reason,
            "plans": [p["reason"] for p in s["plans"]],
            "replans": s["replans"],
            "aloa_min_distance": s["min_distance"],
            "jerk_p99": s["jerk_p99"],
            "jerk_max": s["jerk_max"],
            "accel_sign_flips": s["accel_sign_flips"],
            "status_counts": s["status_counts"],
        },
    )


def aloa_reach(problem: problems.Problem) -> Execution:
    return reach_execution(problem)


def aloa_reactive(problem: problems.Problem) -> Execution:
    return reach_execution(problem, planner=None)
