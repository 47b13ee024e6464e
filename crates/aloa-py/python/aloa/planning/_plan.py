"""``plan``: OMPL in joint space with aloa's state checker and certifying motion validator,
then simplification, a certificate per segment, and the time parametrisation of the core.

OMPL's Python bindings (nanobind) take a validity checker and a motion validator only as
Python objects (a callable or a subclass of ``StateValidityChecker`` /
``MotionValidator``): there is no entry point for a foreign function pointer, so every
state costs one Python call. It is kept to one: ``state[0:n]`` (a list) handed straight to
the Rust validator, ``MotionValidator.is_valid``; every motion likewise to
``MotionValidator.check_motion``. Both go to the one validator, which keeps the ends of the
segments it certified last: a motion from a tree node certified before does not measure
that node again, nor does a state check of it.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._aloa import Interrupted, MotionValidator, StateChecker, WaypointTrajectory
from ._errors import InvalidGoal, InvalidStart
from ._goals import JointGoal, PoseGoal, PositionGoal
from ._ik import solve_ik
from ._shortcut import shortcut

#: OMPL's geometric planners that ``plan`` takes by name (any other subclass of
#: ``ompl.base.Planner`` in ``ompl.geometric`` works too).
PLANNERS = (
    "RRTConnect",
    "RRT",
    "RRTstar",
    "InformedRRTstar",
    "SORRTstar",
    "BITstar",
    "AORRTC",
    "PRM",
    "PRMstar",
    "FMT",
    "BFMT",
    "KPIECE1",
    "BKPIECE1",
    "LBKPIECE1",
)

#: OMPL statuses that mean the planner gave up (anything else short of exact: the budget).
FAILED = ("Crash", "Abort", "Invalid start", "Invalid goal", "Unrecognized goal type")

STATUSES = ("solved", "timeout", "interrupted", "uncertified", "failed")


@dataclass
class Plan:
    """A plan in joint space.

    ``status``: ``"solved"`` (the goal reached, every segment certified), ``"timeout"``
    (nothing reached the goal within the time budget: ``waypoints`` is the best partial
    plan, from the start towards the goal, still certified), ``"interrupted"`` (Ctrl-C:
    the partial plan so far), ``"uncertified"`` (a segment of the planner's path failed
    its certificate: not to be executed), ``"failed"`` (the planner gave up: see
    ``planner_status``).
    """

    status: str
    planner: str
    planner_status: str
    start: np.ndarray
    #: The joint goals the planner was given (the IK's, best first, for a pose goal).
    goals: np.ndarray
    #: ``(m, dof)``: start first; the last is the goal reached when solved.
    waypoints: np.ndarray
    #: One :class:`aloa.SegmentCertificate` per segment.
    certificates: list
    #: Timed within the robot's limits, at rest at each waypoint (None without waypoints).
    trajectory: Any
    planning_time: float
    simplification_time: float
    certification_time: float
    total_time: float
    #: Joint-space distance from the last waypoint to the nearest goal (0 when solved).
    goal_distance: float
    #: The IK's solutions for a pose or position goal (else empty).
    ik_solutions: list = field(default_factory=list)
    #: States and motions the planner asked about.
    state_checks: int = 0
    motion_checks: int = 0

    @property
    def solved(self) -> bool:
        """``True`` if the plan reaches the goal and every segment is certified."""
        return self.status == "solved"

    @property
    def duration(self) -> float:
        """The trajectory's duration (s); 0 without one."""
        return 0.0 if self.trajectory is None else self.trajectory.duration

    def summary(self) -> dict:
        """The plan's numbers as plain data."""
        bounds = [c.distance_bound for c in self.certificates if c.certified]
        return {
            "status": self.status,
            "planner": self.planner,
            "planner_status": self.planner_status,
            "waypoints": len(self.waypoints),
            "duration": self.duration,
            "planning_time": self.planning_time,
            "simplification_time": self.simplification_time,
            "certification_time": self.certification_time,
            "total_time": self.total_time,
            "goal_distance": self.goal_distance,
            "certified_segments": sum(c.certified for c in self.certificates),
            "segments": len(self.certificates),
            "min_distance_bound": min(bounds) if bounds else math.nan,
            "state_checks": self.state_checks,
            "motion_checks": self.motion_checks,
        }


def _ompl():
    try:
        from ompl import base, geometric, util
    except ImportError as e:  # pragma: no cover - the test extra has it
        raise ImportError("aloa.plan needs OMPL: pip install ompl (2.x)") from e
    return base, geometric, util


_ADAPTERS: dict = {}


