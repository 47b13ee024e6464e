//! The `cbf` scheme's viable joint bounds (Del Prete 2018): non-empty from every viable state
//! of random limit sets, and forward invariant: random commands within them never cross a
//! position, velocity or acceleration limit. The braking primitive underneath is checked
//! against a brute-force simulation of braking and a bisection of its monotone condition.

mod common;

use aloa_core::scheme::braking::{
    braking_distance, max_accel_to_stop_below, min_accel_to_stop_above,
};
use aloa_core::scheme::viable_bounds::{joint_bound, JointRange};
use common::Rng;

/// Brake at `decel` step by step (the last step by what is left) and add up the distance.
fn braking_by_simulation(mut v: f64, decel: f64, dt: f64) -> f64 {
    let mut x = 0.0;
    while v > 0.0 {
        let a = (-v / dt).max(-decel);
        x += v * dt + 0.5 * a * dt * dt;
        v += a * dt;
        if v.abs() < 1e-15 {
            v = 0.0;
        }
    }
    x
}

#[test]
fn braking_distance_matches_a_simulated_stop() {
    let mut rng = Rng::new(1);
    for _ in 0..2000 {
        let decel = rng.uniform(0.01, 30.0);
        let dt = rng.uniform(1e-4, 0.05);
        let v = decel * dt * rng.uniform(0.0, 60.0);
        let d = braking_distance(v, decel, dt);
        let sim = braking_by_simulation(v, decel, dt);
        assert!(
            (d - sim).abs() <= 1e-9 * (1.0 + sim),
            "v {v} A {decel} dt {dt}: {d} vs {sim}"
        );
        // Never less than the continuous stop, never more than A dt²/8 above it.
        let cont = v * v / (2.0 * decel);
        assert!(d >= cont - 1e-12 * (1.0 + cont));
        assert!(d <= cont + decel * dt * dt / 8.0 + 1e-12 * (1.0 + cont));
    }
    assert_eq!(braking_distance(-1.0, 1.0, 0.01), 0.0);
}

/// The condition `x' + D(max(v', 0)) ≤ ceiling` of one acceleration.
fn stops_below(x: f64, v: f64, a: f64, ceiling: f64, decel: f64, dt: f64) -> bool {
    let (x1, v1) = (x + v * dt + 0.5 * a * dt * dt, v + a * dt);
    x1 + braking_distance(v1, decel, dt) <= ceiling
}

#[test]
fn max_accel_is_the_edge_of_the_admissible_half_line() {
    let mut rng = Rng::new(2);
    for _ in 0..3000 {
        let decel = rng.uniform(0.05, 20.0);
        let dt = rng.uniform(1e-4, 0.05);
        let ceiling = 0.0;
        let v = rng.uniform(-3.0, 3.0);
        let x = -rng.uniform(-0.01, 0.5);
        let a = max_accel_to_stop_below(x, v, ceiling, decel, dt);
        assert!(a.is_finite());
        // Bisection on the monotone condition, independent of the closed form.
        let (mut lo, mut hi) = (-1e6, 1e6);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if stops_below(x, v, mid, ceiling, decel, dt) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let scale = 1e-7 * (1.0 + a.abs());
        assert!(
            (a - lo).abs() <= scale,
            "x {x} v {v}: closed form {a}, bisection {lo}"
        );
        // Mirror image.
        let b = min_accel_to_stop_above(-x, -v, -ceiling, decel, dt);
        assert!((a + b).abs() <= 1e-12 * (1.0 + a.abs()));
    }
}

fn random_range(rng: &mut Rng) -> JointRange {
    let q_min = rng.uniform(-4.0, 1.0);
    let width = if rng.chance(0.2) {
        rng.uniform(1e-3, 0.05)
    } else {
        rng.uniform(0.05, 8.0)
    };
    let v_max = rng.uniform(0.05, 6.0);
    let v_min = if rng.chance(0.5) {
        -v_max
    } else {
        -rng.uniform(0.05, 6.0)
    };
    let a_max = rng.uniform(0.05, 30.0);
    let a_min = if rng.chance(0.5) {
        -a_max
    } else {
        -rng.uniform(0.05, 30.0)
    };
    JointRange {
        q_min,
        q_max: q_min + width,
        dq_min: v_min,
        dq_max: v_max,
        ddq_min: a_min,
        ddq_max: a_max,
        brake_fraction: if rng.chance(0.5) {
            1.0
        } else {
            rng.uniform(0.1, 1.0)
        },
    }
}

/// A viable state of `r`, by rejection (q uniform, dq uniform or near the viable edge).
fn random_viable_state(rng: &mut Rng, r: &JointRange, dt: f64) -> (f64, f64) {
    loop {
        let q = rng.uniform(r.q_min, r.q_max);
        let dq = if rng.chance(0.5) {
            rng.uniform(r.dq_min, r.dq_max)
        } else {
            // On the edge: the fastest speed towards a limit that still stops before it.
            let room = if rng.chance(0.5) {
                r.q_max - q
            } else {
                q - r.q_min
            };
            let a = if room == r.q_max - q {
                -r.ddq_min
            } else {
                r.ddq_max
            };
            let v = (2.0 * a * room).sqrt() * rng.uniform(0.9, 1.0);
            if room == r.q_max - q {
                v
            } else {
                -v
            }
        };
        if r.is_viable(q, dq, dt) {
            return (q, dq);
        }
    }
}

