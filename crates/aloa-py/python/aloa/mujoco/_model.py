"""The MuJoCo model of one run: the arm with torque drives, and the aloa scene as geoms.

What is changed in the arm's model, and why:

- **Drives.** Menagerie arms come with position servos (``general`` actuators with a
  proportional-derivative bias). Driving them with a computed torque would be fought by
  the servo, so every actuator on an arm joint is removed and each arm joint gets a
  ``motor`` (gear 1, control = torque in N·m) whose control range is the joint's torque
  limit. The joints' own damping, armature and friction loss stay in the model.
- **Bodies past the tip** (a hand, a tool) are removed, so that the model is the arm aloa
  knows, up to its tip; ``Arm(keep_tool=True)`` keeps them (rigid on the tip body), for a
  check of the whole robot against a model that ends at the flange.
- **Other joints** (gripper fingers) are removed: those bodies ride rigidly on the arm.
- **Obstacles.** Each obstacle of the aloa scene becomes one body with its geoms, placed
  in the arm's base frame (aloa's world frame): a static body, or a mocap body when the
  obstacle moves. Spheres, boxes and capsules are MuJoCo's own shapes; a convex hull is a
  mesh (MuJoCo collides its hull); points, segments and window edges, which have no
  thickness, become spheres and capsules of radius :data:`THIN` (1 mm).
- **What touches what.** Obstacles collide with the arm's *mesh* geoms only (collision
  bits below), whether or not the model uses those meshes for its own collisions;
  obstacles do not touch each other or the arm's primitive collision geoms, and the
  arm's meshes do not touch each other. The arm's own collision geoms keep their bits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._aloa import AloaError, Scene
from ._tree import ArmTree, arm_tree, torque_limits

if TYPE_CHECKING:
    import mujoco

    from ._arms import Arm

__all__ = ["THIN", "PhysicsModel", "build_model"]

#: Radius (m) given to obstacles without thickness (points, segments, window edges).
THIN = 1e-3

# Collision bits: arm meshes collide with obstacles only.
_ARM_BIT = 1 << 4
_OBSTACLE_BIT = 1 << 5


@dataclass
class PhysicsModel:
    """A compiled model of the arm and its obstacles, with the indices a run needs."""

    arm: Arm
    model: mujoco.MjModel
    tree: ArmTree
    actuators: np.ndarray  # the motor of each arm joint
    torque_max: np.ndarray  # per arm joint (N·m)
    mesh_geoms: np.ndarray  # the arm's mesh geoms (the oracle's robot geometry)
    obstacle_geoms: list[np.ndarray]  # per obstacle of the scene
    obstacle_bodies: np.ndarray  # per obstacle
    obstacle_mocap: np.ndarray  # per obstacle: its mocap index, or -1 if static
    base_pose: np.ndarray  # 4x4, the arm's base in MuJoCo's world

    def geom_body_name(self, g: int) -> str:
        import mujoco

        b = int(self.model.geom_bodyid[g])
        return mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}"

    def world_pose(self, pose: np.ndarray) -> np.ndarray:
        """An aloa-frame pose (4x4) in MuJoCo's world frame."""
        return self.base_pose @ pose


def _quat(R: np.ndarray) -> np.ndarray:
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).reshape(9))
    return q


def _add_shape(body, kind: str, shape: dict, name: str, spec) -> None:
    """The geoms of one obstacle shape, in its own frame."""
    import mujoco

    gt = mujoco.mjtGeom
    common = {"contype": _OBSTACLE_BIT, "conaffinity": _ARM_BIT, "rgba": [0.85, 0.3, 0.2, 0.6]}

    def capsule(a, b, r, suffix):
        a, b = np.asarray(a, float), np.asarray(b, float)
        if np.linalg.norm(b - a) < 1e-12:  # a degenerate segment is a ball
            body.add_geom(name=name + suffix, type=gt.mjGEOM_SPHERE, size=[r, 0, 0],
                          pos=a.tolist(), **common)
            return
        body.add_geom(name=name + suffix, type=gt.mjGEOM_CAPSULE, size=[r, 0, 0],
                      fromto=[*a.tolist(), *b.tolist()], **common)

    if kind == "sphere":
        body.add_geom(name=name, type=gt.mjGEOM_SPHERE, size=[shape["radius"], 0, 0], **common)
    elif kind == "box":
        body.add_geom(name=name, type=gt.mjGEOM_BOX, size=list(shape["half_extents"]), **common)
    elif kind == "capsule":
        capsule(shape["a"], shape["b"], shape["radius"], "")
    elif kind == "point":
        body.add_geom(name=name, type=gt.mjGEOM_SPHERE, size=[THIN, 0, 0],
                      pos=list(shape["point"]), **common)
    elif kind == "segment":
        capsule(shape["a"], shape["b"], THIN, "")
    elif kind == "window":
        v = np.asarray(shape["vertices"], float)
        for k in range(len(v)):
            capsule(v[k], v[(k + 1) % len(v)], THIN, f"_edge{k}")
    elif kind == "convex_hull":
        mesh = spec.add_mesh(name=name + "_hull", uservert=np.asarray(shape["points"]).ravel())
        del mesh
        body.add_geom(name=name, type=gt.mjGEOM_MESH, meshname=name + "_hull", **common)
    elif kind == "points":
        pts = np.asarray(shape["points"], float).reshape(-1, 3)
        if len(pts) > MAX_CLOUD_GEOMS:
            raise AloaError(
                f"a point cloud of {len(pts)} points is too many MuJoCo geoms "
                f"(at most {MAX_CLOUD_GEOMS}); thin it first"
            )
        r = max(float(shape["radius"]), THIN)
        for k, p in enumerate(pts):
            body.add_geom(name=f"{name}_p{k}", type=gt.mjGEOM_SPHERE, size=[r, 0, 0],
                          pos=p.tolist(), **common)
    else:  # a new obstacle kind must be taught here
        raise AloaError(f"obstacle kind {kind!r} has no MuJoCo geometry")


