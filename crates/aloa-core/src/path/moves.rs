//! Straight moves through waypoints, each with its own duration, at rest at every waypoint:
//! a robot program's sequence of linear moves.
//!
//! Move `i` goes from waypoint `i − 1` (the start point for the first) to waypoint `i` in
//! `durations[i]` seconds on the quintic time law ([`quintic`](super::quintic::quintic())),
//! so the tip arrives at each waypoint at its time, at rest, with zero acceleration: the
//! moves join C² in time. A waypoint equal to the previous one holds still for its move's
//! duration; [`MoveSequence::line`] and [`MoveSequence::hold`] are the one-move cases.
//! For a path that flows through its waypoints without stopping, see
//! [`WaypointPath`](super::WaypointPath).

use super::quintic::{quintic, quintic_peaks};
use super::{Path, PathPoint};
use crate::error::AloaError;
use nalgebra::{Point3, Vector3};

/// Straight moves through waypoints. See the module documentation.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MoveSequence {
    /// The start (the origin) and the waypoints, offsets from the start point (m).
    points: Vec<Vector3<f64>>,
    /// Cumulative times: `times[i]` is when the tip reaches `points[i]` (`times[0] = 0`).
    times: Vec<f64>,
}

impl MoveSequence {
    /// Moves through `waypoints` (offsets from the start, m), move `i` taking
    /// `durations[i]` seconds.
    ///
    /// # Errors
    /// No waypoint, as many durations as waypoints missing, non-finite waypoints, durations
    /// that are not finite and positive, a total time that is not finite, or a move so
    /// fast for its duration that its velocity or acceleration would overflow.
    pub fn new(waypoints: &[Vector3<f64>], durations: &[f64]) -> Result<Self, AloaError> {
        let bad = |name: &'static str, reason: String| AloaError::InvalidSetting { name, reason };
        if waypoints.is_empty() {
            return Err(bad("waypoints", "need at least one waypoint".into()));
        }
        if durations.len() != waypoints.len() {
            return Err(bad(
                "durations",
                format!(
                    "need one duration per waypoint: {} durations for {} waypoints",
                    durations.len(),
                    waypoints.len()
                ),
            ));
        }
        if waypoints.iter().any(|w| !w.iter().all(|v| v.is_finite())) {
            return Err(AloaError::NotFinite { what: "waypoints" });
        }
        let mut points = Vec::with_capacity(waypoints.len() + 1);
        points.push(Vector3::zeros());
        points.extend_from_slice(waypoints);
        let mut times = Vec::with_capacity(points.len());
        times.push(0.0);
        for (i, &d) in durations.iter().enumerate() {
            if !(d.is_finite() && d > 0.0) {
                return Err(bad(
                    "durations",
                    format!("duration {i} is {d}: must be finite and positive"),
                ));
            }
            // |dr| ≤ L·max σ̇ and |ddr| ≤ L·max σ̈: finite bounds mean no evaluation overflows.
            let length = (points[i + 1] - points[i]).norm();
            let (v, a) = quintic_peaks(d);
            if !(length * v <= f64::MAX / 16.0 && length * a <= f64::MAX / 16.0) {
                return Err(bad(
                    "durations",
                    format!(
                        "move {i} ({length:e} m in {d:e} s) would overflow its velocity or acceleration"
                    ),
                ));
            }
            let end = times[i] + d;
            if !end.is_finite() {
                return Err(bad("durations", "the total time must be finite".into()));
            }
            times.push(end);
        }
        Ok(Self { points, times })
    }

    /// One straight move to `to` (an offset from the start, m) in `duration` seconds.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn line(to: Vector3<f64>, duration: f64) -> Result<Self, AloaError> {
        Self::new(&[to], &[duration])
    }

    /// Holding still at the start point for `duration` seconds.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn hold(duration: f64) -> Result<Self, AloaError> {
        Self::new(&[Vector3::zeros()], &[duration])
    }

    /// The waypoints, offsets from the start point (without the start).
    pub fn waypoints(&self) -> &[Vector3<f64>] {
        &self.points[1..]
    }

    /// When the tip reaches each waypoint (s).
    pub fn arrival_times(&self) -> &[f64] {
        &self.times[1..]
    }
}

impl Path for MoveSequence {
    fn evaluate(&self, t: f64, start: &Point3<f64>) -> PathPoint {
        // Move i (from points[i − 1] to points[i]) is the first whose arrival is at or after t.
        let i = self
            .times
            .partition_point(|&k| k < t)
            .clamp(1, self.times.len() - 1);
        let (from, to) = (self.points[i - 1], self.points[i]);
        let (s, ds, dds) = quintic(t - self.times[i - 1], self.times[i] - self.times[i - 1]);
        let delta = to - from;
        PathPoint {
            r: start.coords + from + delta * s,
            dr: delta * ds,
            ddr: delta * dds,
        }
    }
    fn duration(&self) -> f64 {
        self.times[self.times.len() - 1]
    }
}
