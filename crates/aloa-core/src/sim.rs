//! Whole-trajectory simulation (SPEC §6) and its summary.
//!
//! [`simulate`] runs a [`Controller`] along a [`Path`] with a fixed step `dt`: at
//! `t_k = k·dt`, `k = 0..=N` (`N = round(duration/dt)`), it solves the step, records it,
//! and integrates `q += dq dt + ½ ddq dt²`, `dq += ddq dt` (not after the last record).
//! Every record buffer is allocated once, up front. A step that is not solved does not stop
//! the run: its status is recorded and the [`Summary`] counts it.

use crate::controller::{Controller, ControllerSettings, StepStatus};
use crate::distance::ObstacleTrajectory;
use crate::error::AloaError;
use crate::path::Path;
use crate::robot::JointLimits;
use crate::scheme::Task;
use nalgebra::Vector3;
use std::ops::ControlFlow;
use std::time::Instant;

/// Options of one simulation run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Simulated time (s). Default: the path's duration.
    pub duration: Option<f64>,
    /// Control period (s). Default 1 ms.
    pub dt: f64,
    /// Initial joint positions. Default: the robot's home (the paper's `q0` for the PA10).
    pub q0: Option<Vec<f64>>,
    /// Initial joint velocities. Default: zero.
    pub dq0: Option<Vec<f64>>,
    /// Obstacles that move: `(index in the scene, trajectory from its pose at the start)`.
    /// Before every step the obstacle is moved and told how it moves
    /// ([`Scene::set_pose`](crate::Scene::set_pose), [`Scene::set_motion`](crate::Scene::set_motion)),
    /// so that a scheme that anticipates motion (`cbf`) sees its `v_O`, `a_O`. Default: none.
    pub obstacle_trajectories: Vec<(usize, ObstacleTrajectory)>,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            duration: None,
            dt: 1e-3,
            q0: None,
            dq0: None,
            obstacle_trajectories: Vec::new(),
        }
    }
}

/// Every step of a run, in step order, and what the run was run with. Joint arrays are
/// row-major: step `k`, joint `i` at `k * dof + i`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// The controller's settings (its `d_inner` is [`summary`](Self::summary)'s collision
    /// threshold).
    pub settings: ControllerSettings,
    /// The robot's joint limits ([`summary`](Self::summary) checks q, dq, ddq against them).
    pub limits: JointLimits,
    pub dof: usize,
    pub dt: f64,
    pub t: Vec<f64>,
    pub q: Vec<f64>,
    pub dq: Vec<f64>,
    pub ddq: Vec<f64>,
    pub tip: Vec<[f64; 3]>,
    pub reference: Vec<[f64; 3]>,
    pub error: Vec<f64>,
    /// Pose task: the tip's orientation error per step (rad); empty under the position
    /// task.
    pub orientation_error: Vec<f64>,
    pub min_distance: Vec<f64>,
    pub status: Vec<StepStatus>,
    pub iterations: Vec<u32>,
    pub residual: Vec<f64>,
    pub active_pairs: Vec<u32>,
    /// Pose of every obstacle at every step, `[x, y, z, qx, qy, qz, qw]` (step `k`, obstacle
    /// `i` at `k * n_obstacles + i`) — recorded only when some obstacle moves, else empty.
    pub obstacle_poses: Vec<[f64; 7]>,
    /// Wall-clock time of the run (s).
    pub wall_time: f64,
    /// `true` if the progress callback stopped the run before its end.
    pub interrupted: bool,
}

/// Limit violations of one quantity (q, dq or ddq).
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct LimitViolations {
    /// Number of (step, joint) entries beyond a limit by more than [`LIMIT_TOLERANCE`].
    pub count: usize,
    /// The largest excess beyond a limit (0 if none).
    pub worst_excess: f64,
}

/// Excess over a limit that counts as a violation (rounding of the solver's bounds aside).
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// What a run did, in numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub steps: usize,
    /// Largest tip error `|fk(q) − r_d|` (m).
    pub max_error: f64,
    /// Smallest link–obstacle distance (m) and when (s).
    pub min_distance: f64,
    pub min_distance_time: f64,
    /// Distance at the last step (m).
    pub final_distance: f64,
    /// `[first, last]` times of each maximal run of steps closer than `d_inner`.
    pub collision_intervals: Vec<(f64, f64)>,
    pub q_violations: LimitViolations,
    pub dq_violations: LimitViolations,
    pub ddq_violations: LimitViolations,
    /// Largest `|dq_{k+1} − dq_k|` over steps and joints.
    pub max_dq_jump: f64,
    /// Solver iterations per step: median, 99th percentile, maximum.
    pub iterations_median: u32,
    pub iterations_p99: u32,
    pub iterations_max: u32,
    /// Steps per status, in the order of [`StepStatus::ALL`].
    pub status_counts: [(StepStatus, usize); StepStatus::ALL.len()],
    pub wall_time: f64,
}

