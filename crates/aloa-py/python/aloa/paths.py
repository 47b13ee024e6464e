"""Desired tip paths (SPEC §5), all relative to the tip's start point.

The paper's curves are traced once with ``phi(t) = 2 pi sin^2(pi t / (2 T))`` in the plane
tilted by ``tilt`` about x; velocity and acceleration start and end at zero, and the
derivatives are exact. ``circle(center=, normal=)`` is a circle in any plane through the
start; ``waypoints`` makes a C2 spline through offsets from the start, ``moves`` straight
moves with one duration each (``line`` and ``hold`` are single moves). Every path can carry
an orientation for ``task="pose"``: by default the start orientation is held;
``orientations=`` (slerped between waypoints), ``Path.with_orientation`` (constant) and
``Path.with_orientations`` (keyed in time) set one, with exact angular velocity and
acceleration.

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

__all__ = [
    "NAMES",
    "Path",
    "circle",
    "hold",
    "line",
    "moves",
    "named",
    "rhodonea",
    "tricuspid",
    "waypoints",
]

#: The paper's curves by name (``simulate(path=...)`` takes these too).
NAMES = ("circle", "tricuspid", "rhodonea")


def circle(
    radius: float | None = None,
    tilt: float | None = None,
    duration: float = 10.0,
    *,
    center: npt.ArrayLike | None = None,
    normal: npt.ArrayLike | None = None,
) -> Path:
    """``u = R cos(phi) - R``, ``v = R sin(phi)`` (R = 0.2 m, tilt pi/6 by default).

    With ``center`` (an offset from the start, in the plane) and/or ``normal``, the circle
    about that centre in the plane through the start normal to ``normal``, counter-clockwise
    about it; ``radius`` is then ``|center|``.
    """
    return Path.circle(radius, tilt, duration, center=center, normal=normal)


def tricuspid(a: float = 0.05, tilt: float = math.pi / 6, duration: float = 10.0) -> Path:
    """Deltoid ``u = a (2 cos(phi) + cos(2 phi) - 3)``, ``v = a (2 sin(phi) - sin(2 phi))``."""
    return Path.tricuspid(a, tilt, duration)


def rhodonea(
    a: float = 0.06, k: float = 2.0, tilt: float = math.pi / 6, duration: float = 10.0
) -> Path:
    """Rose ``u = a cos(k phi) cos(phi) - a``, ``v = a cos(k phi) sin(phi)``."""
    return Path.rhodonea(a, k, tilt, duration)


def waypoints(
    points: npt.ArrayLike, duration: float, orientations: npt.ArrayLike | None = None
) -> Path:
    """A C2 spline through ``points`` (k, 3), offsets from the start (m), at rest at both ends.

    ``orientations`` (k, 3, 3), world frame, are reached as the tip passes each point.
    """
    return Path.waypoints(points, duration, orientations)


def moves(
    points: npt.ArrayLike, durations: npt.ArrayLike, orientations: npt.ArrayLike | None = None
) -> Path:
    """Straight moves through ``points`` (k, 3), move i taking ``durations[i]`` s, at rest at
    every point; ``orientations`` (k, 3, 3) are reached with the points."""
    return Path.moves(points, durations, orientations)


def line(to: npt.ArrayLike, duration: float, orientation: npt.ArrayLike | None = None) -> Path:
    """One straight move to the offset ``to`` (m), at rest at both ends."""
    return Path.line(to, duration, orientation)


def hold(duration: float, orientation: npt.ArrayLike | None = None) -> Path:
    """Hold the start point for ``duration`` s, turning to ``orientation`` if given."""
    return Path.hold(duration, orientation)


def named(name: str) -> Path:
    """One of :data:`NAMES` with the sizes of SPEC §5."""
    return Path.named(name)
