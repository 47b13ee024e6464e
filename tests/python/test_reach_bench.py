"""The reach benchmark (benches/reach/): a small run end to end, the harness's measures
against closed forms, NEO's collision rows against finite differences, the open-loop
playback of a plan within its speed limits."""

from __future__ import annotations

import json
import math
import pathlib
import sys

import numpy as np
import pytest

BENCH = pathlib.Path(__file__).resolve().parents[2] / "benches" / "reach"
sys.path.insert(0, str(BENCH))

import harness  # noqa: E402

import aloa.problems as problems  # noqa: E402


@pytest.fixture(scope="module")
def problem() -> problems.Problem:
    (p,) = problems.generate("panda", "shelf", seed=1, n=1)
    return p


def test_a_small_benchmark_writes_every_run_and_its_tables(tmp_path: pathlib.Path) -> None:
    import peer_ompl
    import run

    budget = peer_ompl.PLAN_TIME
    peer_ompl.PLAN_TIME = 1.0  # a short planning budget: this is a test of the plumbing
    try:
        code = run.main(
            [
                "--robots",
                "panda",
                "--problems",
                "2",
                "--workers",
                "1",
                "--methods",
                "aloa_line",
                "ompl",
                "aloa_reach",
                "--out",
                str(tmp_path),
            ]
        )
    finally:
        peer_ompl.PLAN_TIME = budget
    assert code == 0
    results = json.loads((tmp_path / "results.json").read_text())
    records = results["records"]
    assert len(records) == 2 and len((tmp_path / "runs.jsonl").read_text().splitlines()) == 2
    assert {r["problem"]["family"] for r in records} == {"table", "shelf"}
    for rec in records:
        assert set(rec["runs"]) == {"aloa_line", "ompl", "aloa_reach"}
        line = rec["runs"]["aloa_line"]
        assert line["status"] == "completed" and line["steps"] == 601
        assert isinstance(line["reached"], bool) and isinstance(line["collided"], bool)
        # aloa's tip is the hand frame the judge and the goal use.
        assert line["info"]["tip_offset_from_pinocchio"] < 1e-9
        assert rec["runs"]["ompl"]["plan_time"] > 0
        if not hasattr(__import__("aloa"), "reach"):
            assert rec["runs"]["aloa_reach"]["status"] == "unavailable"
    table = (tmp_path / "table.md").read_text()
    assert "| shelf | aloa_line |" in table and "| all | ompl |" in table
    assert results["meta"]["tolerances"]["position_m"] == harness.POSITION_TOL


def test_the_harness_measures_a_straight_joint_move_by_closed_forms(problem) -> None:
    qs, qg = np.array(problem.q_start), np.array(problem.q_goal)
    t = np.linspace(0.0, 2.5, 251)
    s = np.clip(t / 2.0, 0.0, 1.0)[:, None]
    run = harness.Execution(t=t, q=qs + s * (qg - qs), status="test")
    rec = harness.evaluate(problem, run, judge=False)
    assert rec["reached"] and rec["final_position_error"] < 1e-9
    # A straight line in joint space: its length is the distance; the hand's is at least its own.
    assert rec["path_joint"] == pytest.approx(float(np.linalg.norm(qg - qs)), rel=1e-12)
    assert rec["path_tip"] >= problem.line_length - 1e-12
    assert 0.0 < rec["time_to_reach"] <= 2.0
    # Standing still at the start reaches nothing, and says how far it stayed.
    still = harness.evaluate(
        problem, harness.Execution(t=t, q=np.tile(qs, (len(t), 1))), judge=False
    )
    assert not still["reached"]
    assert still["final_position_error"] == pytest.approx(problem.line_length, rel=1e-9)
    # A hand that passes the goal at the end without stopping has not settled.
    moving = harness.Execution(t=t[:201], q=qs + np.clip(t[:201] / 2.0, 0, 1)[:, None] * (qg - qs))
    assert not harness.evaluate(problem, moving, judge=False)["reached"]


def test_the_harness_counts_a_collision_the_judge_finds(problem) -> None:
    # Straight through the obstacles: the judge sees what the run touched.
    qs, qg = np.array(problem.q_start), np.array(problem.q_goal)
    t = np.linspace(0.0, 1.0, 11)
    rec = harness.evaluate(problem, harness.Execution(t=t, q=qs + t[:, None] * (qg - qs)))
    verdict = problems.judge(problem, t, qs + t[:, None] * (qg - qs))
    assert rec["collided"] == verdict.collided
    assert rec["judge"]["first_time"] == verdict.first_time


def test_an_open_loop_plan_is_played_within_half_the_velocity_limits() -> None:
    import peer_ompl

    body = problems.body_of("ur5")
    rng = np.random.default_rng(2)
    waypoints = rng.uniform(-1.0, 1.0, (6, body.dof))
    waypoints[3] = waypoints[2]  # a repeated waypoint
    t, q = peer_ompl.execute(waypoints, body, 0.01)
    np.testing.assert_allclose(q[0], waypoints[0])
    np.testing.assert_allclose(q[-1], waypoints[-1])
    speed = np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None]
    assert np.all(speed <= peer_ompl.SPEED_FRACTION * body.model.velocityLimit + 1e-9)
    # Every waypoint is passed through (within one sample's motion).
    for w in waypoints:
        assert np.min(np.abs(q - w).max(axis=1)) <= float(speed.max()) * 0.01 + 1e-9


