//! Forward kinematics, point Jacobians and their time derivatives, without allocation.
//!
//! [`KinematicsData`] is sized once from a [`Robot`]; [`forward_kinematics`] fills it for a
//! state `(q, dq)` by one base-to-tip recursion (body poses, joint axes, and each body's
//! velocity and acceleration at `ddq = 0`). The queries then cost O(n) per point:
//!
//! - [`point_jacobian`]: the 3×n Jacobian of a point fixed on body `k` (columns of joints
//!   after `k` are zero);
//! - [`point_jacobian_dot`]: its time derivative along `dq`;
//! - [`point_bias_acceleration`]: `Jdot·dq`, the point's classical acceleration at `ddq = 0`
//!   (Pinocchio's LOCAL_WORLD_ALIGNED classical linear acceleration, not the spatial one);
//! - [`body_angular_jacobian`], [`body_angular_jacobian_dot`] and
//!   [`body_angular_bias_acceleration`]: the same for a body's angular velocity;
//! - [`KinematicsData::tip_position`], [`tip_jacobian`] and [`tip_bias_acceleration`] for the
//!   tip, and [`KinematicsData::tip_pose`], [`tip_angular_jacobian`],
//!   [`tip_angular_jacobian_dot`] and [`tip_angular_bias_acceleration`] for its orientation.
//!
//! Column `i` of the Jacobian of point `p` is `z_i × (p − o_i)` for a revolute joint with
//! world axis `z_i` through `o_i`, and `z_i` for a prismatic joint (eq. 6 uses the tip's);
//! of the angular Jacobian, `z_i` for a revolute joint and 0 for a prismatic one. All
//! vectors are in the world frame (Pinocchio's LOCAL_WORLD_ALIGNED).
//!
//! Columns are per *variable* (`q`'s entries): a chain joint coupled to variable `v` with
//! multiplier `k` ([`Coupling`](crate::robot::Coupling), URDF mimic joints) adds `k` times
//! its column to column `v`. The body-0 pose is the robot's base pose.

use crate::robot::{Joint, JointKind, Robot};
use nalgebra::{DVectorView, Isometry3, Matrix3xX, Point3, Translation3, UnitQuaternion, Vector3};

/// Per-state buffers of the kinematics, allocated once from a [`Robot`].
#[derive(Clone, Debug)]
pub struct KinematicsData {
    /// World pose of each body (0 = base, k = child of joint k).
    pub body_poses: Vec<Isometry3<f64>>,
    /// World pose of the tip frame.
    pub tip_pose: Isometry3<f64>,
    /// World axis of each chain joint.
    axes: Vec<Vector3<f64>>,
    /// A world point on each joint's axis (the joint frame's origin).
    axis_points: Vec<Vector3<f64>>,
    /// Velocity of each axis point, as a point of the parent body.
    axis_point_velocities: Vec<Vector3<f64>>,
    /// Angular velocity of each body.
    omega: Vec<Vector3<f64>>,
    /// Angular acceleration of each body at `ddq = 0`.
    alpha: Vec<Vector3<f64>>,
    /// Linear velocity of each body's origin.
    velocity: Vec<Vector3<f64>>,
    /// Linear acceleration of each body's origin at `ddq = 0`.
    acceleration: Vec<Vector3<f64>>,
    /// Chain-joint velocities of the last update.
    dq: Vec<f64>,
    /// Number of variables (`q`'s length).
    dof: usize,
}

impl KinematicsData {
    /// The world axis (unit) of each chain joint, as of the last update.
    pub fn joint_axes(&self) -> &[Vector3<f64>] {
        &self.axes
    }

    /// A world point on each chain joint's axis (its frame's origin), as of the last
    /// update.
    pub fn joint_axis_points(&self) -> &[Vector3<f64>] {
        &self.axis_points
    }

    /// Allocates every buffer for `robot`.
    pub fn new(robot: &Robot) -> Self {
        let n = robot.n_bodies();
        let z = Vector3::zeros();
        Self {
            body_poses: vec![*robot.base_pose(); n + 1],
            tip_pose: Isometry3::identity(),
            axes: vec![z; n],
            axis_points: vec![z; n],
            axis_point_velocities: vec![z; n],
            omega: vec![z; n + 1],
            alpha: vec![z; n + 1],
            velocity: vec![z; n + 1],
            acceleration: vec![z; n + 1],
            dq: vec![0.0; n],
            dof: robot.dof(),
        }
    }

    /// Number of variables this workspace was sized for ([`Robot::dof`]).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// World pose of the tip frame (its rotation is the tip's orientation).
    pub fn tip_pose(&self) -> &Isometry3<f64> {
        &self.tip_pose
    }

    /// World position of the tip.
    pub fn tip_position(&self) -> Point3<f64> {
        Point3::from(self.tip_pose.translation.vector)
    }

