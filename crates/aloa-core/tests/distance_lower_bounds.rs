//! `DistanceData::lower_bounds`, the certificate's per-slot distances, against every pair
//! measured one by one: each slot is a lower bound on its link's (or self pair's) exact
//! distance capped at the cutoff, and equal to it wherever the caller's need was not met
//! by the boxes' bound.

mod common;

use aloa_core::distance::{distance_link_link, DistanceData};
use aloa_core::kinematics::KinematicsData;
use common::planning::{arms, placed_at, random_q, random_scene};
use common::Rng;

#[test]
fn lower_bounds_bound_below_and_are_exact_where_needed() {
    let mut rng = Rng::new(19);
    let (mut exact_slots, mut box_slots) = (0, 0);
    for (name, robot) in arms() {
        let pairs = robot.self_collision().pairs().to_vec();
        let n = robot.link_geometry().len();
        for _ in 0..6 {
            let scene = random_scene(&mut rng, 6, 0.7);
            let data = DistanceData::new(n, &scene)
                .with_self_pairs(&pairs)
                .unwrap();
            let mut kin = KinematicsData::new(&robot);
            for _ in 0..30 {
                let q = random_q(&robot, &mut rng);
                let links = placed_at(&robot, &mut kin, &q);
                let cutoff = rng.uniform(0.02, 0.3);
                // The exact slots, capped at the cutoff.
                let mut truth: Vec<f64> = links
                    .iter()
                    .map(|l| {
                        scene
                            .obstacles()
                            .iter()
                            .map(|o| o.distance(l))
                            .fold(cutoff, f64::min)
                    })
                    .collect();
                truth.extend(
                    data.self_pairs()
                        .iter()
                        .map(|&(a, b)| distance_link_link(&links[a], &links[b]).min(cutoff)),
                );
                // Only valid states are certified: a penetrating pair has no lower bound
                // from its boxes.
                if truth.iter().any(|&d| d < 0.0) {
                    continue;
                }
                let needs: Vec<f64> = truth.iter().map(|_| rng.uniform(-0.05, 0.35)).collect();
                let mut out = vec![f64::NAN; truth.len()];
                data.lower_bounds(&scene, &links, cutoff, &needs, &mut out)
                    .unwrap();
                for (slot, ((&got, &want), &need)) in out.iter().zip(&truth).zip(&needs).enumerate()
                {
                    assert!(
                        got <= want + 1e-9,
                        "{name} slot {slot}: {got} above the exact {want}"
                    );
                    if got < need {
                        // Short of the need: it must be the exact distance.
                        assert!(
                            (got - want).abs() < 1e-9,
                            "{name} slot {slot}: {got} vs exact {want} under need {need}"
                        );
                        exact_slots += 1;
                    } else if (got - want).abs() > 1e-9 {
                        box_slots += 1;
                    }
                }
                let mut all_exact = vec![f64::NAN; truth.len()];
                let infinite = vec![f64::INFINITY; truth.len()];
                data.lower_bounds(&scene, &links, cutoff, &infinite, &mut all_exact)
                    .unwrap();
                for (got, want) in all_exact.iter().zip(&truth) {
                    assert!((got - want).abs() < 1e-9, "{name}: {got} vs exact {want}");
                }
            }
        }
    }
    // Both kinds of slot occur.
    assert!(
        exact_slots > 100 && box_slots > 100,
        "{exact_slots} exact, {box_slots} by boxes"
    );
}
