//! # Planning: checkers a planner can trust, joint goals, and timed trajectories
//!
//! A planner knows the robot only through the checkers this module exposes: it asks
//! whether a configuration is valid ([`StateChecker`]) and whether a straight joint-space
//! segment is ([`MotionValidator`], which *certifies* it from a distance lower bound rather
//! than sampling it). Any sampling planner can drive them (the Python package plugs them
//! into OMPL); this module holds no search of its own.
//!
//! | item | what it does |
//! |---|---|
//! | [`StateChecker`], [`CheckerSettings`], [`StateVerdict`], [`Violation`] | is `q` within the joint bounds and clear of obstacles and of the robot's own links, with the numbers behind the verdict |
//! | [`MotionValidator`], [`SegmentCertificate`], [`CertificateStatus`] | certifies `q0 → q1` (Schwarzer, Saha & Latombe 2005), finds a violating state, or says undecided |
//! | [`SweptRadii`] | the configuration-independent bounds `r_jk` on how fast link `k`'s points move per unit speed of joint `j` |
//! | [`IkSolver`], [`IkGoal`], [`IkSettings`], [`IkSolution`], [`IkError`] | pose and position goals turned into ranked, valid joint goals |
//! | [`JointTrajectory`], [`Profile`] | waypoints timed within the velocity, acceleration (and jerk) limits, stopping at each; `sample` into caller buffers |
//!
//! The workspaces follow the crate's model/data split: built once, then
//! [`StateChecker::check`], [`MotionValidator::certify`] and [`JointTrajectory::sample`]
//! allocate nothing.

mod certify;
mod checker;
mod ik;
mod profile;
mod state_cache;
mod swept;
mod trajectory;

pub use certify::{
    CertificateStatus, CertifySettings, MotionValidator, SegmentCertificate, MAX_BISECTIONS,
};
pub use checker::{CheckerSettings, StateChecker, StateVerdict, Violation};
pub use ik::{IkAttempt, IkError, IkGoal, IkSettings, IkSolution, IkSolver, MAX_IK_WORK};
pub use profile::Profile;
pub use state_cache::CACHED_STATES;
pub use swept::SweptRadii;
pub use trajectory::{JointTrajectory, MAX_WAYPOINTS};
