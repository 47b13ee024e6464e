//! The coefficients of eq. 6 and eq. 13 and the distance thresholds, with the paper's
//! defaults (SPEC §1) ([`SchemeSettings`]), and the `cbf` scheme's own ([`CbfSettings`]).

use crate::error::AloaError;
use crate::robot::Robot;

/// The scheme's coefficients, with the paper's defaults.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SchemeSettings {
    /// Velocity feedback gain of eq. 6. Default 1.75.
    pub alpha: f64,
    /// Position feedback gain of eq. 6. Default 1.75.
    pub beta: f64,
    /// Position-limit gain of eq. 13 (1/s²). Default 25.
    pub kp: f64,
    /// Velocity-limit gain of eq. 13 (1/s). Default 25.
    pub kv: f64,
    /// Margin kept from the position limits in eq. 13 (rad or m). Default 0.1.
    pub margin: f64,
    /// Closer than this counts as a collision (m). Default 0.05. The paper's scheme builds
    /// no row from it; a run's [`Summary`](crate::sim::Summary) reports collisions by it.
    pub d_inner: f64,
    /// A pair's inequality row is active below this distance (m). Default 0.12.
    pub d_outer: f64,
}

impl Default for SchemeSettings {
    fn default() -> Self {
        Self {
            alpha: 1.75,
            beta: 1.75,
            kp: 25.0,
            kv: 25.0,
            margin: 0.1,
            d_inner: 0.05,
            d_outer: 0.12,
        }
    }
}

impl SchemeSettings {
    /// Checks every coefficient: finite, non-negative gains, positive eq.-13 gains,
    /// `0 ≤ d_inner < d_outer`, gains within [`MAX_RATE_GAIN`] / [`MAX_POSITION_GAIN`].
    pub fn validate(&self) -> Result<(), AloaError> {
        let bad = |name: &'static str, reason: &str| {
            Err(AloaError::InvalidSetting {
                name,
                reason: reason.to_string(),
            })
        };
        for (name, v) in [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("margin", self.margin),
            ("d_inner", self.d_inner),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, "must be finite and non-negative");
            }
        }
        for (name, v) in [("kp", self.kp), ("kv", self.kv)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, "must be finite and positive");
            }
        }
        if !(self.d_outer.is_finite() && self.d_outer > self.d_inner) {
            return bad("d_outer", "must be finite and greater than d_inner");
        }
        // A gain g with g·dt > 1 (or g·dt² > 1 for the position gains) cannot be realised
        // at the control period, and at 1e308 its product with any error overflows: the
        // limits are those of the shortest sensible period, 1 µs.
        for (name, v, limit) in [
            ("alpha", self.alpha, MAX_RATE_GAIN),
            ("kv", self.kv, MAX_RATE_GAIN),
            ("beta", self.beta, MAX_POSITION_GAIN),
            ("kp", self.kp, MAX_POSITION_GAIN),
        ] {
            if v > limit {
                return Err(AloaError::InvalidSetting {
                    name,
                    reason: format!(
                        "{v:e} is beyond {limit:e}, more than any control period down to 1 µs can follow"
                    ),
                });
            }
        }
        Ok(())
    }

    /// Checks the settings against `robot`: the eq.-13 margin must leave room inside every
    /// joint's range (`q_max − m > q_min + m`), or its bounds cross at every state and no
    /// step can be solved.
    pub fn validate_for(&self, robot: &Robot) -> Result<(), AloaError> {
        let lim = robot.limits();
        for (i, name) in robot.joint_names().enumerate() {
            let range = lim.q_max[i] - lim.q_min[i];
            if 2.0 * self.margin >= range {
                return Err(AloaError::InvalidSetting {
                    name: "margin",
                    reason: format!(
                        "{} leaves no room in joint `{name}`, whose range is {range}: it must be less than half of every joint's range",
                        self.margin
                    ),
                });
            }
        }
        Ok(())
    }
}

