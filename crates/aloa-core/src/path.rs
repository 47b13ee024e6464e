//! Desired tip paths with exact first and second derivatives (SPEC §5), and their
//! orientation.
//!
//! A [`Path`] gives the tip reference `r_d(t)`, `dr_d(t)`, `ddr_d(t)` relative to a start
//! point (the tip's initial position), and an orientation `R_d(t)` with its angular
//! velocity and acceleration (world frame) for a pose task. Provided:
//!
//! - [`PlanarCurve`]: the paper's circle, tricuspid (deltoid) and Rhodonea (rose), traced
//!   once with the time law `phi(t) = 2π sin²(πt / (2T))` in a plane tilted by `tau` about x;
//! - [`Circle`]: a circle about any centre, in any plane through the start
//!   ([`circle`]);
//! - [`WaypointPath`]: a C² cubic spline through user waypoints (chord-length parameter),
//!   traversed with a quintic time law so velocity and acceleration start and end at zero;
//! - [`MoveSequence`]: straight moves through waypoints, one duration
//!   each, at rest at every waypoint; a line and holding still are its one-move cases
//!   ([`moves`]);
//! - [`Oriented`]: any of these with an orientation, constant or
//!   slerped between keyed orientations ([`orientation`]); without one a path holds the
//!   start orientation.
//!
//! Any type implementing [`Path`] can drive a simulation.

pub mod circle;
pub mod moves;
pub mod orientation;
pub mod quintic;

pub use circle::Circle;
pub use moves::MoveSequence;
pub use orientation::{OrientationPoint, OrientationProfile, Oriented};

use crate::error::AloaError;
use crate::memory::{try_filled, try_with_capacity, OutOfMemory};
use nalgebra::{Point3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// The reference at one instant: position, velocity, acceleration.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PathPoint {
    pub r: Vector3<f64>,
    pub dr: Vector3<f64>,
    pub ddr: Vector3<f64>,
}

/// A desired tip path.
pub trait Path: Send + Sync {
    /// The reference at time `t` for a path that starts at `start`. Derivatives are exact.
    fn evaluate(&self, t: f64, start: &Point3<f64>) -> PathPoint;
    /// The time the path takes (s); it holds its final point afterwards.
    fn duration(&self) -> f64;
    /// The orientation reference at time `t` for a path that starts at orientation `start`
    /// (world frame). Derivatives are exact. By default a path holds `start`.
    fn orientation(&self, t: f64, start: &UnitQuaternion<f64>) -> OrientationPoint {
        let _ = t;
        OrientationPoint::at_rest(*start)
    }
}

/// The curves of SPEC §5.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum CurveShape {
    /// `u = R cos φ − R`, `v = R sin φ`.
    Circle { radius: f64 },
    /// `u = a (2 cos φ + cos 2φ − 3)`, `v = a (2 sin φ − sin 2φ)`.
    Tricuspid { a: f64 },
    /// `u = a cos(kφ) cos φ − a`, `v = a cos(kφ) sin φ`.
    Rhodonea { a: f64, k: f64 },
}

/// A closed planar curve traced once (SPEC §5).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PlanarCurve {
    pub shape: CurveShape,
    /// Tilt of the curve's plane about the x axis (rad). Paper: π/6.
    pub tilt: f64,
    /// Time to trace the curve (s). Paper: 10.
    pub duration: f64,
}