def _adapters():
    """OMPL subclasses calling the Rust checkers, made once (OMPL is imported lazily)."""
    if _ADAPTERS:
        return _ADAPTERS["validity"], _ADAPTERS["motion"]
    ob, _, _ = _ompl()

    class _Validity(ob.StateValidityChecker):
        def __init__(self, si, is_valid, n):
            super().__init__(si)
            self._is_valid, self._n, self.count = is_valid, n, 0

        def isValid(self, state):
            self.count += 1
            return self._is_valid(state[0 : self._n])

    class _Motion(ob.MotionValidator):
        def __init__(self, si, check_motion, n):
            super().__init__(si)
            self._check, self._n, self.count = check_motion, n, 0
            # Past this `time.perf_counter()` (or once stopped) every motion is refused:
            # OMPL checks its termination condition only between motions, and a refused
            # motion is never unsafe.
            self.deadline, self.stopped = math.inf, lambda: False

        def checkMotion(self, a, b):
            if time.perf_counter() > self.deadline or self.stopped():
                return False
            self.count += 1
            return self._check(a[0 : self._n], b[0 : self._n])

    _ADAPTERS["validity"], _ADAPTERS["motion"] = _Validity, _Motion
    return _Validity, _Motion


def _waypoints(path, n: int) -> np.ndarray:
    """An OMPL path's states as an array, one row per state."""
    return np.array([path.getState(i)[0:n] for i in range(path.getStateCount())], dtype=float)


def _as_goal(goal, n: int):
    """A goal object: ours, an array (a joint goal), or one with the same attributes."""
    if isinstance(goal, (PoseGoal, PositionGoal, JointGoal)):
        return goal
    if hasattr(goal, "q"):
        return JointGoal(goal.q)
    if hasattr(goal, "position") and getattr(goal, "rotation", None) is not None:
        tol = {
            k: getattr(goal, k)
            for k in ("position_tolerance", "angle_tolerance")
            if hasattr(goal, k)
        }
        return PoseGoal(goal.position, goal.rotation, **tol)
    if hasattr(goal, "position"):
        tol = {"tolerance": goal.tolerance} if hasattr(goal, "tolerance") else {}
        return PositionGoal(goal.position, **tol)
    q = np.array(goal, dtype=float)
    if q.shape != (n,):
        raise ValueError(
            f"goal: expected a PoseGoal, PositionGoal, JointGoal or a joint vector of shape "
            f"({n},), got shape {q.shape}"
        )
    return JointGoal(q)


def _describe(verdict) -> str:
    details = ", ".join(f"{k}={v}" for k, v in verdict.details.items())
    return f"{verdict.violation} ({details})" if details else verdict.violation


# Exported as aloa.Plan: every public class reports the one module users import it from.
Plan.__module__ = "aloa"


