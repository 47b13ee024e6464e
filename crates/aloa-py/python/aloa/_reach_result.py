"""What :func:`aloa.reach` returns: :class:`ReachResult` (the status, the numbers behind it,
the record of every tick) and one :class:`PlanRecord` per plan it made."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: How a reach ends (``ReachResult.status``).
REACH_STATUSES = ("reached", "blocked", "timeout", "unreachable", "invalid_start")

#: Why a plan was made (``PlanRecord.reason``): the first one; after the arm was held back
#: for ``blocked_time``; after the plan ahead was found in collision with the live scene;
#: at the end of a partial plan (the planner's best within its budget, followed only with
#: moving obstacles); after an attempt that gave no plan (or, in a still scene, a partial
#: one).
PLAN_REASONS = ("start", "blocked", "invalid", "partial", "retry")


@dataclass
class PlanRecord:
    """One plan of a reach: when (simulated time ``t`` the arm stood still and planning
    began), why (:data:`PLAN_REASONS`), the :class:`aloa.Plan` (None when planning raised:
    ``error`` says why), the planner's wall time, and the simulated hold that stood for it
    (``hold_time``, s). ``started`` is the simulated time its trajectory began (None: not
    executed). ``clearance`` is the obstacle clearance it was planned with (m)."""

    reason: str
    t: float
    plan: Any
    wall_time: float
    hold_time: float
    clearance: float
    #: When its trajectory began (s, simulated); None: not executed.
    started: float | None
    #: Why planning gave no plan (the exception's sentence); None: it gave one.
    error: str | None
    #: Moving obstacles were swept over this horizon (s) in the planning scene (0: none).
    predicted: float = 0.0

    def summary(self) -> dict[str, Any]:
        """The record as plain data (the plan's own summary under ``plan``)."""
        return {
            "reason": self.reason,
            "t": self.t,
            "wall_time": self.wall_time,
            "hold_time": self.hold_time,
            "clearance": self.clearance,
            "predicted": self.predicted,
            "started": self.started,
            "error": self.error,
            "plan": None if self.plan is None else self.plan.summary(),
        }


@dataclass
class ReachResult:
    """How a reach ended, the numbers behind it, and its record.

    ``status`` (:data:`REACH_STATUSES`) and ``reason`` (a sentence). The final errors are
    measured at the last recorded state: the tip's distance (m) and rotation angle (rad) to
    the goal pose (a position goal: the angle is NaN; a joint goal: to the goal's tip pose),
    and ``joint_error`` (a joint goal's largest ``|q - q_goal|``; else the distance to the
    nearest IK goal the plans aimed at, NaN without a plan). ``min_distance`` is the
    smallest link-obstacle distance over every tick (m, the controller's distance engine).
    ``time_to_reach`` (s, simulated): from the start to the moment after which the goal's
    tolerances held (None unless reached). ``planning_time``: the planner's wall time, all
    plans together (s). ``path_length``: ``sum |Δq|`` over the record (rad).

    The record, one row per control tick (numpy arrays): ``t``, ``q``, ``dq``, ``ddq``,
    ``q_d`` (the joint reference the tick tracked), ``step_status`` (the controller's
    statuses), ``min_distance``, ``joint_error`` (the step's ``max |q - q_d|``) and
    ``phase`` (``"track"``, ``"brake"``, ``"hold"``: the planning hold, ``"goal"``: the
    reactive mode). ``obstacle_poses``: ``{index: (N, 4, 4)}`` for the moving obstacles.
    ``trajectory``: the record as an :class:`aloa.Trajectory` (its ``summary()`` gives the
    limits, the jerk and the statuses; the jerk numbers here come from it).
    """

    status: str
    reason: str
    goal: Any
    position_error: float
    angle_error: float
    joint_error: float
    min_distance: float
    time_to_reach: float | None
    planning_time: float
    path_length: float
    jerk_p99: float
    jerk_max: float
    accel_sign_flips: int
    limits_respected: bool
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    q_d: np.ndarray
    step_status: list
    min_distances: np.ndarray
    joint_errors: np.ndarray
    phase: list
    #: The record as an :class:`aloa.Trajectory` (None: nothing recorded).
    trajectory: Any
    #: The exception behind an ``"unreachable"`` or ``"invalid_start"`` status (else None).
    error: Any
    plans: list = field(default_factory=list)
    obstacle_poses: dict = field(default_factory=dict)
    wall_time: float = 0.0
    interrupted: bool = False
    mode: str = "plan"

    @property
    def reached(self) -> bool:
        """``True`` if the goal's tolerances were met with the arm at rest."""
        return self.status == "reached"

    @property
    def replans(self) -> int:
        """Plans made after the first."""
        return max(0, len(self.plans) - 1)

    @property
    def plan_time(self) -> float:
        """The planning wall time, all plans together (s): ``planning_time``."""
        return self.planning_time

    @property
    def duration(self) -> float:
        """The simulated time of the record (s)."""
        return float(self.t[-1]) if len(self.t) else 0.0

    def summary(self) -> dict[str, Any]:
        """The result's numbers as plain data (no arrays)."""
        counts: dict[str, int] = {}
        for s in self.step_status:
            counts[s] = counts.get(s, 0) + 1
        phases: dict[str, int] = {}
        for p in self.phase:
            phases[p] = phases.get(p, 0) + 1
        return {
            "status": self.status,
            "reason": self.reason,
            "mode": self.mode,
            "position_error": self.position_error,
            "angle_error": self.angle_error,
            "joint_error": self.joint_error,
            "min_distance": self.min_distance,
            "time_to_reach": self.time_to_reach,
            "duration": self.duration,
            "planning_time": self.planning_time,
            "path_length": self.path_length,
            "jerk_p99": self.jerk_p99,
            "jerk_max": self.jerk_max,
            "accel_sign_flips": self.accel_sign_flips,
            "limits_respected": self.limits_respected,
            "replans": self.replans,
            "plans": [p.summary() for p in self.plans],
            "steps": len(self.t),
            "status_counts": counts,
            "phase_steps": phases,
            "max_joint_error": float(np.max(self.joint_errors)) if len(self.t) else math.nan,
            "wall_time": self.wall_time,
            "interrupted": self.interrupted,
        }

    def __repr__(self) -> str:
        return (
            f"ReachResult(status={self.status!r}, position_error={self.position_error:.2e}, "
            f"angle_error={self.angle_error:.2e}, min_distance={self.min_distance:.4f}, "
            f"time={self.duration:.3f}, plans={len(self.plans)}, reason={self.reason!r})"
        )


# Exported as aloa.PlanRecord / aloa.ReachResult: every public class reports the one module
# users import it from.
PlanRecord.__module__ = "aloa"
ReachResult.__module__ = "aloa"
