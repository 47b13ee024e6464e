//! Which shapes stand for the links in the distance computation: [`LinkGeometry`], one
//! [`LinkShape`] per link in the frame of the body it moves with (Pinocchio's
//! `GeometryModel`; [`update_placements`](crate::placement::update_placements) is its
//! `updateGeometryPlacements`).
//!
//! By default the paper's model: one segment per link between consecutive chain points,
//! radius 0 ([`LinkGeometry::segments`]). A radius per link turns them into capsules; a URDF's
//! cylinder, capsule and sphere collision elements can be used instead
//! ([`LinkGeometry::from_collision`]).

use super::Robot;
use crate::distance::LinkShape;
use crate::error::AloaError;

/// The link shapes a controller checks against the obstacles, each fixed on a body.
///
/// Shape `k` has a readable name, a body (only joints `1..=body` move it; body 0 is the
/// base) and a [`LinkShape`] in that body's frame. Pairs and placements refer to shapes by
/// their index `k`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkGeometry {
    names: Vec<String>,
    bodies: Vec<usize>,
    shapes: Vec<LinkShape>,
}

impl LinkGeometry {
    /// No shapes; add them with [`push`](Self::push).
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends `shape`, given in the frame of `body`, under `name`.
    pub fn push(&mut self, name: impl Into<String>, body: usize, shape: LinkShape) {
        self.names.push(name.into());
        self.bodies.push(body);
        self.shapes.push(shape);
    }

    /// The paper's model: the segments between chain points, radius 0.
    pub fn segments(robot: &Robot) -> Self {
        robot.link_segments().clone()
    }

    /// The URDF's collision elements of the chain links (see
    /// [`Robot::collision_geometry`]).
    ///
    /// # Errors
    /// [`AloaError::InvalidSetting`] if the URDF declares none on the chain, or if some are
    /// meshes that were not read (the robot was loaded with
    /// [`MeshShape::Skip`](super::MeshShape::Skip)): a partial model would be silently wrong.
    pub fn from_collision(robot: &Robot) -> Result<Self, AloaError> {
        if !robot.skipped_mesh_links().is_empty() {
            return Err(AloaError::InvalidSetting {
                name: "link_geometry",
                reason: format!(
                    "links {} have mesh collision geometry that was not read: load the URDF \
                     with meshes (Python: collision=\"urdf\"; Rust: UrdfOptions::meshes = \
                     MeshShape::Hull or MeshShape::Capsule)",
                    robot.skipped_mesh_links().join(", ")
                ),
            });
        }
        if robot.collision_geometry().is_empty() {
            return Err(AloaError::InvalidSetting {
                name: "link_geometry",
                reason: "the URDF declares no collision element on the chain's links".into(),
            });
        }
        Ok(robot.collision_geometry().clone())
    }

    /// The same shapes with one radius each (a capsule's radius; a box or hull grows by it).
    ///
    /// # Errors
    /// A size mismatch, or a negative / non-finite radius.
    pub fn with_radii(mut self, radii: &[f64]) -> Result<Self, AloaError> {
        if radii.len() != self.shapes.len() {
            return Err(AloaError::SizeMismatch {
                what: "link radii",
                expected: self.shapes.len(),
                got: radii.len(),
            });
        }
        if radii.iter().any(|r| !(r.is_finite() && *r >= 0.0)) {
            return Err(AloaError::InvalidSetting {
                name: "link radii",
                reason: "each radius must be finite and non-negative".into(),
            });
        }
        for (s, &r) in self.shapes.iter_mut().zip(radii) {
            match s {
                LinkShape::Capsule(c) => c.radius = r,
                LinkShape::Polytope(p) => *p = p.clone().with_radius(r),
            }
        }
        Ok(self)
    }

    /// The shapes, each in its body's frame, in the order pairs refer to them.
    pub fn shapes(&self) -> &[LinkShape] {
        &self.shapes
    }

    /// The body each shape moves with.
    pub fn bodies(&self) -> &[usize] {
        &self.bodies
    }

    /// The readable name of each shape (`"link 1"`, or the URDF link's name).
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// `(name, body, shape)` of each shape, in index order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, usize, &LinkShape)> {
        self.names
            .iter()
            .zip(&self.bodies)
            .zip(&self.shapes)
            .map(|((name, &body), shape)| (name.as_str(), body, shape))
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// `true` if there is no shape.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Checks that every shape is valid and fixed on a body of a chain with `dof` joints.
    ///
    /// # Errors
    /// [`AloaError::IndexOutOfRange`] for a body beyond `dof`; [`AloaError::Scene`] for a
    /// shape with a non-finite number or a negative size.
    pub fn check(&self, dof: usize) -> Result<(), AloaError> {
        for (link, (&body, shape)) in self.bodies.iter().zip(&self.shapes).enumerate() {
            if body > dof {
                return Err(AloaError::IndexOutOfRange {
                    what: "link body",
                    index: body,
                    len: dof + 1,
                });
            }
            if !shape.is_valid() {
                return Err(crate::distance::SceneError::InvalidLink { link }.into());
            }
        }
        Ok(())
    }
}