    /// World position of a point given in a body's frame.
    pub fn point_world(&self, body: usize, local: &Vector3<f64>) -> Point3<f64> {
        self.body_poses[body] * Point3::from(*local)
    }

    /// Angular velocity of body `body` (world frame).
    pub fn angular_velocity(&self, body: usize) -> Vector3<f64> {
        self.omega[body]
    }

    /// Velocity of a world point `p` moving with body `body`.
    pub fn point_velocity(&self, body: usize, p: &Point3<f64>) -> Vector3<f64> {
        let r = p.coords - self.body_poses[body].translation.vector;
        self.velocity[body] + self.omega[body].cross(&r)
    }
}

/// Updates `data` for joint positions `q` and velocities `dq`: body poses, axes, and the
/// velocity/bias-acceleration recursion needed by the `*_dot` and `*_bias_*` queries.
///
/// # Arguments
/// * `q`, `dq` — length [`Robot::dof`]; the caller checks sizes (this is the hot path).
///
/// # Performance
/// One pass over the joints; allocates nothing.
pub fn forward_kinematics(
    robot: &Robot,
    data: &mut KinematicsData,
    q: DVectorView<f64>,
    dq: DVectorView<f64>,
) {
    debug_assert_eq!(q.len(), robot.dof());
    debug_assert_eq!(dq.len(), robot.dof());
    data.body_poses[0] = *robot.base_pose();
    for (i, joint) in robot.joints().iter().enumerate() {
        let parent = i;
        let frame = data.body_poses[parent] * joint.origin;
        let z = frame.rotation * joint.axis.into_inner();
        let o = frame.translation.vector;
        // Parent body's velocity field, evaluated at the joint frame's origin.
        let (w, al) = (data.omega[parent], data.alpha[parent]);
        let r = o - data.body_poses[parent].translation.vector;
        let v_o = data.velocity[parent] + w.cross(&r);
        let a_o = data.acceleration[parent] + al.cross(&r) + w.cross(&w.cross(&r));
        let c = &joint.coupling;
        let (qi, dqi) = (
            c.multiplier * q[c.variable] + c.offset,
            c.multiplier * dq[c.variable],
        );
        let child = i + 1;
        match joint.kind {
            JointKind::Revolute => {
                let rot = UnitQuaternion::from_axis_angle(&joint.axis, qi);
                data.body_poses[child] = frame * rot;
                data.omega[child] = w + z * dqi;
                data.alpha[child] = al + w.cross(&z) * dqi;
                data.velocity[child] = v_o;
                data.acceleration[child] = a_o;
            }
            JointKind::Prismatic => {
                let shift = Translation3::from(joint.axis.into_inner() * qi);
                data.body_poses[child] = frame * shift;
                let r2 = z * qi;
                data.omega[child] = w;
                data.alpha[child] = al;
                data.velocity[child] = v_o + w.cross(&r2) + z * dqi;
                // Coriolis term 2 ω × ż: the slider moves inside a rotating body.
                data.acceleration[child] =
                    a_o + al.cross(&r2) + w.cross(&w.cross(&r2)) + 2.0 * w.cross(&z) * dqi;
            }
        }
        data.axes[i] = z;
        data.axis_points[i] = o;
        data.axis_point_velocities[i] = v_o;
        data.dq[i] = dqi;
    }
    let n = robot.n_bodies();
    data.tip_pose = data.body_poses[n] * robot.tip_in_body();
}

/// Adds `multiplier · col` to the column of the variable driving `joint`.
#[inline]
fn add_column(out: &mut Matrix3xX<f64>, joint: &Joint, col: &Vector3<f64>) {
    let c = &joint.coupling;
    let mut dst = out.column_mut(c.variable);
    dst += col * c.multiplier;
}

/// The 3×n Jacobian of the world point `p` held fixed on body `body`, written into `out`.
///
/// Columns of joints after `body` are zero: they do not move the point. `out` is 3 ×
/// [`Robot::dof`].
pub fn point_jacobian(
    robot: &Robot,
    data: &KinematicsData,
    body: usize,
    p: &Point3<f64>,
    out: &mut Matrix3xX<f64>,
) {
    // One slice fill (a memset); `Matrix::fill` on a dynamic matrix goes element by element,
    // which cost more than the columns below for the `cbf` scheme's dozen pairs a step.
    out.as_mut_slice().fill(0.0);
    for (i, joint) in robot.joints().iter().enumerate().take(body) {
        let col = match joint.kind {
            JointKind::Revolute => data.axes[i].cross(&(p.coords - data.axis_points[i])),
            JointKind::Prismatic => data.axes[i],
        };
        add_column(out, joint, &col);
    }
}

