//! Rotation maths on SO(3): the exponential and logarithm maps, the left Jacobian, its
//! inverse and its time derivative.
//!
//! Rotations are unit quaternions; a rotation vector `e = θ a` (angle θ about the unit axis
//! `a`) is its logarithm. Everything is in one frame (world vectors for world rotations),
//! with the left-perturbation convention `Exp(e + δ) ≈ Exp(J_l(e) δ) · Exp(e)`, so that
//! for `E(t) = Exp(e(t))`
//!
//! ```text
//! Ė = [ω_E]× E    with    ω_E = J_l(e) ė.
//! ```
//!
//! The pose task ([`scheme::tracking`](crate::scheme::tracking)) uses [`log`],
//! [`left_jacobian_inverse`] and [`left_jacobian_dot_times`]; the paths' slerp
//! ([`path::orientation`](crate::path::orientation)) uses [`log`] and [`exp`]. Near θ = 0 the
//! closed forms cancel, so each coefficient switches to its Taylor series there (below
//! `SERIES_BELOW`): every function is accurate to rounding at every angle in `[0, π]`.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Below this angle (rad) the coefficients use their Taylor series.
const SERIES_BELOW: f64 = 0.5;

/// The rotation vector `e = θ a` of `q`, with `θ ∈ [0, π]`.
///
/// Accurate to rounding at every angle (it uses `atan2`, not `acos` of the scalar part,
/// which loses half the digits of small angles). At θ = π both `±π a` are logarithms; the
/// one returned follows the sign of the quaternion's vector part.
pub fn log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let q = q.quaternion();
    // q and −q are the same rotation; w ≥ 0 picks the angle in [0, π].
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    // |v| scaled by its largest entry: squaring entries below 1e-154 would underflow.
    let big = v.amax();
    if big == 0.0 {
        return Vector3::zeros();
    }
    let s = big * (v / big).norm();
    // θ = 2 atan2(s, w), e = θ v / s.
    v * (2.0 * s.atan2(w) / s)
}

/// The rotation `Exp(e)` of the rotation vector `e`.
pub fn exp(e: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(*e)
}

/// `[v]×`, the matrix of `x ↦ v × x`.
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    v.cross_matrix()
}

/// `Σ_{k ≥ k0} (−1)^k num(k) θ^{2(k − k0)} / (2k + shift)!`: the common shape of the
/// series of `A`, `B` and their rates below. Twelve terms; at θ < 0.5 the first omitted
/// one is below 1e-30.
fn series(theta2: f64, k0: u32, shift: u32, num: impl Fn(u32) -> f64) -> f64 {
    let first = 2 * k0 + shift;
    let mut inv_fact = 1.0 / (1..=first).map(f64::from).product::<f64>();
    let mut sign = if k0.is_multiple_of(2) { 1.0 } else { -1.0 };
    let (mut sum, mut power) = (0.0, 1.0);
    for k in k0..k0 + 12 {
        sum += sign * num(k) * inv_fact * power;
        let m = f64::from(2 * k + shift);
        inv_fact /= (m + 1.0) * (m + 2.0);
        power *= theta2;
        sign = -sign;
    }
    sum
}

/// `A(θ) = (1 − cos θ)/θ²` and `B(θ) = (θ − sin θ)/θ³`, the coefficients of
/// `J_l(e) = I + A [e]× + B [e]×²`.
fn coefficients_ab(theta: f64) -> (f64, f64) {
    if theta < SERIES_BELOW {
        let t2 = theta * theta;
        (series(t2, 0, 2, |_| 1.0), series(t2, 0, 3, |_| 1.0))
    } else {
        let t2 = theta * theta;
        (
            (1.0 - theta.cos()) / t2,
            (theta - theta.sin()) / (t2 * theta),
        )
    }
}

