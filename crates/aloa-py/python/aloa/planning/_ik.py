"""``solve_ik``: world-frame goals to ranked, valid joint goals, by the core's damped least
squares (``aloa_core::planning::IkSolver``)."""

from __future__ import annotations

from .._aloa import IkInCollision, _solve_ik
from ._goals import PoseGoal, PositionGoal


def solve_ik(
    robot,
    scene,
    goal,
    q=None,
    *,
    clearance: float = 0.01,
    self_clearance: float = 0.005,
    joint_margin: float = 0.0,
    self_collision: bool = True,
    random_seeds: int = 30,
    max_iterations: int = 200,
    seed: int = 0,
    max_solutions: int = 8,
    prefer_clearance: float = 0.05,
    clearance_weight: float = 20.0,
    more_seeds: int = 300,
):
    """The joint goals of ``goal`` (a :class:`PoseGoal` or :class:`PositionGoal`), cheapest
    first: each within the joint bounds (limits less ``joint_margin``) and valid by
    :class:`aloa.StateChecker` with ``clearance`` / ``self_clearance``.

    Seeds: ``q`` (default: the robot's home), the home, then ``random_seeds`` seeded random
    configurations; when every solution they reach is in collision or within a margin, the
    search runs again with ``more_seeds`` random seeds (0: never). A redundant arm reaches a
    pose along a whole family of configurations, and few seeds can miss the clear part of
    it: on the reach benchmark's xArm7 problems, 30 seeds found no clear solution for 6 of
    24 goals that 100 to 300 seeds all found. Cost:
    ``|q_sol - q| + clearance_weight * max(0, prefer_clearance - d)`` with ``d`` the
    solution's obstacle distance. Returns a list of :class:`aloa.IkSolution`.

    Raises :class:`aloa.IkUnreachable` (no seed reached the goal) or
    :class:`aloa.IkInCollision` (reached only in collision or within a margin), both with
    ``closest_q``, ``closest_pose``, ``position_error``, ``angle_error`` and ``verdict``;
    ``aloa.Interrupted`` on Ctrl-C, with the ``solutions`` found so far; ``ValueError`` for
    bad numbers.
    """
    if q is None:
        q = robot.q0
    if isinstance(goal, PositionGoal):
        position, rotation = goal.position, None
        ptol, atol = goal.tolerance, 1.0
    elif isinstance(goal, PoseGoal):
        position, rotation = goal.position, goal.rotation
        ptol, atol = goal.position_tolerance, goal.angle_tolerance
    else:
        raise TypeError(
            f"goal: expected aloa.planning.PoseGoal or PositionGoal, got {type(goal).__name__}"
        )
    if not (isinstance(more_seeds, int) and more_seeds >= 0):
        raise ValueError(f"more_seeds: must be an integer >= 0, got {more_seeds!r}")

    def search(seeds: int):
        return _solve_ik(
            robot,
            scene,
            q,
            position,
            rotation,
            ptol,
            atol,
            clearance=clearance,
            self_clearance=self_clearance,
            joint_margin=joint_margin,
            self_collision=self_collision,
            random_seeds=seeds,
            max_iterations=max_iterations,
            seed=seed,
            max_solutions=max_solutions,
            prefer_clearance=prefer_clearance,
            clearance_weight=clearance_weight,
        )

    try:
        return search(random_seeds)
    except IkInCollision:
        if more_seeds <= random_seeds:
            raise
    # The same generator and seed: the first seeds are the ones just tried, so the error
    # this raises has the clearest solution of both.
    return search(more_seeds)