impl Summary {
    /// `true` if no q, dq or ddq entry left its limits.
    pub fn limits_respected(&self) -> bool {
        self.q_violations.count + self.dq_violations.count + self.ddq_violations.count == 0
    }
    /// Steps whose status is not `Solved`.
    pub fn failed_steps(&self) -> usize {
        self.status_counts
            .iter()
            .filter(|(s, _)| !s.is_solved())
            .map(|(_, c)| c)
            .sum()
    }
}

/// Runs `controller` along `path`. See the module documentation.
///
/// `progress`, if given, is called every 1000 steps and at the end with `(done, total)`;
/// returning `ControlFlow::Break(())` stops the run there, and the trajectory recorded so
/// far is returned with [`Trajectory::interrupted`] set.
///
/// # Errors
/// Invalid options (`dt`, duration, wrong-length or non-finite `q0`/`dq0`). A step that
/// fails is not an error: it is recorded.
pub fn simulate(
    controller: &mut Controller,
    path: &dyn Path,
    options: &SimOptions,
    mut progress: Option<&mut dyn FnMut(usize, usize) -> ControlFlow<()>>,
) -> Result<Trajectory, AloaError> {
    let robot = controller.robot().clone();
    let n = robot.dof();
    let dt = options.dt;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(AloaError::InvalidSetting {
            name: "dt",
            reason: "must be finite and positive".into(),
        });
    }
    // The cbf scheme plans over the control period: it is this run's dt.
    controller.set_dt(dt)?;
    let duration = options.duration.unwrap_or_else(|| path.duration());
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(AloaError::InvalidSetting {
            name: "duration",
            reason: "must be finite and non-negative".into(),
        });
    }
    let steps = (duration / dt).round();
    if steps > 1e8 {
        return Err(AloaError::InvalidSetting {
            name: "duration",
            reason: format!("{steps} steps is more than 1e8"),
        });
    }
    let steps = steps as usize;
    let mut q = init(options.q0.as_deref(), robot.home().as_slice(), n, "q0")?;
    let mut dq = init(options.dq0.as_deref(), &vec![0.0; n], n, "dq0")?;

    let n_obstacles = controller.scene().len();
    for &(i, traj) in &options.obstacle_trajectories {
        if i >= n_obstacles {
            return Err(AloaError::IndexOutOfRange {
                what: "moving obstacle",
                index: i,
                len: n_obstacles,
            });
        }
        traj.validate()?;
    }
    // Each moving obstacle's pose at the start, which its trajectory starts from.
    let starts: Vec<_> = options
        .obstacle_trajectories
        .iter()
        .map(|&(i, _)| *controller.scene().obstacles()[i].pose())
        .collect();
    let moving = !options.obstacle_trajectories.is_empty();

    let start_kin = controller.kinematics_at(&q);
    let start = start_kin.tip_position();
    let start_rotation = start_kin.tip_pose().rotation;
    let pose = controller.settings().task == Task::Pose;
    let rows = steps + 1;
    let mut tr = Trajectory {
        settings: controller.settings().clone(),
        limits: robot.limits().clone(),
        dof: n,
        dt,
        t: Vec::with_capacity(rows),
        q: Vec::with_capacity(rows * n),
        dq: Vec::with_capacity(rows * n),
        ddq: Vec::with_capacity(rows * n),
        tip: Vec::with_capacity(rows),
        reference: Vec::with_capacity(rows),
        error: Vec::with_capacity(rows),
        orientation_error: Vec::with_capacity(if pose { rows } else { 0 }),
        min_distance: Vec::with_capacity(rows),
        status: Vec::with_capacity(rows),
        iterations: Vec::with_capacity(rows),
        residual: Vec::with_capacity(rows),
        active_pairs: Vec::with_capacity(rows),
        obstacle_poses: Vec::with_capacity(if moving { rows * n_obstacles } else { 0 }),
        wall_time: 0.0,
        interrupted: false,
    };
    let clock = Instant::now();
    for k in 0..=steps {
        let t = k as f64 * dt;
        for (&(i, traj), start) in options.obstacle_trajectories.iter().zip(&starts) {
            let (pose, motion) = traj.at(start, t);
            let scene = controller.scene_mut();
            scene.set_pose(i, pose)?;
            scene.set_motion(i, motion)?;
        }
        if moving {
            for o in controller.scene().obstacles() {
                let (p, r) = (o.pose().translation.vector, o.pose().rotation.coords);
                tr.obstacle_poses.push([p.x, p.y, p.z, r.x, r.y, r.z, r.w]);
            }
        }
        let reference = path.evaluate(t, &start);
        let out = if pose {
            let orientation = path.orientation(t, &start_rotation);
            let out = controller.step_pose(&q, &dq, &reference, &orientation)?;
            tr.orientation_error.push(out.orientation_error);
            out
        } else {
            controller.step(&q, &dq, &reference.r, &reference.dr, &reference.ddr)?
        };
        let ddq = controller.ddq();
        let tip = controller.kinematics().tip_position();
        tr.t.push(t);
        tr.q.extend_from_slice(&q);
        tr.dq.extend_from_slice(&dq);
        tr.ddq.extend_from_slice(ddq);
        tr.tip.push([tip.x, tip.y, tip.z]);
        tr.reference.push(reference.r.into());
        tr.error.push(out.tracking_error);
        tr.min_distance.push(out.min_distance);
        tr.status.push(out.status);
        tr.iterations.push(out.iterations);
        tr.residual.push(out.residual);
        tr.active_pairs.push(out.active_pairs as u32);
        if k < steps {
            integrate(&mut q, &mut dq, ddq, dt);
        }
        if let Some(cb) = progress.as_mut() {
            if (k % 1000 == 999 || k == steps) && cb(k + 1, rows).is_break() {
                tr.interrupted = k < steps;
                break;
            }
        }
    }
    tr.wall_time = clock.elapsed().as_secs_f64();
    Ok(tr)
}

