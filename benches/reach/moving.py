#!/usr/bin/env python3
"""A box crossing the planned path: ``aloa.reach`` on the reach problems with one moving
obstacle that the first plan did not know.

    python benches/reach/moving.py --robots panda ur5 xarm7 --problems 24 --seed 0 --out DIR

For each problem (the same generator, seed and settings as ``run.py``'s ``aloa_reach``):

1. ``aloa.reach`` without the box, seeded: where its hand is half way through its first
   plan's motion, and when (``t_cross``);
2. a box of 4 cm half extents placed so that, moving at ``--speed`` (default 0.2 m/s)
   horizontally and across the hand's way there, its centre passes that point at
   ``t_cross``; it moves on along the same line for the whole run. Its way keeps
   ``CLEAR`` from every static obstacle from the start to ``AFTER`` s past the crossing
   (coal, every 2 cm), and its line never comes nearer than ``BASE_CLEAR`` to the arm's
   base axis (the vertical through the base; the other direction is tried when one does
   not). A box that passes through a shelf or a cage wall would press the arm against it,
   and one that runs on into the arm's base column meets links that cannot step aside:
   no controller can prevent either (aloa reports the pair as ``unliftable_pair``);
3. ``aloa.reach`` again, the same seed, with the box as an ``ObstacleTrajectory``.

A problem whose box would start within 5 cm of the arm, whose box finds no clear way, or
whose first run did not reach, is left out (counted). Each run is judged by the harness
(hand within the tolerances, settled; the arm's meshes against the static obstacles by the
coal judge) and against the box by coal on each element's hull at every recorded step
(the box moves 2 mm per 10 ms step). ``DIR/moving.jsonl`` gets one line per problem as it
is done; ``DIR/table.md`` the table.
"""

from __future__ import annotations

import argparse
import datetime
import json
import pathlib
import platform
import subprocess
import sys
import time
from typing import Any

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import harness  # noqa: E402
import numpy as np  # noqa: E402
import peer_aloa  # noqa: E402

import aloa  # noqa: E402
import aloa.problems as problems  # noqa: E402
from aloa.problems._shapes import Box  # noqa: E402

HALF = 0.04  # m: the box's half extents
SEED = 1  # the seed of both reaches of a problem
CLEAR = 0.03  # m: the box's way keeps this from every static obstacle ...
AFTER = 5.0  # s: ... up to this long after the crossing
BASE_CLEAR = 0.3  # m: the box's line keeps this (horizontally) from the base axis


def crossing(problem: problems.Problem, speed: float) -> dict[str, Any] | None:
    """Where and how the box crosses: the first reach's hand half way through the first
    plan it followed, and a horizontal velocity across the hand's way there (None if it
    did not reach or followed no plan). A partial plan in a still scene is searched again,
    not followed (its ``started`` is None), so the first plan is not always the one."""
    first, _ = peer_aloa.run_reach(problem, seed=SEED)
    followed = [r for r in first.plans if r.plan is not None and r.started is not None]
    if not first.reached or not followed:
        return None
    record = followed[0]
    t_cross = record.started + 0.5 * record.plan.duration
    k = int(np.searchsorted(first.t, t_cross))
    k = min(max(k, 1), len(first.t) - 2)
    robot = peer_aloa.robot_of(problem.arm)
    here = robot.tip_pose(first.q[k])[:3, 3]
    way = robot.tip_pose(first.q[k + 1])[:3, 3] - robot.tip_pose(first.q[k - 1])[:3, 3]
    across = np.cross(way, [0.0, 0.0, 1.0])
    if np.linalg.norm(across) < 1e-9:  # the hand moves straight up or down there
        across = np.array([1.0, 0.0, 0.0])
    velocity = speed * across / np.linalg.norm(across)
    for v in (velocity, -velocity):
        if way_is_clear(problem, here, v, t_cross):
            return {"t_cross": float(t_cross), "point": here, "velocity": v}
    return {"t_cross": float(t_cross), "point": here, "velocity": None}


def way_is_clear(
    problem: problems.Problem, point: np.ndarray, v: np.ndarray, t_cross: float
) -> bool:
    """Whether the box, through ``point`` at ``t_cross`` at velocity ``v``, keeps ``CLEAR``
    from every static obstacle from time 0 to ``t_cross + AFTER`` (coal, every 2 cm), and
    ``BASE_CLEAR`` from the base axis for ever."""
    import coal

    # The line's closest horizontal approach to the base axis, over t >= 0.
    base = peer_aloa.robot_of(problem.arm).base_pose[:2, 3]
    start = point[:2] - v[:2] * t_cross
    vh = v[:2]
    t_near = max(0.0, float(np.dot(base - start, vh) / max(np.dot(vh, vh), 1e-300)))
    if np.linalg.norm(start + vh * t_near - base) < BASE_CLEAR:
        return False
    speed = float(np.linalg.norm(v))
    times = np.arange(0.0, t_cross + AFTER, 0.02 / speed)
    shape = coal.Box(2 * HALF, 2 * HALF, 2 * HALF)
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    for t in times:
        pose = coal.Transform3s(np.eye(3), point + v * (t - t_cross))
        for obstacle in problem.obstacles:
            other, other_pose = obstacle.coal()
            result.clear()
            if coal.distance(shape, pose, other, other_pose, request, result) < CLEAR:
                return False
    return True


