"""The plan's simplification, ``aloa.planning._shortcut.shortcut``: greedy certified
shortcuts between a planner's waypoints, against a brute-force shortest chain on paths
whose clear segments are known."""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass

import numpy as np

from aloa.planning._shortcut import shortcut


@dataclass
class Cert:
    certified: bool


def blocked_by(walls):
    """A certify() that refuses a segment crossing any of the vertical walls ``x = c``
    whose y-extent ``[lo, hi]`` it passes through (a 2-D stand-in for a scene)."""
    calls = []

    def certify(a, b):
        calls.append((tuple(a), tuple(b)))
        for c, lo, hi in walls:
            if (a[0] - c) * (b[0] - c) < 0:
                t = (c - a[0]) / (b[0] - a[0])
                y = a[1] + t * (b[1] - a[1])
                if lo <= y <= hi:
                    return Cert(False)
        return Cert(True)

    return certify, calls


def fewest(path, certify):
    """Brute force: the fewest segments from the first waypoint to the last through
    waypoints in order, each one certified or one of the path's own."""
    m = len(path) - 1
    best = [math.inf] * (m + 1)
    best[0] = 0
    for j in range(1, m + 1):
        for i in range(j):
            if j == i + 1 or certify(path[i], path[j]).certified:
                best[j] = min(best[j], best[i] + 1)
    return best[m]


def test_a_clear_straight_path_becomes_one_segment():
    path = np.array([[x, 0.0] for x in np.linspace(0, 1, 9)])
    certify, _ = blocked_by([])
    kept, certs = shortcut(path, certify, math.inf, lambda: False)
    assert kept.tolist() == [path[0].tolist(), path[-1].tolist()]
    assert len(certs) == 1 and certs[0].certified


def test_every_kept_segment_is_certified_or_the_planners_own_and_near_the_fewest():
    rng = np.random.default_rng(3)
    for _ in range(200):
        m = int(rng.integers(2, 12))
        path = np.cumsum(rng.normal(0, 1, (m, 2)), axis=0)
        walls = [(rng.normal(), rng.normal() - 1, rng.normal() + 1) for _ in range(3)]
        certify, _ = blocked_by(walls)
        kept, certs = shortcut(path, certify, math.inf, lambda: False)
        # The kept waypoints are the path's, in order, the ends kept.
        index = [int(np.flatnonzero((path == w).all(axis=1))[0]) for w in kept]
        assert index == sorted(index) and index[0] == 0 and index[-1] == m - 1
        for (i, j), c in zip(itertools.pairwise(index), certs):
            if c is None:
                assert j == i + 1  # the planner's own segment
            else:
                assert c.certified and certify(path[i], path[j]).certified
        # Greedy farthest-first is not always the fewest, but never worse than the path.
        assert fewest(path, certify) <= len(kept) - 1 <= m - 1


def test_past_its_deadline_or_stopped_it_keeps_the_path():
    path = np.array([[x, 0.0] for x in np.linspace(0, 1, 6)])
    certify, calls = blocked_by([])
    for deadline, stopped in ((time.perf_counter() - 1.0, lambda: False), (math.inf, lambda: True)):
        calls.clear()
        kept, certs = shortcut(path, certify, deadline, stopped)
        assert np.array_equal(kept, path) and certs == [None] * 5 and not calls
