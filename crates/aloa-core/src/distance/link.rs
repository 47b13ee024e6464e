//! The shape of a link, as the distance queries see it: [`LinkShape`], one kind per
//! geometry the link queries support: the capsule ([`Capsule`]: the paper's segment, a
//! URDF sphere, capsule or cylinder, a fitted mesh) and the convex polytope
//! ([`LinkPolytope`]: a URDF box, a mesh's convex hull).
//!
//! A `LinkShape` is a plain description in some frame. The robot's model keeps each one in
//! the frame of the body it moves with ([`LinkGeometry`](crate::robot::LinkGeometry)); the
//! one placement step, [`update_placements`](crate::placement::update_placements), writes
//! them at the body poses into world-frame `LinkShape`s, which [`DistanceData`](super::DistanceData)
//! measures against the obstacles. This module never sees joint angles.
//!
//! A new kind (a box, a convex hull from a mesh) is a new variant here, its arm in
//! [`LinkShape::transform_into`], [`LinkShape::is_valid`] and
//! [`LinkShape::distance_lower_bound`], and its queries in
//! [`Obstacle::contact`](super::Obstacle::contact).

use nalgebra::{Isometry3, Point3};

use super::aabb::Aabb;
use super::link_polytope::LinkPolytope;
use super::query::distance_segment_point;

/// All points within `radius` of the segment `a`–`b`.
///
/// `radius = 0` is the paper's line-segment link; `a == b` is a sphere (or a point).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    /// Start of the axis (the chain point nearer the base).
    pub a: Point3<f64>,
    /// End of the axis.
    pub b: Point3<f64>,
    /// Radius around the axis, `>= 0`.
    pub radius: f64,
}

impl Capsule {
    /// A capsule around the axis `a`–`b`.
    pub fn new(a: Point3<f64>, b: Point3<f64>, radius: f64) -> Self {
        Self { a, b, radius }
    }

    /// A bare segment, the paper's link model.
    pub fn segment(a: Point3<f64>, b: Point3<f64>) -> Self {
        Self::new(a, b, 0.0)
    }

    /// `true` if both end points and the radius lie within
    /// [`MAX_COORDINATE`](super::MAX_COORDINATE) (so are finite) and the radius is `>= 0`.
    #[inline]
    pub fn is_valid(&self) -> bool {
        let (a, b) = (&self.a, &self.b);
        [a.x, a.y, a.z, b.x, b.y, b.z, self.radius]
            .iter()
            .all(|x| x.abs() <= super::MAX_COORDINATE)
            && self.radius >= 0.0
    }
}

impl Default for Capsule {
    /// A zero-length, zero-radius capsule at the origin (a placeholder for preallocated
    /// slices).
    fn default() -> Self {
        Self::segment(Point3::origin(), Point3::origin())
    }
}

/// The shape of one link, in the frame its coordinates are given in (its body's frame in a
/// robot's [`LinkGeometry`](crate::robot::LinkGeometry), the world once placed).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum LinkShape {
    /// A capsule: the paper's segment (radius 0), a link with thickness, or a URDF
    /// cylinder, capsule or sphere.
    Capsule(Capsule),
    /// A convex polytope: a URDF box, or the convex hull of a collision mesh.
    Polytope(LinkPolytope),
}

impl LinkShape {
    /// A capsule of `radius` around `a`–`b`.
    pub fn capsule(a: Point3<f64>, b: Point3<f64>, radius: f64) -> Self {
        Self::Capsule(Capsule::new(a, b, radius))
    }

    /// A bare segment `a`–`b`, the paper's link model.
    pub fn segment(a: Point3<f64>, b: Point3<f64>) -> Self {
        Self::Capsule(Capsule::segment(a, b))
    }

    /// The capsule, if the shape is one.
    pub fn as_capsule(&self) -> Option<&Capsule> {
        match self {
            Self::Capsule(c) => Some(c),
            Self::Polytope(_) => None,
        }
    }

    /// The polytope, if the shape is one.
    pub fn as_polytope(&self) -> Option<&LinkPolytope> {
        match self {
            Self::Polytope(p) => Some(p),
            Self::Capsule(_) => None,
        }
    }

