//! A path's orientation: the SO(3) maths it and the pose task stand on match finite
//! differences, slerped keys are reached at their times, at rest, and `ω`, `ω̇` are the
//! exact derivatives of the rotation.

mod common;

use aloa_core::path::{OrientationProfile, Oriented};
use aloa_core::so3::{exp, left_jacobian, left_jacobian_dot_times, left_jacobian_inverse, log};
use aloa_core::{MoveSequence, Path};
use common::Rng;
use nalgebra::{Point3, UnitQuaternion, Vector3};

fn random_vector(rng: &mut Rng, scale: f64) -> Vector3<f64> {
    Vector3::new(rng.normal(), rng.normal(), rng.normal()) * scale
}

/// The world angular velocity of `R(t)` by central differences: `log(R(t+h) R(t−h)ᵀ)/2h`.
fn angular_velocity_fd(f: impl Fn(f64) -> UnitQuaternion<f64>, t: f64, h: f64) -> Vector3<f64> {
    log(&(f(t + h) * f(t - h).inverse())) / (2.0 * h)
}

#[test]
fn left_jacobian_maps_the_rate_of_a_rotation_vector_to_its_angular_velocity() {
    let mut rng = Rng::new(7);
    let h = 1e-6;
    for k in 0..200 {
        // Angles from 1e-9 to nearly π, through the series/closed-form switch.
        let theta = [1e-9, 1e-4, 0.2, 0.49, 0.51, 1.5, 3.0][k % 7];
        let e0 = random_vector(&mut rng, 1.0).normalize() * theta;
        let de = random_vector(&mut rng, 1.0);
        let path = |t: f64| exp(&(e0 + de * t));
        let omega = left_jacobian(&e0) * de;
        let fd = angular_velocity_fd(path, 0.0, h);
        assert!(
            (omega - fd).amax() < 1e-8,
            "θ = {theta}: {omega:?} vs {fd:?}"
        );
        let back = left_jacobian_inverse(&e0) * omega;
        assert!(
            (back - de).amax() < 1e-12 * (1.0 + de.amax()),
            "θ = {theta}"
        );
    }
}

#[test]
fn left_jacobian_derivative_matches_finite_differences() {
    let mut rng = Rng::new(11);
    let h = 1e-6;
    for k in 0..200 {
        let theta = [1e-7, 1e-3, 0.3, 0.499, 0.501, 2.0, 3.1][k % 7];
        let e0 = random_vector(&mut rng, 1.0).normalize() * theta;
        let de = random_vector(&mut rng, 1.0);
        let x = random_vector(&mut rng, 1.0);
        let exact = left_jacobian_dot_times(&e0, &de, &x);
        let fd = (left_jacobian(&(e0 + de * h)) - left_jacobian(&(e0 - de * h))) * x / (2.0 * h);
        assert!(
            (exact - fd).amax() < 1e-8,
            "θ = {theta}: {exact:?} vs {fd:?}"
        );
    }
}

#[test]
fn log_is_accurate_at_tiny_angles_and_at_pi() {
    let axis = Vector3::new(1.0, 2.0, -2.0) / 3.0;
    for theta in [1e-300, 1e-15, 1e-8, 1.0, std::f64::consts::PI - 1e-9] {
        let q = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(axis), theta);
        let e = log(&q);
        assert!(
            (e - axis * theta).amax() <= 4.0 * f64::EPSILON * theta,
            "θ = {theta}: {e:?}"
        );
        // −q is the same rotation.
        let neg = UnitQuaternion::new_unchecked(-q.into_inner());
        assert!((log(&neg) - e).amax() <= 4.0 * f64::EPSILON * theta);
    }
    let half_turn = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    assert!((log(&half_turn).norm() - std::f64::consts::PI).abs() < 1e-15);
}

fn random_rotation(rng: &mut Rng) -> UnitQuaternion<f64> {
    exp(&(random_vector(rng, 1.0).normalize() * rng.uniform(0.0, 3.1)))
}

