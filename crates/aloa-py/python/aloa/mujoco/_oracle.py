"""An independent collision oracle: the arm's meshes against the obstacles, judged by MuJoCo.

aloa measures distances on its own link model (segments, or the shapes a URDF gives);
MuJoCo measures them on the arm's meshes (their convex hulls) with its own collision code
(``mj_geomDistance``: signed, negative inside). Three entry points:

- :func:`mesh_distances` — per configuration, MuJoCo's smallest arm-mesh/obstacle
  distance, the arm body it belongs to, and aloa's own smallest distance at the same ``q``;
- :func:`verdict` — one scene, one scheme: the kinematic run (``aloa.simulate``) replayed
  on the meshes, and optionally the same scene run on MuJoCo's physics (:func:`run`),
  with "did any mesh touch an obstacle";
- :func:`distance_table` — many configurations: where aloa and the meshes agree on
  "colliding", and where aloa's link model is too thin (aloa clear, a mesh touching) or too
  fat (aloa colliding, every mesh clear), with the distribution of the difference.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .._aloa import Controller, Robot, Scene, simulate
from ._arms import Arm
from ._model import PhysicsModel, build_model
from ._tree import check_kinematics

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["MeshDistances", "distance_table", "mesh_distances", "verdict"]

# Distances beyond this are not refined (m): far is far.
_FAR = 1.0


@dataclass(frozen=True)
class MeshDistances:
    """Per configuration: MuJoCo's smallest arm-mesh/obstacle distance (m, negative:
    penetration), which arm body and obstacle, and aloa's smallest distance at that ``q``."""

    mesh: np.ndarray  # (N,)
    link: list[str]  # (N,) the arm body of the closest mesh
    obstacle: np.ndarray  # (N,) its obstacle
    aloa: np.ndarray  # (N,)

    @property
    def touching(self) -> np.ndarray:
        """Configurations where a mesh touches or penetrates an obstacle."""
        return self.mesh <= 0.0


def _model(arm: Arm, scene: Scene) -> PhysicsModel:
    return build_model(arm, scene, timestep=1e-3)


def mesh_distances(
    arm: Arm,
    robot: Robot,
    scene: Scene,
    qs: npt.ArrayLike,
    model: PhysicsModel | None = None,
) -> MeshDistances:
    """MuJoCo's and aloa's smallest arm-obstacle distances at each row of ``qs`` (N, dof)."""
    import mujoco

    pm = model or _model(arm, scene)
    qs = np.atleast_2d(np.asarray(qs, dtype=float))
    if qs.shape[1] != robot.dof or robot.dof != pm.tree.joint_ids.size:
        raise ValueError(
            f"qs: expected shape (N, {pm.tree.joint_ids.size}) for arm {arm.name!r}, "
            f"got {qs.shape} (robot dof {robot.dof})"
        )
    m = pm.model
    d = mujoco.MjData(m)
    n = len(qs)
    mesh = np.full(n, np.inf)
    link = [""] * n
    obstacle = np.full(n, -1)
    ours = np.full(n, np.inf)
    pairs = [(int(g), i, int(o)) for i, gs in enumerate(pm.obstacle_geoms) for o in gs
             for g in pm.mesh_geoms]
    for k, q in enumerate(qs):
        d.qpos[pm.tree.qpos_adr] = q
        mujoco.mj_kinematics(m, d)
        for g, i, o in pairs:
            dist = mujoco.mj_geomDistance(m, d, g, o, _FAR, None)
            if dist < mesh[k]:
                mesh[k], obstacle[k] = dist, i
                link[k] = pm.geom_body_name(g)
        if len(scene):
            ours[k] = scene.min_distance(robot, q)
    return MeshDistances(mesh=mesh, link=link, obstacle=obstacle, aloa=ours)


