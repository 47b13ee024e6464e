"""The paper's six-panel figure of a run (needs ``aloa[plot]``, i.e. matplotlib).

(a) the arm in 3D as stick figures every ~0.5 s, with the obstacles and the desired path;
(b) tip error; (c) minimum link-obstacle distance with ``d_inner``/``d_outer``;
(d) q; (e) dq; (f) ddq with its limits.

>>> aloa.plot.trajectory(traj, "fig3.png")

Rendering uses matplotlib's Agg canvas directly, so no pyplot state or GUI backend is
touched.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ._aloa import Obstacle, Trajectory

__all__ = ["figure", "trajectory"]


def _matplotlib() -> Any:
    try:
        import matplotlib
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("aloa.plot needs matplotlib: pip install 'aloa[plot]'") from e
    return matplotlib


def _to_world(pose: np.ndarray, pts: np.ndarray) -> np.ndarray:
    pts = np.atleast_2d(pts)
    return pts @ pose[:3, :3].T + pose[:3, 3]


def _draw_obstacle(ax: Any, obstacle: Obstacle, color: str, label: str | None) -> None:
    shape = obstacle.shape()
    pose = obstacle.pose
    kind = shape["kind"]
    kw: dict[str, Any] = {"color": color, "label": label}
    if kind == "point":
        p = _to_world(pose, shape["point"])[0]
        ax.scatter(*p, s=60, marker="o", depthshade=False, **kw)
    elif kind in ("segment", "capsule"):
        ab = _to_world(pose, np.array([shape["a"], shape["b"]]))
        ax.plot(
            *ab.T, lw=2 if kind == "segment" else 6, alpha=1.0 if kind == "segment" else 0.5, **kw
        )
    elif kind == "window":
        v = _to_world(pose, shape["vertices"])
        v = np.vstack([v, v[:1]])
        ax.plot(*v.T, lw=2.5, **kw)
    elif kind == "sphere":
        u, w = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
        r = shape["radius"]
        c = pose[:3, 3]
        ax.plot_wireframe(
            c[0] + r * np.cos(u) * np.sin(w),
            c[1] + r * np.sin(u) * np.sin(w),
            c[2] + r * np.cos(w),
            lw=0.5,
            **kw,
        )
    elif kind == "box":
        h = np.asarray(shape["half_extents"])
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        w = _to_world(pose, corners)
        first = True
        for i in range(8):
            for j in range(i + 1, 8):
                if bin(i ^ j).count("1") == 1:  # corners differing in one coordinate
                    ax.plot(*w[[i, j]].T, lw=1.5, **(kw if first else {"color": color}))
                    first = False
    else:  # convex hull
        w = _to_world(pose, shape["points"])
        ax.scatter(*w.T, s=12, depthshade=False, **kw)


def _equal_axes(ax: Any, pts: np.ndarray) -> None:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre, half = (lo + hi) / 2, max((hi - lo).max() / 2, 1e-3) * 1.05
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))


def _joint_panel(ax: Any, t: np.ndarray, values: np.ndarray, names: list[str], ylabel: str) -> None:
    for i in range(values.shape[1]):
        ax.plot(t, values[:, i], lw=1.2, label=names[i])
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)


def figure(traj: Trajectory, title: str | None = None, every: float = 0.5) -> Figure:
    """The six-panel figure of ``traj`` as a matplotlib ``Figure`` (not shown, not saved)."""
    _matplotlib()
    from matplotlib.figure import Figure

    robot, scene, settings = traj.robot, traj.scene, traj.settings
    t, q, dq, ddq = traj.t, traj.q, traj.dq, traj.ddq
    names = [f"q{i + 1}" for i in range(traj.dof)]
    summary = traj.summary()

    fig = Figure(figsize=(17, 9.5), layout="constrained")
    grid = fig.add_gridspec(2, 3, width_ratios=(1.3, 1, 1))
    ax3 = fig.add_subplot(grid[0, 0], projection="3d")

    # (a) stick figures every `every` seconds, coloured by time.
    step = max(1, round(every / traj.dt)) if traj.dt > 0 else 1
    frames = list(range(0, len(t), step))
    if frames and frames[-1] != len(t) - 1:
        frames.append(len(t) - 1)
    cmap = _matplotlib().colormaps["viridis"]
    everything = [traj.reference, traj.tip]
    for n, k in enumerate(frames):
        pts = robot.forward_kinematics(q[k])
        everything.append(pts)
        colour = cmap(n / max(1, len(frames) - 1))
        ax3.plot(*pts.T, "-o", color=colour, lw=1.3, ms=2.5, alpha=0.85)
    ax3.plot(*traj.reference.T, "--", color="black", lw=1.2, label="desired path")
    ax3.plot(*traj.tip.T, color="tab:red", lw=0.9, label="tip")
    for i, obstacle in enumerate(scene.obstacles):
        _draw_obstacle(ax3, obstacle, "tab:orange", "obstacle" if i == 0 else None)
        shape = obstacle.shape()
        for key in ("point", "vertices", "a", "b", "points"):
            if key in shape:
                everything.append(_to_world(obstacle.pose, np.asarray(shape[key])))
    _equal_axes(ax3, np.vstack(everything))
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
    ax3.set_zlabel("z (m)")
    ax3.view_init(elev=20, azim=-60)
    ax3.legend(loc="upper left", fontsize=8)
    ax3.locator_params(nbins=5)
    times = fig.colorbar(
        _matplotlib().cm.ScalarMappable(
            norm=_matplotlib().colors.Normalize(t[0], t[-1]), cmap=cmap
        ),
        ax=ax3,
        shrink=0.5,
        pad=0.04,
    )
    times.set_label("stick figure time (s)")
    ax3.set_title(f"(a) motion (stick figure every {every:g} s)")

    # (b) tip error.
    ax = fig.add_subplot(grid[0, 1])
    ax.plot(t, traj.error, color="tab:blue")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|fk(q) - r_d| (m)")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    ax.grid(True, alpha=0.3)
    ax.set_title(f"(b) tip error, max {summary['max_error']:.3e} m")

    # (c) minimum distance with the two thresholds.
    ax = fig.add_subplot(grid[0, 2])
    d = traj.min_distance
    ax.plot(t, d, color="tab:green", label="d_m")
    ax.axhline(
        settings["d_inner"],
        color="tab:red",
        ls="--",
        lw=1,
        label=f"d_inner = {settings['d_inner']:g} m",
    )
    ax.axhline(
        settings["d_outer"],
        color="tab:orange",
        ls=":",
        lw=1,
        label=f"d_outer = {settings['d_outer']:g} m",
    )
    for t0, t1 in summary["collision_intervals"]:
        ax.axvspan(t0, t1, color="tab:red", alpha=0.15)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("minimum distance (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    intervals = ", ".join(f"[{a:.2f}, {b:.2f}]" for a, b in summary["collision_intervals"])
    ax.set_title(
        "(c) minimum distance"
        + (f"; < d_inner during {intervals} s" if intervals else "; no collision")
    )

    # (d)-(f) joint trajectories.
    ax = fig.add_subplot(grid[1, 0])
    _joint_panel(ax, t, q, names, "q (rad)")
    ax.set_title("(d) joint angles")
    ax.legend(fontsize=7, ncol=2)
    ax = fig.add_subplot(grid[1, 1])
    _joint_panel(ax, t, dq, names, "dq (rad/s)")
    ax.set_title("(e) joint velocities")
    ax = fig.add_subplot(grid[1, 2])
    _joint_panel(ax, t, ddq, names, "ddq (rad/s²)")
    for lim in (robot.ddq_min, robot.ddq_max):
        for value in np.unique(lim):
            ax.axhline(value, color="black", ls="--", lw=0.9)
    ax.set_title("(f) joint accelerations and limits")

    status = "limits respected" if summary["limits_respected"] else "LIMITS VIOLATED"
    heading = title or f"{settings['scheme'].upper()} along the {traj.path.kind}"
    fig.suptitle(
        f"{heading} — dt = {traj.dt:g} s, {status}, {summary['failed_steps']} unsolved steps"
    )
    return fig


def trajectory(
    traj: Trajectory, path_png: str | os.PathLike[str], title: str | None = None, dpi: int = 110
) -> str:
    """Draws the six panels of ``traj`` and saves them as PNG at ``path_png``; returns the path."""
    _matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = figure(traj, title=title)
    FigureCanvasAgg(fig)
    out = os.fspath(path_png)
    fig.savefig(out, dpi=dpi)
    return out
