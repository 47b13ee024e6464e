//! The swept-radius bounds `r_jk` (Schwarzer, Saha & Latombe 2005) hold: no point of a
//! link moves farther than `Σ_j r_jk |Δq_j|`, measured by finite displacements of its
//! placed vertices (capsule ends, box and hull vertices) — one joint at a time and along
//! random segments — on arms with revolute and prismatic joints and every link shape kind.

// Joint-indexed loops read as the formulas they check.
#![allow(clippy::needless_range_loop)]

mod common;

use aloa_core::kinematics::{forward_kinematics, KinematicsData};
use aloa_core::placed;
use aloa_core::planning::SweptRadii;
use common::planning::{arms, random_q, shape_points};
use common::Rng;
use nalgebra::DVector;

/// `kin` updated at `q`, at rest.
fn update(robot: &aloa_core::Robot, kin: &mut KinematicsData, q: &[f64]) {
    forward_kinematics(
        robot,
        kin,
        DVector::from_column_slice(q).as_view(),
        DVector::zeros(robot.dof()).as_view(),
    );
}

/// The kinematics of `robot` at `q`, at rest.
fn kinematics_at(robot: &aloa_core::Robot, q: &[f64]) -> KinematicsData {
    let mut kin = KinematicsData::new(robot);
    update(robot, &mut kin, q);
    kin
}

fn placed_points(robot: &aloa_core::Robot, q: &[f64]) -> Vec<Vec<nalgebra::Point3<f64>>> {
    let kin = kinematics_at(robot, q);
    placed(robot.link_geometry(), &kin)
        .unwrap()
        .iter()
        .map(shape_points)
        .collect()
}

/// The largest displacement of each link's points between `q0` and `q1`.
fn displacements(robot: &aloa_core::Robot, q0: &[f64], q1: &[f64]) -> Vec<f64> {
    let (a, b) = (placed_points(robot, q0), placed_points(robot, q1));
    a.iter()
        .zip(&b)
        .map(|(pa, pb)| {
            pa.iter()
                .zip(pb)
                .map(|(x, y)| (x - y).norm())
                .fold(0.0, f64::max)
        })
        .collect()
}

#[test]
fn one_joint_displacements_stay_within_r_jk() {
    let mut rng = Rng::new(7);
    for (name, robot) in arms() {
        let radii = SweptRadii::new(&robot, robot.link_geometry());
        let n = robot.dof();
        let mut tightest: f64 = 0.0;
        for _ in 0..40 {
            let q0 = random_q(&robot, &mut rng);
            for v in 0..n {
                for step in [1e-5, 0.05, 0.5] {
                    let mut q1 = q0.clone();
                    q1[v] += step;
                    let mut dq = vec![0.0; n];
                    dq[v] = step;
                    for (k, moved) in displacements(&robot, &q0, &q1).iter().enumerate() {
                        let bound = radii.displacement_bound(k, &dq);
                        assert!(
                            *moved <= bound * (1.0 + 1e-9) + 1e-12,
                            "{name}: link {k}, variable {v}, step {step}: moved {moved} > bound {bound}"
                        );
                        if bound > 0.0 && step == 1e-5 {
                            tightest = tightest.max(moved / bound);
                        }
                    }
                }
            }
        }
        // Not vacuous: some link moves at more than a third of its bound.
        assert!(tightest > 0.33, "{name}: the bounds are loose ({tightest})");
    }
}

#[test]
fn random_segment_displacements_stay_within_lambda() {
    let mut rng = Rng::new(11);
    for (name, robot) in arms() {
        let radii = SweptRadii::new(&robot, robot.link_geometry());
        for _ in 0..200 {
            let q0 = random_q(&robot, &mut rng);
            let q1 = random_q(&robot, &mut rng);
            let dq: Vec<f64> = q0.iter().zip(&q1).map(|(a, b)| b - a).collect();
            // Every intermediate state too: the bound covers the whole path, not just its ends.
            for t in [0.25, 0.5, 1.0] {
                let qt: Vec<f64> = q0.iter().zip(&dq).map(|(a, d)| a + t * d).collect();
                let dt: Vec<f64> = dq.iter().map(|d| t * d).collect();
                for (k, moved) in displacements(&robot, &q0, &qt).iter().enumerate() {
                    let bound = radii.displacement_bound(k, &dt);
                    assert!(
                        *moved <= bound * (1.0 + 1e-9) + 1e-12,
                        "{name}: link {k}: moved {moved} > lambda {bound}"
                    );
                }
            }
        }
    }
}

