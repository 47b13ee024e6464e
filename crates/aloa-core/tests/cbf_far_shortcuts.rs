//! The cheap sufficient tests that let a `cbf` step skip a closed form where a limit or an
//! obstacle is far (`braking::admits_with_room`, `barrier::condition_met_by`) never claim
//! what the closed form denies, rounding included, even right at the edge; and the viable
//! bounds and the null-space reference built with them equal, bit for bit, the same
//! quantities built from the closed forms alone (the formulas as they were before the
//! shortcut), on random states from deep inside the limits to past them.

mod common;

use aloa_core::scheme::barrier::{
    barrier_threshold, braking_aware_margin, braking_deceleration, condition_met_by,
};
use aloa_core::scheme::braking::{
    admits_above_with_room, admits_with_room, max_accel_to_stop_below, min_accel_to_stop_above,
};
use aloa_core::scheme::distance_dynamics::DistanceRate;
use aloa_core::scheme::null_space::null_space_reference;
use aloa_core::scheme::viable_bounds::{joint_bound, JointRange};
use aloa_core::scheme::CbfSettings;
use aloa_core::Robot;
use common::Rng;
use nalgebra::DVector;

/// A random double-integrator case: position, speed, ceiling, deceleration, period, spread
/// from a ceiling far away to one already passed.
fn random_case(rng: &mut Rng) -> (f64, f64, f64, f64, f64) {
    let decel = rng.uniform(1e-3, 30.0);
    let dt = if rng.chance(0.5) {
        rng.uniform(1e-4, 1e-3)
    } else {
        rng.uniform(1e-3, 0.05)
    };
    let x = rng.uniform(-4.0, 4.0);
    let gap = match rng.int(0, 3) {
        0 => rng.uniform(-0.1, 0.1),
        1 => rng.uniform(0.0, 1e-3),
        _ => rng.uniform(0.0, 6.0),
    };
    let v = rng.uniform(-3.0, 3.0) * if rng.chance(0.3) { 1e-3 } else { 1.0 };
    (x, v, x + gap, decel, dt)
}

#[test]
fn admits_with_room_never_claims_more_than_the_closed_form() {
    let mut rng = Rng::new(11);
    let (mut admitted, mut far) = (0usize, 0usize);
    for _ in 0..200_000 {
        let (x, v, ceiling, decel, dt) = random_case(&mut rng);
        let edge = max_accel_to_stop_below(x, v, ceiling, decel, dt);
        // Probes far below the edge, at it, and a hair either side of it.
        let probes = [
            edge - rng.uniform(0.0, 100.0),
            edge,
            edge - 1e-12 * (1.0 + edge.abs()),
            edge - 1e-6 * (1.0 + edge.abs()),
            edge + 1e-9,
            rng.uniform(-50.0, 50.0),
        ];
        for a in probes {
            if admits_with_room(x, v, ceiling, decel, dt, a) {
                admitted += 1;
                assert!(
                    edge > a,
                    "x {x} v {v} ceiling {ceiling} A {decel} dt {dt}: edge {edge} < a {a}"
                );
            }
            // The mirror image, through the negated coordinate.
            if admits_above_with_room(-x, -v, -ceiling, decel, dt, -a) {
                let floor_edge = min_accel_to_stop_above(-x, -v, -ceiling, decel, dt);
                assert!(floor_edge < -a, "mirror: {floor_edge} vs {}", -a);
            }
        }
        // Not a test that admits nothing: a far ceiling and a modest demand pass.
        if ceiling - x > 0.5 && v.abs() < 1.0 && dt <= 0.01 && decel > 0.5 {
            far += 1;
            assert!(
                admits_with_room(x, v, ceiling, decel, dt, decel.min(10.0)),
                "far case refused: x {x} v {v} ceiling {ceiling} A {decel} dt {dt}"
            );
        }
    }
    assert!(admitted > 100_000 && far > 1000, "{admitted} {far}");
    // Non-finite input says nothing; an infinite ceiling admits every acceleration.
    assert!(!admits_with_room(f64::NAN, 0.0, 1.0, 1.0, 0.01, 0.0));
    assert!(!admits_with_room(0.0, 0.0, 1.0, 0.0, 0.01, 0.0));
    assert!(admits_with_room(0.0, 0.0, f64::INFINITY, 1.0, 0.01, 1e300));
}

/// [`joint_bound`]'s `lower`/`upper` from the closed forms alone.
fn joint_bound_closed_forms(r: &JointRange, q: f64, dq: f64, dt: f64) -> (f64, f64) {
    let (a_min, a_max) = (r.ddq_min, r.ddq_max);
    let (brake_up, brake_down) = (-r.brake_fraction * r.ddq_min, r.brake_fraction * r.ddq_max);
    let mut upper = a_max
        .min((r.dq_max - dq) / dt)
        .min(max_accel_to_stop_below(q, dq, r.q_max, brake_up, dt));
    let mut lower = a_min
        .max((r.dq_min - dq) / dt)
        .max(min_accel_to_stop_above(q, dq, r.q_min, brake_down, dt));
    upper = upper.clamp(a_min, a_max);
    lower = lower.clamp(a_min, a_max);
    if lower > upper {
        if dq > 0.0 {
            lower = upper;
        } else {
            upper = lower;
        }
    }
    (lower, upper)
}

