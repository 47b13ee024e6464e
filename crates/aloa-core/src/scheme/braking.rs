//! One-step viability of a sampled double integrator: the primitive under the `cbf` scheme's
//! viable joint bounds ([`viable_bounds`](super::viable_bounds)) and its barrier rows
//! ([`barrier`](super::barrier)).
//!
//! A coordinate `x` (a joint angle, or a pair's distance) with velocity `v` is driven by an
//! acceleration `a` held for one control period `dt`, as SPEC §6 integrates:
//!
//! ```text
//! x' = x + v dt + ½ a dt²,    v' = v + a dt.
//! ```
//!
//! To stop a motion towards a ceiling the controller can decelerate at most `A > 0`. Braking
//! at `A` step by step, and in the last step by exactly what is left, stops after the
//! **discrete braking distance** ([`braking_distance`])
//!
//! ```text
//! D(v) = v²/(2A) + (A dt²/2)·f(1 − f),    f = frac(v / (A dt)),    v ≥ 0,
//! ```
//!
//! which exceeds the continuous `v²/(2A)` by at most `A dt²/8`, and which satisfies
//! `D(v) = (v dt − ½A dt²) + D(v − A dt)` for `v ≥ A dt` and `D(v) = v dt/2` below: one
//! braking step moves the stopping point nowhere. So the set
//! `{x + D(max(v, 0)) ≤ ceiling}` is invariant: from each of its states, braking keeps the
//! next one in it. [`max_accel_to_stop_below`] returns the largest `a` that keeps the next
//! state in the set (the condition `x' + D(max(v', 0)) ≤ ceiling` is monotone in `a`, so the
//! admissible accelerations are a half-line), and [`min_accel_to_stop_above`] the mirror
//! image for a floor. Both are closed forms: one square root, no iteration.
//!
//! Within the step `x(t)` is a parabola; the set also bounds it, not only the samples: a
//! vertex inside the step needs `|a| > v/dt`, possible under `|a| ≤ A` only for `v < A dt`,
//! and then the vertex `x + v²/(2|a|) ≤ x + v dt/2 = x + D(v)` stays below the ceiling.

/// The discrete braking distance `D(v)` (module documentation) of a motion at speed
/// `speed ≥ 0` towards a limit, braking at `decel > 0` with period `dt > 0`.
///
/// Negative speeds (moving away) give 0; an infinite speed gives infinity.
///
/// # Example
/// ```
/// use aloa_core::scheme::braking::braking_distance;
/// // Three whole braking steps of 0.1 s at 1 m/s²: 0.025 + 0.015 + 0.005 m.
/// assert!((braking_distance(0.3, 1.0, 0.1) - 0.045).abs() < 1e-12);
/// // Between whole steps it lies above v²/(2A) by at most A dt²/8.
/// let (v, a, dt) = (0.25, 1.0, 0.1);
/// let excess = braking_distance(v, a, dt) - v * v / (2.0 * a);
/// assert!(excess > 0.0 && excess <= a * dt * dt / 8.0 + 1e-15);
/// ```
pub fn braking_distance(speed: f64, decel: f64, dt: f64) -> f64 {
    if speed <= 0.0 {
        return 0.0;
    }
    let u = speed / (decel * dt);
    if !u.is_finite() {
        return f64::INFINITY;
    }
    let m = fast_floor(u);
    let f = u - m;
    // (A dt²/2)(m² + 2mf + f) = v²/(2A) + (A dt²/2) f (1 − f)
    0.5 * decel * dt * dt * (m * m + 2.0 * m * f + f)
}

/// `⌊u⌋`, bit for bit as [`f64::floor`], without the library call that `floor` compiles to
/// on a baseline x86-64 target (no SSE4.1) in the common case: the hot path calls it per
/// joint and per pair every step, always with `u ≥ 0`. From 0 to 2⁵² the truncating
/// conversion is the floor; anything else (negative, `−0`, larger, `∞`, NaN) takes `floor`.
#[inline]
fn fast_floor(u: f64) -> f64 {
    if u.is_sign_positive() && u < 4_503_599_627_370_496.0 {
        (u as u64) as f64
    } else {
        u.floor()
    }
}

/// The largest acceleration `a` (held for `dt`) after which the state `(x', v')` can still
/// stop at or below `ceiling` by braking at `decel`: `x' + D(max(v', 0)) ≤ ceiling`.
///
/// Every smaller `a` qualifies too. The result may be below `−decel` (the state is already
/// past saving) or above any acceleration limit; the caller clamps. An infinite `ceiling`
/// gives `+∞`.
///
/// # Arguments
/// * `x`, `v` — the coordinate and its velocity now.
/// * `ceiling` — the level the coordinate must never pass.
/// * `decel` — the deceleration available to stop (> 0).
/// * `dt` — the control period (> 0).
pub fn max_accel_to_stop_below(x: f64, v: f64, ceiling: f64, decel: f64, dt: f64) -> f64 {
    if ceiling == f64::INFINITY {
        return f64::INFINITY;
    }
    // With u = v'/(A dt) = m + f (m whole, 0 ≤ f < 1), x' + D(v') is
    // x + v dt/2 + (A dt²/2)(m + 1)(m + 2f): piecewise linear and increasing in u.
    let k = 2.0 * (ceiling - x - 0.5 * v * dt) / (decel * dt * dt);
    if k < 0.0 {
        // Even stopping dead in this step (v' = 0) ends above the ceiling: the next
        // velocity must point down, and then only x' ≤ ceiling is left to ask.
        return 2.0 * (ceiling - x - v * dt) / (dt * dt);
    }
    if !k.is_finite() {
        return f64::INFINITY;
    }
    // The m with m(m + 1) ≤ k < (m + 1)(m + 2), corrected for rounding of the root.
    let mut m = fast_floor((((1.0 + 4.0 * k).sqrt() - 1.0) * 0.5).max(0.0));
    if m * (m + 1.0) > k {
        m -= 1.0;
    } else if (m + 1.0) * (m + 2.0) <= k {
        m += 1.0;
    }
    let f = (0.5 * (k / (m + 1.0) - m)).clamp(0.0, 1.0);
    decel * (m + f) - v / dt
}