/// The largest velocity gains `alpha`, `kv` (1/s): `gain · dt ≤ 1` at dt = 1 µs.
pub const MAX_RATE_GAIN: f64 = 1e6;

/// The largest position gains `beta`, `kp` (1/s²): `gain · dt² ≤ 1` at dt = 1 µs.
pub const MAX_POSITION_GAIN: f64 = 1e12;
/// The `cbf` scheme's coefficients (SPEC §8), with defaults. Its tracking uses eq. 6's
/// `alpha`, `beta`, and it keeps `d ≥ d_inner + barrier_margin`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CbfSettings {
    /// `γ` (1/s): how fast a pair's braking-aware margin `h` may shrink, `ḣ ≥ −γh`
    /// ([`barrier`](super::barrier)). Default 10. `γ·dt ≥ 1` is the bare viability condition
    /// (brake only at the last moment).
    pub barrier_rate: f64,
    /// `κ ∈ (0, 1]`: the share of the acceleration limits that braking plans with — a
    /// pair's braking deceleration `ā = κ Σ|g_i| A_i`, and a joint's stop before its limit at
    /// `κ` of its acceleration limit ([`viable_bounds`](super::viable_bounds)) — leaving the
    /// rest to the other rows and to tracking. Default 0.5.
    pub brake_fraction: f64,
    /// `d_safe − d_inner` (m): how far above the collision threshold the barrier holds.
    /// Default 0.001: room for the model's error (0.3 mm at most on the campaign of the
    /// README), so that the collision threshold itself is never reached.
    pub barrier_margin: f64,
    /// `k_d` (1/s) of the null-space reference `−k_d q̇ − k_p (q − q_home)`: damps
    /// self-motion, which the paper's `Q = I, p = 0` leaves undamped. Default 4.
    pub damping: f64,
    /// `k_p` (1/s²) of that reference: a pull towards the robot's home posture within the
    /// task's null space, so that repeated paths do not drift. Default 4 (critically damped
    /// with `k_d = 4`); 0 for damping alone.
    pub posture: f64,
    /// `d_self` (m): the distance between two links of the robot that counts as a
    /// self-collision; the barrier keeps a self-collision pair at
    /// `d ≥ d_self + barrier_margin`, as it keeps an obstacle pair at
    /// `d ≥ d_inner + barrier_margin`. Default 0.005: the URDF collision shapes of an arm
    /// already wrap its surface, and the links of a wrist pass within millimetres of each
    /// other (the UR5's forearm and wrist-2 hulls are 6.7 mm apart at its home pose), so
    /// `d_inner`'s 5 cm would forbid poses the arm is made for.
    pub d_self: f64,
}

impl Default for CbfSettings {
    fn default() -> Self {
        Self {
            barrier_rate: 10.0,
            brake_fraction: 0.5,
            barrier_margin: 0.001,
            damping: 4.0,
            posture: 4.0,
            d_self: 0.005,
        }
    }
}

impl CbfSettings {
    /// Checks every coefficient: `barrier_rate > 0`, `0 < brake_fraction ≤ 1`, the others
    /// non-negative, all finite.
    pub fn validate(&self) -> Result<(), AloaError> {
        let bad = |name: &'static str, reason: &str| {
            Err(AloaError::InvalidSetting {
                name,
                reason: reason.into(),
            })
        };
        if !(self.barrier_rate.is_finite() && self.barrier_rate > 0.0) {
            return bad("barrier_rate", "must be finite and positive");
        }
        if !(self.brake_fraction > 0.0 && self.brake_fraction <= 1.0) {
            return bad("brake_fraction", "must be in (0, 1]");
        }
        for (name, v) in [
            ("barrier_margin", self.barrier_margin),
            ("damping", self.damping),
            ("posture", self.posture),
            ("d_self", self.d_self),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, "must be finite and non-negative");
            }
        }
        Ok(())
    }
}
