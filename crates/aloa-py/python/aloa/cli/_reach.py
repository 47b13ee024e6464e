"""``aloa reach``: plan a way to a goal, follow it under cbf, replan when blocked."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Sequence
from typing import Any

from .. import Scene
from .._outputs import OutputFolder
from .._run import SUMMARY, finite_json, robot_source, write_csv
from ._common import INTERRUPTED, _no_interrupt, _progress
from ._robot_options import _per_joint, _robot, _robot_options


def _rotation(rpy: Sequence[float] | None, quat: Sequence[float] | None) -> Any:
    """The rotation of ``--rpy R P Y`` (fixed axes x, y, z: ``Rz(Y) Ry(P) Rx(R)``) or
    ``--quat X Y Z W`` (normalised), or None."""
    import numpy as np

    if rpy is not None:
        r, p, y = rpy
        cr, sr, cp, sp, cy, sy = (
            math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
        )  # fmt: skip
        return np.array(
            [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ]
        )
    if quat is not None:
        x, y, z, w = quat
        norm = math.sqrt(x * x + y * y + z * z + w * w)
        if norm < 1e-12:
            raise ValueError("--quat: a zero quaternion is no rotation")
        x, y, z, w = (v / norm for v in quat)
        return np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
    return None


def reach_command(args: argparse.Namespace) -> int:
    from ..planning import JointGoal, PoseGoal, PositionGoal
    from ..reach import reach

    robot = _robot(args)
    scene = Scene([])
    if args.scene is not None:
        from ..scene_file import load_scene

        scene = load_scene(args.scene)
    if args.joint_goal is not None:
        goal: Any = JointGoal(_per_joint(args.joint_goal, robot, "--joint-goal", False))
    else:
        rotation = _rotation(args.rpy, args.quat)
        if rotation is None:
            goal = PositionGoal(args.goal, tolerance=args.position_tolerance)
        else:
            goal = PoseGoal(
                args.goal,
                rotation,
                position_tolerance=args.position_tolerance,
                angle_tolerance=args.angle_tolerance,
            )
    settings = {} if args.d_inner is None else {"d_inner": args.d_inner}
    planner = None if args.planner.lower() == "none" else args.planner
    retry_planner = None if args.retry_planner.lower() == "none" else args.retry_planner
    folder = OutputFolder(args.out, "reach")
    folder.start_run()
    interrupted = False
    try:
        result = reach(
            robot,
            scene,
            goal,
            dt=args.dt,
            timeout=args.timeout,
            planner=planner,
            retry_planner=retry_planner,
            plan_time=args.plan_time,
            max_replans=args.max_replans,
            seed=args.seed,
            joint_tolerance=args.joint_tolerance,
            progress=_progress("reach", sys.stderr),
            **settings,
        )
    except KeyboardInterrupt as e:
        result = getattr(e, "result", None)
        if result is None:
            raise
        interrupted = True
    if sys.stderr.isatty():
        sys.stderr.write("\n")
    files = []
    with _no_interrupt():
        if result.trajectory is not None:
            with folder.replacing("reach.csv") as tmp:
                write_csv(result.trajectory, tmp)
            files.append("reach.csv")
        record = {
            "command": "reach",
            "robot": robot.name,
            "robot_source": robot_source(args.robot),
            "robot_options": _robot_options(args),
            "scene_file": os.path.abspath(args.scene) if args.scene is not None else None,
            "goal": {
                k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in vars(goal).items()
            },
            "goal_kind": type(goal).__name__,
            "planner": planner,
            "dt": args.dt,
            "summary": result.summary(),
            "waypoints": [
                None if p.plan is None else p.plan.waypoints.tolist() for p in result.plans
            ],
            "settings": None if result.trajectory is None else result.trajectory.settings,
            "files": [*files, SUMMARY],
        }
        folder.write_text(SUMMARY, json.dumps(finite_json(record), indent=2))
    s = result.summary()
    print(
        f"{result.status}: {result.reason}; position error {s['position_error']:.2e} m, "
        f"angle error {s['angle_error']:.2e} rad, min distance {s['min_distance']:.4f} m, "
        f"{len(result.plans)} plan(s), planning {s['planning_time']:.2f} s, "
        f"{s['duration']:.2f} s simulated; wrote "
        + ", ".join(os.path.join(args.out, f) for f in record["files"])
    )
    if interrupted:
        return INTERRUPTED
    return 0 if result.reached else 1