/// One step of SPEC §6's integrator, in place: `q += dq dt + ½ ddq dt²`, `dq += ddq dt`.
pub fn integrate(q: &mut [f64], dq: &mut [f64], ddq: &[f64], dt: f64) {
    for ((q, dq), ddq) in q.iter_mut().zip(dq.iter_mut()).zip(ddq) {
        *q += *dq * dt + 0.5 * ddq * dt * dt;
        *dq += ddq * dt;
    }
}

fn init(
    given: Option<&[f64]>,
    default: &[f64],
    n: usize,
    what: &'static str,
) -> Result<Vec<f64>, AloaError> {
    let v = given.unwrap_or(default);
    if v.len() != n {
        return Err(AloaError::SizeMismatch {
            what,
            expected: n,
            got: v.len(),
        });
    }
    if !v.iter().all(|x| x.is_finite()) {
        return Err(AloaError::NotFinite { what });
    }
    Ok(v.to_vec())
}

impl Trajectory {
    /// Number of recorded steps.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// `true` if nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Joint positions of step `k`.
    pub fn q_at(&self, k: usize) -> &[f64] {
        &self.q[k * self.dof..(k + 1) * self.dof]
    }

    /// Summarises the run against its robot's joint limits and its settings' `d_inner`
    /// (closer counts as a collision).
    pub fn summary(&self) -> Summary {
        self.summary_with(self.settings.coefficients.d_inner)
    }

    /// [`summary`](Self::summary) with another collision threshold `d_inner` (m).
    pub fn summary_with(&self, d_inner: f64) -> Summary {
        let limits = &self.limits;
        let n = self.dof;
        let rows = self.len();
        let max_error = self.error.iter().copied().fold(0.0, f64::max);
        let (mut min_d, mut min_t) = (f64::INFINITY, 0.0);
        for (k, &d) in self.min_distance.iter().enumerate() {
            if d < min_d {
                (min_d, min_t) = (d, self.t[k]);
            }
        }
        let mut intervals = Vec::new();
        let mut open: Option<f64> = None;
        for k in 0..rows {
            let hit = self.min_distance[k] < d_inner;
            match (hit, open) {
                (true, None) => open = Some(self.t[k]),
                (false, Some(t0)) => {
                    intervals.push((t0, self.t[k - 1]));
                    open = None;
                }
                _ => {}
            }
        }
        if let Some(t0) = open {
            intervals.push((t0, self.t[rows - 1]));
        }
        let violations =
            |data: &[f64], lo: &nalgebra::DVector<f64>, hi: &nalgebra::DVector<f64>| {
                let mut v = LimitViolations::default();
                for (idx, &x) in data.iter().enumerate() {
                    let i = idx % n;
                    let excess = (x - hi[i]).max(lo[i] - x);
                    if excess > v.worst_excess {
                        v.worst_excess = excess;
                    }
                    if excess > LIMIT_TOLERANCE || !x.is_finite() {
                        v.count += 1;
                    }
                }
                v
            };
        let mut max_jump: f64 = 0.0;
        for k in 1..rows {
            for i in 0..n {
                max_jump = max_jump.max((self.dq[k * n + i] - self.dq[(k - 1) * n + i]).abs());
            }
        }
        let mut iters = self.iterations.clone();
        iters.sort_unstable();
        let pct = |p: f64| {
            iters
                .get(((iters.len().saturating_sub(1)) as f64 * p).round() as usize)
                .copied()
                .unwrap_or(0)
        };
        let status_counts =
            StepStatus::ALL.map(|s| (s, self.status.iter().filter(|&&x| x == s).count()));
        Summary {
            steps: rows,
            max_error,
            min_distance: min_d,
            min_distance_time: min_t,
            final_distance: self.min_distance.last().copied().unwrap_or(f64::INFINITY),
            collision_intervals: intervals,
            q_violations: violations(&self.q, &limits.q_min, &limits.q_max),
            dq_violations: violations(&self.dq, &limits.dq_min, &limits.dq_max),
            ddq_violations: violations(&self.ddq, &limits.ddq_min, &limits.ddq_max),
            max_dq_jump: max_jump,
            iterations_median: pct(0.5),
            iterations_p99: pct(0.99),
            iterations_max: iters.last().copied().unwrap_or(0),
            status_counts,
            wall_time: self.wall_time,
        }
    }

    /// The tip reference of step `k`.
    pub fn reference_at(&self, k: usize) -> Vector3<f64> {
        Vector3::from(self.reference[k])
    }
}
