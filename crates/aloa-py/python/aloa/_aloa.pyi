"""Type stub of the extension module ``aloa._aloa`` (see the package docstring)."""

from collections.abc import Callable, Sequence
from os import PathLike
from typing import Any, Literal, TypedDict, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Self, Unpack, disjoint_base

__version__: str
SETTING_NAMES: list[str]
SETTINGS: list[SettingInfo]

_F = npt.NDArray[np.float64]
_U = npt.NDArray[np.uint32]
SelfPairReason = Literal[
    "same_body", "frozen", "adjacent", "srdf", "home", "always", "never"
]
StatusName = Literal[
    "solved",
    "tracking_relaxed",
    "max_iterations",
    "max_time",
    "infeasible",
    "numerical_error",
    "invalid_input",
    "barrier_relaxed",
    "limit_recovery",
    "unliftable_pair",
]
STEP_STATUSES: list[StatusName]
GoalStatusName = Literal["reached", "blocked", "timeout", "invalid_input", "stopped"]
GOAL_STATUSES: list[GoalStatusName]
QpStatusName = Literal[
    "solved", "almost_solved", "max_iterations", "max_time", "interrupted", "infeasible",
    "numerical_error",
]

class AloaError(Exception):
    """Base class of the errors aloa raises itself (bad input arrays raise ValueError)."""

class UrdfError(AloaError):
    """A robot model could not be loaded: missing file, malformed URDF, bad chain."""

class MarginWarning(UserWarning):
    """A run starts with links closer than their margins (d_inner, d_self or the robot's
    per-link margins): the cbf barrier's guarantee holds only from a start outside them."""

class PerformanceWarning(UserWarning):
    """A robot or scene so large that one control tick may take far longer than a period."""

class Interrupted(KeyboardInterrupt):
    """Ctrl-C stopped a long call: a simulation (``trajectory``: the steps recorded so far),
    an IK search (``solutions``: the joint goals found so far) or a plan (``plan``)."""

    trajectory: Trajectory
    solutions: list[IkSolution]
    plan: Any

class IkError(AloaError):
    """The IK found no joint goal; the attributes tell the closest attempt."""

    closest_q: _F
    closest_pose: _F
    position_error: float
    angle_error: float
    verdict: StateVerdict

class IkUnreachable(IkError):
    """No seed reached the goal within its tolerances."""

class IkInCollision(IkError):
    """Seeds reached the goal, but only in collision or within a margin."""

class UrdfWarning(UserWarning):
    """A URDF loaded, but something in it deserves a word (an ignored attribute, missing
    acceleration limits)."""

class SafetyWarning(UserWarning):
    """A run the distance guarantee does not cover in full: a start inside d_safe or
    outside the viable limits, or a pair no command can lift (its summary has the numbers)."""

class ChainJoint(TypedDict):
    """A movable joint of the chain: ``q_joint = multiplier * q[variable] + offset``."""

    name: str
    kind: Literal["revolute", "prismatic"]
    variable: int
    multiplier: float
    offset: float

# --- generated from aloa.SETTINGS (python tests/python/test_stub.py --write) ---
SchemeName = Literal["cbf", "aloa", "man"]
SolverName = Literal["pc", "clarabel"]

class RunSettings(TypedDict, total=False):
    """Keyword settings of ``simulate`` and ``Scenario.simulate``."""

    task: Literal["position", "pose", "joint"]  # what is tracked: tip, pose or joints ("position")
    alpha: float  # eq. 6 velocity gain (1.75)
    beta: float  # eq. 6 position gain (1.75)
    kp: float  # eq. 13 position-limit gain, 1/s^2 (25)
    kv: float  # eq. 13 velocity-limit gain, 1/s (25)
    margin: float  # eq. 13 margin from the position limits, rad (0.1)
    d_inner: float  # closer counts as a collision, m (0.05)
    d_outer: float  # a pair's eq. 4/5 row is active below it, m (0.12)
    tol: float  # solver stopping tolerance, on eq. 19's |e(y)| (1e-9)
    max_iter: int  # iteration cap of the solver, per QP (20000)
    polish: bool  # verified active-set acceleration of eq. 19 (True)
    on_failure: Literal["relax", "brake"]  # on an unsolved QP: relax tracking, or brake ("relax")
    relax_weight: float  # weight of the tracking residual in the relaxed QP (1e6)
    deadline_us: float  # time budget of one step, us (inf: none) (inf)
    max_rows: int  # most obstacle rows per QP (cbf keeps the smallest margins) (64)
    pairs_per_cloud: int  # pairs of one link with one point cloud (1)
    cluster_radius: float  # least distance between one link's cloud points, m (0.05)
    barrier_pairs_per_cloud: int  # cbf: a link's pairs with one cloud, soonest reached first (8)
    plane_tolerance: float  # cbf: slack of a picked cloud point's tangent plane, m (0.001)
    self_collision: bool  # rows for the robot's self-collision pairs, if it has any (True)
    barrier_rate: float  # cbf: how fast a pair's braking margin may shrink, 1/s (10)
    brake_fraction: float  # cbf: share of the acceleration limits braking plans with (0.5)
    barrier_margin: float  # cbf: distance kept above d_inner, m (0.001)
    damping: float  # cbf: null-space damping of joint velocities, 1/s (4)
    posture: float  # cbf: null-space pull towards the home posture, 1/s^2 (4)
    d_self: float  # cbf: closer between two links counts as a self-collision, m (0.005)
    joint_kp: float  # joint task: PD position gain on q_d - q, 1/s^2 (100)
    joint_kd: float  # joint task: PD velocity gain on dq_d - dq, 1/s (20)

class Settings(RunSettings, total=False):
    """Keyword settings of ``Controller``: a run's, and its own control period."""

    dt: float  # cbf: the control period it plans over, s (simulate sets it) (0.001)
# --- end of the generated block ---