/// `A'(θ)/θ` and `B'(θ)/θ`: with `θ̇ = eᵀė/θ`, `Ȧ = (A'/θ)(eᵀė)` and likewise `Ḃ`.
fn coefficient_rates(theta: f64) -> (f64, f64) {
    if theta < SERIES_BELOW {
        let t2 = theta * theta;
        // A = Σ (−1)^k θ^{2k}/(2k+2)!, so A'/θ = Σ_{k≥1} (−1)^k 2k θ^{2k−2}/(2k+2)!; B likewise.
        (
            series(t2, 1, 2, |k| 2.0 * f64::from(k)),
            series(t2, 1, 3, |k| 2.0 * f64::from(k)),
        )
    } else {
        let (s, c) = theta.sin_cos();
        let t4 = theta.powi(4);
        (
            (theta * s - 2.0 * (1.0 - c)) / t4,
            ((1.0 - c) * theta - 3.0 * (theta - s)) / (t4 * theta),
        )
    }
}

/// The left Jacobian `J_l(e) = I + A [e]× + B [e]×²` (`A = (1 − cos θ)/θ²`,
/// `B = (θ − sin θ)/θ³`): `d/dt Exp(e) = [J_l(e) ė]× Exp(e)`.
pub fn left_jacobian(e: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b) = coefficients_ab(e.norm());
    let k = hat(e);
    Matrix3::identity() + k * a + k * k * b
}

/// `J_l(e)⁻¹ = I − ½[e]× + C [e]×²`, `C = 1/θ² − (1 + cos θ)/(2θ sin θ)`: `ė = J_l⁻¹ ω_E`.
/// Finite on `θ < 2π`; at θ = π, `C = 1/π²`.
pub fn left_jacobian_inverse(e: &Vector3<f64>) -> Matrix3<f64> {
    let theta = e.norm();
    let c = if theta < 1e-2 {
        // 1/12 + θ²/720 + θ⁴/30240 + θ⁶/1209600 (Bernoulli numbers); the next term is
        // below 1e-17 here.
        let t2 = theta * theta;
        1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 / 1_209_600.0))
    } else {
        let (s, co) = theta.sin_cos();
        1.0 / (theta * theta) - (1.0 + co) / (2.0 * theta * s)
    };
    let k = hat(e);
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// `J̇_l(e, ė) · x`: the time derivative of [`left_jacobian`] along `ė`, applied to `x`.
///
/// `J̇_l = Ȧ [e]× + A [ė]× + Ḃ [e]×² + B ([ė]×[e]× + [e]×[ė]×)` with `Ȧ = (A'/θ)(eᵀė)`,
/// `Ḃ = (B'/θ)(eᵀė)`.
pub fn left_jacobian_dot_times(
    e: &Vector3<f64>,
    de: &Vector3<f64>,
    x: &Vector3<f64>,
) -> Vector3<f64> {
    let theta = e.norm();
    let (a, b) = coefficients_ab(theta);
    let (ra, rb) = coefficient_rates(theta);
    let rate = e.dot(de);
    let ex = e.cross(x);
    let dex = de.cross(x);
    ex * (ra * rate) + dex * a + e.cross(&ex) * (rb * rate) + (de.cross(&ex) + e.cross(&dex)) * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficient_series_and_closed_forms_agree_at_the_switch() {
        for theta in [SERIES_BELOW * (1.0 - 1e-12), SERIES_BELOW] {
            let t2 = theta * theta;
            let (a, b) = coefficients_ab(theta);
            assert!((a - (1.0 - theta.cos()) / t2).abs() < 1e-15);
            assert!((b - (theta - theta.sin()) / (t2 * theta)).abs() < 1e-15);
            let (ra, rb) = coefficient_rates(theta);
            let (s, c) = theta.sin_cos();
            let t4 = t2 * t2;
            assert!((ra - (theta * s - 2.0 * (1.0 - c)) / t4).abs() < 1e-13);
            assert!((rb - ((1.0 - c) * theta - 3.0 * (theta - s)) / (t4 * theta)).abs() < 1e-12);
        }
    }

    #[test]
    fn log_inverts_exp_at_small_and_large_angles() {
        for theta in [0.0, 1e-12, 1e-6, 0.3, 2.0, 3.1] {
            let e = Vector3::new(0.3, -0.5, 0.8).normalize() * theta;
            assert!((log(&exp(&e)) - e).norm() <= 1e-15 + 1e-15 * theta);
        }
    }
}
