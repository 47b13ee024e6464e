"""`run`: aloa's controller driving a MuJoCo arm through torques, and what came of it.

Every control tick (period ``control_dt``) of a run:

1. MuJoCo's position and velocity stages run at the current state (``mj_step1``): the
   mass matrix ``M(q)``, the bias forces ``c(q, q̇)`` (Coriolis, centrifugal, gravity),
   the passive forces ``f_p`` (joint damping, springs) and the contacts.
2. aloa's controller steps on the *measured* state ``(q, q̇)`` and commands ``q̈_cmd``.
3. Computed torque with a PD correction on the tracking of the commanded motion:
   ``τ = M(q) (q̈_cmd + k_p (q_r - q) + k_d (q̇_r - q̇)) + c(q, q̇) - f_p``, where
   ``(q_r, q̇_r)`` is the reference that integrates the commands exactly as the kinematic
   simulation does (``q_r += q̇_r T + ½ q̈_cmd T²``, ``q̇_r += q̈_cmd T``). Contact and
   joint-limit forces are not in ``τ``: a controller does not know them.
4. ``τ`` is clipped at the joint torque limits (the motors' control range); a tick whose
   ``τ`` needed more is *saturated*, and the run's status says so.
5. MuJoCo integrates ``control_dt / timestep`` steps of its own with ``τ`` held (and moving
   obstacles held where the tick put them).

The result is a :class:`PhysicsRun`: an :class:`aloa.Trajectory` of the measured states
(its tip, error and distances are aloa's, on the measured ``q``), the torques, and the
contacts MuJoCo found between the arm's meshes and the obstacles, with their depth.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .._aloa import AloaError, Controller, Path, Trajectory
from ._arms import Arm, load
from ._model import PhysicsModel, build_model
from ._tree import plain_model, require_kinematics

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["RUN_STATUSES", "Contact", "PhysicsRun", "run"]

#: How a run ended, in order of precedence.
RUN_STATUSES = ("completed", "torque_limited", "stopped", "interrupted", "unstable")

#: Default PD gains on the tracking of the commanded motion (1/s², 1/s): critically
#: damped at 20 rad/s, well inside the 1 kHz loop.
DEFAULT_KP = 400.0
DEFAULT_KD = 40.0

# A tick is saturated when its torque exceeds a limit by more than this fraction.
_SATURATION_TOL = 1e-9
# The records of a longer run would not fit in memory (7 arrays of dof floats a tick).
_MAX_TICKS = 20_000_000


@dataclass(frozen=True)
class Contact:
    """One contact MuJoCo found between an arm mesh and an obstacle.

    ``distance`` is MuJoCo's signed distance (m; negative: penetration), ``position`` the
    contact point in aloa's frame (the arm's base), ``link`` the arm body's name.
    """

    t: float
    link: str
    obstacle: int
    distance: float
    position: tuple[float, float, float]


@dataclass
class PhysicsRun:
    """A run on MuJoCo. Arrays have one row per control tick, like the trajectory's."""

    trajectory: Trajectory
    torque: np.ndarray  # applied (after clipping), (N, dof), N·m
    torque_demand: np.ndarray  # computed, before clipping, (N, dof)
    torque_max: np.ndarray  # (dof,)
    saturated: np.ndarray  # (N,) bool
    penetration: np.ndarray  # deepest arm-mesh/obstacle penetration per tick, (N,), m
    contacts: list[Contact]
    status: str
    message: str
    control_dt: float
    timestep: float
    arm: Arm = field(repr=False)

    @property
    def substeps(self) -> int:
        return round(self.control_dt / self.timestep)

    def summary(self) -> dict[str, Any]:
        """The trajectory's summary plus: status, message, max_penetration (m),
        contact_ticks, contact_links, saturated_ticks, first_saturation_time (s or None),
        max_torque_ratio (largest |τ demanded| / limit)."""
        s = dict(self.trajectory.summary())
        sat = np.nonzero(self.saturated)[0]
        ratio = np.abs(self.torque_demand) / self.torque_max if len(self.torque) else np.zeros(1)
        s.update(
            status=self.status,
            message=self.message,
            max_penetration=float(self.penetration.max(initial=0.0)),
            contact_ticks=int(np.count_nonzero(self.penetration > 0.0)),
            contact_links=sorted({c.link for c in self.contacts if c.distance < 0.0}),
            saturated_ticks=len(sat),
            first_saturation_time=float(self.trajectory.t[sat[0]]) if len(sat) else None,
            max_torque_ratio=float(ratio.max(initial=0.0)),
            control_dt=self.control_dt,
            timestep=self.timestep,
        )
        return s