#[test]
fn joint_bounds_equal_the_closed_forms_bit_for_bit() {
    let mut rng = Rng::new(12);
    for _ in 0..200_000 {
        let half = rng.uniform(0.2, 3.2);
        let centre = rng.uniform(-0.5, 0.5);
        let vmax = rng.uniform(0.2, 3.0);
        let r = JointRange {
            q_min: centre - half,
            q_max: centre + half,
            dq_min: -vmax,
            dq_max: vmax * rng.uniform(0.5, 1.5),
            ddq_min: -rng.uniform(0.1, 20.0),
            ddq_max: rng.uniform(0.1, 20.0),
            brake_fraction: rng.uniform(0.1, 1.0),
        };
        let dt = if rng.chance(0.5) { 1e-3 } else { 1e-2 };
        // Anywhere from the middle to a little past either limit, at any speed.
        let q = rng.uniform(r.q_min - 0.05, r.q_max + 0.05);
        let dq = rng.uniform(1.2 * r.dq_min, 1.2 * r.dq_max);
        let b = joint_bound(&r, q, dq, dt);
        let (lower, upper) = joint_bound_closed_forms(&r, q, dq, dt);
        assert_eq!(
            (b.lower.to_bits(), b.upper.to_bits()),
            (lower.to_bits(), upper.to_bits()),
            "{r:?} q {q} dq {dq} dt {dt}"
        );
    }
}

#[test]
fn null_space_reference_equals_the_closed_forms_bit_for_bit() {
    let robot = Robot::pa10();
    let limits = robot.limits();
    let n = robot.dof();
    let home = robot.home();
    let s = CbfSettings::default();
    let margin = 0.1;
    let mut rng = Rng::new(13);
    let mut out = DVector::zeros(n);
    for _ in 0..20_000 {
        let dt = if rng.chance(0.5) { 1e-3 } else { 1e-2 };
        let q = DVector::from_fn(n, |i, _| {
            rng.uniform(limits.q_min[i] - 0.05, limits.q_max[i] + 0.05)
        });
        let dq = DVector::from_fn(n, |i, _| {
            rng.uniform(limits.dq_min[i], limits.dq_max[i]) * rng.uniform(0.0, 1.0)
        });
        null_space_reference(
            s.damping,
            s.posture,
            limits,
            margin,
            s.brake_fraction,
            q.as_view(),
            dq.as_view(),
            home.as_view(),
            dt,
            &mut out,
        );
        for i in 0..n {
            let pd = -s.damping * dq[i] - s.posture * (q[i] - home[i]);
            let (lo, hi) = (limits.q_min[i] + margin, limits.q_max[i] - margin);
            let gentle = 0.5 * s.brake_fraction;
            let up = max_accel_to_stop_below(q[i], dq[i], hi, -gentle * limits.ddq_min[i], dt);
            let down = min_accel_to_stop_above(q[i], dq[i], lo, gentle * limits.ddq_max[i], dt);
            let soft = if lo < hi && down <= up {
                pd.clamp(down, up)
            } else {
                pd
            };
            let expected = soft.clamp(limits.ddq_min[i], limits.ddq_max[i]);
            assert_eq!(
                out[i].to_bits(),
                expected.to_bits(),
                "joint {i}: q {q} dq {dq}"
            );
        }
    }
}

#[test]
fn condition_met_by_never_hides_a_row_that_binds() {
    let s = CbfSettings::default();
    let d_safe = 0.051;
    let mut rng = Rng::new(14);
    let (mut met, mut near_met) = (0usize, 0usize);
    for _ in 0..200_000 {
        let dt = if rng.chance(0.5) { 1e-3 } else { 1e-2 };
        let rate = DistanceRate {
            distance: d_safe + rng.uniform(-0.02, 0.6),
            rate: rng.uniform(-1.0, 1.0),
            bias: 0.0,
        };
        let authority = if rng.chance(0.1) {
            rng.uniform(0.0, 1e-3)
        } else {
            rng.uniform(0.01, 20.0)
        };
        let bound = barrier_threshold(&s, d_safe, &rate, authority, dt);
        let brake = braking_deceleration(&s, authority);
        let margin = braking_aware_margin(d_safe, &rate, brake, dt);
        assert_eq!(margin.to_bits(), bound.margin.to_bits());
        assert_eq!(brake.to_bits(), bound.brake.to_bits());
        // The least d̈ the bounds allow: anywhere, and a hair above the threshold.
        for lowest in [
            rng.uniform(-50.0, 5.0),
            bound.min_accel + 1e-7 * (1.0 + bound.min_accel.abs()),
            bound.min_accel,
        ] {
            if condition_met_by(&s, d_safe, &rate, brake, margin, dt, lowest) {
                met += 1;
                near_met += usize::from(lowest - bound.min_accel < 1e-3);
                assert!(
                    lowest >= bound.min_accel,
                    "{rate:?} authority {authority} dt {dt}: lowest {lowest} < {}",
                    bound.min_accel
                );
            }
        }
    }
    // It spares most far pairs, and is not only right far from the edge.
    assert!(met > 100_000 && near_met > 100, "{met} {near_met}");
}