impl PlanarCurve {
    /// The paper's circle: `R = 0.2` m, tilt π/6, 10 s.
    pub fn circle() -> Self {
        Self::new(CurveShape::Circle { radius: 0.2 })
    }
    /// The tricuspid of SPEC §5: `a = 0.05` m.
    pub fn tricuspid() -> Self {
        Self::new(CurveShape::Tricuspid { a: 0.05 })
    }
    /// The Rhodonea of SPEC §5: `a = 0.06` m, `k = 2`.
    pub fn rhodonea() -> Self {
        Self::new(CurveShape::Rhodonea { a: 0.06, k: 2.0 })
    }
    /// A curve with the paper's tilt (π/6) and duration (10 s).
    pub fn new(shape: CurveShape) -> Self {
        Self {
            shape,
            tilt: PI / 6.0,
            duration: 10.0,
        }
    }
    /// Checks sizes, tilt and duration are finite, sizes and duration positive, and that no
    /// evaluation of the path can overflow (a Rhodonea with `k = 1e300`, a duration of
    /// 1e-300 s).
    pub fn validate(&self) -> Result<(), AloaError> {
        let bad = |name: &'static str, reason: &str| {
            Err(AloaError::InvalidSetting {
                name,
                reason: reason.into(),
            })
        };
        let size = match self.shape {
            CurveShape::Circle { radius } => radius,
            CurveShape::Tricuspid { a } => a,
            CurveShape::Rhodonea { a, k } => {
                if !k.is_finite() {
                    return bad("k", "must be finite");
                }
                a
            }
        };
        if !(size.is_finite() && size > 0.0) {
            return bad("size", "must be finite and positive");
        }
        if !self.tilt.is_finite() {
            return bad("tilt", "must be finite");
        }
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return bad("duration", "must be finite and positive");
        }
        // Bounds on |r − start|, |dr|, |ddr| over the whole path: if they are finite (with
        // room for the sums in `evaluate`), no evaluation can overflow to inf or NaN.
        let fits = |shape, duration| {
            Self::bounds(shape, duration)
                .iter()
                .all(|b| *b <= f64::MAX / 16.0)
        };
        if !fits(self.shape, self.duration) {
            // Name the parameter to change: the duration if the paper's 10 s would do, else
            // k for a Rhodonea whose k = 0 would, else the size.
            let name = match self.shape {
                _ if fits(self.shape, 10.0) => "duration",
                CurveShape::Rhodonea { a, .. }
                    if fits(CurveShape::Rhodonea { a, k: 0.0 }, self.duration) =>
                {
                    "k"
                }
                _ => "size",
            };
            let [b0, b1, b2] = Self::bounds(self.shape, self.duration);
            return Err(AloaError::InvalidSetting {
                name,
                reason: format!(
                    "the path's position, velocity or acceleration would overflow \
                     (bounds {b0:e} m, {b1:e} m/s, {b2:e} m/s²)"
                ),
            });
        }
        Ok(())
    }

    /// Upper bounds on `|r − start|`, `|dr|`, `|ddr|` over the whole path, for `shape`
    /// traced in `duration` (`φ' ≤ π²/T`, `|φ''| ≤ π³/T²`).
    fn bounds(shape: CurveShape, duration: f64) -> [f64; 3] {
        let [b0, b1, b2] = Self::shape_bounds(shape);
        let (dphi, ddphi) = (PI * PI / duration, PI.powi(3) / (duration * duration));
        [b0, b1 * dphi, b2 * dphi * dphi + b1 * ddphi]
    }

    /// Upper bounds on `|(u, v)|` and its first and second derivatives in φ, over all φ.
    fn shape_bounds(shape: CurveShape) -> [f64; 3] {
        match shape {
            CurveShape::Circle { radius: r } => [2.0 * r, r, r],
            CurveShape::Tricuspid { a } => [6.0 * a, 4.0 * a, 6.0 * a],
            CurveShape::Rhodonea { a, k } => {
                let k1 = k.abs() + 1.0;
                [2.0 * a, a * k1, a * k1 * k1]
            }
        }
    }

    /// `(φ, φ', φ'')` of `φ(t) = 2π sin²(πt/(2T))`; held at 2π after `T`.
    pub(crate) fn phase(&self, t: f64) -> (f64, f64, f64) {
        let tt = self.duration;
        if t > tt {
            return (2.0 * PI, 0.0, 0.0);
        }
        let t = t.max(0.0);
        let s = (PI * t / (2.0 * tt)).sin();
        (
            2.0 * PI * s * s,
            PI * PI / tt * (PI * t / tt).sin(),
            PI.powi(3) / (tt * tt) * (PI * t / tt).cos(),
        )
    }

    /// In-plane `(u, v)` and their first and second derivatives with respect to φ.
    fn curve(&self, phi: f64) -> [[f64; 2]; 3] {
        let (c, s) = (phi.cos(), phi.sin());
        match self.shape {
            CurveShape::Circle { radius: r } => {
                [[r * c - r, r * s], [-r * s, r * c], [-r * c, -r * s]]
            }
            CurveShape::Tricuspid { a } => {
                let (c2, s2) = ((2.0 * phi).cos(), (2.0 * phi).sin());
                [
                    [a * (2.0 * c + c2 - 3.0), a * (2.0 * s - s2)],
                    [a * (-2.0 * s - 2.0 * s2), a * (2.0 * c - 2.0 * c2)],
                    [a * (-2.0 * c - 4.0 * c2), a * (-2.0 * s + 4.0 * s2)],
                ]
            }
            CurveShape::Rhodonea { a, k } => {
                let (ck, sk) = ((k * phi).cos(), (k * phi).sin());
                // ρ(φ) = a cos kφ; u = ρ cos φ − a, v = ρ sin φ.
                let (rho, drho, ddrho) = (a * ck, -a * k * sk, -a * k * k * ck);
                [
                    [rho * c - a, rho * s],
                    [drho * c - rho * s, drho * s + rho * c],
                    [
                        ddrho * c - 2.0 * drho * s - rho * c,
                        ddrho * s + 2.0 * drho * c - rho * s,
                    ],
                ]
            }
        }
    }
}