def _positive(v: float, name: str) -> float:
    try:
        v = float(v)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected a number > 0, got {v!r}") from e
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name}: expected a finite number > 0, got {v}")
    return v


def _gain(v: float | None, default: float, name: str) -> float:
    if v is None:
        return default
    try:
        v = float(v)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected a number >= 0, got {v!r}") from e
    if not (math.isfinite(v) and v >= 0):
        raise ValueError(f"{name}: expected a finite number >= 0, got {v}")
    return v


def _timestep(own: float, control_dt: float, timestep: float | None) -> tuple[float, int]:
    """MuJoCo's step and the number per tick: ``timestep`` must divide ``control_dt``;
    by default the model's own step, shortened until it does."""
    if timestep is None:
        n = max(1, math.ceil(control_dt / own - 1e-9))
        return control_dt / n, n
    timestep = _positive(timestep, "timestep")
    n = round(control_dt / timestep)
    if n < 1 or abs(n * timestep - control_dt) > 1e-9 * control_dt:
        raise ValueError(
            f"timestep: {timestep} s does not divide the control period {control_dt} s "
            "into whole MuJoCo steps"
        )
    return timestep, n


def _path(path: str | Path) -> Path:
    if isinstance(path, Path):
        return path
    if isinstance(path, str):
        return Path.named(path)
    raise ValueError(f"path: expected an aloa.Path or a path name, got {path!r}")


def _state(v: npt.ArrayLike | None, default: np.ndarray, name: str) -> np.ndarray:
    if v is None:
        return default.copy()
    a = np.asarray(v, dtype=float)
    if a.shape != default.shape:
        raise ValueError(f"{name}: expected shape {default.shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected finite numbers")
    return a