class SettingInfo(TypedDict):
    """One entry of ``SETTINGS``, the core's settings table."""

    name: str
    type: Literal["float", "int", "bool", "choice"]
    choices: list[str]
    default: float | int | bool | str
    doc: str
    keyword: bool

@final
class Robot:
    """A serial arm: joints, limits and the paper's link model (immutable)."""

    @staticmethod
    def pa10() -> Robot: ...
    @staticmethod
    def panda() -> Robot: ...
    @staticmethod
    def from_urdf(
        path: str | PathLike[str],
        base_link: str | None = None,
        tip_link: str | None = None,
        *,
        tip_offset: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        collision: Literal["urdf", "segments"] = "urdf",
        mesh: Literal["pieces", "hull", "capsule"] = "pieces",
        mesh_bound: float = 0.003,
        max_pieces: int = 8,
        fixed: dict[str, float] | None = None,
        package_dirs: Sequence[str | PathLike[str]] | None = None,
        srdf: str | PathLike[str] | None = None,
        progress: Callable[[int, int], object] | None = None,
        allow_outside_package: bool = False,
    ) -> Robot:
        """The chain from base_link (default: the root; its frame is the world frame unless
        base_pose places it) to tip_link (default: the arm's flange: the end of the longest
        chain of arm joints -- mimic and gripper/hand joints excluded -- then the frame fixed
        to it named *flange, *tool0, *ee_link, *end_effector or *eef, else the one leaf of
        its fixed frames; two arms or several candidates raise UrdfError listing them),
        with the whole body: every joint off the chain held at its value in fixed (else its
        aloa:home, else 0 clamped into its limits; chain joints named in fixed leave the
        chain), every link hanging from the chain through fixed or held joints on the body
        it hangs from. tip_offset: a point (3,) or a 4x4 frame in the tip link.
        collision="urdf" (default): the URDF's collision elements are the link shapes
        (spheres, capsules, cylinders as capsules, boxes, meshes as convex pieces within
        mesh_bound of them -- at most max_pieces each --, or mesh="hull" one hull each,
        mesh="capsule" fitted capsules; package:// resolved in package_dirs, then the
        file's own folders), and the robot checks its links against each other
        (self_collision_pairs, the optional srdf's disabled pairs left out).
        collision="segments": the paper's zero-thickness segments. Links without thickness
        are named in one UrdfWarning. Loading runs without the GIL; Ctrl-C raises
        aloa.Interrupted; progress(done, total) is told the meshes made into shapes, then
        the self-collision samples. FIFOs, devices and files over 32 MiB are refused."""
    @staticmethod
    def from_urdf_string(
        text: str,
        base_link: str | None = None,
        tip_link: str | None = None,
        *,
        tip_offset: npt.ArrayLike | None = None,
        base_pose: npt.ArrayLike | None = None,
        collision: Literal["urdf", "segments"] = "urdf",
        mesh: Literal["pieces", "hull", "capsule"] = "pieces",
        mesh_bound: float = 0.003,
        max_pieces: int = 8,
        fixed: dict[str, float] | None = None,
        package_dirs: Sequence[str | PathLike[str]] | None = None,
        srdf: str | PathLike[str] | None = None,
        progress: Callable[[int, int], object] | None = None,
        allow_outside_package: bool = False,
    ) -> Robot: ...
    @property
    def frozen_joints(self) -> dict[str, float]:
        """The joints held at a value when loaded, and the values (rad, or m)."""
    @property
    def link_margins(self) -> dict[str | tuple[str, str], float]:
        """Per-link (and per-pair) margins overriding d_inner (and d_self)."""
    def with_link_margins(self, margins: dict[str | tuple[str, str], float]) -> Robot:
        """The same robot with per-link margins: {link: m} kept from the obstacles instead
        of d_inner, {(link, link): m} between two links instead of d_self."""
    @property
    def link_shapes(self) -> list[dict[str, Any]]:
        """The link shapes in their bodies' frames: name (URDF link, or "link k"), body,
        frozen, excess (m: how far it lies outside its mesh, an upper bound; nan where not
        measured), kind ("capsule": a, b, radius; "box": pose, half_extents, vertices,
        radius; "hull": pose, vertices, triangles, radius)."""
    def link_shapes_at(self, q: npt.ArrayLike) -> list[dict[str, Any]]:
        """The link shapes at q, world frame."""
    @property
    def link_model(self) -> Literal["segments", "urdf", "custom"]: ...
    @property
    def self_collision_pairs(self) -> list[tuple[str, str]]:
        """The link pairs checked against each other (URDF link names)."""
    @property
    def self_collision_excluded(self) -> list[tuple[str, str, SelfPairReason]]:
        """The link pairs left out of the self-collision check, with the reason."""
    @property
    def checks_self_collision(self) -> bool: ...
    def self_distances(self, q: npt.ArrayLike) -> list[Pair]:
        """The self-collision pairs at q, each naming both links (obstacle None)."""
    def with_self_collision(
        self,
        srdf: str | PathLike[str] | None = None,
        *,
        samples: int = 1000,
        seed: int = 0x5E1FC011,
        never_margin: float = 0.10,
        always_fraction: float = 0.95,
        home_margin: float = 0.01,
    ) -> Robot:
        """A copy checking its link shapes against each other (the rule of
        self_collision_pairs, with these options)."""
    def without_self_collision(self) -> Robot: ...
    def with_link_radii(self, radii: npt.ArrayLike) -> Robot:
        """A copy with one radius per link shape (a capsule's radius; a box or hull grows)."""
    def with_limits(
        self,
        *,
        q_min: npt.ArrayLike | float | None = None,
        q_max: npt.ArrayLike | float | None = None,
        dq_min: npt.ArrayLike | float | None = None,
        dq_max: npt.ArrayLike | float | None = None,
        ddq_min: npt.ArrayLike | float | None = None,
        ddq_max: npt.ArrayLike | float | None = None,
        dddq_max: npt.ArrayLike | float | None = None,
    ) -> Robot:
        """A copy with some limits replaced ((dof,) each, or a number for every joint);
        dq_max / ddq_max alone are symmetric; dddq_max is the jerk limit (inf: none)."""
    def with_home(self, q: npt.ArrayLike) -> Robot: ...
    def with_base_pose(self, pose: npt.ArrayLike) -> Robot:
        """A copy placed in the world: the base link frame's pose, (3,) or 4x4."""
    def with_tip_offset(self, offset: npt.ArrayLike) -> Robot:
        """A copy with the tip at offset in the tip link: a point (3,) or a 4x4 frame."""
    def joints_without_acceleration_limit(self) -> list[str]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def base_pose(self) -> _F:
        """4x4"""
    @property
    def tip_offset(self) -> _F:
        """4x4"""
    @property
    def chain_joints(self) -> list[ChainJoint]: ...
    @property
    def dof(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def base_link(self) -> str: ...
    @property
    def tip_link(self) -> str: ...
    @property
    def q0(self) -> _F:
        """Home configuration, (dof,): the paper's q0 for the PA10."""
    @property
    def q_min(self) -> _F: ...
    @property
    def q_max(self) -> _F: ...
    @property
    def dq_min(self) -> _F: ...
    @property
    def dq_max(self) -> _F: ...
    @property
    def ddq_min(self) -> _F: ...
    @property
    def ddq_max(self) -> _F: ...
    @property
    def dddq_max(self) -> _F:
        """Jerk limits (inf: none)."""
    @property
    def n_links(self) -> int: ...
    def forward_kinematics(self, q: npt.ArrayLike) -> _F:
        """Distinct chain points at q, (k, 3), base first, tip last."""
    def link_segments(self, q: npt.ArrayLike) -> _F:
        """Link segments at q, (n_links, 2, 3)."""
    def tip_position(self, q: npt.ArrayLike) -> _F:
        """(3,)"""
    def jacobian(self, q: npt.ArrayLike) -> _F:
        """Tip position Jacobian, (3, dof)."""
    def jacobian_dot(self, q: npt.ArrayLike, dq: npt.ArrayLike) -> _F:
        """Time derivative of the tip Jacobian along dq, (3, dof)."""
    def bias_acceleration(self, q: npt.ArrayLike, dq: npt.ArrayLike) -> _F:
        """Jdot dq: the tip's acceleration at ddq = 0, (3,)."""
    def tip_pose(self, q: npt.ArrayLike) -> _F:
        """World pose of the tip frame, 4x4."""
    def angular_jacobian(self, q: npt.ArrayLike) -> _F:
        """Tip angular-velocity Jacobian (world frame), (3, dof)."""
    def angular_jacobian_dot(self, q: npt.ArrayLike, dq: npt.ArrayLike) -> _F:
        """Time derivative of the angular Jacobian along dq, (3, dof)."""
    def angular_bias_acceleration(self, q: npt.ArrayLike, dq: npt.ArrayLike) -> _F:
        """Jw_dot dq: the tip's angular acceleration at ddq = 0, (3,)."""

@disjoint_base
class Obstacle:
    """One obstacle: a shape in its own frame and the frame's pose in the world.

    Every obstacle is an instance of its kind's subclass (``Sphere``, ``Box``, ...),
    however it was made.
    """

    @staticmethod
    def point(p: npt.ArrayLike) -> Point: ...
    @staticmethod
    def segment(a: npt.ArrayLike, b: npt.ArrayLike) -> Segment: ...
    @staticmethod
    def window(vertices: npt.ArrayLike) -> Window: ...
    @staticmethod
    def sphere(center: npt.ArrayLike, radius: float) -> Sphere: ...
    @staticmethod
    def box(
        center: npt.ArrayLike, half_extents: npt.ArrayLike, rotation: npt.ArrayLike | None = None
    ) -> Box: ...
    @staticmethod
    def capsule(a: npt.ArrayLike, b: npt.ArrayLike, radius: float) -> Capsule: ...
    @staticmethod
    def cylinder(
        center: npt.ArrayLike,
        radius: float,
        length: float,
        axis: npt.ArrayLike | None = None,
        rotation: npt.ArrayLike | None = None,
    ) -> Cylinder: ...
    @staticmethod
    def convex_hull(points: npt.ArrayLike) -> ConvexHull: ...
    @staticmethod
    def points(
        points: npt.ArrayLike,
        radius: float | None = None,
        capacity: int | None = None,
        pose: npt.ArrayLike | None = None,
    ) -> PointCloud:
        """A point cloud, (k, 3) with k >= 0: a ball of radius (default 0) around each point, in
        the frame placed by pose; room for capacity points (default k)."""
    @property
    def kind(
        self,
    ) -> Literal[
        "point",
        "segment",
        "window",
        "sphere",
        "box",
        "capsule",
        "cylinder",
        "convex_hull",
        "points",
    ]: ...
    @property
    def velocity(self) -> tuple[_F, _F]: ...
    @property
    def acceleration(self) -> tuple[_F, _F]: ...
    @property
    def pose(self) -> _F:
        """4x4 homogeneous transform of the obstacle's frame."""
    def shape(self) -> dict[str, Any]:
        """The shape's parameters in the obstacle's frame, with "kind"."""

@final
class Point(Obstacle):
    """A point obstacle at ``p`` (3,)."""

    def __new__(cls, p: npt.ArrayLike) -> Self: ...

@final
class Segment(Obstacle):
    """A segment obstacle ``a``-``b`` of zero thickness."""

    def __new__(cls, a: npt.ArrayLike, b: npt.ArrayLike) -> Self: ...

@final
class Window(Obstacle):
    """A closed frame through ``vertices`` (k, 3), in order; its edges are the obstacle."""

    def __new__(cls, vertices: npt.ArrayLike) -> Self: ...

@final
class Sphere(Obstacle):
    """A ball of ``radius`` around ``center``."""

    def __new__(cls, center: npt.ArrayLike, radius: float) -> Self: ...

@final
class Box(Obstacle):
    """A box of ``half_extents`` (3,) centred at ``center``, turned by a 3x3 ``rotation``."""

    def __new__(
        cls,
        center: npt.ArrayLike,
        half_extents: npt.ArrayLike,
        rotation: npt.ArrayLike | None = None,
    ) -> Self: ...

@final
class Capsule(Obstacle):
    """All points within ``radius`` of the segment ``a``-``b``."""

    def __new__(cls, a: npt.ArrayLike, b: npt.ArrayLike, radius: float) -> Self: ...

@final
class Cylinder(Obstacle):
    """A solid cylinder of ``radius`` and ``length`` (flat caps) centred at ``center``, along
    ``axis`` (default z) or the third column of a 3x3 ``rotation``; ``center`` may instead be
    a 4x4 pose whose z is the axis. ``shape()``: ``{"kind": "cylinder", "radius", "length"}``
    about the pose's z."""

    def __new__(
        cls,
        center: npt.ArrayLike,
        radius: float,
        length: float,
        axis: npt.ArrayLike | None = None,
        rotation: npt.ArrayLike | None = None,
    ) -> Self: ...

@final
class ConvexHull(Obstacle):
    """The convex hull of ``points`` (k, 3)."""

    def __new__(cls, points: npt.ArrayLike) -> Self: ...

@final
class PointCloud(Obstacle):
    """A ball of ``radius`` around each of ``points`` (k, 3), in the frame placed by ``pose``."""

    def __new__(
        cls,
        points: npt.ArrayLike,
        radius: float | None = None,
        capacity: int | None = None,
        pose: npt.ArrayLike | None = None,
    ) -> Self: ...

@final
class Pair:
    """One link-obstacle pair, or a self-collision pair of two links (obstacle None,
    other_link set); link_point - obstacle_point = distance * normal."""

    @property
    def link(self) -> int: ...
    @property
    def link_name(self) -> str: ...
    @property
    def obstacle(self) -> int | None: ...
    @property
    def other_link(self) -> int | None: ...
    @property
    def other_link_name(self) -> str | None: ...
    @property
    def point(self) -> int | None:
        """For a point cloud, the point's index (in the order given); else None."""
    @property
    def distance(self) -> float: ...
    @property
    def link_point(self) -> _F: ...
    @property
    def obstacle_point(self) -> _F: ...
    @property
    def normal(self) -> _F: ...

@final
class Scene:
    """The obstacles around the robot."""

    def __new__(cls, obstacles: Sequence[Obstacle] = ...) -> Self: ...
    @staticmethod
    def paper(name: Literal["window", "point"]) -> Scene: ...
    @staticmethod
    def load(path: str | PathLike[str]) -> Scene:
        """The scene in a scene file: aloa's .json / .yaml, or MoveIt's .scene."""
    def save(self, path: str | PathLike[str]) -> str:
        """Writes the scene in aloa's format (.json or .yaml), atomically."""
    def __len__(self) -> int: ...
    @property
    def obstacles(self) -> list[Obstacle]: ...
    def set_pose(self, index: int, pose: npt.ArrayLike) -> None: ...
    def set_points(self, index: int, points: npt.ArrayLike) -> None:
        """New points (k, 3) for point cloud `index`, in the cloud's frame."""
    def set_velocity(
        self, index: int, linear: npt.ArrayLike, angular: npt.ArrayLike | None = None
    ) -> None: ...
    def set_acceleration(
        self, index: int, linear: npt.ArrayLike, angular: npt.ArrayLike | None = None
    ) -> None: ...
    def distances(self, robot: Robot, q: npt.ArrayLike, cutoff: float = ...) -> list[Pair]: ...
    def min_distance(self, robot: Robot, q: npt.ArrayLike) -> float: ...

@final
class StepOutput:
    @property
    def ddq(self) -> _F: ...
    @property
    def status(self) -> StatusName: ...
    @property
    def iterations(self) -> int: ...
    @property
    def residual(self) -> float: ...
    @property
    def active_pairs(self) -> int: ...
    @property
    def min_distance(self) -> float: ...
    @property
    def min_self_distance(self) -> float:
        """Smallest distance between two links over the self-collision pairs (inf: none)."""
    @property
    def min_clearance(self) -> float:
        """Smallest d - margin over the link-obstacle pairs (negative: inside a margin)."""
    @property
    def tracking_error(self) -> float: ...
    @property
    def orientation_error(self) -> float:
        """Pose task: angle between the tip's orientation and the reference (rad)."""
    @property
    def recovering_joints(self) -> int: ...
    @property
    def barrier_margin(self) -> float: ...
    @property
    def barrier_violation(self) -> float: ...
    @property
    def joint_error(self) -> float:
        """task="joint": the largest |q - q_d| (0 under a tip task)."""
    @property
    def unliftable_pairs(self) -> int:
        """cbf: pairs below d_safe that no command can lift (status "unliftable_pair")."""
    @property
    def unliftable_depth(self) -> float: ...
    @property
    def pairs_without_row(self) -> int:
        """Pairs left without a row by a budget (max_rows, barrier_pairs_per_cloud)."""

@final
class Goal:
    """A goal in the world frame (a tip position, a tip pose, or joint positions) with its
    tolerances and the caps of its bounded approach."""

    @staticmethod
    def position(
        position: npt.ArrayLike,
        *,
        tolerance: float | None = None,
        max_speed: float | None = None,
        max_acceleration: float | None = None,
        natural_frequency: float | None = None,
    ) -> Goal: ...
    @staticmethod
    def pose(
        position: npt.ArrayLike,
        orientation: npt.ArrayLike | None = None,
        *,
        position_tolerance: float | None = None,
        angle_tolerance: float | None = None,
        max_speed: float | None = None,
        max_acceleration: float | None = None,
        max_angular_speed: float | None = None,
        max_angular_acceleration: float | None = None,
        natural_frequency: float | None = None,
    ) -> Goal:
        """``position`` (3,) and ``orientation`` (3, 3), or a (4, 4) pose as ``position``."""
    @staticmethod
    def joints(
        q: npt.ArrayLike,
        *,
        tolerance: float | None = None,
        joint_fraction: float | None = None,
        natural_frequency: float | None = None,
    ) -> Goal: ...
    @property
    def kind(self) -> Literal["position", "pose", "joints"]: ...
    @property
    def task(self) -> Literal["position", "pose", "joint"]: ...
    @property
    def target_position(self) -> _F | None: ...
    @property
    def target_orientation(self) -> _F | None: ...
    @property
    def target_q(self) -> _F | None: ...
    @property
    def tolerances(self) -> dict[str, float]: ...
    @property
    def approach(self) -> dict[str, float]: ...

@final
class JointTrajectory:
    """Samples of q (and dq, ddq) at increasing times t, interpolated C2 (quintic Hermite;
    without dq and ddq: the C2 cubic spline through q at rest at both ends)."""

    def __new__(
        cls,
        t: npt.ArrayLike,
        q: npt.ArrayLike,
        dq: npt.ArrayLike | None = None,
        ddq: npt.ArrayLike | None = None,
    ) -> Self: ...
    def evaluate(self, t: float) -> tuple[_F, _F, _F]: ...
    @property
    def duration(self) -> float: ...
    @property
    def dof(self) -> int: ...
    @property
    def t(self) -> _F: ...
    def __len__(self) -> int: ...

@final
class PostureTask:
    """A posture drawn towards with a weight, in the null space of the tracking."""

    def __new__(
        cls,
        target: npt.ArrayLike,
        weight: float = 1.0,
        stiffness: float = 4.0,
        damping: float = 4.0,
    ) -> Self: ...
    @property
    def target(self) -> _F: ...
    @property
    def weight(self) -> float: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def damping(self) -> float: ...

@final
class GoalResult:
    """How a goal run ended, with its record."""

    @property
    def status(self) -> GoalStatusName: ...
    @property
    def steps(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def position_error(self) -> float: ...
    @property
    def angle_error(self) -> float: ...
    @property
    def joint_error(self) -> float: ...
    @property
    def normalized_error(self) -> float: ...
    @property
    def min_distance(self) -> float: ...
    @property
    def q(self) -> _F: ...
    @property
    def dq(self) -> _F: ...
    @property
    def trajectory(self) -> Trajectory: ...

def run_goal(
    robot: Robot,
    scene: Scene,
    goal: Goal,
    scheme: SchemeName | None = None,
    dt: float | None = None,
    timeout: float | None = None,
    blocked_time: float | None = None,
    settle_time: float | None = None,
    q0: npt.ArrayLike | None = None,
    dq0: npt.ArrayLike | None = None,
    solver: SolverName | None = None,
    progress: Callable[[int, int], object] | None = None,
    max_record_bytes: int | None = None,
    obstacle_trajectories: dict[int, ObstacleTrajectory] | None = None,
    posture_task: PostureTask | None = None,
    **settings: Unpack[RunSettings],
) -> GoalResult:
    """Drives towards ``goal`` until "reached", "blocked", "timeout" or "invalid_input"
    (on a worker thread; Ctrl-C raises Interrupted with the steps so far)."""

@final
class Controller:
    """A controller: one QP per control tick, under scheme="cbf" (the default), the
    paper's scheme (scheme="aloa") or its MAN baseline (scheme="man"); ``task`` says what it
    tracks ("position", "pose", "joint"); ``posture_task`` a PostureTask in the null space."""

    def __new__(
        cls,
        robot: Robot,
        scene: Scene,
        scheme: SchemeName | None = None,
        solver: SolverName | None = None,
        posture_task: PostureTask | None = None,
        **settings: Unpack[Settings],
    ) -> Self: ...
    def step(
        self,
        q: npt.ArrayLike,
        dq: npt.ArrayLike,
        r: npt.ArrayLike,
        dr: npt.ArrayLike,
        ddr: npt.ArrayLike,
        orientation: npt.ArrayLike | None = None,
        omega: npt.ArrayLike | None = None,
        domega: npt.ArrayLike | None = None,
    ) -> StepOutput:
        """Under task="pose", ``orientation`` (3, 3) with its rates ``omega``, ``domega`` (3,)
        is the tip's reference (world frame); without one the current orientation is held."""
    def step_joint(
        self,
        q: npt.ArrayLike,
        dq: npt.ArrayLike,
        q_d: npt.ArrayLike,
        dq_d: npt.ArrayLike,
        ddq_d: npt.ArrayLike,
    ) -> StepOutput:
        """task="joint": track (q_d, dq_d, ddq_d) with the PD of joint_kp, joint_kd."""
    def step_goal(self, q: npt.ArrayLike, dq: npt.ArrayLike, goal: Goal) -> StepOutput:
        """Towards ``goal`` (of the controller's task), through its bounded approach."""
    def set_posture(self, posture: PostureTask | None) -> None: ...
    @property
    def posture(self) -> PostureTask | None: ...
    def last_qp(self) -> dict[str, Any]:
        """Q, p, J, d, A, b, lower, upper (arrays), n_ineq and row_keys of the last QP."""
    @property
    def settings(self) -> dict[str, Any]: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def scene(self) -> Scene: ...
    def set_obstacle_pose(self, index: int, pose: npt.ArrayLike) -> None: ...
    def set_obstacle_points(self, index: int, points: npt.ArrayLike) -> None: ...
    def set_obstacle_velocity(
        self, index: int, linear: npt.ArrayLike, angular: npt.ArrayLike | None = None
    ) -> None: ...
    def set_obstacle_acceleration(
        self, index: int, linear: npt.ArrayLike, angular: npt.ArrayLike | None = None
    ) -> None: ...
    def reset(self) -> None: ...

@final
class QpResult:
    @property
    def x(self) -> _F: ...
    @property
    def mu(self) -> _F: ...
    @property
    def nu(self) -> _F: ...
    @property
    def status(self) -> QpStatusName: ...
    @property
    def iterations(self) -> int: ...
    @property
    def residual(self) -> float: ...
    @property
    def primal_residual(self) -> float:
        """The certificate's largest violation of an equality, row or bound at x."""
    @property
    def dual_residual(self) -> float:
        """The certificate's largest stationarity violation (projected on the bounds)."""
    @property
    def complementarity(self) -> float:
        """The certificate's largest complementarity violation of a row."""
    @property
    def solver(self) -> SolverName: ...

def convex_hull(points: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """The convex hull of points (k, 3) by aloa's one hull builder: vertices (v, 3) and
    outward triangles (t, 3) indexing them (a flat set: its polygon as a fan)."""
def _robot_from_state(state: bytes) -> Robot:
    """Rebuilds a pickled Robot."""

def _path_from_state(kind: str, state: bytes) -> Path:
    """Rebuilds a pickled Path."""

def _obstacle_from_state(
    kind: str,
    params: Sequence[float],
    pose: Sequence[float],
    motion: Sequence[float],
    capacity: int,
) -> Obstacle:
    """Rebuilds a pickled Obstacle."""

def solve_qp(
    Q: npt.ArrayLike,
    p: npt.ArrayLike,
    J: npt.ArrayLike | None = None,
    d: npt.ArrayLike | None = None,
    A: npt.ArrayLike | None = None,
    b: npt.ArrayLike | None = None,
    lower: npt.ArrayLike | None = None,
    upper: npt.ArrayLike | None = None,
    solver: SolverName | None = None,
    tol: float | None = None,
    max_iter: int | None = None,
    polish: bool | None = None,
    deadline_us: float | None = None,
) -> QpResult:
    """min 1/2 x'Qx + p'x  s.t.  J x = d,  A x <= b,  lower <= x <= upper."""

@final
class QpSolver:
    """A solver kept between solves: the eq.-19 solver warm-starts from the last solve."""

    def __new__(
        cls,
        n: int,
        m_eq: int,
        max_ineq: int,
        solver: SolverName | None = None,
        tol: float | None = None,
        max_iter: int | None = None,
        polish: bool | None = None,
        deadline_us: float | None = None,
    ) -> Self: ...
    def solve(
        self,
        Q: npt.ArrayLike,
        p: npt.ArrayLike,
        J: npt.ArrayLike | None = None,
        d: npt.ArrayLike | None = None,
        A: npt.ArrayLike | None = None,
        b: npt.ArrayLike | None = None,
        lower: npt.ArrayLike | None = None,
        upper: npt.ArrayLike | None = None,
        row_keys: Sequence[int] | None = None,
    ) -> QpResult:
        """As solve_qp; row_keys name A's rows so a row seen before keeps its dual."""
    def reset(self) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def m_eq(self) -> int: ...
    @property
    def max_ineq(self) -> int: ...
    @property
    def solver(self) -> SolverName: ...

@final
class Path:
    """A desired tip path relative to a start point; exact derivatives."""

    @staticmethod
    def circle(
        radius: float | None = None,
        tilt: float | None = None,
        duration: float | None = None,
        *,
        center: npt.ArrayLike | None = None,
        normal: npt.ArrayLike | None = None,
    ) -> Path:
        """Radius 0.2 m, tilt pi/6, duration 10 s unless given (SPEC §5); with ``center``
        (offset from the start) and/or ``normal``, the circle about that centre in that plane."""
    @staticmethod
    def tricuspid(
        a: float | None = None, tilt: float | None = None, duration: float | None = None
    ) -> Path:
        """Size a = 0.05 m, tilt pi/6, duration 10 s unless given (SPEC §5)."""
    @staticmethod
    def rhodonea(
        a: float | None = None,
        k: float | None = None,
        tilt: float | None = None,
        duration: float | None = None,
    ) -> Path:
        """Size a = 0.06 m, k = 2, tilt pi/6, duration 10 s unless given (SPEC §5)."""
    @staticmethod
    def waypoints(
        points: npt.ArrayLike, duration: float, orientations: npt.ArrayLike | None = None
    ) -> Path:
        """C2 spline through (k, 3) offsets; (k, 3, 3) orientations reached at each point."""
    @staticmethod
    def moves(
        points: npt.ArrayLike, durations: npt.ArrayLike, orientations: npt.ArrayLike | None = None
    ) -> Path:
        """Straight moves through (k, 3) offsets, one duration each, at rest at every point."""
    @staticmethod
    def line(to: npt.ArrayLike, duration: float, orientation: npt.ArrayLike | None = None) -> Path:
        """One straight move to the offset ``to``, at rest at both ends."""
    @staticmethod
    def hold(duration: float, orientation: npt.ArrayLike | None = None) -> Path:
        """Hold the start point (turning to ``orientation`` if given)."""
    @staticmethod
    def named(name: Literal["circle", "tricuspid", "rhodonea"]) -> Path: ...
    def with_orientation(self, rotation: npt.ArrayLike) -> Path:
        """The same positions with one constant (3, 3) orientation, world frame."""
    def with_orientations(self, times: npt.ArrayLike, rotations: npt.ArrayLike) -> Path:
        """The same positions, slerped from the start orientation through (k, 3, 3) keys."""
    @property
    def orientation_kind(self) -> Literal["hold", "constant", "keys"]: ...
    def orientation(self, t: float, start: npt.ArrayLike | None = None) -> tuple[_F, _F, _F]:
        """(R (3, 3), omega (3,), domega (3,)) at time t for a tip starting at ``start``."""
    @property
    def kind(self) -> Literal["circle", "tricuspid", "rhodonea", "waypoints", "moves"]: ...
    @property
    def duration(self) -> float: ...
    def evaluate(self, t: float, start: npt.ArrayLike) -> tuple[_F, _F, _F]:
        """(r, dr, ddr) at time t, (3,) each."""
    def sample(self, times: npt.ArrayLike, start: npt.ArrayLike) -> tuple[_F, _F, _F]:
        """(r, dr, ddr) at each time, (N, 3) each."""

@final
class Trajectory:
    """A recorded run: one row per control step.

    The record arrays are views of the record (no copy), shared and read-only, and cannot
    be made writable again; ``.copy()`` one to change it.
    """

    @staticmethod
    def from_records(
        controller: Controller,
        path: str | Path,
        dt: float,
        t: npt.ArrayLike,
        q: npt.ArrayLike,
        dq: npt.ArrayLike,
        ddq: npt.ArrayLike,
        tip: npt.ArrayLike,
        reference: npt.ArrayLike,
        error: npt.ArrayLike,
        min_distance: npt.ArrayLike,
        status: Sequence[StatusName],
        iterations: Sequence[int] | None = None,
        residual: npt.ArrayLike | None = None,
        active_pairs: Sequence[int] | None = None,
        wall_time: float = 0.0,
        interrupted: bool = False,
    ) -> Trajectory:
        """A trajectory recorded elsewhere (e.g. on MuJoCo); robot, scene and settings are
        the controller's."""
    def __len__(self) -> int: ...
    @property
    def dof(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def wall_time(self) -> float: ...
    @property
    def interrupted(self) -> bool:
        """True if the run was stopped before the end of its path."""
    @property
    def t(self) -> _F: ...
    @property
    def q(self) -> _F: ...
    @property
    def dq(self) -> _F: ...
    @property
    def ddq(self) -> _F: ...
    @property
    def tip(self) -> _F: ...
    @property
    def reference(self) -> _F: ...
    @property
    def error(self) -> _F: ...
    @property
    def orientation_error(self) -> _F:
        """Pose task: the tip's orientation error per step (rad); empty otherwise."""
    @property
    def joint_error(self) -> _F:
        """Joint task: the largest |q - q_d| per step; empty otherwise."""
    @property
    def min_distance(self) -> _F: ...
    @property
    def min_self_distance(self) -> _F:
        """Smallest distance between two links per step (m), when the controller checks
        self-collision pairs; empty otherwise."""
    @property
    def iterations(self) -> _U: ...
    @property
    def residual(self) -> _F: ...
    @property
    def active_pairs(self) -> _U: ...
    @property
    def obstacle_poses(self) -> _F | None: ...
    @property
    def status(self) -> list[StatusName]: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def scene(self) -> Scene: ...
    @property
    def path(self) -> Path | None:
        """The tip path; None for a run that followed a joint trajectory or a goal."""
    @property
    def joint_trajectory(self) -> JointTrajectory | None: ...
    @property
    def goal(self) -> Goal | None: ...
    @property
    def settings(self) -> dict[str, Any]: ...
    def summary(
        self, d_inner: float | None = None, tracking_tolerance: float | None = None
    ) -> dict[str, Any]:
        """The run in numbers; the keys and their meanings are in docs/guide/control-loop.md:
        tracking (max_error, error_p50/p95/p99, time_above_tolerance, tracking_held),
        distances (min_distance, collision_intervals, d_safe, start_distance,
        start_inside_d_safe, start_joints_not_viable, unliftable_steps,
        unliftable_worst_depth), limits (limits_respected, q/dq/ddq/jerk_violations,
        jerk_p99, jerk_max, accel_sign_flips), steps (status_counts, failed_steps,
        relaxed_steps, iterations, steps_missing_rows), warnings, wall_time_s.

        steps_missing_rows counts the steps that left a pair whose row could bind without
        one (a row budget too small: simulate warns). A NaN anywhere in the record makes the
        maxima it enters NaN and limits_respected False; non_finite_steps counts the steps
        that recorded one."""

def simulate(
    robot: Robot,
    scene: Scene,
    path: str | Path | JointTrajectory | WaypointTrajectory | None = None,
    scheme: SchemeName | None = None,
    duration: float | None = None,
    dt: float | None = None,
    q0: npt.ArrayLike | None = None,
    dq0: npt.ArrayLike | None = None,
    solver: SolverName | None = None,
    progress: Callable[[int, int], object] | None = None,
    max_record_bytes: int | None = None,
    obstacle_trajectories: dict[int, ObstacleTrajectory] | None = None,
    posture_task: PostureTask | None = None,
    **settings: Unpack[RunSettings],
) -> Trajectory:
    """Runs the controller along the path (a JointTrajectory or a WaypointTrajectory: under
    task="joint") and records every step (on a worker thread; the GIL is released). ``dt``
    is at most 1 s. A record larger than ``max_record_bytes`` (default 4 GiB) raises
    MemoryError before the first step. Ctrl-C raises
    :class:`Interrupted` within 20 ms with the steps recorded so far; an exception from
    ``progress`` is re-raised with them as its ``trajectory`` attribute."""

@final
class ObstacleTrajectory:
    """How an obstacle moves over a simulation: along a line or around a circle."""

    @staticmethod
    def line(velocity: npt.ArrayLike) -> ObstacleTrajectory: ...
    @staticmethod
    def circle(
        center: npt.ArrayLike, axis: npt.ArrayLike, angular_speed: float
    ) -> ObstacleTrajectory: ...
    def pose_at(self, start: npt.ArrayLike, t: float) -> _F: ...

def run_campaign(
    robot: Robot,
    scenes: int = 500,
    seed: int = 0,
    schemes: Sequence[str] | None = None,
    dt: float = 0.01,
    paths: Sequence[str | Path] | None = None,
    duration: float | None = None,
    spheres: tuple[int, int] | None = None,
    radius: tuple[float, float] | None = None,
    clearance: tuple[float, float] | None = None,
    start_clearance: float | None = None,
    progress: Callable[[int, int], object] | None = None,
    solver: SolverName | None = None,
    workers: int | None = None,
    scene_range: tuple[int, int] | None = None,
    **settings: Any,
) -> dict[str, Any]:
    """A randomised campaign (see ``aloa.campaign``, which adds the progress bar)."""

def campaign_table(
    schemes: Sequence[str], paths: Sequence[str], runs: list[dict[str, Any]], d_inner: float
) -> dict[str, Any]:
    """The table of run records gathered from a campaign's batches."""

@final
class Scenario:
    """One figure of the paper (SPEC §7)."""

    @property
    def name(self) -> str: ...
    @property
    def scheme(self) -> SchemeName: ...
    @property
    def path(self) -> Literal["circle", "tricuspid", "rhodonea"]: ...
    @property
    def obstacle(self) -> Literal["window", "point"]: ...
    @property
    def paper_max_error(self) -> float | None: ...
    @property
    def paper_collision(self) -> tuple[float, float] | None: ...
    @property
    def scene(self) -> Scene: ...
    @property
    def reference_path(self) -> Path: ...
    @property
    def settings(self) -> dict[str, Any]: ...
    def simulate(
        self,
        dt: float | None = None,
        duration: float | None = None,
        solver: SolverName | None = None,
        progress: Callable[[int, int], object] | None = None,
        **settings: Unpack[RunSettings],
    ) -> Trajectory: ...

def scenario(name: str) -> Scenario: ...
def scenarios() -> list[Scenario]: ...

ViolationName = Literal["none", "not_finite", "joint_limit", "obstacle", "self_collision"]

@final
class StateVerdict:
    """A state's verdict and the numbers behind it."""

    @property
    def valid(self) -> bool: ...
    @property
    def violation(self) -> ViolationName: ...
    @property
    def details(self) -> dict[str, Any]: ...
    @property
    def min_distance(self) -> float: ...
    @property
    def nearest(self) -> tuple[str, int] | None: ...
    @property
    def min_self_distance(self) -> float: ...
    @property
    def nearest_self(self) -> tuple[str, str] | None: ...
    @property
    def limit_slack(self) -> float: ...
    @property
    def limit_joint(self) -> str | None: ...

@final
class StateChecker:
    """Joint bounds, obstacles and self-collision, with margins (m, rad)."""

    def __new__(
        cls,
        robot: Robot,
        scene: Scene,
        *,
        clearance: float = 0.01,
        self_clearance: float = 0.005,
        joint_margin: float = 0.0,
        bound_cutoff: float = 0.15,
        self_collision: bool = True,
    ) -> Self: ...
    def check(self, q: npt.ArrayLike) -> StateVerdict: ...
    def is_valid(self, q: npt.ArrayLike) -> bool: ...
    @property
    def lower(self) -> _F: ...
    @property
    def upper(self) -> _F: ...
    @property
    def settings(self) -> dict[str, Any]: ...
    @property
    def dof(self) -> int: ...

@final
class SegmentCertificate:
    """Certified, a collision found (where and why), or undecided."""

    @property
    def status(self) -> Literal["certified", "collision", "undecided"]: ...
    @property
    def certified(self) -> bool: ...
    @property
    def distance_bound(self) -> float: ...
    @property
    def self_distance_bound(self) -> float: ...
    @property
    def at(self) -> float: ...
    @property
    def verdict(self) -> StateVerdict: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def pieces(self) -> int: ...
    @property
    def shortest_piece(self) -> float: ...

@final
class MotionValidator:
    """Certifies straight joint segments from swept-radius distance bounds."""

    def __new__(cls, checker: StateChecker, *, max_bisections: int = 1000) -> Self: ...
    def certify(
        self, q0: npt.ArrayLike, q1: npt.ArrayLike, *, explain: bool = True
    ) -> SegmentCertificate: ...
    def check_motion(self, q0: npt.ArrayLike, q1: npt.ArrayLike) -> bool: ...
    def check(self, q: npt.ArrayLike) -> StateVerdict: ...
    def is_valid(self, q: npt.ArrayLike) -> bool: ...
    @property
    def swept_radii(self) -> _F: ...
    @property
    def max_bisections(self) -> int: ...

@final
class WaypointTrajectory:
    """Waypoints timed within the robot's limits, at rest at each."""

    def __new__(
        cls,
        robot: Robot,
        waypoints: npt.ArrayLike,
        *,
        jerk_max: npt.ArrayLike | float | None = None,
    ) -> Self: ...
    @property
    def duration(self) -> float: ...
    @property
    def n_segments(self) -> int: ...
    @property
    def waypoints(self) -> _F: ...
    @property
    def times(self) -> _F: ...
    def joint_trajectory(self, dt: float = 0.001) -> JointTrajectory: ...
    def sample(self, t: float) -> tuple[_F, _F, _F]: ...
    def sample_into(self, t: float, q: _F, dq: _F, ddq: _F) -> None: ...
    def sample_many(self, times: npt.ArrayLike) -> tuple[_F, _F, _F]: ...

@final
class IkSolution:
    """One joint goal found by the IK."""

    @property
    def q(self) -> _F: ...
    @property
    def position_error(self) -> float: ...
    @property
    def angle_error(self) -> float: ...
    @property
    def joint_distance(self) -> float: ...
    @property
    def cost(self) -> float: ...
    @property
    def clearance(self) -> float: ...
    @property
    def verdict(self) -> StateVerdict: ...
    @property
    def seed_index(self) -> int: ...

def _solve_ik(
    robot: Robot,
    scene: Scene,
    q: npt.ArrayLike,
    position: npt.ArrayLike,
    rotation: npt.ArrayLike | None,
    position_tolerance: float,
    angle_tolerance: float,
    *,
    clearance: float,
    self_clearance: float,
    joint_margin: float,
    self_collision: bool,
    random_seeds: int,
    max_iterations: int,
    seed: int,
    max_solutions: int,
    prefer_clearance: float,
    clearance_weight: float,
) -> list[IkSolution]: ...