def plan(
    robot,
    scene,
    start,
    goal,
    planner: str = "RRTConnect",
    *,
    time_limit: float = 1.0,
    seed: int | None = None,
    clearance: float = 0.01,
    self_clearance: float = 0.005,
    joint_margin: float = 0.0,
    bound_cutoff: float = 0.15,
    max_bisections: int = 1000,
    simplify: bool = True,
    simplify_time: float | None = None,
    jerk_max=None,
    goal_samples: int = 4,
    ik: dict | None = None,
    planner_range: float | str | None = "auto",
) -> Plan:
    """Plans from ``start`` to ``goal`` among ``scene``'s obstacles, in joint space.

    ``goal``: a joint vector or :class:`JointGoal`, or a :class:`PoseGoal` /
    :class:`PositionGoal`, which :func:`solve_ik` turns into up to ``goal_samples`` joint
    goals (``ik``: its keyword options) that the planner may reach any of. ``planner``:
    any OMPL geometric planner by name (:data:`PLANNERS`). ``time_limit`` (s) bounds the
    search; ``simplify_time`` (default ``min(time_limit, 0.5)``) the simplification, which
    replaces the planner's path by certified straight shortcuts between its waypoints
    (greedy, farthest first: fewer waypoints, each one a stop of the trajectory) and ends when it
    finds no more.
    ``seed`` seeds OMPL's generators (OMPL seeds them once per process: later plans in the
    same process are reproducible only as a sequence). The checkers' margins are
    ``clearance``, ``self_clearance``, ``joint_margin`` (see :class:`aloa.StateChecker`);
    ``max_bisections`` bounds each certificate. ``jerk_max`` (a number or ``(dof,)``)
    adds jerk bounds to the time parametrisation. ``planner_range`` (rad) is the longest
    motion a tree-growing planner tries at once: a certificate costs about its length, and
    a motion that fails costs its share of the budget before it does. ``"auto"``: 0.5 rad
    for RRT-Connect (measured: faster on clutter than OMPL's default, a fifth of the
    space's extent), OMPL's own for the others; None: OMPL's own.

    Returns a :class:`Plan` (see its ``status``). Raises :class:`InvalidStart`,
    :class:`InvalidGoal`, :class:`aloa.IkUnreachable`, :class:`aloa.IkInCollision`,
    ``ValueError`` for bad numbers, and ``aloa.Interrupted`` on Ctrl-C with the partial
    ``plan``.
    """
    clock = time.perf_counter()
    ob, og, ou = _ompl()
    if not (isinstance(time_limit, (int, float)) and math.isfinite(time_limit) and time_limit > 0):
        raise ValueError(f"time_limit: must be a positive number of seconds, got {time_limit!r}")
    if simplify_time is None:
        simplify_time = min(float(time_limit), 0.5)
    elif not (math.isfinite(simplify_time) and simplify_time >= 0):
        raise ValueError(f"simplify_time: must be >= 0, got {simplify_time!r}")
    if not isinstance(goal_samples, int) or goal_samples < 1:
        raise ValueError(f"goal_samples: must be a positive integer, got {goal_samples!r}")
    planner_class = getattr(og, planner, None) if isinstance(planner, str) else None
    if not (isinstance(planner_class, type) and issubclass(planner_class, ob.Planner)):
        raise ValueError(
            f"planner: {planner!r} is not an OMPL geometric planner; try one of {PLANNERS}"
        )
    n = robot.dof
    start = np.array(start, dtype=float)
    if start.shape != (n,):
        raise ValueError(f"start: expected shape ({n},), got {start.shape}")
    if not np.all(np.isfinite(start)):
        raise ValueError("start: values must be finite")
    if not (np.all(np.isfinite(robot.ddq_max)) and np.all(np.isfinite(robot.ddq_min))):
        raise ValueError(
            "the time parametrisation needs finite acceleration limits: "
            "robot.with_limits(ddq_max=...)"
        )
    checker = StateChecker(
        robot,
        scene,
        clearance=clearance,
        self_clearance=self_clearance,
        joint_margin=joint_margin,
        bound_cutoff=bound_cutoff,
    )
    validator = MotionValidator(checker, max_bisections=max_bisections)
    verdict = checker.check(start)
    if not verdict.valid:
        raise InvalidStart(f"the start is not a valid state: {_describe(verdict)}", verdict)

    goal = _as_goal(goal, n)
    ik_solutions: list = []
    if isinstance(goal, JointGoal):
        if goal.q.shape != (n,):
            raise ValueError(f"goal: expected shape ({n},), got {goal.q.shape}")
        v = checker.check(goal.q)
        if not v.valid:
            raise InvalidGoal(f"the goal is not a valid state: {_describe(v)}", v)
        goals = [goal.q]
    else:
        ik_solutions = solve_ik(
            robot,
            scene,
            goal,
            start,
            clearance=clearance,
            self_clearance=self_clearance,
            joint_margin=joint_margin,
            **(ik or {}),
        )
        goals = [s.q for s in ik_solutions[:goal_samples]]

    # The state space: the joint bounds; a joint without limits within ±π of everything.
    lower, upper = checker.lower, checker.upper
    everything = np.vstack([start, *goals])
    lower = np.where(np.isfinite(lower), lower, np.minimum(-math.pi, everything.min(axis=0)))
    upper = np.where(np.isfinite(upper), upper, np.maximum(math.pi, everything.max(axis=0)))
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    validity_class, motion_class = _adapters()
    validity = validity_class(si, validator.is_valid, n)
    motion = motion_class(si, validator.check_motion, n)
    si.setStateValidityChecker(validity)
    si.setMotionValidator(motion)
    si.setup()
    ss = og.SimpleSetup(si)

    def state(q):
        s = si.allocState()
        for i in range(n):
            s[i] = float(q[i])
        return s

    ss.setStartState(state(start))
    if len(goals) == 1:
        ss.setGoalState(state(goals[0]))
    else:
        goal_states = ob.GoalStates(si)
        for g in goals:
            goal_states.addState(state(g))
        ss.setGoal(goal_states)
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_WARN)
    if seed is not None:
        # OMPL takes a seed only before its first generator is made (once per process);
        # after that it says so at its error level, which is no error of ours.
        ou.setLogLevel(ou.LOG_NONE)
        ou.RNG.setSeed(int(seed))
        ou.setLogLevel(ou.LOG_WARN)
    search = planner_class(si)
    if planner_range == "auto":
        planner_range = 0.5 if planner == "RRTConnect" else None
    elif planner_range is not None and not (
        isinstance(planner_range, (int, float))
        and math.isfinite(planner_range)
        and planner_range > 0
    ):
        raise ValueError(
            f"planner_range: must be a positive number of radians, got {planner_range!r}"
        )
    if planner_range is not None and hasattr(search, "setRange"):
        search.setRange(float(planner_range))
    ss.setPlanner(search)

    stop: dict[str, Any] = {"flag": False}
    previous = None
    if threading.current_thread() is threading.main_thread():
        current = signal.getsignal(signal.SIGINT)
        if current is not signal.SIG_IGN:
            previous = current

            def on_sigint(signum, frame):
                stop["flag"] = True
                if "ptc" in stop:
                    stop["ptc"].terminate()

            signal.signal(signal.SIGINT, on_sigint)
    try:

        def stopped() -> bool:
            return stop["flag"]

        # A condition of C++ parts only: the PRM planners evaluate it on a thread of their
        # own, which cannot take the GIL that solve() holds, so a Python callable there
        # deadlocks the search. Ctrl-C ends it through terminate() instead.
        ptc = ob.timedPlannerTerminationCondition(float(time_limit))
        stop["ptc"] = ptc
        motion.stopped = stopped
        t = time.perf_counter()
        motion.deadline = t + float(time_limit)
        status = ss.solve(ptc)
        planning_time = time.perf_counter() - t
        motion.deadline = math.inf
        exact = ss.haveExactSolutionPath()
        simplification_time = 0.0
        unsimplified = None
        known: list = []
        if ss.haveSolutionPath():
            waypoints = _waypoints(ss.getSolutionPath(), n)
        else:
            waypoints = start[None, :].copy()
        if exact and simplify and simplify_time > 0 and not stop["flag"]:
            unsimplified = waypoints
            t = time.perf_counter()
            # A failed shortcut is dropped: its violation is not measured.
            waypoints, known = shortcut(
                waypoints,
                lambda a, b: validator.certify(a, b, explain=False),
                t + float(simplify_time),
                stopped,
            )
            simplification_time = time.perf_counter() - t
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
        ou.setLogLevel(level)

    def certify(path: np.ndarray, known: list) -> list:
        # A shortcut's certificate is kept; every other segment is certified here.
        return [
            k if k is not None else validator.certify(a, b)
            for a, b, k in zip(path[:-1], path[1:], known + [None] * len(path))
        ]

    t = time.perf_counter()
    certificates = certify(waypoints, known)
    all_certified = all(c.certified for c in certificates)
    if unsimplified is not None and not all_certified:
        # The planner's own path was built of checked motions: it is the plan then.
        kept = certify(unsimplified, [])
        if all(c.certified for c in kept):
            waypoints, certificates, all_certified = unsimplified, kept, True
    certification_time = time.perf_counter() - t
    goal_distance = float(min(np.linalg.norm(waypoints[-1] - g) for g in goals))
    if stop["flag"]:
        outcome = "interrupted"
    elif not all_certified:
        outcome = "uncertified"
    elif exact:
        outcome = "solved"
    elif str(status) in FAILED:
        outcome = "failed"
    else:
        outcome = "timeout"
    # The certified prefix is what may be executed: an uncertified segment is not timed.
    timed = waypoints
    if not all_certified:
        first_bad = next(i for i, c in enumerate(certificates) if not c.certified)
        timed = waypoints[: first_bad + 1]
    trajectory = WaypointTrajectory(robot, timed, jerk_max=jerk_max)
    result = Plan(
        status=outcome,
        planner=planner,
        planner_status=str(status),
        start=start,
        goals=np.array(goals),
        waypoints=waypoints,
        certificates=certificates,
        trajectory=trajectory,
        planning_time=planning_time,
        simplification_time=simplification_time,
        certification_time=certification_time,
        total_time=time.perf_counter() - clock,
        goal_distance=0.0 if outcome == "solved" else goal_distance,
        ik_solutions=ik_solutions,
        state_checks=validity.count,
        motion_checks=motion.count,
    )
    # OMPL's objects hold ours: release them before returning.
    ss.clear()
    if stop["flag"]:
        err = Interrupted(
            f"planning interrupted after {planning_time:.3f} s; the partial plan "
            f"({len(waypoints)} waypoints, certified) is in .plan"
        )
        err.plan = result
        raise err
    return result