#[test]
fn base_links_never_move_and_prismatic_joints_count_one() {
    let mixed = arms().into_iter().find(|(n, _)| *n == "mixed").unwrap().1;
    let radii = SweptRadii::new(&mixed, mixed.link_geometry());
    for (k, (_, body, _)) in mixed.link_geometry().iter().enumerate() {
        for (j, joint) in mixed.joints().iter().enumerate() {
            let r = radii.radius(k, j);
            if j >= body {
                assert_eq!(r, 0.0, "a joint after the link's body does not move it");
            } else if joint.kind == aloa_core::robot::JointKind::Prismatic {
                assert_eq!(r, 1.0);
            }
        }
    }
}

/// Every link's points in the frame of `body`, at `q`.
fn points_in_body(
    robot: &aloa_core::Robot,
    q: &[f64],
    body: usize,
) -> Vec<Vec<nalgebra::Point3<f64>>> {
    let kin = kinematics_at(robot, q);
    let to_body = kin.body_poses[body].inverse();
    placed(robot.link_geometry(), &kin)
        .unwrap()
        .iter()
        .map(|s| shape_points(s).iter().map(|p| to_body * p).collect())
        .collect()
}

/// The relative bound of a pair: its distance changes by no more (measured by the exact
/// link–link distance at points along random segments), the other link's points move no
/// farther in the frame of the lower body, and it is never above the sum of the two links'
/// own bounds, and well below it for a pair far up the chain.
#[test]
fn pair_distances_change_within_the_relative_bound() {
    use aloa_core::distance::distance_link_link;
    let mut rng = Rng::new(23);
    for (name, robot) in arms() {
        let radii = SweptRadii::new(&robot, robot.link_geometry());
        let geometry = robot.link_geometry();
        let bodies = geometry.bodies();
        let n_links = geometry.len();
        let mut smallest_ratio: f64 = 1.0;
        let mut kin = KinematicsData::new(&robot);
        let mut shapes_at = |q: &[f64]| {
            update(&robot, &mut kin, q);
            placed(geometry, &kin).unwrap()
        };
        for _ in 0..60 {
            let q0 = random_q(&robot, &mut rng);
            let q1 = random_q(&robot, &mut rng);
            let dq: Vec<f64> = q0.iter().zip(&q1).map(|(a, b)| b - a).collect();
            let s0 = shapes_at(&q0);
            for t in [0.1, 0.5, 1.0] {
                let qt: Vec<f64> = q0.iter().zip(&dq).map(|(a, d)| a + t * d).collect();
                let dt: Vec<f64> = dq.iter().map(|d| t * d).collect();
                let st = shapes_at(&qt);
                for a in 0..n_links {
                    for b in a + 1..n_links {
                        let bound = radii.relative_displacement_bound(a, b, &dt);
                        let both =
                            radii.displacement_bound(a, &dt) + radii.displacement_bound(b, &dt);
                        assert!(bound <= both * (1.0 + 1e-12) + 1e-15, "{name}: ({a}, {b})");
                        if both > 0.0 {
                            smallest_ratio = smallest_ratio.min(bound / both);
                        }
                        let change = (distance_link_link(&s0[a], &s0[b])
                            - distance_link_link(&st[a], &st[b]))
                        .abs();
                        assert!(
                            change <= bound * (1.0 + 1e-9) + 1e-9,
                            "{name}: pair ({a}, {b}): distance changed {change} > bound {bound}"
                        );
                    }
                }
            }
            // The points of each link seen from each lower body.
            for a in 0..n_links {
                let low = bodies[a];
                let (p0, p1) = (
                    points_in_body(&robot, &q0, low),
                    points_in_body(&robot, &q1, low),
                );
                for b in 0..n_links {
                    if bodies[b] < low {
                        continue;
                    }
                    let moved = p0[b]
                        .iter()
                        .zip(&p1[b])
                        .map(|(x, y)| (x - y).norm())
                        .fold(0.0, f64::max);
                    let bound = radii.relative_displacement_bound(a, b, &dq);
                    assert!(
                        moved <= bound * (1.0 + 1e-9) + 1e-12,
                        "{name}: link {b} seen from body {low}: moved {moved} > bound {bound}"
                    );
                }
            }
        }
        if n_links > 2 && bodies.iter().max() > bodies.iter().min() {
            assert!(
                smallest_ratio < 0.7,
                "{name}: the relative bound drops nothing ({smallest_ratio})"
            );
        }
    }
}