#[test]
fn slerped_keys_are_reached_at_their_times_with_exact_rates() {
    let mut rng = Rng::new(3);
    let start = random_rotation(&mut rng);
    let keys = [random_rotation(&mut rng), random_rotation(&mut rng), start];
    let times = [1.0, 2.5, 4.0];
    let profile = OrientationProfile::keys(&times, &keys).unwrap();
    assert_eq!(profile.duration(), 4.0);
    for (r, &t) in keys.iter().zip(&times) {
        let p = profile.evaluate(t, &start);
        assert!(p.rotation.angle_to(r) < 1e-14, "key at {t}");
        assert!(
            p.omega.amax() == 0.0 && p.domega.amax() == 0.0,
            "at rest at {t}"
        );
    }
    let p0 = profile.evaluate(0.0, &start);
    assert!(p0.rotation.angle_to(&start) < 1e-15 && p0.omega.amax() == 0.0);
    let h = 1e-5;
    for k in 1..400 {
        let t = 4.0 * k as f64 / 400.0;
        if times.iter().any(|&key| (t - key).abs() < 2.0 * h) {
            // The jerk jumps at a key: differences there are O(h), not O(h²).
            continue;
        }
        let p = profile.evaluate(t, &start);
        let omega_fd = angular_velocity_fd(|s| profile.evaluate(s, &start).rotation, t, h);
        let domega_fd = (profile.evaluate(t + h, &start).omega
            - profile.evaluate(t - h, &start).omega)
            / (2.0 * h);
        assert!((p.omega - omega_fd).amax() < 1e-8, "ω at {t}");
        assert!((p.domega - domega_fd).amax() < 1e-6, "ω̇ at {t}");
    }
    // Between keys the rotation turns by the shortest angle about one axis.
    let mid = profile.evaluate(0.5, &start);
    let full = log(&(keys[0] * start.inverse()));
    assert!((log(&(mid.rotation * start.inverse())) - full * 0.5).amax() < 1e-14);
    let after = profile.evaluate(9.0, &start);
    assert!(after.rotation.angle_to(&start) < 1e-14 && after.omega.amax() == 0.0);
}

#[test]
fn an_oriented_move_turns_while_it_moves_and_a_plain_path_holds_its_start() {
    let start_r = UnitQuaternion::from_euler_angles(0.1, -0.4, 0.9);
    let goal = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let line = MoveSequence::line(Vector3::new(0.1, 0.0, -0.1), 2.0).unwrap();
    let plain = line.orientation(1.0, &start_r);
    assert!(plain.rotation == start_r && plain.omega.amax() == 0.0);
    let oriented = Oriented {
        path: line.clone(),
        orientation: OrientationProfile::keys(line.arrival_times(), &[goal]).unwrap(),
    };
    let start = Point3::new(0.3, 0.2, 0.5);
    assert_eq!(oriented.evaluate(0.7, &start), line.evaluate(0.7, &start));
    assert_eq!(oriented.duration(), 2.0);
    assert!(oriented.orientation(2.0, &start_r).rotation.angle_to(&goal) < 1e-14);
    // A first key at 0 replaces the start orientation.
    let at_zero = OrientationProfile::keys(&[0.0, 1.0], &[goal, start_r]).unwrap();
    assert_eq!(at_zero.evaluate(0.0, &start_r).rotation, goal);
    assert!(at_zero.evaluate(1.0, &start_r).rotation.angle_to(&start_r) < 1e-14);
    let constant = OrientationProfile::constant(goal).unwrap();
    assert_eq!(constant.evaluate(0.0, &start_r).rotation, goal);
}

#[test]
fn orientation_keys_refuse_bad_input() {
    let r = UnitQuaternion::identity();
    assert!(OrientationProfile::keys(&[], &[]).is_err());
    assert!(OrientationProfile::keys(&[1.0], &[r, r]).is_err());
    assert!(OrientationProfile::keys(&[-1.0], &[r]).is_err());
    assert!(OrientationProfile::keys(&[1.0, 1.0], &[r, r]).is_err());
    assert!(OrientationProfile::keys(&[2.0, 1.0], &[r, r]).is_err());
    assert!(OrientationProfile::keys(&[f64::NAN], &[r]).is_err());
    let nan = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
    assert!(OrientationProfile::keys(&[1.0], &[nan]).is_err());
    assert!(OrientationProfile::constant(nan).is_err());
}
