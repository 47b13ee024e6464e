"""Desired tip paths (SPEC §5), all relative to the tip's start point.

The paper's curves are traced once with ``phi(t) = 2 pi sin^2(pi t / (2 T))`` in the plane
tilted by ``tilt`` about x; velocity and acceleration start and end at zero, and the
derivatives are exact. ``waypoints`` makes a C2 spline through offsets from the start.

>>> import math, aloa
>>> path = aloa.paths.circle(radius=0.2, tilt=math.pi / 6, duration=10.0)
>>> r, dr, ddr = path.evaluate(2.5, [0.0, 0.0, 1.0])
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ._aloa import Path

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["NAMES", "Path", "circle", "named", "rhodonea", "tricuspid", "waypoints"]

#: The paper's curves by name (``simulate(path=...)`` takes these too).
NAMES = ("circle", "tricuspid", "rhodonea")


def circle(radius: float = 0.2, tilt: float = math.pi / 6, duration: float = 10.0) -> Path:
    """``u = R cos(phi) - R``, ``v = R sin(phi)``."""
    return Path.circle(radius, tilt, duration)


def tricuspid(a: float = 0.05, tilt: float = math.pi / 6, duration: float = 10.0) -> Path:
    """Deltoid ``u = a (2 cos(phi) + cos(2 phi) - 3)``, ``v = a (2 sin(phi) - sin(2 phi))``."""
    return Path.tricuspid(a, tilt, duration)


def rhodonea(
    a: float = 0.06, k: float = 2.0, tilt: float = math.pi / 6, duration: float = 10.0
) -> Path:
    """Rose ``u = a cos(k phi) cos(phi) - a``, ``v = a cos(k phi) sin(phi)``."""
    return Path.rhodonea(a, k, tilt, duration)


def waypoints(points: npt.ArrayLike, duration: float) -> Path:
    """A C2 spline through ``points`` (k, 3), offsets from the start (m), at rest at both ends."""
    return Path.waypoints(points, duration)


def named(name: str) -> Path:
    """One of :data:`NAMES` with the sizes of SPEC §5."""
    return Path.named(name)
