//! The scene: the list of obstacles, and the paper's two scenes (SPEC §4).

use nalgebra::{Isometry3, Point3, Vector3};

use super::error::SceneError;
use super::motion::ObstacleMotion;
use super::obstacle::{check_pose, Obstacle};

/// Corners of the paper's window-shaped obstacle, in order (world coordinates, m).
pub const PAPER_WINDOW_VERTICES: [[f64; 3]; 4] = [
    [0.35, 0.09, 1.42],
    [0.35, 0.09, 0.58],
    [-0.65, 0.09, 0.58],
    [-0.65, 0.09, 1.42],
];

/// The paper's point obstacle (world coordinates, m).
pub const PAPER_POINT: [f64; 3] = [-0.35, -0.08, 0.32];

/// The obstacles around the robot. Immutable in size after construction; obstacles can be
/// moved between control steps with [`Scene::set_pose`], which never allocates.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    obstacles: Vec<Obstacle>,
}

impl Scene {
    /// A scene of the given obstacles (each already validated by its constructor).
    pub fn new(obstacles: Vec<Obstacle>) -> Self {
        Self { obstacles }
    }

    /// The paper's window-shaped obstacle: one closed frame of four edges in the plane
    /// `y = 0.09` (SPEC §4).
    pub fn paper_window() -> Self {
        let vertices = PAPER_WINDOW_VERTICES
            .iter()
            .map(|&v| Point3::from(v))
            .collect();
        Self::new(vec![
            Obstacle::window(vertices).expect("paper window is valid")
        ])
    }

    /// The paper's point obstacle at (-0.35, -0.08, 0.32) m (SPEC §4).
    pub fn paper_point() -> Self {
        Self::new(vec![
            Obstacle::point(Point3::from(PAPER_POINT)).expect("paper point is valid")
        ])
    }

    /// Number of obstacles.
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    /// `true` if there is no obstacle.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// All obstacles, in index order (the `obstacle` index of a [`Pair`](super::Pair)).
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Obstacle `i`, if it exists.
    pub fn get(&self, i: usize) -> Option<&Obstacle> {
        self.obstacles.get(i)
    }

    /// Moves obstacle `i` to `pose` (the pose of its own frame in the world).
    ///
    /// # Arguments
    /// * `i` — obstacle index.
    /// * `pose` — the new pose; must be finite, its translation within
    ///   [`MAX_COORDINATE`](super::MAX_COORDINATE).
    ///
    /// # Returns
    /// `Ok(())`, or [`SceneError::IndexOutOfRange`], [`SceneError::NonFinitePose`] or
    /// [`SceneError::PoseOutOfRange`], in which case the scene is unchanged.
    ///
    /// # Performance
    /// Rewrites the obstacle's cached world-space data in place (one transform per window
    /// vertex); never allocates.
    pub fn set_pose(&mut self, i: usize, pose: Isometry3<f64>) -> Result<(), SceneError> {
        let len = self.obstacles.len();
        let obstacle = self
            .obstacles
            .get_mut(i)
            .ok_or(SceneError::IndexOutOfRange { index: i, len })?;
        match check_pose(&pose) {
            Err(SceneError::OutOfRange { value, .. }) => {
                return Err(SceneError::PoseOutOfRange { obstacle: i, value })
            }
            Err(e @ SceneError::NotARotation { .. }) => return Err(e),
            Err(_) => return Err(SceneError::NonFinitePose { obstacle: i }),
            Ok(()) => {}
        }
        obstacle.set_pose_unchecked(pose);
        Ok(())
    }

    /// Sets how obstacle `i` moves now: the linear velocity of its frame's origin and its
    /// angular velocity (world coordinates). Barriers that anticipate moving obstacles (the
    /// `cbf` scheme) read it; the pose is unchanged (move it with [`set_pose`](Self::set_pose)).
    ///
    /// # Returns
    /// `Ok(())`, or [`SceneError::IndexOutOfRange`] / [`SceneError::NonFinite`], in which
    /// case the scene is unchanged.
    ///
    /// # Performance
    /// Never allocates.
    pub fn set_velocity(
        &mut self,
        i: usize,
        linear: Vector3<f64>,
        angular: Vector3<f64>,
    ) -> Result<(), SceneError> {
        let mut motion = *self.obstacle(i)?.motion();
        motion.linear_velocity = linear;
        motion.angular_velocity = angular;
        self.set_motion(i, motion)
    }

    /// Sets the acceleration of obstacle `i`'s frame: the linear acceleration of its origin
    /// and its angular acceleration (world coordinates). See [`set_velocity`](Self::set_velocity).
    pub fn set_acceleration(
        &mut self,
        i: usize,
        linear: Vector3<f64>,
        angular: Vector3<f64>,
    ) -> Result<(), SceneError> {
        let mut motion = *self.obstacle(i)?.motion();
        motion.linear_acceleration = linear;
        motion.angular_acceleration = angular;
        self.set_motion(i, motion)
    }

    /// Sets velocity and acceleration of obstacle `i` at once.
    pub fn set_motion(&mut self, i: usize, motion: ObstacleMotion) -> Result<(), SceneError> {
        if !motion.is_finite() {
            return Err(SceneError::NonFinite { what: "motion" });
        }
        let len = self.obstacles.len();
        self.obstacles
            .get_mut(i)
            .ok_or(SceneError::IndexOutOfRange { index: i, len })?
            .set_motion_unchecked(motion);
        Ok(())
    }

    /// `true` if every obstacle is at rest.
    pub fn is_static(&self) -> bool {
        self.obstacles.iter().all(|o| o.motion().is_static())
    }

    fn obstacle(&self, i: usize) -> Result<&Obstacle, SceneError> {
        let len = self.obstacles.len();
        self.obstacles
            .get(i)
            .ok_or(SceneError::IndexOutOfRange { index: i, len })
    }
}