def judge_box(problem: problems.Problem, q: np.ndarray, poses: np.ndarray) -> float:
    """The arm's least coal distance from the moving box over the recorded steps."""
    body = problems.body_of(problem.arm)
    lowest = np.inf
    for qk, pose in zip(q, poses):
        body.place(qk)
        box = Box(tuple(pose[:3, 3]), (HALF, HALF, HALF), tuple(map(tuple, pose[:3, :3])))
        lowest = min(lowest, float(body.distances([box], cutoff=np.inf).value.min()))
    return lowest


def one(problem: problems.Problem, speed: float) -> dict[str, Any]:
    row: dict[str, Any] = {"arm": problem.arm, "index": problem.index, "family": problem.family}
    cross = crossing(problem, speed)
    if cross is None:
        return {**row, "status": "skipped", "why": "the run without the box did not reach"}
    if cross["velocity"] is None:
        return {
            **row,
            "status": "skipped",
            "why": "the box's way crosses a static obstacle or the base column",
        }
    start = cross["point"] - cross["velocity"] * cross["t_cross"]
    box = aloa.Box(start, [HALF, HALF, HALF])
    checker = aloa.StateChecker(
        peer_aloa.robot_of(problem.arm), aloa.Scene([box]), clearance=0.05, self_collision=False
    )
    if not checker.check(np.array(problem.q_start)).valid:
        return {**row, "status": "skipped", "why": "the box starts within 5 cm of the arm"}
    scene = aloa.Scene([*[o.aloa() for o in problem.obstacles], box])
    moving = len(problem.obstacles)
    res, wall = peer_aloa.run_reach(
        problem,
        scene=scene,
        seed=SEED,
        obstacle_trajectories={moving: aloa.ObstacleTrajectory.line(cross["velocity"])},
    )
    record = harness.evaluate(problem, peer_aloa.execution_of(res, wall))
    box_distance = judge_box(problem, np.array(res.q), res.obstacle_poses[moving])
    return {
        **row,
        "status": res.status,
        "reached": bool(record["reached"]),
        "collided_static": bool(record["collided"]),
        "box_distance": box_distance,
        "aloa_min_distance": float(res.min_distance),
        "replans": int(res.replans),
        "planning_time": float(res.planning_time),
        "t_cross": cross["t_cross"],
        "speed": speed,
    }


def table(rows: list[dict[str, Any]]) -> str:
    out = [
        "| arm | problems | skipped | reached | collided (static) | touched the box | "
        "least box distance (mm) | replans, median |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for arm in [*sorted({r["arm"] for r in rows}), "all"]:
        mine = [r for r in rows if arm in ("all", r["arm"])]
        ran = [r for r in mine if r["status"] != "skipped"]
        if not mine:
            continue
        n = max(len(ran), 1)
        reached = sum(r["reached"] for r in ran)
        static = sum(r["collided_static"] for r in ran)
        touched = sum(r["box_distance"] <= 0.0 for r in ran)
        least = min((r["box_distance"] for r in ran), default=float("nan"))
        replans = float(np.median([r["replans"] for r in ran])) if ran else float("nan")
        out.append(
            f"| {arm} | {len(mine)} | {len(mine) - len(ran)} | {100 * reached / n:.0f}% "
            f"({reached}) | {100 * static / n:.0f}% ({static}) | {100 * touched / n:.0f}% "
            f"({touched}) | {1e3 * least:.1f} | {replans:.0f} |"
        )
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", nargs="+", default=["panda"])
    ap.add_argument("--problems", type=int, default=24)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--speed", type=float, default=0.2)
    ap.add_argument("--out", type=pathlib.Path, required=True)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    lines = args.out / "moving.jsonl"
    rows: list[dict[str, Any]] = []
    clock = time.perf_counter()
    try:
        for arm in args.robots:
            for p in problems.generate(arm, "all", args.seed, n=args.problems):
                row = one(p, args.speed)
                rows.append(row)
                with lines.open("a") as f:
                    f.write(json.dumps(row) + "\n")
                print(f"[{len(rows)}] {arm}/{p.index} {p.family}: {row['status']}", flush=True)
    except KeyboardInterrupt:
        print("interrupted: the finished problems are kept", file=sys.stderr)
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=HERE
    ).stdout.strip()
    head = (
        f"{datetime.date.today()}, commit {commit}: `python benches/reach/moving.py "
        f"{' '.join(argv if argv is not None else sys.argv[1:])}` ({platform.machine()}, "
        f"{time.perf_counter() - clock:.0f} s)\n\n"
    )
    (args.out / "table.md").write_text(head + table(rows) + "\n")
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
