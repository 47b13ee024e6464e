"""Shortening a planner's path by certified straight shortcuts, before it is timed.

The time parametrisation stops at every waypoint, so a plan is as good as it has few. OMPL's
own simplifier (``SimpleSetup.simplifySolution``) ends each round with B-spline smoothing,
which subdivides the path: measured on the reach benchmark's Panda problems it returned 10
to 49 waypoints and never finished early, spending its whole time budget (1 s) on every
plan. Here instead: from each kept waypoint, the farthest later one that a certified
straight segment reaches (tried from the far end), then on from there. Each try is a
certificate of the motion validator the planner used, so every segment kept is proved
clear; a waypoint that reaches nothing farther keeps the planner's own next segment.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np


def shortcut(
    waypoints: np.ndarray,
    certify: Callable[[np.ndarray, np.ndarray], Any],
    deadline: float,
    stopped: Callable[[], bool],
) -> tuple[np.ndarray, list]:
    """The path through the fewest of ``waypoints`` that greedy shortcuts find.

    ``certify(a, b)``: a segment's :class:`aloa.SegmentCertificate`. Past ``deadline``
    (``time.perf_counter()``) or once ``stopped()``, no more shortcuts are tried and the
    rest of the path is kept as it is.

    Returns the kept waypoints (the first and the last always among them) and, per
    segment, the certificate a shortcut earned, or None where the planner's own segment
    was kept (not certified here).
    """
    m = len(waypoints) - 1
    kept, certificates = [0], []
    i = 0
    while i < m:
        step: tuple[int, Any] = (i + 1, None)
        for j in range(m, i + 1, -1):
            if time.perf_counter() > deadline or stopped():
                break
            c = certify(waypoints[i], waypoints[j])
            if c.certified:
                step = (j, c)
                break
        i = step[0]
        kept.append(i)
        certificates.append(step[1])
    return waypoints[kept], certificates