#: A point cloud becomes one sphere geom per point, up to this many.
MAX_CLOUD_GEOMS = 5000


def build_model(
    arm: Arm,
    scene: Scene,
    timestep: float,
    moving: frozenset[int] = frozenset(),
) -> PhysicsModel:
    """The arm's model with torque drives and the scene's obstacles (``moving`` ones as
    mocap bodies), integrating at ``timestep`` (s)."""
    import mujoco

    spec = arm.spec()
    plain = arm_tree(arm)
    base_pose = _base_pose(plain)
    limits = torque_limits(arm, plain.model, plain)
    arm_joints = set(arm.joints)
    if not arm.keep_tool:
        tip_body = spec.body(_body_name(plain, plain.tip_body))
        for child in list(tip_body.bodies):
            spec.delete(child)
    # Drives: every actuator goes (the arm's servos, and those of the joints removed
    # below), with the tendons and equalities that couple those joints; then one motor
    # per arm joint.
    for act in list(spec.actuators):
        spec.delete(act)
    for tendon in list(spec.tendons):
        spec.delete(tendon)
    for eq in list(spec.equalities):
        spec.delete(eq)
    for joint in list(spec.joints):
        if joint.name not in arm_joints:
            spec.delete(joint)
    for key in list(spec.keys):  # keyframes name the removed joints' qpos
        spec.delete(key)
    for name, tau in zip(arm.joints, limits):
        spec.add_actuator(
            name=f"{name}__motor",
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gaintype=mujoco.mjtGain.mjGAIN_FIXED,
            gainprm=[1.0] + [0.0] * 9,
            biastype=mujoco.mjtBias.mjBIAS_NONE,
            ctrllimited=1,
            ctrlrange=[-float(tau), float(tau)],
        )
    # The arm's meshes: collide with obstacles only.
    for geom in spec.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_MESH:
            geom.contype = _ARM_BIT
            geom.conaffinity = _OBSTACLE_BIT
    # Obstacles, in the base frame.
    for i, obstacle in enumerate(scene.obstacles):
        T = base_pose @ obstacle.pose
        kwargs = {"name": f"aloa_obstacle{i}", "pos": T[:3, 3].tolist(),
                  "quat": _quat(T[:3, :3]).tolist()}
        if i in moving:
            kwargs["mocap"] = True
        body = spec.worldbody.add_body(**kwargs)
        shape = obstacle.shape()
        _add_shape(body, shape.pop("kind"), shape, f"aloa_obstacle{i}", spec)
    spec.option.timestep = timestep
    m = _compile(spec, arm)
    tree = arm_tree(arm, m)
    obj = mujoco.mjtObj
    actuators = np.array(
        [mujoco.mj_name2id(m, obj.mjOBJ_ACTUATOR, f"{j}__motor") for j in arm.joints]
    )
    bodies = np.array(
        [mujoco.mj_name2id(m, obj.mjOBJ_BODY, f"aloa_obstacle{i}") for i in range(len(scene))],
        dtype=int,
    )
    geoms = [np.nonzero(m.geom_bodyid == b)[0] for b in bodies]
    mesh = np.nonzero(
        (m.geom_type == int(mujoco.mjtGeom.mjGEOM_MESH))
        & ~np.isin(m.geom_bodyid, bodies)
    )[0]
    return PhysicsModel(
        arm=arm,
        model=m,
        tree=tree,
        actuators=actuators,
        torque_max=np.asarray(limits, dtype=float),
        mesh_geoms=mesh,
        obstacle_geoms=geoms,
        obstacle_bodies=bodies,
        obstacle_mocap=np.array([m.body_mocapid[b] for b in bodies], dtype=int),
        base_pose=base_pose,
    )


def _body_name(tree: ArmTree, b: int) -> str:
    import mujoco

    return mujoco.mj_id2name(tree.model, mujoco.mjtObj.mjOBJ_BODY, b)


def _compile(spec, arm):
    try:
        return spec.compile()
    except Exception as e:
        raise AloaError(f"MuJoCo could not compile the model of {arm.path}: {e}") from e


def _base_pose(tree: ArmTree) -> np.ndarray:
    import mujoco

    d = mujoco.MjData(tree.model)
    mujoco.mj_kinematics(tree.model, d)
    return tree.base_pose(d)