/// The radii at a state and the bound over a piece from its two ends: no point moves
/// farther (measured on sub-pieces of random segments, with the radii at the sub-piece's
/// own ends), no pair's distance changes by more than the pair's share, the bound is never
/// above the configuration-free one, and on short pieces (as bisection makes them) on
/// average well below it.
#[test]
fn local_radii_bound_each_piece_and_tighten_the_free_bound() {
    use aloa_core::distance::distance_link_link;
    let mut rng = Rng::new(31);
    for (name, robot) in arms() {
        let radii = SweptRadii::new(&robot, robot.link_geometry());
        let geometry = robot.link_geometry();
        let (n_links, nj) = (geometry.len(), radii.n_joints());
        let mut kin = KinematicsData::new(&robot);
        let mut at = |q: &[f64]| {
            update(&robot, &mut kin, q);
            let shapes = placed(geometry, &kin).unwrap();
            let mut row = vec![0.0; n_links * nj];
            radii.radii_at(&kin, &shapes, &mut row);
            (shapes, row)
        };
        let (mut local_sum, mut free_sum) = (0.0, 0.0);
        for _ in 0..60 {
            let q0 = random_q(&robot, &mut rng);
            let q1 = random_q(&robot, &mut rng);
            // Pieces of a few sizes, as the bisection makes them.
            for scale in [1.0, 0.1, 0.01] {
                let qb: Vec<f64> = q0
                    .iter()
                    .zip(&q1)
                    .map(|(a, b)| a + scale * (b - a))
                    .collect();
                let dq: Vec<f64> = q0.iter().zip(&qb).map(|(a, b)| b - a).collect();
                let ((sa, ra), (sb, rb)) = (at(&q0), at(&qb));
                let mut inner = Vec::new();
                for t in [0.3, 0.7] {
                    let qt: Vec<f64> = q0.iter().zip(&dq).map(|(a, d)| a + t * d).collect();
                    inner.push((qt.clone(), at(&qt).0));
                }
                let pa = placed_points(&robot, &q0);
                for k in 0..n_links {
                    let row = k * nj..(k + 1) * nj;
                    let local =
                        radii.displacement_bound_at(k, 0, &dq, &ra[row.clone()], &rb[row.clone()]);
                    let free = radii.displacement_bound(k, &dq);
                    assert!(local <= free * (1.0 + 1e-12) + 1e-15, "{name}: link {k}");
                    if scale == 0.01 {
                        local_sum += local;
                        free_sum += free;
                    }
                    for (qt, _) in &inner {
                        let pt = placed_points(&robot, qt);
                        let moved = pa[k]
                            .iter()
                            .zip(&pt[k])
                            .map(|(x, y)| (x - y).norm())
                            .fold(0.0, f64::max);
                        assert!(
                            moved <= local * (1.0 + 1e-9) + 1e-12,
                            "{name}: link {k}, piece x{scale}: moved {moved} > local bound {local}"
                        );
                    }
                }
                for a in 0..n_links {
                    for b in a + 1..n_links {
                        let first = radii.first_joint_between(a, b);
                        let (row_a, row_b) = (a * nj..(a + 1) * nj, b * nj..(b + 1) * nj);
                        let bound = radii.displacement_bound_at(
                            a,
                            first,
                            &dq,
                            &ra[row_a.clone()],
                            &rb[row_a],
                        ) + radii.displacement_bound_at(
                            b,
                            first,
                            &dq,
                            &ra[row_b.clone()],
                            &rb[row_b],
                        );
                        let d0 = distance_link_link(&sa[a], &sa[b]);
                        for (_, st) in inner.iter().map(|(q, s)| (q, s)).chain([(&qb, &sb)]) {
                            let change = (d0 - distance_link_link(&st[a], &st[b])).abs();
                            assert!(
                                change <= bound * (1.0 + 1e-9) + 1e-9,
                                "{name}: pair ({a}, {b}): changed {change} > bound {bound}"
                            );
                        }
                    }
                }
            }
        }
        if free_sum > 0.0 {
            assert!(
                local_sum < 0.9 * free_sum,
                "{name}: the radii at the ends tighten nothing ({local_sum} vs {free_sum})"
            );
        }
    }
}
