//! How an obstacle moves over a simulation: along a line at constant velocity, or around a
//! circle at constant speed. Each gives the pose, velocity and acceleration at any time, so a
//! simulation can move the obstacle and tell the barriers how it moves
//! ([`ObstacleMotion`]).

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::error::SceneError;
use super::motion::ObstacleMotion;

/// A rigid motion of an obstacle from its pose at `t = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObstacleTrajectory {
    /// Translation at constant `velocity` (m/s): `p(t) = p₀ + v t`.
    Line { velocity: Vector3<f64> },
    /// Translation around a circle: the frame's origin turns about the line through
    /// `center` along `axis` at `angular_speed` (rad/s, right-handed about `axis`); the
    /// orientation stays as it was (the obstacle does not spin).
    Circle {
        center: Point3<f64>,
        axis: Unit<Vector3<f64>>,
        angular_speed: f64,
    },
}

impl ObstacleTrajectory {
    /// Checks that every number is finite (the axis is a unit vector by its type).
    pub fn validate(&self) -> Result<(), SceneError> {
        let finite = match self {
            ObstacleTrajectory::Line { velocity } => velocity.iter().all(|v| v.is_finite()),
            ObstacleTrajectory::Circle {
                center,
                axis,
                angular_speed,
            } => {
                center.iter().all(|v| v.is_finite())
                    && axis.iter().all(|v| v.is_finite())
                    && angular_speed.is_finite()
            }
        };
        if finite {
            Ok(())
        } else {
            Err(SceneError::NonFinite {
                what: "obstacle trajectory",
            })
        }
    }

    /// The pose at time `t` of an obstacle that was at `start` at `t = 0`, and how it moves
    /// then (velocity and acceleration of its frame's origin; no rotation).
    pub fn at(&self, start: &Isometry3<f64>, t: f64) -> (Isometry3<f64>, ObstacleMotion) {
        match self {
            ObstacleTrajectory::Line { velocity } => {
                let p = start.translation.vector + velocity * t;
                let motion = ObstacleMotion {
                    linear_velocity: *velocity,
                    ..ObstacleMotion::default()
                };
                (
                    Isometry3::from_parts(Translation3::from(p), start.rotation),
                    motion,
                )
            }
            ObstacleTrajectory::Circle {
                center,
                axis,
                angular_speed,
            } => {
                let turn = UnitQuaternion::from_axis_angle(axis, angular_speed * t);
                let r = turn * (Point3::from(start.translation.vector) - center);
                let w = axis.into_inner() * *angular_speed;
                let motion = ObstacleMotion {
                    linear_velocity: w.cross(&r),
                    linear_acceleration: w.cross(&w.cross(&r)),
                    ..ObstacleMotion::default()
                };
                (
                    Isometry3::from_parts(Translation3::from(center.coords + r), start.rotation),
                    motion,
                )
            }
        }
    }
}
