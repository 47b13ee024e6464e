//! Which shapes stand for the links in the distance computation.
//!
//! By default the paper's model: one segment per link between consecutive chain points,
//! radius 0 ([`LinkGeometry::segments`]). A radius per link turns them into capsules; a URDF's
//! cylinder, capsule and sphere collision elements can be used instead
//! ([`LinkGeometry::from_collision`]).

use super::Robot;
use crate::error::AloaError;
use nalgebra::Vector3;

/// One link shape: a segment with a radius, fixed on a body.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkShape {
    /// A readable name (`"link 1"`, or the URDF link's name).
    pub name: String,
    /// The body it moves with: only joints `1..=body` move it.
    pub body: usize,
    /// Segment end points in the body frame.
    pub a: Vector3<f64>,
    pub b: Vector3<f64>,
    /// Radius around the segment (m).
    pub radius: f64,
}

/// The list of link shapes a controller checks against the obstacles.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkGeometry {
    shapes: Vec<LinkShape>,
}

impl LinkGeometry {
    /// The paper's model: the segments between chain points, radius 0.
    pub fn segments(robot: &Robot) -> Self {
        let shapes = robot
            .links()
            .iter()
            .enumerate()
            .map(|(i, l)| LinkShape {
                name: format!("link {}", i + 1),
                body: l.body,
                a: l.a,
                b: l.b,
                radius: 0.0,
            })
            .collect();
        Self { shapes }
    }

    /// The URDF's cylinder, capsule and sphere collision elements of the chain links.
    ///
    /// # Errors
    /// [`AloaError::InvalidSetting`] if the URDF declares none.
    pub fn from_collision(robot: &Robot) -> Result<Self, AloaError> {
        if robot.collision_primitives().is_empty() {
            return Err(AloaError::InvalidSetting {
                name: "link_geometry",
                reason: "the URDF declares no cylinder, capsule or sphere collision element on the chain".into(),
            });
        }
        let shapes = robot
            .collision_primitives()
            .iter()
            .map(|c| LinkShape {
                name: c.link.clone(),
                body: c.body,
                a: c.a,
                b: c.b,
                radius: c.radius,
            })
            .collect();
        Ok(Self { shapes })
    }

    /// The same shapes with one radius each.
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
            s.radius = r;
        }
        Ok(self)
    }

    /// The shapes, in the order pairs refer to them.
    pub fn shapes(&self) -> &[LinkShape] {
        &self.shapes
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// `true` if there is no shape.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }
}
