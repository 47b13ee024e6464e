"""Physics in the loop: aloa's controller driving MuJoCo arms, and MuJoCo judging collisions.

``aloa.simulate`` integrates the commanded accelerations exactly (the paper's double
integrator). This package asks the two questions that leaves open, with MuJoCo
(``pip install 'aloa[mujoco]'``):

- does the scheme hold up with dynamics, torque limits and a control rate? —
  :func:`run` steps a MuJoCo model, turning each tick's ``ddq`` into torques by computed
  torque with a PD correction, clipped at the drives' limits;
- does it hold up when someone else's geometry judges the collisions? — :func:`verdict`,
  :func:`mesh_distances` and :func:`distance_table` measure the arm's *meshes* against the
  obstacles with MuJoCo's collision code.

>>> import aloa, aloa.mujoco
>>> arm = aloa.mujoco.load("panda")                 # or "ur5e", "iiwa14"
>>> robot = arm.robot()                             # aloa's robot, from the model's tree
>>> ctrl = aloa.Controller(robot, aloa.Scene([aloa.Sphere([0.4, 0.2, 0.5], 0.05)]))
>>> res = aloa.mujoco.run(arm, ctrl, aloa.Path.circle(radius=0.1, duration=4.0))
>>> res.status, res.summary()["max_penetration"]    # doctest: +SKIP
('completed', 0.0)

What a run does to the model (:mod:`aloa.mujoco._model`): the arm's position servos are
replaced by torque motors (control = torque, range = the joint's torque limit); bodies
past the tip and the joints that are not the arm's (gripper fingers) are removed; each
obstacle becomes a body with MuJoCo geoms in the arm's base frame (a mocap body if it
moves); obstacles collide with the arm's mesh geoms.

Entry points: :func:`load`, :func:`from_mjcf`, :func:`from_urdf` (an :class:`Arm`);
:meth:`Arm.robot` and :func:`check_kinematics` (the aloa robot and the check of its joint
mapping against MuJoCo's kinematics); :func:`build_model`; :func:`run` (a
:class:`PhysicsRun`); :func:`mesh_distances`, :func:`verdict`, :func:`distance_table`,
:func:`format_table`; :func:`campaign` (the safety campaign's scenes judged on the meshes
and on MuJoCo's physics; also ``aloa.campaign(..., physics="mujoco")`` and
``aloa campaign --physics mujoco``).
"""

from ._arms import ARM_NAMES, Arm, from_mjcf, from_urdf, load
from ._campaign import campaign
from ._model import THIN, PhysicsModel, build_model
from ._oracle import MeshDistances, distance_table, format_table, mesh_distances, verdict
from ._run import DEFAULT_KD, DEFAULT_KP, RUN_STATUSES, Contact, PhysicsRun, run
from ._tree import check_kinematics, robot_from_arm, urdf_from_arm

__all__ = [
    "ARM_NAMES",
    "DEFAULT_KD",
    "DEFAULT_KP",
    "RUN_STATUSES",
    "THIN",
    "Arm",
    "Contact",
    "MeshDistances",
    "PhysicsModel",
    "PhysicsRun",
    "build_model",
    "campaign",
    "check_kinematics",
    "distance_table",
    "format_table",
    "from_mjcf",
    "from_urdf",
    "load",
    "mesh_distances",
    "robot_from_arm",
    "run",
    "urdf_from_arm",
    "verdict",
]