/// `true` if [`max_accel_to_stop_below`]`(x, v, ceiling, decel, dt)` is sure to return at
/// least `a`, rounding included: a cheap sufficient test (two divisions, no root) that lets
/// a caller who only needs `min(a, that edge)` skip the closed form when the ceiling is far.
/// `false` says nothing. The callers (the viable bounds, the null-space reference, the
/// barrier rows) then get the same bits as with the closed form.
///
/// It checks the condition `x' + D(max(v', 0)) ≤ ceiling` at `a + δ` with `D` bounded above
/// by `v'²/(2·decel) + decel·dt²/8` (module documentation). The condition is monotone in
/// the acceleration, so it then holds at every acceleration up to `a + δ`, and the exact
/// edge is at least `a + δ`. The closed form's rounding error is below
/// `10ε·(decel + |v|/dt + (|ceiling| + |x| + |v|dt)/dt²)` (`ε` the machine epsilon: each of its
/// terms is of that size, `decel·√k` included by `√(2gA)/dt ≤ g/dt² + A/2`), and `δ` is
/// 10⁻⁹ of that sum, so the closed form returns more than `a`. The test's own rounding is
/// covered by a relative slack of 10⁻¹². A non-finite input, `decel ≤ 0` or `dt ≤ 0` give
/// `false`, except a ceiling of `+∞` (the edge is then `+∞`).
pub fn admits_with_room(x: f64, v: f64, ceiling: f64, decel: f64, dt: f64, a: f64) -> bool {
    if !(decel > 0.0 && dt > 0.0) {
        return false;
    }
    if ceiling == f64::INFINITY {
        return !a.is_nan();
    }
    let inv_dt = 1.0 / dt;
    let sizes = (ceiling.abs() + x.abs() + v.abs() * dt) * inv_dt * inv_dt;
    let room = 1e-9 * (1.0 + a.abs() + decel + v.abs() * inv_dt + sizes);
    let a = a + room;
    let v_next = (v + a * dt).max(0.0);
    let braking = if v_next > 0.0 {
        v_next * v_next * (0.5 / decel) + 0.125 * decel * dt * dt
    } else {
        0.0
    };
    let (coast, push) = (v * dt, 0.5 * a * dt * dt);
    let rounding = 1e-12 * (x.abs() + coast.abs() + push.abs() + braking + ceiling.abs());
    x + coast + push + braking + rounding <= ceiling
}

/// The smallest acceleration `a` (held for `dt`) after which the state `(x', v')` can still
/// stop at or above `floor` by braking at `accel`: `x' − D(max(−v', 0)) ≥ floor`. The mirror
/// image of [`max_accel_to_stop_below`]; every larger `a` qualifies too.
pub fn min_accel_to_stop_above(x: f64, v: f64, floor: f64, accel: f64, dt: f64) -> f64 {
    -max_accel_to_stop_below(-x, -v, -floor, accel, dt)
}

/// `true` if [`min_accel_to_stop_above`]`(x, v, floor, accel, dt)` is sure to return at most
/// `a`, rounding included: the mirror image of [`admits_with_room`].
pub fn admits_above_with_room(x: f64, v: f64, floor: f64, accel: f64, dt: f64, a: f64) -> bool {
    admits_with_room(-x, -v, -floor, accel, dt, -a)
}

/// `x − D(max(−v, 0))`: where the coordinate stops if it brakes at `accel` from now on, for
/// a motion towards a floor. The state can keep above a floor `f` iff this is `≥ f`.
pub fn stopping_point_above(x: f64, v: f64, accel: f64, dt: f64) -> f64 {
    x - braking_distance(-v, accel, dt)
}

/// `x + D(max(v, 0))`: where the coordinate stops if it brakes at `decel` from now on, for a
/// motion towards a ceiling.
pub fn stopping_point_below(x: f64, v: f64, decel: f64, dt: f64) -> f64 {
    x + braking_distance(v, decel, dt)
}

#[cfg(test)]
mod tests {
    use super::fast_floor;

    #[test]
    fn fast_floor_is_floor_bit_for_bit() {
        let mut specials = vec![
            0.0,
            -0.0,
            0.5,
            1.0,
            1.0 - f64::EPSILON / 2.0,
            -0.5,
            -1.0,
            2f64.powi(52) - 0.5,
            2f64.powi(52),
            2f64.powi(52) + 1.0,
            2f64.powi(63),
            2f64.powi(64) + 2048.0,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        // A spread of magnitudes, each just below, at and just above a whole number.
        let mut x: f64 = 1e-3;
        while x < 1e17 {
            for v in [x, x.floor(), x.floor() - x.floor() * f64::EPSILON, x.ceil()] {
                specials.push(v);
                specials.push(-v);
            }
            x *= 1.37;
        }
        for u in specials {
            assert_eq!(fast_floor(u).to_bits(), u.floor().to_bits(), "{u:e}");
        }
    }
}
