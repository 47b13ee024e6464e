//! Set-up errors of the distance module: bad obstacle data, bad link data, sizes that do not
//! match the workspace.
//!
//! These are returned by constructors and by the cheap input checks of
//! [`DistanceData::compute`](super::DistanceData::compute) and
//! [`Scene::set_pose`](super::Scene::set_pose); none of them allocates, so they are safe to
//! return from the control loop. [`SceneError::OutOfMemory`] comes from constructors only.

/// What went wrong while building or updating a [`Scene`](super::Scene), or while feeding
/// links to a [`DistanceData`](super::DistanceData).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// A coordinate, radius, half extent or pose component of an obstacle is NaN or
    /// infinite.
    #[error("obstacle {what} is not finite")]
    NonFinite {
        /// Which quantity (`"vertex"`, `"radius"`, `"pose"`, ...).
        what: &'static str,
    },
    /// A coordinate, radius, half extent or pose translation is beyond the working range
    /// `±MAX_COORDINATE` (see [`MAX_COORDINATE`](super::MAX_COORDINATE)).
    #[error("obstacle {what} = {value:e} m is outside aloa's working range of ±1e6 m, where distances lose their accuracy")]
    OutOfRange {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A radius or half extent is negative.
    #[error("obstacle {what} = {value} must be >= 0")]
    Negative {
        /// Which quantity (`"radius"`, `"half extent"`).
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A window needs at least two vertices (two give a single edge).
    #[error("window needs at least 2 vertices, got {got}")]
    TooFewVertices {
        /// Number of vertices given.
        got: usize,
    },
    /// A convex hull needs at least one point.
    #[error("convex hull needs at least one point")]
    EmptyHull,
    /// A new pose for obstacle `obstacle` has a translation beyond
    /// [`MAX_COORDINATE`](super::MAX_COORDINATE).
    #[error("obstacle {obstacle}: pose translation {value:e} m is outside aloa's working range of ±1e6 m")]
    PoseOutOfRange {
        /// Index of the obstacle in the scene.
        obstacle: usize,
        /// The offending translation component.
        value: f64,
    },
    /// A new pose for obstacle `obstacle` has a NaN or infinite component.
    #[error("obstacle {obstacle}: pose is not finite")]
    NonFinitePose {
        /// Index of the obstacle in the scene.
        obstacle: usize,
    },
    /// A pose whose rotation is not one: its quaternion's norm is not 1 (a zero quaternion,
    /// or one whose normalisation overflowed).
    #[error("obstacle pose rotation is not a rotation: its quaternion has norm {norm:e}, not 1")]
    NotARotation {
        /// The quaternion's norm.
        norm: f64,
    },
    /// [`Scene::set_points`](super::Scene::set_points) on an obstacle that is not a point
    /// cloud.
    #[error("obstacle {obstacle} is not a point cloud")]
    NotAPointCloud {
        /// Index of the obstacle in the scene.
        obstacle: usize,
    },
    /// A [`PairSelection`](super::PairSelection) setting is out of range.
    #[error("pair selection: {what}")]
    InvalidSelection {
        /// What is wrong.
        what: &'static str,
    },
    /// A self-collision pair names a link the workspace does not have, or a link twice.
    #[error("self-collision pair ({a}, {b}): needs two different links below {links}")]
    InvalidSelfPair {
        /// The pair's first link.
        a: usize,
        /// The pair's second link.
        b: usize,
        /// Number of links of the workspace.
        links: usize,
    },
    /// A workspace sized by the scene (pairs of links and obstacles) cannot be allocated.
    #[error(transparent)]
    OutOfMemory(#[from] crate::memory::OutOfMemory),
    /// An obstacle index is out of range.
    #[error("obstacle index {index} out of range for a scene of {len} obstacles")]
    IndexOutOfRange {
        /// The index asked for.
        index: usize,
        /// Number of obstacles in the scene.
        len: usize,
    },
    /// A link shape has a non-finite number (an end point, a radius), one beyond
    /// [`MAX_COORDINATE`](super::MAX_COORDINATE), or a negative size.
    #[error("link {link}: its shape needs finite coordinates and sizes within ±1e6 m, sizes >= 0")]
    InvalidLink {
        /// Index of the link in the slice passed in.
        link: usize,
    },
    /// The number of links or obstacles differs from the one the workspace was sized for.
    #[error("{what}: workspace sized for {expected}, got {got}")]
    SizeMismatch {
        /// `"links"`, `"obstacles"` or `"point clouds"`.
        what: &'static str,
        /// The size the workspace was built for.
        expected: usize,
        /// The size passed in.
        got: usize,
    },
}
