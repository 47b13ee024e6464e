//! A circle about any centre, in any plane through the start point, traced once with the
//! paper's time law `φ(t) = 2π sin²(πt / (2T))` (SPEC §5).
//!
//! The centre is an offset from the start point, like every position of a path, and lies in
//! the circle's plane: the start is on the circle and the radius is the centre's distance.
//! With `u` the unit vector from the centre to the start and `v = n × u`, the tip moves
//! counter-clockwise about the normal `n`:
//!
//! ```text
//! r_d(t) = start + c + R (cos φ u + sin φ v),    R = |c|
//! ```
//!
//! The paper's circle is the case `c = −R x̂`, `n = (0, −sin τ, cos τ)`; its
//! [`PlanarCurve`] is kept for the paper's runs, bit for bit.

use super::{Path, PathPoint, PlanarCurve};
use crate::error::AloaError;
use nalgebra::{Point3, Vector3};

/// A circle through the start point. See the module documentation.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Circle {
    /// The centre, offset from the start point (m).
    center: Vector3<f64>,
    /// Unit normal of the circle's plane (the tip turns counter-clockwise about it).
    normal: Vector3<f64>,
    /// Unit vector from the centre to the start, and `normal × u`.
    u: Vector3<f64>,
    v: Vector3<f64>,
    /// The paper's time law for this duration.
    law: PlanarCurve,
}

impl Circle {
    /// The circle about `center` (an offset from the start point, m) in the plane normal to
    /// `normal`, traced in `duration` seconds.
    ///
    /// # Errors
    /// Non-finite values, a zero normal or centre, a centre off the circle's plane (more
    /// than 1e-9 of the radius: the start would not be on the circle), or a duration that
    /// is not finite and positive or would overflow the velocity or acceleration.
    pub fn new(
        center: Vector3<f64>,
        normal: Vector3<f64>,
        duration: f64,
    ) -> Result<Self, AloaError> {
        let bad = |name: &'static str, reason: String| AloaError::InvalidSetting { name, reason };
        if !(center.iter().chain(normal.iter()).all(|v| v.is_finite())) {
            return Err(AloaError::NotFinite {
                what: "circle centre or normal",
            });
        }
        let radius = center.norm();
        if !(radius.is_finite() && radius > 0.0) {
            return Err(bad(
                "center",
                "the centre must differ from the start point, at a finite distance".into(),
            ));
        }
        let n_len = normal.norm();
        if !(n_len.is_finite() && n_len > 0.0) {
            return Err(bad(
                "normal",
                "must be non-zero and of finite length".into(),
            ));
        }
        let normal = normal / n_len;
        let off_plane = center.dot(&normal);
        if off_plane.abs() > 1e-9 * radius {
            return Err(bad(
                "center",
                format!(
                    "the centre is {off_plane:e} m off the plane through the start normal to \
                     {normal:?}: the start point must lie on the circle"
                ),
            ));
        }
        let law = PlanarCurve {
            shape: super::CurveShape::Circle { radius },
            tilt: 0.0,
            duration,
        };
        law.validate()?;
        let u = -center / radius;
        Ok(Self {
            center,
            normal,
            u,
            v: normal.cross(&u),
            law,
        })
    }

    /// The radius (m).
    pub fn radius(&self) -> f64 {
        self.center.norm()
    }
    /// The centre, offset from the start point (m).
    pub fn center(&self) -> Vector3<f64> {
        self.center
    }
    /// The unit normal.
    pub fn normal(&self) -> Vector3<f64> {
        self.normal
    }
}

impl Path for Circle {
    fn evaluate(&self, t: f64, start: &Point3<f64>) -> PathPoint {
        let (phi, dphi, ddphi) = self.law.phase(t);
        let radius = self.radius();
        let (s, c) = phi.sin_cos();
        // p(φ) = R (cos φ u + sin φ v); chain rule through φ(t).
        let p = (self.u * c + self.v * s) * radius;
        let dp = (self.v * c - self.u * s) * radius;
        PathPoint {
            r: start.coords + self.center + p,
            dr: dp * dphi,
            ddr: dp * ddphi - p * (dphi * dphi),
        }
    }
    fn duration(&self) -> f64 {
        self.law.duration
    }
}
