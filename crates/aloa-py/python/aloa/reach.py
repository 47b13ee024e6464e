"""``reach``: plan a way to a goal, follow it under ``cbf``, replan when the way is blocked.

One call (issue 27 §4): :func:`aloa.plan` finds a way in joint space on the scene as it is;
a ``Controller(task="joint")`` under ``cbf`` follows the plan's trajectory tick by tick,
with the barrier rows on the *live* scene (moving obstacles moved each tick, with their
velocity and acceleration, as ``simulate`` moves them); the arm brakes and a new plan is
made when the arm is held back (``blocked_time``) or the plan ahead collides with the live
scene. The model of time, the statuses and what it does not do are in
``docs/guide/reach.md``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from . import _aloa
from ._aloa import Interrupted, MotionValidator, StateChecker
from ._reach_reactive import ProgressWatch
from ._reach_result import PLAN_REASONS, REACH_STATUSES, PlanRecord, ReachResult
from ._reach_run import _Goal, _goal_of, _positive, _predicted_scene, _Run, _Timeout
from .planning import PLANNERS, InvalidGoal, InvalidStart
from .planning import plan as make_plan

__all__ = ["PLAN_REASONS", "REACH_STATUSES", "PlanRecord", "ReachResult", "reach"]


def reach(
    robot: Any,
    scene: Any,
    goal: Any,
    *,
    q0: Any = None,
    dq0: Any = None,
    dt: float = 0.001,
    timeout: float = 30.0,
    planner: str | None = "RRTConnect",
    retry_planner: str | None = "BKPIECE1",
    plan_time: float = 1.0,
    max_replans: int = 5,
    seed: int | None = None,
    obstacle_trajectories: dict | None = None,
    blocked_time: float = 0.5,
    blocked_error: float = 0.05,
    settle_time: float = 0.2,
    rest_speed: float = 0.01,
    joint_tolerance: float = 1e-3,
    plan_margin: float = 0.01,
    plan_speed: float = 0.8,
    plan_acceleration: float = 0.5,
    self_margin: float = 0.002,
    planning_hold: str | float = "wall",
    predict: float = 1.0,
    check_period: float = 0.05,
    check_horizon: float = 1.0,
    retry_wait: float = 0.25,
    plan_options: dict | None = None,
    progress: Callable[[int, int], object] | None = None,
    **settings: Any,
) -> ReachResult:
    """Plans from ``(q0, dq0)`` to ``goal`` among ``scene``'s obstacles, follows the plan under
    ``cbf`` on the live scene, and replans when blocked; returns a :class:`ReachResult`.

    ``goal``: an ``aloa.planning`` :class:`PoseGoal`, :class:`PositionGoal` or
    :class:`JointGoal` (a joint vector, a 4x4 pose or an ``aloa.Goal`` are taken too); its
    tolerances are what ``"reached"`` is judged by (a joint goal: ``joint_tolerance``).
    ``planner``: an OMPL planner name (:data:`aloa.planning.PLANNERS`), each plan given
    ``plan_time`` s (doubled after each attempt that gave none, up to 4x), seeded by ``seed``;
    after an attempt that gave none, every second one uses ``retry_planner`` instead (a
    planner that searches differently: BKPIECE1 found the way into UR5 cages that
    RRT-Connect did not; None: ``planner`` throughout);
    ``plan_options``: more keywords for :func:`aloa.plan`. ``planner=None``: no planner, the
    goal run of :func:`aloa.run_goal` (the reactive mode). ``obstacle_trajectories``:
    ``{index: aloa.ObstacleTrajectory}`` as ``simulate`` takes it. ``**settings``: the
    controller's (``d_inner``, ``barrier_margin``, ``joint_kp``, ...; ``scheme`` defaults to
    ``"cbf"``).

    The arm is simulated at ``dt`` up to ``timeout`` s (simulated). Each plan's wall time is
    simulated as a hold under cbf (``planning_hold="wall"``; a number: that many simulated
    seconds instead, for reproducible runs). The plan keeps ``d_inner + barrier_margin +
    plan_margin`` from the obstacles and ``d_self + barrier_margin + self_margin`` between
    links, and avoids each moving obstacle's sweep over the next ``predict`` s. Blocked: the
    joint error to the plan above ``blocked_error`` (rad) for ``blocked_time`` s; invalid:
    every ``check_period`` s (with moving obstacles), the plan's next ``check_horizon`` s fail
    a certificate on the live scene at ``d_inner + barrier_margin``. Then the arm brakes to
    rest under cbf and a new plan is made from there, at most ``max_replans`` times. A plan
    that stops short of the goal is followed only with moving obstacles; in a still scene
    the arm holds and the next attempt searches again. With
    moving obstacles, an attempt that gives no plan (the goal or the start held by an
    obstacle passing by) holds the arm ``retry_wait`` s and tries again, until ``timeout``;
    such attempts do not count towards ``max_replans``.
    Reached: the goal's tolerances held for ``settle_time`` s, and every joint slower than
    ``rest_speed`` (rad/s), measured on the recorded state.

    Statuses (:data:`REACH_STATUSES`): ``"reached"``; ``"blocked"`` (replans exhausted);
    ``"timeout"``; ``"unreachable"`` (the goal out of reach or in collision: the IK's or the
    planner's error in ``.error``); ``"invalid_start"`` (the start in collision or outside
    the joint limits: ``.error`` has the verdict). Bad numbers (a NaN goal, a tolerance <= 0,
    a bad ``q0``) raise ``ValueError``. Ctrl-C (or a ``KeyboardInterrupt`` from ``progress``)
    raises :class:`aloa.Interrupted` with the partial result as ``.result``; another exception
    from ``progress`` is re-raised with ``.result`` set.
    """
    wall = time.perf_counter()
    goal = _goal_of(goal, robot)
    dt = _positive("dt", dt)
    if dt > 1.0:
        raise ValueError(f"dt: at most 1 s, got {dt}")
    timeout = _positive("timeout", timeout)
    plan_time = _positive("plan_time", plan_time)
    blocked_time = _positive("blocked_time", blocked_time)
    blocked_error = _positive("blocked_error", blocked_error)
    settle_time = _positive("settle_time", settle_time, allow_zero=True)
    rest_speed = _positive("rest_speed", rest_speed)
    joint_tolerance = _positive("joint_tolerance", joint_tolerance)
    plan_margin = _positive("plan_margin", plan_margin, allow_zero=True)
    self_margin = _positive("self_margin", self_margin, allow_zero=True)
    for name, share in (("plan_speed", plan_speed), ("plan_acceleration", plan_acceleration)):
        if not (_positive(name, share) <= 1.0):
            raise ValueError(f"{name}: a share of the robot's limits in (0, 1], got {share}")
    predict = _positive("predict", predict, allow_zero=True)
    check_period = _positive("check_period", check_period)
    check_horizon = _positive("check_horizon", check_horizon)
    retry_wait = _positive("retry_wait", retry_wait)
    if planning_hold != "wall":
        planning_hold = _positive("planning_hold", planning_hold, allow_zero=True)
    if retry_planner is not None and retry_planner not in PLANNERS:
        raise ValueError(f"retry_planner: one of {PLANNERS} or None, got {retry_planner!r}")
    if not isinstance(max_replans, int) or isinstance(max_replans, bool) or max_replans < 0:
        raise ValueError(f"max_replans: expected an integer >= 0, got {max_replans!r}")
    n = robot.dof
    q0 = np.array(robot.q0 if q0 is None else q0, dtype=float)
    dq0 = np.zeros(n) if dq0 is None else np.array(dq0, dtype=float)
    for name, v in (("q0", q0), ("dq0", dq0)):
        if v.shape != (n,):
            raise ValueError(f"{name}: expected shape ({n},), got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name}: values must be finite")
    moving = []
    for i, traj in (obstacle_trajectories or {}).items():
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= i < len(scene):
            raise ValueError(f"obstacle_trajectories: no obstacle {i!r} in a scene of {len(scene)}")
        if not isinstance(traj, _aloa.ObstacleTrajectory):
            raise ValueError(f"obstacle_trajectories[{i}]: expected an aloa.ObstacleTrajectory")
        moving.append((int(i), traj, scene.obstacles[int(i)].pose))
    measure = _Goal(robot, goal, joint_tolerance)
    if planner is None:
        from ._reach_reactive import reach_reactive

        return reach_reactive(
            robot, scene, goal, measure, q0, dq0, dt, timeout, blocked_time, settle_time,
            rest_speed, obstacle_trajectories, progress, settings, wall,
        )  # fmt: skip

    watched = None if progress is None else ProgressWatch(progress)
    run = _Run(robot, scene, q0, dq0, dt, timeout, moving, watched, settings)
    s = run.ctrl.settings
    barrier = float(s.get("barrier_margin", 0.0))
    d_safe = float(s["d_inner"]) + barrier
    clearance = d_safe + plan_margin
    self_clearance = float(s.get("d_self", 0.005)) + barrier + self_margin
    options = dict(plan_options or {})
    clearance = float(options.pop("clearance", clearance))
    self_clearance = float(options.pop("self_clearance", self_clearance))
    if "jerk_max" not in options and np.all(np.isfinite(robot.dddq_max)):
        options["jerk_max"] = robot.dddq_max
    # The plan is timed within shares of the limits: the rest is the feedback's room (a
    # plan at the full limits leaves the PD none, and every tick would be relaxed).
    planning_robot = robot.with_limits(
        dq_max=plan_speed * robot.dq_max,
        dq_min=plan_speed * robot.dq_min,
        ddq_max=plan_acceleration * robot.ddq_max,
        ddq_min=plan_acceleration * robot.ddq_min,
    )
    plans: list[PlanRecord] = []
    state: dict[str, Any] = {"status": None, "reason": "", "error": None}

    def finish(status: str, reason: str, error: Any = None) -> None:
        state.update(status=status, reason=reason, error=error)

    def attempt(reason: str, failures: int) -> Any:
        """One plan from the current state: the Plan, or None (``finish`` was called for a
        final status, or the attempt gave nothing to execute)."""
        q_start, t_start = run.q.copy(), run.t
        live = run.live_scene()
        planning_scene = live
        predicted = 0.0
        if moving and predict > 0:
            planning_scene = _predicted_scene(live, moving, t_start, predict, 0.1)
            predicted = predict
        c, sc = clearance, self_clearance
        checker = StateChecker(robot, planning_scene, clearance=c, self_clearance=sc)
        verdict = checker.check(q_start)
        if not verdict.valid and predicted:
            # The sweep reaches the arm: plan on the scene as it is now.
            planning_scene, predicted = live, 0.0
            checker = StateChecker(robot, live, clearance=c, self_clearance=sc)
            verdict = checker.check(q_start)
        if not verdict.valid and verdict.violation in ("obstacle", "self_collision"):
            # Closer than the plan's margins but clear of collision: plan with what the
            # start has (the barrier keeps d_safe whatever the plan's clearance).
            d_self = float(s.get("d_self", 0.005))
            if verdict.min_distance < c:
                c = max(float(s["d_inner"]), verdict.min_distance - 1e-4)
            if verdict.min_self_distance < sc:
                sc = max(d_self, verdict.min_self_distance - 1e-4)
        record = PlanRecord(reason, t_start, None, 0.0, 0.0, c, None, None, predicted)
        plans.append(record)
        clock = time.perf_counter()
        budget = plan_time * min(4.0, 2.0**failures)
        p: Any = None
        error: Exception | None = None
        extra = dict(options)
        # Every waypoint is a stop: the shortcuts may take as long as the search (they end
        # when none is left, mostly within tens of milliseconds).
        extra.setdefault("simplify_time", budget)
        try:
            # After a failure, every second attempt searches with the other planner.
            name = retry_planner if retry_planner and failures % 2 == 1 else planner
            p = make_plan(
                planning_robot,
                planning_scene,
                q_start,
                goal,
                name,
                time_limit=budget,
                seed=None if seed is None else seed + len(plans) - 1,
                clearance=c,
                self_clearance=sc,
                **extra,
            )
        except Interrupted as e:
            record.plan = getattr(e, "plan", None)
            record.wall_time = time.perf_counter() - clock
            raise
        except InvalidStart as e:
            error = e
        except (InvalidGoal, _aloa.IkError) as e:
            error = e
        record.wall_time = time.perf_counter() - clock
        record.plan = p
        hold = record.wall_time if planning_hold == "wall" else float(planning_hold)
        record.hold_time = math.ceil(hold / dt - 1e-9) * dt
        if error is not None:
            record.error = f"{type(error).__name__}: {error}"
        first = len(plans) == 1
        if isinstance(error, InvalidStart):
            v = error.verdict
            in_collision = (
                v is None
                or v.violation in ("joint_limit", "not_finite")
                or (
                    v.min_distance < float(s["d_inner"])
                    or v.min_self_distance < float(s.get("d_self", 0.0))
                )
            )
            if first and in_collision:
                finish("invalid_start", str(error), error)
                return None
        elif isinstance(error, _aloa.IkUnreachable) or (error is not None and not moving):
            finish("unreachable", f"{type(error).__name__}: {error}", error)
            return None
        run.hold(q_start, record.hold_time)
        if error is not None:
            state["error"] = error
            return None
        if len(p.waypoints) < 2 or p.duration == 0:
            record.error = f"no plan to execute ({p.status}, {p.planner_status})"
            return None
        if not p.solved and not moving:
            # In a still scene a partial plan leads wherever the search stopped, and
            # following it costs seconds: the next attempt searches again, from here, with
            # twice the budget (measured on the reach benchmark: benches/RESULTS.md).
            record.error = f"no plan reached the goal ({p.status}, {p.planner_status})"
            return None
        return p

    def track(p: Any, record: PlanRecord) -> str:
        """Follows ``p``'s trajectory: ``"reached"``, ``"blocked"``, ``"invalid"`` or
        ``"partial"`` (the end of a plan that does not reach the goal)."""
        traj = p.trajectory
        duration, times = traj.duration, traj.times
        final = traj.waypoints[-1]
        q_d, dq_d, ddq_d = np.empty(n), np.empty(n), np.empty(n)
        t0 = run.t
        record.started = t0
        above = within = None
        next_check = t0 + check_period
        checker = validator = None
        while True:
            tau = run.t - t0
            if tau < duration:
                traj.sample_into(tau, q_d, dq_d, ddq_d)
            else:
                q_d[:], dq_d[:], ddq_d[:] = final, 0.0, 0.0
            out = run.tick(q_d, dq_d, ddq_d, "track")
            now = run.t - run.dt  # the tick's time
            if out.joint_error > blocked_error:
                above = now if above is None else above
                if now - above >= blocked_time - 1e-12:
                    return "blocked"
            else:
                above = None
            if moving and tau < duration and now >= next_check:
                next_check += check_period
                checker = StateChecker(
                    robot, run.live_scene(), clearance=d_safe, self_collision=False
                )
                validator = MotionValidator(checker, max_bisections=100)
                ahead = [q_d.copy()]
                end = min(duration, tau + check_horizon)
                ahead += [traj.waypoints[j] for j, tj in enumerate(times) if tau < tj < end]
                ahead.append(traj.sample(end)[0])
                for a, b in zip(ahead[:-1], ahead[1:]):
                    if validator.certify(a, b).status == "collision":
                        return "invalid"
            if tau >= duration:
                if not p.solved:
                    if run.at_rest(rest_speed):
                        return "partial"
                    continue
                if measure.met(run.q):
                    within = now if within is None else within
                    if now - within >= settle_time - 1e-12 and run.at_rest(rest_speed):
                        return "reached"
                else:
                    within = None

    interrupted = False
    pending: BaseException | None = None
    try:
        if not run.at_rest(rest_speed):
            run.brake(rest_speed, 1.0)
        reason, failures = "start", 0
        # Attempts that count towards max_replans (with moving obstacles, one that gave no
        # plan does not: what held the goal or the start moves on).
        counted = 0
        while state["status"] is None:
            if counted > max_replans:
                last = state["error"]
                if isinstance(last, (InvalidGoal, _aloa.IkError)):
                    finish("unreachable", f"{len(plans)} plans: {last}", last)
                else:
                    finish("blocked", f"{len(plans)} plans, none reached the goal ({reason})")
                break
            p = attempt(reason, failures)
            if state["status"] is not None:
                break
            if p is None and moving:
                run.hold(run.q.copy(), retry_wait)
                reason = "retry"
                continue
            counted += 1
            if p is None:
                reason, failures = "retry", failures + 1
                continue
            outcome = track(p, plans[-1])
            # A plan that stopped short earns the next one a longer budget.
            failures = failures + 1 if outcome == "partial" else 0
            if outcome == "reached":
                finish("reached", "the goal's tolerances held with the arm at rest")
                break
            reason = outcome
            if outcome != "partial":
                run.brake(rest_speed, 1.0)
    except _Timeout:
        finish("timeout", f"not reached within {timeout} s (simulated)")
    except KeyboardInterrupt:
        interrupted = True
        finish("timeout", "interrupted (Ctrl-C)")
    except Exception as e:
        if watched is None or not watched.raised:
            raise
        interrupted = True
        pending = e
        finish("timeout", f"stopped by {type(e).__name__}")
    result = _result(run, measure, goal, plans, state, time.perf_counter() - wall, interrupted)
    if pending is not None:
        pending.result = result  # type: ignore[attr-defined]
        raise pending
    if interrupted:
        err = Interrupted(
            f"reach interrupted at t = {result.duration:.3f} s (simulated); the partial "
            "result is in .result"
        )
        err.result = result  # type: ignore[attr-defined]
        err.trajectory = result.trajectory  # type: ignore[attr-defined]
        err.plan = plans[-1].plan if plans else None  # type: ignore[attr-defined]
        raise err
    return result


def _result(run: _Run, measure: _Goal, goal, plans, state, wall: float, interrupted: bool):
    """The ReachResult of the record so far."""
    from ._reach_reactive import build_result

    r = run.rec
    n = run.robot.dof
    arrays = {
        "t": np.array(r["t"], dtype=float),
        "q": np.array(r["q"], dtype=float).reshape(-1, n),
        "dq": np.array(r["dq"], dtype=float).reshape(-1, n),
        "ddq": np.array(r["ddq"], dtype=float).reshape(-1, n),
        "q_d": np.array(r["q_d"], dtype=float).reshape(-1, n),
        "min_distance": np.array(r["min_distance"], dtype=float),
        "joint_error": np.array(r["joint_error"], dtype=float),
    }
    targets = [p.plan.goals for p in plans if p.plan is not None and len(p.plan.goals)]
    goals = np.vstack(targets) if targets else None
    return build_result(
        run.ctrl,
        measure,
        goal,
        arrays,
        r["status"],
        r["phase"],
        {"iterations": r["iterations"], "residual": r["residual"], "active": r["active_pairs"]},
        plans,
        {i: np.array(v).reshape(-1, 4, 4) for i, v in run.obstacle_poses.items()},
        state,
        wall,
        interrupted,
        run.dt,
        goals,
        "plan",
    )
