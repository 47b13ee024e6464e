//! After construction, `DistanceData::compute` and `Scene::set_pose` never touch the heap:
//! a counting global allocator sees no allocation in 1000 control steps.

mod common;

use aloa_core::distance::{DistanceData, LinkShape, Scene};
use common::alloc_counter::{allocations_during, Counting};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn compute_and_set_pose_do_not_allocate() {
    let mut scene = common::scenes::every_shape_scene(Isometry3::translation(-0.2, 0.0, 0.2));
    let base: Vec<Isometry3<f64>> = scene.obstacles().iter().map(|o| *o.pose()).collect();
    let chain = common::geometry::pa10_q0_chain();
    let mut links: [LinkShape; 4] = Default::default();
    let mut data = DistanceData::new(links.len(), &scene);

    let step =
        |k: usize, scene: &mut Scene, data: &mut DistanceData, links: &mut [LinkShape; 4]| {
            let t = k as f64 * 1e-3;
            let shift = Vector3::new(0.0, -0.15 + 0.3 * t, 0.02 * (6.0 * t).sin());
            for (i, link) in links.iter_mut().enumerate() {
                *link = LinkShape::capsule(chain[i] + shift, chain[i + 1] + shift, 0.01 * i as f64);
            }
            for (i, pose) in base.iter().enumerate() {
                let spin = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2 * t);
                let moved = Isometry3::from_parts(
                    Translation3::from(pose.translation.vector + Vector3::new(0.0, 0.0, 0.01 * t)),
                    spin * pose.rotation,
                );
                scene.set_pose(i, moved).unwrap();
            }
            // Alternate cutoffs so both the culled and the exact paths run.
            let cutoff = if k.is_multiple_of(2) {
                0.12
            } else {
                f64::INFINITY
            };
            data.compute(scene, links, cutoff).unwrap();
            assert!(data.min_distance().is_finite());
        };

    for k in 0..10 {
        step(k, &mut scene, &mut data, &mut links);
    }
    let n = allocations_during(|| {
        for k in 10..1010 {
            step(k, &mut scene, &mut data, &mut links);
        }
        // The error paths allocate nothing either.
        assert!(data.compute(&scene, &links[..3], 0.12).is_err());
        assert!(scene.set_pose(99, Isometry3::identity()).is_err());
    });
    assert_eq!(n, 0, "{n} allocations in 1000 steps");
    // The measurement itself works: an allocation on this thread is seen.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);
}

#[test]
fn point_clouds_and_many_obstacles_do_not_allocate() {
    use aloa_core::distance::{Obstacle, PairSelection};
    use nalgebra::Point3;
    let mut rng = common::Rng::new(9);
    let blob = |n: usize, rng: &mut common::Rng| -> Vec<Point3<f64>> {
        (0..n)
            .map(|_| {
                Point3::new(
                    rng.normal() * 0.2,
                    rng.normal() * 0.2,
                    0.6 + rng.normal() * 0.2,
                )
            })
            .collect()
    };
    let mut obstacles: Vec<Obstacle> = (0..500)
        .map(|_| {
            let c = Point3::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(0.0, 1.5),
            );
            Obstacle::sphere(c, 0.02).unwrap()
        })
        .collect();
    for _ in 0..2 {
        let first = blob(1000, &mut rng);
        obstacles.push(
            Obstacle::point_cloud_with_capacity(first, 0.01, 3000, Isometry3::identity()).unwrap(),
        );
    }
    let mut scene = Scene::new(obstacles);
    let frames: Vec<Vec<Point3<f64>>> = (0..4).map(|k| blob(1000 + 600 * k, &mut rng)).collect();
    let chain = common::geometry::pa10_q0_chain();
    let links: Vec<LinkShape> = (0..4)
        .map(|i| LinkShape::capsule(chain[i], chain[i + 1], 0.02))
        .collect();
    let selections = [
        PairSelection::uncapped(),
        PairSelection {
            max_pairs: Some(3),
            pairs_per_cloud: 4,
            ..PairSelection::default()
        },
    ];
    let mut data: Vec<DistanceData> = selections
        .iter()
        .map(|&s| DistanceData::with_selection(links.len(), &scene, s).unwrap())
        .collect();
    let step = |k: usize, scene: &mut Scene, data: &mut [DistanceData]| {
        for c in [500, 501] {
            scene.set_points(c, &frames[(k + c) % 4]).unwrap();
            let pose = Isometry3::translation(0.0, 0.0, 0.01 * (k % 7) as f64);
            scene.set_pose(c, pose).unwrap();
        }
        scene
            .set_pose(k % 500, Isometry3::translation(0.0, 0.0, 0.001))
            .unwrap();
        for (i, d) in data.iter_mut().enumerate() {
            let cutoff = [0.0, 0.12, f64::INFINITY][(k + i) % 3];
            d.compute(scene, &links, cutoff).unwrap();
            assert!(d.min_distance().is_finite());
        }
    };
    for k in 0..8 {
        step(k, &mut scene, &mut data);
    }
    let n = allocations_during(|| {
        for k in 8..208 {
            step(k, &mut scene, &mut data);
        }
        scene.rebuild_index();
    });
    assert_eq!(n, 0, "{n} allocations in 200 steps");
}
