//! The orientation a path asks of the tip frame: held, constant, or slerped between keyed
//! orientations, with exact angular velocity and acceleration.
//!
//! Orientations are absolute (world frame), unlike a path's positions, which are offsets
//! from the start point: a pose task asks for "the tool pointing down", not for a rotation
//! relative to wherever the tip happened to start. The start orientation is the first key
//! of every slerp, so a path begins where the tip is, as its position does.
//!
//! Between two keys `R₀` (at `t₀`) and `R₁` (at `t₁`) the orientation turns about one fixed
//! world axis by the shortest angle, on the quintic time law
//! ([`quintic`](super::quintic::quintic())):
//!
//! ```text
//! R(t) = Exp(σ(t) w) R₀,   w = log(R₁ R₀ᵀ),   ω(t) = σ̇(t) w,   ω̇(t) = σ̈(t) w
//! ```
//!
//! (the world-frame angular velocity of `Exp(σ w)` about a fixed axis is `σ̇ w`), so `ω`
//! and `ω̇` are zero at every key and the reference is C² in time.

use super::quintic::quintic;
use super::{Path, PathPoint};
use crate::error::AloaError;
use crate::so3::{exp, log};
use nalgebra::{Point3, UnitQuaternion, Vector3};

/// The orientation reference at one instant: the rotation (world frame) and its angular
/// velocity and acceleration (world vectors).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct OrientationPoint {
    pub rotation: UnitQuaternion<f64>,
    pub omega: Vector3<f64>,
    pub domega: Vector3<f64>,
}

impl OrientationPoint {
    /// `rotation`, not turning.
    pub fn at_rest(rotation: UnitQuaternion<f64>) -> Self {
        Self {
            rotation,
            omega: Vector3::zeros(),
            domega: Vector3::zeros(),
        }
    }
}

/// What orientation a path asks for over time.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum OrientationProfile {
    /// The start orientation, held (every path's default).
    #[default]
    Hold,
    /// One orientation throughout, from `t = 0` (a start at another orientation is an
    /// offset the pose task's feedback removes).
    Constant(UnitQuaternion<f64>),
    /// From the start orientation at `t = 0` through `rotations[i]` at `times[i]`, slerped
    /// between consecutive keys; the last is held afterwards. A first key at `t = 0`
    /// replaces the start orientation.
    Keys {
        times: Vec<f64>,
        rotations: Vec<UnitQuaternion<f64>>,
    },
}

impl OrientationProfile {
    /// Keyed orientations: `rotations[i]` reached at `times[i]`.
    ///
    /// # Errors
    /// No key, lengths that differ, times that are not finite, increasing and (but for a
    /// first key at 0) positive, or a rotation that is not finite.
    pub fn keys(times: &[f64], rotations: &[UnitQuaternion<f64>]) -> Result<Self, AloaError> {
        if times.is_empty() || times.len() != rotations.len() {
            return Err(AloaError::InvalidSetting {
                name: "orientations",
                reason: format!(
                    "need one orientation per key time: {} orientations for {} times",
                    rotations.len(),
                    times.len()
                ),
            });
        }
        let mut last = 0.0;
        for (i, &t) in times.iter().enumerate() {
            if !(t.is_finite() && (t > last || (i == 0 && t == 0.0))) {
                return Err(AloaError::InvalidSetting {
                    name: "orientations",
                    reason: format!(
                        "key times must be finite, positive and increasing: {t} after {last}"
                    ),
                });
            }
            last = t;
        }
        check_rotations(rotations)?;
        Ok(Self::Keys {
            times: times.to_vec(),
            rotations: rotations.to_vec(),
        })
    }

    /// A constant orientation.
    ///
    /// # Errors
    /// A rotation that is not finite.
    pub fn constant(rotation: UnitQuaternion<f64>) -> Result<Self, AloaError> {
        check_rotations(&[rotation])?;
        Ok(Self::Constant(rotation))
    }

    /// The time of the last key (0 for a held or constant orientation).
    pub fn duration(&self) -> f64 {
        match self {
            Self::Keys { times, .. } => times.last().copied().unwrap_or(0.0),
            _ => 0.0,
        }
    }

    /// The orientation at time `t` for a tip that starts at orientation `start`.
    ///
    /// # Performance
    /// A binary search over the keys and one log and exp; no allocation.
    pub fn evaluate(&self, t: f64, start: &UnitQuaternion<f64>) -> OrientationPoint {
        match self {
            Self::Hold => OrientationPoint::at_rest(*start),
            Self::Constant(r) => OrientationPoint::at_rest(*r),
            Self::Keys { times, rotations } => {
                // Segment i runs from key i − 1 (the start for i = 0) to key i.
                let i = times.partition_point(|&k| k < t);
                let Some(&to) = rotations.get(i) else {
                    return OrientationPoint::at_rest(rotations[rotations.len() - 1]);
                };
                let (t0, from) = match i {
                    0 if times[0] == 0.0 => return OrientationPoint::at_rest(rotations[0]),
                    0 => (0.0, *start),
                    _ => (times[i - 1], rotations[i - 1]),
                };
                let (s, ds, dds) = quintic(t - t0, times[i] - t0);
                let w = log(&(to * from.inverse()));
                OrientationPoint {
                    rotation: exp(&(w * s)) * from,
                    omega: w * ds,
                    domega: w * dds,
                }
            }
        }
    }
}

/// Rotations must be finite (a unit quaternion built from NaN is NaN).
fn check_rotations(rotations: &[UnitQuaternion<f64>]) -> Result<(), AloaError> {
    if rotations
        .iter()
        .all(|r| r.coords.iter().all(|v| v.is_finite()))
    {
        Ok(())
    } else {
        Err(AloaError::NotFinite {
            what: "orientations",
        })
    }
}

/// A path with an orientation: positions from `path`, orientation from `orientation`.
/// Its duration is the longer of the two.
#[derive(Clone, Debug, PartialEq)]
pub struct Oriented<P> {
    pub path: P,
    pub orientation: OrientationProfile,
}

impl<P: Path> Path for Oriented<P> {
    fn evaluate(&self, t: f64, start: &Point3<f64>) -> PathPoint {
        self.path.evaluate(t, start)
    }
    fn duration(&self) -> f64 {
        self.path.duration().max(self.orientation.duration())
    }
    fn orientation(&self, t: f64, start: &UnitQuaternion<f64>) -> OrientationPoint {
        self.orientation.evaluate(t, start)
    }
}