impl Path for PlanarCurve {
    fn evaluate(&self, t: f64, start: &Point3<f64>) -> PathPoint {
        let (phi, dphi, ddphi) = self.phase(t);
        let [p, d1, d2] = self.curve(phi);
        let (ct, st) = (self.tilt.cos(), self.tilt.sin());
        let lift = |uv: [f64; 2]| Vector3::new(uv[0], uv[1] * ct, uv[1] * st);
        // Chain rule: d/dt = φ' d/dφ, d²/dt² = φ'² d²/dφ² + φ'' d/dφ.
        let du = [d1[0] * dphi, d1[1] * dphi];
        let ddu = [
            d2[0] * dphi * dphi + d1[0] * ddphi,
            d2[1] * dphi * dphi + d1[1] * ddphi,
        ];
        PathPoint {
            r: start.coords + lift(p),
            dr: lift(du),
            ddr: lift(ddu),
        }
    }
    fn duration(&self) -> f64 {
        self.duration
    }
}

/// A smooth path through waypoints: a natural cubic spline (C²) in the chord-length
/// parameter `s`, traversed by the quintic time law `s(t) = L (10τ³ − 15τ⁴ + 6τ⁵)`,
/// `τ = t/T`, so the tip starts and stops at rest with zero acceleration.
///
/// The waypoints are offsets from the start point; a first waypoint other than the origin
/// is preceded by the origin so the path begins where the tip is.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Debug, PartialEq)]
pub struct WaypointPath {
    /// Knots: cumulative chord length at each waypoint.
    knots: Vec<f64>,
    /// Waypoint offsets.
    points: Vec<Vector3<f64>>,
    /// Spline second derivatives at the knots.
    second: Vec<Vector3<f64>>,
    duration: f64,
}

impl WaypointPath {
    /// A path through `waypoints` (offsets from the start, m) taking `duration` seconds.
    ///
    /// # Errors
    /// Fewer than one waypoint besides the origin, non-finite values, a non-positive
    /// duration, two consecutive waypoints that coincide, a path so long (beyond ~1e154 m)
    /// that its spline would overflow, or one so fast for its duration that its velocity or
    /// acceleration would; [`AloaError::OutOfMemory`] if its buffers cannot be allocated.
    pub fn new(waypoints: &[Vector3<f64>], duration: f64) -> Result<Self, AloaError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(AloaError::InvalidSetting {
                name: "duration",
                reason: "must be finite and positive".into(),
            });
        }
        if waypoints.iter().any(|w| !w.iter().all(|v| v.is_finite())) {
            return Err(AloaError::NotFinite { what: "waypoints" });
        }
        let mut points = try_with_capacity(waypoints.len().saturating_add(1), "waypoints")?;
        if waypoints.first().is_none_or(|w| w.norm() > 0.0) {
            points.push(Vector3::zeros());
        }
        points.extend_from_slice(waypoints);
        if points.len() < 2 {
            return Err(AloaError::InvalidSetting {
                name: "waypoints",
                reason: "need at least one waypoint away from the start".into(),
            });
        }
        let mut knots = try_with_capacity(points.len(), "waypoints")?;
        knots.push(0.0);
        for w in points.windows(2) {
            let h = (w[1] - w[0]).norm();
            if h < 1e-9 {
                return Err(AloaError::InvalidSetting {
                    name: "waypoints",
                    reason: "consecutive waypoints coincide".into(),
                });
            }
            knots.push(knots.last().unwrap() + h);
        }
        // The spline squares its knot spacings: beyond ~1e154 m they overflow and the path
        // would evaluate to NaN.
        let length = *knots.last().unwrap();
        if !(length * length).is_finite() {
            return Err(AloaError::InvalidSetting {
                name: "waypoints",
                reason: format!("the path is {length:e} m long; its square must be finite"),
            });
        }
        let second = natural_spline_second_derivatives(&knots, &points)?;
        let path = Self {
            knots,
            points,
            second,
            duration,
        };
        // |dr| ≤ B_v·max|ṡ| and |ddr| ≤ B_a·max|ṡ|² + B_v·max|s̈| over the whole path, with
        // the spline's bounds B_v (slope) and B_a (curvature term) and the quintic time law's
        // max|ṡ| = 15L/(8T), max|s̈| = 10L/(√3 T²): finite bounds mean no evaluation
        // overflows.
        let (b_v, b_a) = path.spline_bounds();
        let (ds, dds) = (
            1.875 * length / duration,
            5.773_502_691_896_258 * length / (duration * duration),
        );
        let bounds = [b_v * ds, b_a * ds * ds + b_v * dds];
        if !bounds.iter().all(|b| *b <= f64::MAX / 16.0) {
            return Err(AloaError::InvalidSetting {
                name: "duration",
                reason: format!(
                    "the path's velocity or acceleration would overflow (bounds {:e} m/s, {:e} m/s²); use a longer duration or closer waypoints",
                    bounds[0], bounds[1]
                ),
            });
        }
        Ok(path)
    }

    /// Upper bounds on the spline's slope `|dp/ds|` and second derivative `|d²p/ds²|`.
    fn spline_bounds(&self) -> (f64, f64) {
        let curvature = self.second.iter().map(|m| m.norm()).fold(0.0, f64::max);
        let slope = self
            .knots
            .windows(2)
            .zip(self.points.windows(2))
            .map(|(k, p)| {
                let h = k[1] - k[0];
                (p[1] - p[0]).norm() / h + curvature * h * 2.0 / 3.0
            })
            .fold(0.0, f64::max);
        (slope, curvature)
    }

    /// Total chord length (m).
    pub fn length(&self) -> f64 {
        *self.knots.last().unwrap()
    }

    /// When the tip passes each point of the spline (s): the times at which the time law
    /// reaches each knot. The first is the start point's, 0; the waypoints follow (the
    /// first waypoint is that start point when it is the origin).
    pub fn knot_times(&self) -> Vec<f64> {
        let l = self.length();
        self.knots
            .iter()
            .map(|&k| self.duration * quintic::quintic_inverse(k / l))
            .collect()
    }

    /// Spline position and its first two derivatives in `s`.
    fn spline(&self, s: f64) -> [Vector3<f64>; 3] {
        let s = s.clamp(0.0, self.length());
        let i = match self.knots.partition_point(|&k| k <= s) {
            0 => 0,
            k => (k - 1).min(self.knots.len() - 2),
        };
        let h = self.knots[i + 1] - self.knots[i];
        let (a, b) = ((self.knots[i + 1] - s) / h, (s - self.knots[i]) / h);
        let (p0, p1, m0, m1) = (
            self.points[i],
            self.points[i + 1],
            self.second[i],
            self.second[i + 1],
        );
        let pos = p0 * a + p1 * b + (m0 * (a * a * a - a) + m1 * (b * b * b - b)) * (h * h / 6.0);
        let vel = (p1 - p0) / h + (m1 * (3.0 * b * b - 1.0) - m0 * (3.0 * a * a - 1.0)) * (h / 6.0);
        let acc = m0 * a + m1 * b;
        [pos, vel, acc]
    }
}