fn next_state(q: f64, dq: f64, a: f64, dt: f64) -> (f64, f64) {
    (q + dq * dt + 0.5 * a * dt * dt, dq + a * dt)
}

#[test]
fn bounds_are_non_empty_from_every_viable_state_of_random_limits() {
    let mut rng = Rng::new(3);
    for _ in 0..400 {
        let r = random_range(&mut rng);
        let dt = rng.uniform(1e-4, 0.05);
        for _ in 0..200 {
            let (q, dq) = random_viable_state(&mut rng, &r, dt);
            let b = joint_bound(&r, q, dq, dt);
            assert!(b.viable);
            assert!(
                b.lower <= b.upper,
                "{r:?} dt {dt} q {q} dq {dq}: [{}, {}]",
                b.lower,
                b.upper
            );
            assert!(b.lower >= r.ddq_min && b.upper <= r.ddq_max);
            for a in [b.lower, b.upper, rng.uniform(b.lower, b.upper)] {
                let (q1, dq1) = next_state(q, dq, a, dt);
                assert!(r.is_viable(q1, dq1, dt), "{r:?} dt {dt}: ({q}, {dq}) a {a}");
            }
        }
    }
}

#[test]
fn random_commands_within_the_bounds_never_cross_a_limit() {
    let mut rng = Rng::new(4);
    for _ in 0..200 {
        let r = random_range(&mut rng);
        let dt = rng.uniform(1e-3, 0.05);
        let (mut q, mut dq) = random_viable_state(&mut rng, &r, dt);
        for _ in 0..2000 {
            let b = joint_bound(&r, q, dq, dt);
            // Mostly bang-bang: the hardest test of the position limits.
            let a = match rng.int(0, 3) {
                0 => b.lower,
                1 => b.upper,
                _ => rng.uniform(b.lower, b.upper),
            };
            // The continuous motion within the step stays inside too.
            for s in 1..=4 {
                let t = dt * s as f64 / 4.0;
                let qt = q + dq * t + 0.5 * a * t * t;
                assert!(
                    qt <= r.q_max + 1e-9 && qt >= r.q_min - 1e-9,
                    "{r:?}: q(t) {qt}"
                );
            }
            (q, dq) = next_state(q, dq, a, dt);
            assert!(q <= r.q_max + 1e-9 && q >= r.q_min - 1e-9, "{r:?}: q {q}");
            assert!(
                dq <= r.dq_max + 1e-9 && dq >= r.dq_min - 1e-9,
                "{r:?}: dq {dq}"
            );
        }
    }
}

#[test]
fn a_joint_past_its_limit_comes_back_at_the_strongest_deceleration() {
    let r = JointRange {
        q_min: -1.0,
        q_max: 1.0,
        dq_min: -1.0,
        dq_max: 1.0,
        ddq_min: -0.3,
        ddq_max: 0.3,
        brake_fraction: 1.0,
    };
    let dt = 0.01;
    // 0.5 rad past the upper limit and still moving out.
    let (mut q, mut dq) = (1.5, 0.2);
    let b = joint_bound(&r, q, dq, dt);
    assert!(!b.viable);
    assert_eq!((b.lower, b.upper), (-0.3, -0.3));
    let mut steps = 0;
    while !r.is_viable(q, dq, dt) {
        let b = joint_bound(&r, q, dq, dt);
        assert!(b.lower <= b.upper);
        (q, dq) = next_state(q, dq, b.lower, dt);
        steps += 1;
        assert!(steps < 100_000, "never came back");
    }
    // Back inside, then kept inside; it never overshoots the lower limit.
    for _ in 0..20_000 {
        let b = joint_bound(&r, q, dq, dt);
        (q, dq) = next_state(q, dq, b.lower, dt);
        assert!(q >= r.q_min - 1e-9 && q <= r.q_max + 1e-9, "q {q}");
    }
    // Too fast: over the velocity limit inside the range.
    let b = joint_bound(&r, 0.0, 1.4, dt);
    assert!(!b.viable);
    assert_eq!(b.upper, -0.3);
}

#[test]
fn unlimited_positions_leave_the_velocity_and_acceleration_limits() {
    let r = JointRange {
        q_min: f64::NEG_INFINITY,
        q_max: f64::INFINITY,
        dq_min: -2.0,
        dq_max: 2.0,
        ddq_min: -1.0,
        ddq_max: 1.0,
        brake_fraction: 0.5,
    };
    let b = joint_bound(&r, 123.0, 1.995, 0.01);
    assert!(b.viable);
    assert_eq!(b.lower, -1.0);
    assert!((b.upper - 0.5).abs() < 1e-9);
}