/// The time derivative along `dq` of [`point_jacobian`], written into `out`.
///
/// For a revolute joint, `d/dt [z × (p − o)] = ż × (p − o) + z × (ṗ − ȯ)` with
/// `ż = ω_parent × z`; for a prismatic one, `ż`.
pub fn point_jacobian_dot(
    robot: &Robot,
    data: &KinematicsData,
    body: usize,
    p: &Point3<f64>,
    out: &mut Matrix3xX<f64>,
) {
    out.as_mut_slice().fill(0.0);
    let p_dot = data.point_velocity(body, p);
    for (i, joint) in robot.joints().iter().enumerate().take(body) {
        let z = data.axes[i];
        let z_dot = data.omega[i].cross(&z);
        let col = match joint.kind {
            JointKind::Revolute => {
                let r = p.coords - data.axis_points[i];
                z_dot.cross(&r) + z.cross(&(p_dot - data.axis_point_velocities[i]))
            }
            JointKind::Prismatic => z_dot,
        };
        add_column(out, joint, &col);
    }
}

/// `Jdot·dq` of the world point `p` held fixed on body `body`: its classical acceleration
/// when `ddq = 0`. O(1) after [`forward_kinematics`].
pub fn point_bias_acceleration(
    data: &KinematicsData,
    body: usize,
    p: &Point3<f64>,
) -> Vector3<f64> {
    let r = p.coords - data.body_poses[body].translation.vector;
    let (w, al) = (data.omega[body], data.alpha[body]);
    data.acceleration[body] + al.cross(&r) + w.cross(&w.cross(&r))
}

/// The 3×n Jacobian of body `body`'s angular velocity: `ω_body = J_ω · dq`, written into
/// `out`. Column `i` is the world axis of revolute joint `i <= body`, else zero.
pub fn body_angular_jacobian(
    robot: &Robot,
    data: &KinematicsData,
    body: usize,
    out: &mut Matrix3xX<f64>,
) {
    out.as_mut_slice().fill(0.0);
    for (i, joint) in robot.joints().iter().enumerate().take(body) {
        if joint.kind == JointKind::Revolute {
            add_column(out, joint, &data.axes[i]);
        }
    }
}

/// The time derivative along `dq` of [`body_angular_jacobian`]: column `i` is
/// `ż_i = ω_parent × z_i` for a revolute joint.
pub fn body_angular_jacobian_dot(
    robot: &Robot,
    data: &KinematicsData,
    body: usize,
    out: &mut Matrix3xX<f64>,
) {
    out.as_mut_slice().fill(0.0);
    for (i, joint) in robot.joints().iter().enumerate().take(body) {
        if joint.kind == JointKind::Revolute {
            add_column(out, joint, &data.omega[i].cross(&data.axes[i]));
        }
    }
}

/// `J̇_ω·dq` of body `body`: its angular acceleration when `ddq = 0`. O(1) after
/// [`forward_kinematics`].
pub fn body_angular_bias_acceleration(data: &KinematicsData, body: usize) -> Vector3<f64> {
    data.alpha[body]
}

/// The 3×n Jacobian of the tip position (eq. 6's `J`).
pub fn tip_jacobian(robot: &Robot, data: &KinematicsData, out: &mut Matrix3xX<f64>) {
    point_jacobian(robot, data, robot.n_bodies(), &data.tip_position(), out);
}

/// The time derivative of the tip Jacobian along `dq`.
pub fn tip_jacobian_dot(robot: &Robot, data: &KinematicsData, out: &mut Matrix3xX<f64>) {
    point_jacobian_dot(robot, data, robot.n_bodies(), &data.tip_position(), out);
}

/// `Jdot·dq` of the tip (eq. 6).
pub fn tip_bias_acceleration(robot: &Robot, data: &KinematicsData) -> Vector3<f64> {
    point_bias_acceleration(data, robot.n_bodies(), &data.tip_position())
}

/// The 3×n Jacobian of the tip frame's angular velocity (world frame).
pub fn tip_angular_jacobian(robot: &Robot, data: &KinematicsData, out: &mut Matrix3xX<f64>) {
    body_angular_jacobian(robot, data, robot.n_bodies(), out);
}

/// The time derivative of [`tip_angular_jacobian`] along `dq`.
pub fn tip_angular_jacobian_dot(robot: &Robot, data: &KinematicsData, out: &mut Matrix3xX<f64>) {
    body_angular_jacobian_dot(robot, data, robot.n_bodies(), out);
}

/// `J̇_ω·dq` of the tip frame: its angular acceleration when `ddq = 0`.
pub fn tip_angular_bias_acceleration(robot: &Robot, data: &KinematicsData) -> Vector3<f64> {
    body_angular_bias_acceleration(data, robot.n_bodies())
}