def test_neo_collision_rows_are_the_distance_rates(problem) -> None:
    import peer_neo

    neo = peer_neo.neo_arm("panda")
    body = neo.body
    q = np.array(problem.q_goal)  # 2 cm from a board: rows are active
    body.place(q)
    rows, bounds = peer_neo.collision_rows(neo, neo.full(q), problem.obstacles)
    assert len(rows) > 0
    # Row k is n·J_p: minus the rate of that pair's distance, by finite differences.
    pairs = []
    for o_index, o in enumerate(problem.obstacles):
        near = o.point_distance(body.centers()) - body.radius
        for i in neo.elements:
            if near[i] < peer_neo.DI:
                d, _, _ = body.nearest(i, o)
                if 0 < d < peer_neo.DI:
                    pairs.append((i, o_index, d))
    assert len(pairs) == len(rows)
    # Each row's bound is the damper's: xi (d - ds) / (di - ds).
    expected = [peer_neo.XI * (d - peer_neo.DS) / (peer_neo.DI - peer_neo.DS) for _, _, d in pairs]
    np.testing.assert_allclose(bounds, expected, rtol=1e-12)
    rng = np.random.default_rng(5)
    dq = rng.normal(size=body.dof)
    eps = 1e-6
    for (i, k, _), row in zip(pairs, rows):
        o = problem.obstacles[k]
        body.place(q + eps * dq)
        up, _, _ = body.nearest(i, o)
        body.place(q - eps * dq)
        down, _, _ = body.nearest(i, o)
        rate = (up - down) / (2 * eps)
        assert -row[: body.dof] @ dq == pytest.approx(rate, abs=1e-5 * (1 + abs(rate)))


def test_neo_joint_damper_is_roboticstoolbox_s(problem) -> None:
    import peer_neo

    neo = peer_neo.neo_arm("panda")
    rng = np.random.default_rng(8)
    lo, hi = neo.q_lim
    for _ in range(20):
        q = rng.uniform(lo, hi)
        mine = peer_neo.joint_velocity_damper(neo, q)
        theirs = neo.robot.joint_velocity_damper(neo.full(q), peer_neo.PS, peer_neo.PI, neo.n)
        np.testing.assert_array_equal(mine[0], theirs[0])
        np.testing.assert_allclose(mine[1], theirs[1], rtol=1e-15)


def test_neo_without_the_manipulability_term_reaches_a_goal_in_free_space(problem) -> None:
    import dataclasses

    import peer_neo

    far = problems.Box((0.0, 0.0, -5.0), (0.1, 0.1, 0.1), name="far away")
    free = dataclasses.replace(problem, obstacles=(far,))
    run = peer_neo.neo_nomanip(free)
    rec = harness.evaluate(free, run)
    assert run.status == "settled" and rec["reached"], (run.status, rec["final_position_error"])
    assert not rec["collided"]
    assert math.isfinite(rec["time_to_reach"])


def test_ctrl_c_keeps_the_finished_problems(tmp_path: pathlib.Path) -> None:
    import signal
    import subprocess
    import time

    log = tmp_path / "runs.jsonl"
    cmd = [
        sys.executable,
        str(BENCH / "run.py"),
        "--robots",
        "panda",
        "--problems",
        "40",
        "--methods",
        "aloa_line",
        "--workers",
        "1",
        "--out",
        str(tmp_path),
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 600
        while not (log.exists() and log.read_text().count("\n") >= 1):
            assert proc.poll() is None, proc.stdout.read()
            assert time.monotonic() < deadline, "no problem finished in 10 minutes"
            time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, out
    assert "interrupted: keeping the finished problems" in out
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["meta"]["interrupted"] is True
    finished = [r for r in results["records"] if "problem" in r]
    assert 1 <= len(finished) < 40
    assert len(finished) == len(log.read_text().splitlines())
    assert "interrupted" in (tmp_path / "table.md").read_text()


def test_the_moving_box_way_rules_against_closed_forms(problem) -> None:
    """``moving.way_is_clear``: a way through a static obstacle, or passing nearer than
    30 cm to the base axis, is refused; one far from both is not (closed forms: the box's
    centre line against the obstacles' boxes and the vertical through the base)."""
    import moving

    # An obstacle whose centre is away from the base axis, crossed at right angles to the
    # radius (the line's nearest approach to the axis is the centre's own distance).
    board = max(problem.obstacles, key=lambda o: np.linalg.norm(np.array(o.center)[:2]))
    c = np.array(board.center)
    assert np.linalg.norm(c[:2]) > 0.35
    radial = c[:2] / np.linalg.norm(c[:2])
    v = 0.2 * np.array([-radial[1], radial[0], 0.0])
    assert not moving.way_is_clear(problem, c, v, 1.0)
    # The same way lifted 3 m: clear of the obstacle, and still away from the base.
    assert moving.way_is_clear(problem, c + np.array([0.0, 0.0, 3.0]), v, 1.0)
    v = np.array([0.2, 0.0, 0.0])
    # High above everything, and well away from the base: clear.
    far = np.array([0.0, 2.0, 3.0])
    assert moving.way_is_clear(problem, far, v, 1.0)
    # The same height, its line 10 cm from the base axis (y = 0.1): refused.
    assert not moving.way_is_clear(problem, np.array([0.0, 0.1, 3.0]), v, 1.0)


def test_a_small_moving_box_run_writes_every_problem(tmp_path: pathlib.Path) -> None:
    import moving

    assert moving.main(["--robots", "panda", "--problems", "2", "--out", str(tmp_path)]) == 0
    rows = [json.loads(line) for line in (tmp_path / "moving.jsonl").read_text().splitlines()]
    assert len(rows) == 2
    for r in rows:
        assert r["status"] == "skipped" or (r["box_distance"] > 0.0 and not r["collided_static"])
    assert "| all | 2 |" in (tmp_path / "table.md").read_text()
