"""Shapes on a matplotlib 3D axes: one function per shape kind (see :mod:`aloa._geometry`).

Each takes the axes, a shape in its own frame, the frame's pose, a colour and a legend
label, and returns the artists it made (so an animation can remove and redraw them).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ._geometry import Shape, to_world

Artists = list[Any]


def _point(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    p = to_world(pose, shape["point"])[0]
    return [ax.scatter(*p, s=60, marker="o", depthshade=False, color=colour, label=label)]


def _segment(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    ab = to_world(pose, np.array([shape["a"], shape["b"]]))
    return ax.plot(*ab.T, lw=2, color=colour, label=label)


def _capsule(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    ab = to_world(pose, np.array([shape["a"], shape["b"]]))
    return ax.plot(*ab.T, lw=6, alpha=0.5, color=colour, label=label, solid_capstyle="round")


def _window(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    v = to_world(pose, shape["vertices"])
    v = np.vstack([v, v[:1]])
    return ax.plot(*v.T, lw=2.5, color=colour, label=label)


def _sphere(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    u, w = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
    r, c = shape["radius"], pose[:3, 3]
    x = c[0] + r * np.cos(u) * np.sin(w)
    y = c[1] + r * np.sin(u) * np.sin(w)
    z = c[2] + r * np.cos(w)
    return [ax.plot_wireframe(x, y, z, lw=0.5, color=colour, label=label)]


def _edges(ax: Any, w: np.ndarray, pairs: Any, colour: Any, label: Any) -> Artists:
    out: Artists = []
    for n, (i, j) in enumerate(pairs):
        out += ax.plot(*w[[i, j]].T, lw=1.5, color=colour, label=label if n == 0 else None)
    return out


def _box(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    h = np.asarray(shape["half_extents"])
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    # Corners differing in one coordinate are joined by an edge.
    pairs = [(i, j) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1]
    return _edges(ax, to_world(pose, corners), pairs, colour, label)


def _cylinder(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    a, z = np.meshgrid(np.linspace(0, 2 * np.pi, 25), [-0.5, 0.5])
    r, length = shape["radius"], shape["length"]
    local = np.stack([r * np.cos(a), r * np.sin(a), length * z], axis=-1).reshape(-1, 3)
    w = to_world(pose, local).reshape(2, -1, 3)
    surf = ax.plot_surface(
        w[..., 0], w[..., 1], w[..., 2], color=colour, alpha=0.6, linewidth=0, label=label
    )
    return [surf]


def _convex_hull(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    w = to_world(pose, shape["points"])
    return [ax.scatter(*w.T, s=12, depthshade=False, color=colour, label=label)]


#: A drawn point cloud shows at most this many points (evenly thinned): a figure of 10^5
#: markers draws slowly and shows no more.
MAX_DRAWN_POINTS = 5000


def _points(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    pts = np.asarray(shape["points"], float).reshape(-1, 3)
    pts = pts[:: max(1, -(-len(pts) // MAX_DRAWN_POINTS))]
    w = to_world(pose, pts) if len(pts) else np.zeros((0, 3))
    return [ax.scatter(*w.T, s=2, depthshade=False, color=colour, label=label)]


def _mesh(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any) -> Artists:
    w = to_world(pose, shape["vertices"])
    faces = np.asarray(shape["faces"])
    return [
        ax.plot_trisurf(
            w[:, 0], w[:, 1], w[:, 2], triangles=faces, color=colour, alpha=0.6, label=label
        )
    ]


DRAWERS: dict[str, Callable[[Any, Shape, np.ndarray, Any, Any], Artists]] = {
    "point": _point,
    "segment": _segment,
    "capsule": _capsule,
    "window": _window,
    "sphere": _sphere,
    "box": _box,
    "cylinder": _cylinder,
    "convex_hull": _convex_hull,
    "points": _points,
    "mesh": _mesh,
}


def draw(ax: Any, shape: Shape, pose: np.ndarray, colour: Any, label: Any = None) -> Artists:
    """Draws ``shape`` at ``pose``; an unknown kind is drawn as its bounding points."""
    drawer = DRAWERS.get(shape["kind"])
    if drawer is None:
        from ._geometry import shape_points

        w = to_world(pose, shape_points(shape))
        return [ax.scatter(*w.T, s=12, color=colour, label=label)]
    return drawer(ax, shape, pose, colour, label)
