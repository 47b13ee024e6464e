//! # aloa-core
//!
//! Acceleration-level obstacle avoidance (ALOA) for redundant manipulators, after
//! "Acceleration-Level Obstacle Avoidance of Redundant Manipulators" (IEEE Access 2019).
//!
//! Every control tick solves a small QP in the joint accelerations `ddq`: minimum norm,
//! subject to tip-path tracking (eq. 6), one obstacle inequality per nearby link–obstacle
//! pair (eq. 4/5), and joint limits folded into bounds (eq. 13); the QP is solved by the
//! paper's projection iteration (eq. 19).
//!
//! The crate follows a model/workspace split: immutable models ([`Robot`], the scene's
//! obstacles) and workspaces that own every buffer an algorithm needs, sized once.
//!
//! | module | concept |
//! |---|---|
//! | [`robot`] | the kinematic model, loaded from URDF |
//! | [`kinematics`] | forward kinematics, point Jacobians and their time derivatives |
//! | [`distance`] | obstacles, scenes and link–obstacle distances |
//! | [`error`] | set-up errors (bad URDF, wrong sizes) |

pub mod distance;
pub mod error;
pub mod kinematics;
pub mod robot;

pub use distance::{DistanceData, LinkCapsule, Obstacle, ObstacleShape, Pair, Scene, SceneError};
pub use error::{AloaError, UrdfError};
pub use kinematics::KinematicsData;
pub use robot::Robot;