    /// Writes this shape, moved by `pose`, into `out` (e.g. body frame to world frame).
    /// Reuses `out`'s buffers when it is of the same kind, so placing a shape into its own
    /// earlier placement never allocates.
    #[inline]
    pub fn transform_into(&self, pose: &Isometry3<f64>, out: &mut LinkShape) {
        match (self, out) {
            (Self::Capsule(c), out) => {
                *out = Self::Capsule(Capsule::new(pose * c.a, pose * c.b, c.radius));
            }
            (Self::Polytope(p), Self::Polytope(o)) => p.transform_into(pose, o),
            (Self::Polytope(p), out) => *out = Self::Polytope(p.transformed(pose)),
        }
    }

    /// This shape moved by `pose`.
    pub fn transformed(&self, pose: &Isometry3<f64>) -> LinkShape {
        let mut out = self.clone();
        self.transform_into(pose, &mut out);
        out
    }

    /// `true` if every number is finite and every size non-negative.
    #[inline]
    pub fn is_valid(&self) -> bool {
        match self {
            Self::Capsule(c) => c.is_valid(),
            Self::Polytope(p) => p.is_valid(),
        }
    }

    /// A box containing the shape.
    pub fn aabb(&self) -> Aabb {
        self.box_bound().shape_box
    }

    /// What the broad phase bounds this shape by: a box containing it, and a segment swept
    /// by a radius containing it (a capsule: itself; a polytope: its bounding sphere).
    #[inline]
    pub(crate) fn box_bound(&self) -> LinkBound {
        let (a, b, radius) = self.bounding_capsule();
        let shape_box = match self {
            Self::Capsule(c) => Aabb::of_segment(&c.a, &c.b).loosened(c.radius),
            Self::Polytope(p) => p.vertex_box().loosened(p.total_radius()),
        };
        LinkBound {
            a,
            b,
            shape_box,
            radius,
        }
    }

    /// A capsule containing the shape: `(a, b, radius)`, the capsule itself or a
    /// polytope's bounding sphere (`a = b`, its centre).
    pub(crate) fn bounding_capsule(&self) -> (Point3<f64>, Point3<f64>, f64) {
        match self {
            Self::Capsule(c) => (c.a, c.b, c.radius),
            Self::Polytope(p) => {
                let (center, radius) = p.bounding_sphere();
                (center, center, radius)
            }
        }
    }

    /// A point of the shape (the capsule's first end, the polytope's centre).
    pub(crate) fn bounding_point(&self) -> Point3<f64> {
        match self {
            Self::Capsule(c) => c.a,
            Self::Polytope(p) => p.bounding_sphere().0,
        }
    }

    /// A lower bound on the distance from this shape to a ball of `radius` around
    /// `center` (for culling pairs before an exact query).
    #[inline]
    pub fn distance_lower_bound(&self, center: &Point3<f64>, radius: f64) -> f64 {
        match self {
            Self::Capsule(c) => distance_segment_point(&c.a, &c.b, center) - radius - c.radius,
            Self::Polytope(p) => {
                let (c, r) = p.bounding_sphere();
                (c - center).norm() - r - radius
            }
        }
    }
}

impl Default for LinkShape {
    /// A zero-length, zero-radius segment at the origin (a placeholder for preallocated
    /// slices).
    fn default() -> Self {
        Self::Capsule(Capsule::default())
    }
}

impl From<Capsule> for LinkShape {
    fn from(c: Capsule) -> Self {
        Self::Capsule(c)
    }
}

impl From<LinkPolytope> for LinkShape {
    fn from(p: LinkPolytope) -> Self {
        Self::Polytope(p)
    }
}

/// The broad phase's view of a link: a box containing it, and a segment `a`–`b` swept by
/// `radius` containing it, with a lower bound on its distance to a box.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkBound {
    a: Point3<f64>,
    b: Point3<f64>,
    shape_box: Aabb,
    radius: f64,
}

impl LinkBound {
    /// A lower bound on the *signed* distance from the link to an obstacle inside `aabb`
    /// (`+∞` for the empty box): the larger of the boxes' gap and the swept segment's
    /// separating-axis gap ([`Aabb::segment_lower_bound`]) less its radius. While that is
    /// positive the two are apart and it bounds the distance; once it is not, the link may
    /// be deep inside a solid obstacle and nothing bounds the (negative) distance: `−∞`.
    #[inline]
    pub fn box_lower_bound(&self, aabb: &Aabb) -> f64 {
        let by_box = aabb.gap(&self.shape_box);
        let by_axis =
            aabb.segment_lower_bound(&self.a, &self.b, &Aabb::of_segment(&self.a, &self.b))
                - self.radius;
        let lower = by_box.max(by_axis);
        if lower > 0.0 {
            lower
        } else {
            f64::NEG_INFINITY
        }
    }
}