def run(
    arm: Arm | str,
    controller: Controller,
    path: str | Path = "circle",
    *,
    duration: float | None = None,
    control_dt: float = 1e-3,
    timestep: float | None = None,
    q0: npt.ArrayLike | None = None,
    dq0: npt.ArrayLike | None = None,
    kp: float | None = None,
    kd: float | None = None,
    on_torque_limit: str = "continue",
    obstacle_motion: Callable[[float], Mapping[int, npt.ArrayLike]] | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> PhysicsRun:
    """Runs ``controller`` on the MuJoCo model of ``arm`` along ``path`` (see the module
    documentation for what one tick does).

    ``arm`` is an :class:`Arm` or a known arm's name; the controller's robot must be that
    arm (checked: tip position and Jacobian at random configurations; build it with
    ``arm.robot()``), and its scene's obstacles are put into the model. ``control_dt`` is
    the control period (s); ``timestep`` MuJoCo's step (default: the model's own, cut to
    divide ``control_dt``). ``q0``/``dq0`` default to the robot's home and rest. ``kp``,
    ``kd``: the PD gains (default :data:`DEFAULT_KP`, :data:`DEFAULT_KD`; 0 turns the
    correction off). ``on_torque_limit="stop"`` ends the run at the first saturated tick
    (status ``"torque_limited"``); ``"continue"`` applies the clipped torque, as a drive
    would, and the status still says ``"torque_limited"``. ``obstacle_motion(t)`` returns
    ``{obstacle index: 4x4 pose in aloa's frame}`` for the obstacles that move (asked once
    at ``t = 0`` for which ones do); they become mocap bodies, and the controller is told
    their velocity and acceleration each tick (central differences of ``obstacle_motion``
    over half a control period), which the ``cbf`` scheme anticipates. ``progress(done, total)`` is
    called every 100 ticks; returning ``False`` stops the run (status ``"stopped"``).
    Ctrl-C ends it with status ``"interrupted"``; either way the ticks done are kept.
    """
    import mujoco

    if isinstance(arm, str):
        arm = load(arm)
    if not isinstance(arm, Arm):
        raise ValueError(f"arm: expected an aloa.mujoco.Arm or an arm name, got {arm!r}")
    if not isinstance(controller, Controller):
        raise ValueError(f"controller: expected an aloa.Controller, got {controller!r}")
    if on_torque_limit not in ("continue", "stop"):
        raise ValueError(f'on_torque_limit: expected "continue" or "stop", got {on_torque_limit!r}')
    path = _path(path)
    control_dt = _positive(control_dt, "control_dt")
    duration = path.duration if duration is None else _positive(duration, "duration")
    kp = _gain(kp, DEFAULT_KP, "kp")
    kd = _gain(kd, DEFAULT_KD, "kd")
    robot = controller.robot
    n = robot.dof
    q = _state(q0, robot.q0, "q0")
    dq = _state(dq0, np.zeros(n), "dq0")

    moving: dict[int, np.ndarray] = {}
    if obstacle_motion is not None:
        moving = _poses(obstacle_motion, 0.0, len(controller.scene))
    own = _own_timestep(arm)
    timestep, substeps = _timestep(own, control_dt, timestep)
    pm = build_model(arm, controller.scene, timestep, frozenset(moving))
    require_kinematics(arm, robot, tree=pm.tree)
    m = pm.model
    d = mujoco.MjData(m)
    qa, va = pm.tree.qpos_adr, pm.tree.dof_adr
    d.qpos[qa] = q
    d.qvel[va] = dq
    for i, pose in moving.items():
        _set_mocap(pm, d, i, pose)
        controller.set_obstacle_pose(i, pose)
    if moving:
        _set_motion(controller, obstacle_motion, 0.0, control_dt, moving)
    controller.reset()
    T_inv = np.linalg.inv(pm.base_pose)

    steps = round(duration / control_dt)
    if steps > _MAX_TICKS:
        raise ValueError(
            f"duration: {duration} s at control_dt = {control_dt} s is {steps} ticks; "
            f"a run records at most {_MAX_TICKS}"
        )
    rows = steps + 1
    rec = {
        k: np.zeros((rows, w))
        for k, w in (("q", n), ("dq", n), ("ddq", n), ("tip", 3), ("reference", 3),
                     ("torque", n), ("demand", n))
    }
    t_rec = np.zeros(rows)
    err = np.zeros(rows)
    dmin = np.zeros(rows)
    resid = np.zeros(rows)
    iters = np.zeros(rows, dtype=np.uint32)
    active = np.zeros(rows, dtype=np.uint32)
    status: list[str] = []
    sat = np.zeros(rows, dtype=bool)
    pen = np.zeros(rows)
    contacts: list[Contact] = []
    tau_max = pm.torque_max
    start = robot.tip_position(q)
    # The pose task follows the path's orientation from the tip's own at the start.
    start_rotation = robot.tip_pose(q)[:3, :3] if controller.settings["task"] == "pose" else None
    q_r, dq_r = q.copy(), dq.copy()
    a = np.zeros(m.nv)
    Ma = np.zeros(m.nv)
    run_status, message = "completed", ""
    done = 0
    wall = time.perf_counter()
    try:
        for k in range(rows):
            t = k * control_dt
            if obstacle_motion is not None and k > 0:
                for i, pose in _poses(obstacle_motion, t, len(controller.scene)).items():
                    if i not in moving:
                        raise AloaError(
                            f"obstacle_motion moved obstacle {i} at t = {t:.6g} s, but not "
                            "at t = 0, when the moving obstacles were chosen"
                        )
                    controller.set_obstacle_pose(i, pose)
                    _set_mocap(pm, d, i, pose)
                _set_motion(controller, obstacle_motion, t, control_dt, moving)
            mujoco.mj_step1(m, d)
            _contacts(pm, d, t, T_inv, k, pen, contacts)
            q = d.qpos[qa].copy()
            dq = d.qvel[va].copy()
            if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
                run_status, message = "unstable", f"MuJoCo's state is not finite at t = {t:.6g} s"
                break
            r, dr, ddr = path.evaluate(t, start)
            if start_rotation is None:
                out = controller.step(q, dq, r, dr, ddr)
            else:
                out = controller.step(q, dq, r, dr, ddr, *path.orientation(t, start_rotation))
            ddq = out.ddq
            a[:] = 0.0
            a[va] = ddq + kp * (q_r - q) + kd * (dq_r - dq)
            mujoco.mj_mulM(m, d, Ma, a)
            tau = (Ma + d.qfrc_bias - d.qfrc_passive)[va]
            applied = np.clip(tau, -tau_max, tau_max)
            tip = robot.tip_position(q)
            t_rec[k] = t
            rec["q"][k], rec["dq"][k], rec["ddq"][k] = q, dq, ddq
            rec["tip"][k], rec["reference"][k] = tip, r
            rec["torque"][k], rec["demand"][k] = applied, tau
            err[k] = float(np.linalg.norm(tip - r))
            dmin[k] = out.min_distance
            resid[k] = out.residual
            iters[k] = out.iterations
            active[k] = out.active_pairs
            status.append(out.status)
            sat[k] = bool(np.any(np.abs(tau) > tau_max * (1.0 + _SATURATION_TOL)))
            done = k + 1
            if sat[k] and on_torque_limit == "stop":
                break
            if k == steps:
                break
            d.ctrl[pm.actuators] = applied
            mujoco.mj_step2(m, d)
            for _ in range(substeps - 1):
                mujoco.mj_step(m, d)
                _contacts(pm, d, t, T_inv, k, pen, contacts)
            if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
                run_status = "unstable"
                message = f"MuJoCo reported a bad acceleration at t = {t:.6g} s"
                break
            # The reference integrates the command as the kinematic simulation does.
            q_r += dq_r * control_dt + 0.5 * ddq * control_dt**2
            dq_r += ddq * control_dt
            if progress is not None and done % 100 == 0 and progress(done, rows) is False:
                run_status = "stopped"
                message = f"stopped by the progress callback at t = {t:.6g} s"
                break
    except KeyboardInterrupt:
        run_status, message = "interrupted", f"interrupted after {done} of {rows} ticks"
    wall = time.perf_counter() - wall
    sat_ticks = np.nonzero(sat[:done])[0]
    if run_status == "completed" and len(sat_ticks):
        run_status = "torque_limited"
    if len(sat_ticks):
        ratio = np.abs(rec["demand"][:done]) / tau_max
        k0 = int(sat_ticks[0])
        j = int(np.argmax(ratio[k0]))
        note = (
            f"torque over the limit in {len(sat_ticks)} of {done} ticks, first at "
            f"t = {t_rec[k0]:.4g} s ({robot.joint_names[j]}: {rec['demand'][k0, j]:.4g} N·m "
            f"for a limit of {tau_max[j]:.4g}); worst {ratio.max():.3g}x the limit"
        )
        message = note if not message else f"{message}; {note}"
    traj = Trajectory.from_records(
        controller,
        path,
        control_dt,
        t_rec[:done],
        rec["q"][:done],
        rec["dq"][:done],
        rec["ddq"][:done],
        rec["tip"][:done],
        rec["reference"][:done],
        err[:done],
        dmin[:done],
        status,
        iterations=iters[:done].tolist(),
        residual=resid[:done],
        active_pairs=active[:done].tolist(),
        wall_time=wall,
        interrupted=run_status in ("stopped", "interrupted") or done < rows,
    )
    return PhysicsRun(
        trajectory=traj,
        torque=rec["torque"][:done],
        torque_demand=rec["demand"][:done],
        torque_max=tau_max.copy(),
        saturated=sat[:done],
        penetration=pen[:done],
        contacts=contacts,
        status=run_status,
        message=message,
        control_dt=control_dt,
        timestep=timestep,
        arm=arm,
    )


def _own_timestep(arm: Arm) -> float:
    return float(plain_model(arm).opt.timestep)


def _poses(motion, t: float, count: int) -> dict[int, np.ndarray]:
    poses = motion(t)
    if not isinstance(poses, Mapping):
        raise ValueError(
            f"obstacle_motion: expected a mapping {{obstacle index: 4x4 pose}}, got {poses!r}"
        )
    out = {}
    for i, pose in poses.items():
        if not isinstance(i, (int, np.integer)) or not 0 <= i < count:
            raise IndexError(f"obstacle_motion: obstacle index {i!r} out of range 0..{count - 1}")
        p = np.asarray(pose, dtype=float)
        if p.shape != (4, 4) or not np.all(np.isfinite(p)):
            raise ValueError(f"obstacle_motion: pose of obstacle {i} is not a finite 4x4 matrix")
        out[int(i)] = p
    return out


def _set_motion(controller: Controller, motion, t: float, control_dt: float, moving) -> None:
    """Tells the controller how the moving obstacles move at ``t`` (the ``cbf`` scheme
    anticipates it): velocity and linear acceleration by central differences of
    ``obstacle_motion`` over half a control period (forward at ``t = 0``)."""
    h = 0.5 * control_dt
    t0 = max(t - h, 0.0)
    before, now, after = (_poses(motion, s, len(controller.scene)) for s in (t0, t, t + h))
    for i in moving:
        if i not in before or i not in after or i not in now:
            continue
        span = t + h - t0
        linear = (after[i][:3, 3] - before[i][:3, 3]) / span
        # The rotation from `before` to `after`, as a rotation vector over the span (world).
        rel = after[i][:3, :3] @ before[i][:3, :3].T
        skew = 0.5 * (rel - rel.T)
        axis_sin = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
        s_ = float(np.linalg.norm(axis_sin))
        angle = math.atan2(s_, 0.5 * (np.trace(rel) - 1.0))
        angular = axis_sin * (angle / s_ / span) if s_ > 1e-15 else np.zeros(3)
        if t0 < t:
            accel = (after[i][:3, 3] - 2.0 * now[i][:3, 3] + before[i][:3, 3]) / (h * h)
        else:
            accel = np.zeros(3)
        controller.set_obstacle_velocity(i, linear, angular)
        controller.set_obstacle_acceleration(i, accel)


def _set_mocap(pm: PhysicsModel, d, i: int, pose: np.ndarray) -> None:
    import mujoco

    W = pm.world_pose(pose)
    mid = pm.obstacle_mocap[i]
    d.mocap_pos[mid] = W[:3, 3]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(W[:3, :3]).reshape(9))
    d.mocap_quat[mid] = quat