/// Second derivatives of the natural cubic spline through `points` at `knots`
/// (tridiagonal solve, Thomas algorithm; ends have zero second derivative).
fn natural_spline_second_derivatives(
    knots: &[f64],
    points: &[Vector3<f64>],
) -> Result<Vec<Vector3<f64>>, OutOfMemory> {
    const WHAT: &str = "waypoint spline";
    let n = knots.len();
    let mut m = try_filled(n, Vector3::zeros(), WHAT)?;
    if n < 3 {
        return Ok(m);
    }
    let mut diag = try_filled(n, 0.0, WHAT)?;
    let mut rhs = try_filled(n, Vector3::zeros(), WHAT)?;
    let mut upper = try_filled(n, 0.0, WHAT)?;
    for i in 1..n - 1 {
        let (h0, h1) = (knots[i] - knots[i - 1], knots[i + 1] - knots[i]);
        diag[i] = (h0 + h1) / 3.0;
        upper[i] = h1 / 6.0;
        rhs[i] = (points[i + 1] - points[i]) / h1 - (points[i] - points[i - 1]) / h0;
        if i > 1 {
            let lower = h0 / 6.0;
            let w = lower / diag[i - 1];
            diag[i] -= w * upper[i - 1];
            let prev = rhs[i - 1];
            rhs[i] -= prev * w;
        }
    }
    for i in (1..n - 1).rev() {
        let next = if i + 1 < n - 1 {
            m[i + 1] * upper[i]
        } else {
            Vector3::zeros()
        };
        m[i] = (rhs[i] - next) / diag[i];
    }
    Ok(m)
}

impl Path for WaypointPath {
    fn evaluate(&self, t: f64, start: &Point3<f64>) -> PathPoint {
        let tt = self.duration;
        let tau = (t / tt).clamp(0.0, 1.0);
        let l = self.length();
        let (s, ds, dds) = if t >= tt || t <= 0.0 {
            (l * tau, 0.0, 0.0)
        } else {
            let (t2, t3) = (tau * tau, tau * tau * tau);
            (
                l * (10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2),
                l / tt * (30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2),
                l / (tt * tt) * (60.0 * tau - 180.0 * t2 + 120.0 * t3),
            )
        };
        let [p, v, a] = self.spline(s);
        PathPoint {
            r: start.coords + p,
            dr: v * ds,
            ddr: a * ds * ds + v * dds,
        }
    }
    fn duration(&self) -> f64 {
        self.duration
    }
}