def verdict(
    arm: Arm,
    robot: Robot,
    scene: Scene,
    path: Any = "circle",
    scheme: str | None = None,
    dt: float = 1e-3,
    duration: float | None = None,
    physics: bool = False,
    every: int = 10,
    **settings: Any,
) -> dict[str, Any]:
    """MuJoCo's verdict on one scene: the kinematic run replayed on the meshes (every
    ``every``-th step), and with ``physics=True`` the same controller run on MuJoCo
    (control period ``dt``). ``scheme`` defaults to the controller's default (``cbf``).

    Returns a dict: ``kinematic`` (``min_distance`` aloa's, ``mesh_min_distance``,
    ``mesh_contact`` bool, ``closest_link``) and, with physics, ``physics`` (``status``,
    ``mesh_contact``, ``max_penetration``, ``contact_links``, ``min_distance`` aloa's on the
    measured states, ``max_error``).
    """
    worst = check_kinematics(arm, robot, samples=4)
    if max(worst.values()) > 1e-6:
        raise ValueError(f"robot: not the kinematics of arm {arm.name!r} ({worst})")
    pm = _model(arm, scene)
    traj = simulate(robot, scene, path=path, scheme=scheme, dt=dt, duration=duration, **settings)
    qs = traj.q[:: max(1, int(every))]
    md = mesh_distances(arm, robot, scene, qs, model=pm)
    k = int(np.argmin(md.mesh)) if len(md.mesh) else 0
    out: dict[str, Any] = {
        "kinematic": {
            "min_distance": float(traj.summary()["min_distance"]),
            "mesh_min_distance": float(md.mesh.min(initial=np.inf)),
            "mesh_contact": bool(np.any(md.touching)),
            "closest_link": md.link[k] if len(md.link) else "",
        }
    }
    if physics:
        from ._run import run

        ctrl = Controller(robot, scene, scheme=scheme, **settings)
        res = run(arm, ctrl, path, duration=duration, control_dt=dt)
        s = res.summary()
        out["physics"] = {
            "status": res.status,
            "mesh_contact": bool(s["contact_ticks"] > 0),
            "max_penetration": s["max_penetration"],
            "contact_links": s["contact_links"],
            "min_distance": s["min_distance"],
            "max_error": s["max_error"],
        }
    return out


def distance_table(
    arm: Arm,
    robot: Robot,
    scene: Scene,
    qs: npt.ArrayLike,
    d_inner: float = 0.05,
) -> dict[str, Any]:
    """aloa's link model against the meshes on the configurations ``qs``.

    "aloa colliding" is aloa's distance below ``d_inner`` (its collision threshold);
    "mesh colliding" is a mesh touching an obstacle. Returns counts (``both_clear``,
    ``both_colliding``, ``too_thin``: aloa clear while a mesh touches, ``too_fat``: aloa
    colliding while every mesh is clear), ``agreement`` (share of configurations where
    both say the same), and the offset ``aloa - mesh`` (m): median, 5th and 95th
    percentile, and per arm body the median offset (where that body's mesh is the
    closest): the thickness aloa's model lacks (positive) or adds (negative) there.
    """
    md = mesh_distances(arm, robot, scene, qs)
    finite = np.isfinite(md.mesh) & np.isfinite(md.aloa)
    ours = md.aloa < d_inner
    theirs = md.touching
    offset = (md.aloa - md.mesh)[finite]
    per_link: dict[str, float] = {}
    for name in sorted(set(md.link)):
        sel = np.array([lk == name for lk in md.link]) & finite
        if name and np.any(sel):
            per_link[name] = float(np.median(md.aloa[sel] - md.mesh[sel]))
    n = len(md.mesh)
    table = {
        "configurations": n,
        "both_clear": int(np.sum(~ours & ~theirs)),
        "both_colliding": int(np.sum(ours & theirs)),
        "too_thin": int(np.sum(~ours & theirs)),
        "too_fat": int(np.sum(ours & ~theirs)),
        "agreement": float(np.mean(ours == theirs)) if n else float("nan"),
        "offset_median": float(np.median(offset)) if len(offset) else float("nan"),
        "offset_p5": float(np.percentile(offset, 5)) if len(offset) else float("nan"),
        "offset_p95": float(np.percentile(offset, 95)) if len(offset) else float("nan"),
        "offset_per_link": per_link,
        "d_inner": d_inner,
    }
    return table


def format_table(rows: Iterable[tuple[str, dict[str, Any]]]) -> str:
    """A markdown table of :func:`distance_table` results, one row per label."""
    head = (
        "| case | configs | agree | both clear | both colliding | too thin | too fat | "
        "offset median (m) | p5 | p95 |\n|---|---|---|---|---|---|---|---|---|---|"
    )
    lines = [head]
    for label, t in rows:
        lines.append(
            f"| {label} | {t['configurations']} | {t['agreement']:.1%} | {t['both_clear']} | "
            f"{t['both_colliding']} | {t['too_thin']} | {t['too_fat']} | "
            f"{t['offset_median']:.4f} | {t['offset_p5']:.4f} | {t['offset_p95']:.4f} |"
        )
    return "\n".join(lines)