def _contacts(pm: PhysicsModel, d, t: float, T_inv, k: int, pen, out: list[Contact]) -> None:
    """Records the arm-mesh/obstacle contacts of the current collision pass."""
    if d.ncon == 0:
        return
    geom = d.contact.geom
    dist = d.contact.dist
    obstacle_of = _obstacle_lookup(pm)
    for c in range(d.ncon):
        g1, g2 = int(geom[c, 0]), int(geom[c, 1])
        o1, o2 = obstacle_of.get(g1), obstacle_of.get(g2)
        if (o1 is None) == (o2 is None):
            continue
        arm_geom, obstacle = (g2, o1) if o1 is not None else (g1, o2)
        dc = float(dist[c])
        if dc < 0.0:
            pen[k] = max(pen[k], -dc)
        p = T_inv[:3, :3] @ d.contact.pos[c] + T_inv[:3, 3]
        out.append(Contact(t, pm.geom_body_name(arm_geom), obstacle, dc, tuple(p.tolist())))


def _obstacle_lookup(pm: PhysicsModel) -> dict[int, int]:
    cache = getattr(pm, "_obstacle_of", None)
    if cache is None:
        cache = {int(g): i for i, gs in enumerate(pm.obstacle_geoms) for g in gs}
        pm._obstacle_of = cache  # type: ignore[attr-defined]
    return cache
