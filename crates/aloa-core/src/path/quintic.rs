//! The quintic rest-to-rest time law `σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = t/T`: from 0 to 1 in
//! `T` seconds with zero velocity and acceleration at both ends, so that moves and
//! rotations built on it join at rest and their references stay C² in time.

/// `(σ, σ̇, σ̈)` at time `t` of a move that takes `duration` seconds: `(0, 0, 0)` before it
/// starts, `(1, 0, 0)` after it ends.
///
/// `duration` must be positive (the constructors check it).
pub fn quintic(t: f64, duration: f64) -> (f64, f64, f64) {
    if t <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if t >= duration {
        return (1.0, 0.0, 0.0);
    }
    let tau = t / duration;
    let (t2, t3) = (tau * tau, tau * tau * tau);
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2) / duration,
        60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / (duration * duration),
    )
}

/// `max |σ̇| = 15/(8T)` and `max |σ̈| = 10/(√3 T²)` of [`quintic`]: a move of length `L`
/// needs at most `L·15/(8T)` m/s and `L·10/(√3 T²)` m/s².
pub fn quintic_peaks(duration: f64) -> (f64, f64) {
    (
        1.875 / duration,
        5.773_502_691_896_258 / (duration * duration),
    )
}

/// The time fraction `τ ∈ [0, 1]` at which [`quintic`]'s `σ` reaches `fraction ∈ [0, 1]`
/// (σ is increasing): bisection to the last bit.
pub fn quintic_inverse(fraction: f64) -> f64 {
    let target = fraction.clamp(0.0, 1.0);
    // The ends exactly: bisection would stop a rounding step inside them.
    if target == 0.0 || target == 1.0 {
        return target;
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if quintic(mid, 1.0).0 < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}
