//! The broad phase never misses: on random scenes of hundreds of obstacles of every shape
//! and point clouds of thousands of points, `DistanceData::compute` (scene tree, cloud
//! trees, pair selection) gives exactly what brute force gives — every (link, obstacle)
//! pair computed, every cloud point measured by an independent point–segment distance,
//! the clustering and the cap applied literally as documented:
//!
//! * the minimum distance and its pair;
//! * the listed pairs below the cutoff, with and without a cap;
//! * the same after obstacles move far (a loosened tree) and clouds get new points;
//!
//! for capsule links and box links (against clouds measured by an independent box distance).

mod common;

use aloa_core::distance::{
    Capsule, DistanceData, LinkPolytope, LinkShape, Obstacle, ObstacleShape, PairSelection,
};
use aloa_core::Scene;
use common::geometry::ref_point_segment;
use common::Rng;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

fn point(rng: &mut Rng, half: f64) -> Point3<f64> {
    Point3::new(
        rng.uniform(-half, half),
        rng.uniform(-half, half),
        rng.uniform(-half, half) + 0.5,
    )
}

fn rotation(rng: &mut Rng) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(
        rng.uniform(-3.0, 3.0),
        rng.uniform(-1.5, 1.5),
        rng.uniform(-3.0, 3.0),
    )
}

/// A random cloud: a blob around a centre, so that links meet dense and sparse parts.
fn cloud_points(rng: &mut Rng, n: usize) -> Vec<Point3<f64>> {
    let c = point(rng, 0.6);
    let spread = rng.uniform(0.05, 0.4);
    (0..n)
        .map(|_| c + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * spread)
        .collect()
}

fn random_obstacle(rng: &mut Rng) -> Obstacle {
    let kind = rng.int(0, 8);
    let o = match kind {
        0 => Obstacle::point(point(rng, 1.0)),
        1 => {
            let a = point(rng, 1.0);
            Obstacle::segment(
                a,
                a + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.1,
            )
        }
        2 => Obstacle::sphere(point(rng, 1.0), rng.uniform(0.0, 0.08)),
        3 => {
            let a = point(rng, 1.0);
            let b = a + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.1;
            Obstacle::capsule(a, b, rng.uniform(0.0, 0.05))
        }
        4 => Obstacle::cuboid(
            Isometry3::from_parts(Translation3::from(point(rng, 1.0).coords), rotation(rng)),
            Vector3::new(
                rng.uniform(0.0, 0.1),
                rng.uniform(0.01, 0.1),
                rng.uniform(0.01, 0.1),
            ),
        ),
        5 => {
            let c = point(rng, 1.0);
            let pts = (0..rng.int(1, 9))
                .map(|_| c + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.05)
                .collect();
            Obstacle::convex_hull(pts)
        }
        6 => {
            let c = point(rng, 1.0);
            let pts = (0..rng.int(2, 6))
                .map(|_| c + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.2)
                .collect();
            Obstacle::window(pts)
        }
        _ => {
            // A small cloud in its own frame, with a pose.
            let m = rng.int(0, 40);
            let pts = cloud_points(rng, m);
            let pose = Isometry3::from_parts(
                Translation3::new(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0.0),
                rotation(rng),
            );
            Obstacle::point_cloud_with_capacity(pts, rng.uniform(0.0, 0.02), 64, pose)
        }
    };
    o.expect("random obstacles are valid")
}

/// Capsule links, and box links (a URDF `<box>`), some grown by a radius.
fn random_links(rng: &mut Rng) -> Vec<LinkShape> {
    (0..rng.int(1, 8))
        .map(|_| {
            let a = point(rng, 0.8);
            if rng.chance(0.25) {
                let pose = Isometry3::from_parts(Translation3::from(a.coords), rotation(rng));
                let h = Vector3::new(rng.uniform(0.01, 0.15), rng.uniform(0.01, 0.05), 0.03);
                let radius = if rng.chance(0.5) {
                    0.0
                } else {
                    rng.uniform(0.0, 0.03)
                };
                let link = LinkPolytope::cuboid(pose, h).unwrap().with_radius(radius);
                return LinkShape::Polytope(link);
            }
            let b = a + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.25;
            let radius = if rng.chance(0.3) {
                0.0
            } else {
                rng.uniform(0.0, 0.06)
            };
            LinkShape::capsule(a, b, radius)
        })
        .collect()
}

/// Signed distance from the point `p` to a link: the capsule's axis distance, or the box's
/// (negative inside: the depth to its nearest face), less the link's radius. Independent of
/// the library's queries.
fn link_point_distance(link: &LinkShape, p: &Point3<f64>) -> f64 {
    match link {
        LinkShape::Capsule(c) => ref_point_segment(p, &c.a, &c.b) - c.radius,
        LinkShape::Polytope(b) => {
            let h = b
                .half_extents()
                .expect("the test's polytope links are boxes");
            let l = b.pose().inverse_transform_point(p);
            let outside = Vector3::new(
                (l.x.abs() - h.x).max(0.0),
                (l.y.abs() - h.y).max(0.0),
                (l.z.abs() - h.z).max(0.0),
            );
            let inside = (h.x - l.x.abs()).min(h.y - l.y.abs()).min(h.z - l.z.abs());
            let d = if inside > 0.0 {
                -inside
            } else {
                outside.norm()
            };
            d - b.radius()
        }
        _ => unreachable!("capsules and boxes only"),
    }
}

/// One candidate of the brute force: (distance, link, obstacle, point).
type Cand = (f64, usize, usize, Option<usize>);

fn key(c: &Cand) -> (usize, usize, Option<usize>) {
    (c.1, c.2, c.3)
}

fn nearer(a: &Cand, b: &Cand) -> std::cmp::Ordering {
    a.0.total_cmp(&b.0).then(key(a).cmp(&key(b)))
}

/// Brute force: every pair, every cloud point; the documented clustering and cap.
fn brute(
    scene: &Scene,
    links: &[LinkShape],
    cutoff: f64,
    sel: &PairSelection,
) -> (Vec<Cand>, Option<Cand>) {
    let mut cands = Vec::new();
    let mut min: Option<Cand> = None;
    let consider = |c: Cand, min: &mut Option<Cand>| {
        if min.is_none_or(|m| nearer(&c, &m).is_lt()) {
            *min = Some(c);
        }
    };
    for (li, link) in links.iter().enumerate() {
        for (oi, o) in scene.obstacles().iter().enumerate() {
            if let ObstacleShape::PointCloud { points, radius } = o.shape() {
                let world: Vec<Point3<f64>> = points.iter().map(|p| o.pose() * p).collect();
                let mut d: Vec<Cand> = world
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (link_point_distance(link, p) - radius, li, oi, Some(k)))
                    .collect();
                d.sort_by(nearer);
                if let Some(first) = d.first() {
                    consider(*first, &mut min);
                }
                let mut kept: Vec<usize> = Vec::new();
                for c in d.iter().filter(|c| c.0 < cutoff) {
                    if kept.len() == sel.pairs_per_cloud {
                        break;
                    }
                    let p = world[c.3.unwrap()];
                    if kept
                        .iter()
                        .all(|&k| (world[k] - p).norm() >= sel.cluster_radius)
                    {
                        kept.push(c.3.unwrap());
                        cands.push(*c);
                    }
                }
            } else {
                let c = (o.contact(link).distance, li, oi, None);
                consider(c, &mut min);
                if c.0 < cutoff {
                    cands.push(c);
                }
            }
        }
    }
    if let Some(cap) = sel.max_pairs.filter(|&c| cands.len() > c) {
        // Each link's nearest, nearest links first, then the nearest others.
        let mut firsts: Vec<Cand> = (0..links.len())
            .filter_map(|l| {
                cands
                    .iter()
                    .filter(|c| c.1 == l)
                    .min_by(|a, b| nearer(a, b))
                    .copied()
            })
            .collect();
        firsts.sort_by(nearer);
        firsts.truncate(cap);
        let mut others: Vec<Cand> = cands
            .iter()
            .filter(|c| {
                !firsts.iter().any(|f| key(f) == key(c)) && {
                    // A link's nearest that did not fit is not an "other".
                    let l = c.1;
                    cands
                        .iter()
                        .filter(|d| d.1 == l)
                        .min_by(|a, b| nearer(a, b))
                        .is_none_or(|m| key(m) != key(c))
                }
            })
            .copied()
            .collect();
        others.sort_by(nearer);
        others.truncate(cap - firsts.len().min(cap));
        cands = firsts.into_iter().chain(others).collect();
    }
    cands.sort_by_key(key);
    (cands, min)
}

/// Checks `data` (kept across calls, so the search seeded by the last minimum is tested
/// too) against the brute force.
fn check(scene: &Scene, links: &[LinkShape], cutoff: f64, data: &mut DistanceData, what: &str) {
    let sel = *data.selection();
    data.compute(scene, links, cutoff).unwrap();
    let (want, want_min) = brute(scene, links, cutoff, &sel);
    let got: Vec<Cand> = data
        .pairs()
        .iter()
        .map(|p| (p.proximity.distance, p.link, p.obstacle, p.point))
        .collect();
    let ctx = format!("{what}: cutoff {cutoff}, {sel:?}");
    assert_eq!(
        got.iter().map(key).collect::<Vec<_>>(),
        want.iter().map(key).collect::<Vec<_>>(),
        "{ctx}: listed pairs differ"
    );
    for (g, w) in got.iter().zip(&want) {
        assert!((g.0 - w.0).abs() <= 1e-12, "{ctx}: {g:?} vs {w:?}");
    }
    match (data.min_pair(), want_min) {
        (None, None) => assert_eq!(data.min_distance(), f64::INFINITY),
        (Some(p), Some(w)) => {
            assert!(
                (p.proximity.distance - w.0).abs() <= 1e-12,
                "{ctx}: min {} vs brute force {}",
                p.proximity.distance,
                w.0
            );
            // The pair holding the minimum is the same one (ties are measure zero here).
            assert_eq!((p.link, p.obstacle, p.point), key(&w), "{ctx}: min pair");
            assert_eq!(data.min_distance(), p.proximity.distance);
        }
        (got, want) => panic!("{ctx}: min pair {got:?} vs brute force {want:?}"),
    }
    assert!(
        data.pairs().len() <= data.max_pairs(),
        "{ctx}: over the cap"
    );
}

const SELECTIONS: [PairSelection; 4] = [
    PairSelection {
        max_pairs: None,
        cluster_radius: 0.05,
        pairs_per_cloud: 4,
        ..PairSelection::DEFAULT
    },
    PairSelection {
        max_pairs: Some(1),
        cluster_radius: 0.0,
        pairs_per_cloud: 1,
        ..PairSelection::DEFAULT
    },
    PairSelection {
        max_pairs: Some(3),
        cluster_radius: 0.1,
        pairs_per_cloud: 2,
        ..PairSelection::DEFAULT
    },
    PairSelection {
        max_pairs: Some(12),
        cluster_radius: 0.02,
        pairs_per_cloud: 6,
        ..PairSelection::DEFAULT
    },
];

#[test]
fn broad_phase_matches_brute_force_on_random_scenes() {
    let mut rng = Rng::new(16);
    for case in 0..12 {
        let n = [1, 3, 40, 300][case % 4];
        let mut obstacles: Vec<Obstacle> = (0..n).map(|_| random_obstacle(&mut rng)).collect();
        // One dense cloud per scene.
        obstacles.push(
            Obstacle::point_cloud_with_capacity(
                cloud_points(&mut rng, 2000),
                0.01,
                3000,
                Isometry3::identity(),
            )
            .unwrap(),
        );
        let mut scene = Scene::new(obstacles);
        let links = random_links(&mut rng);
        let mut data: Vec<DistanceData> = SELECTIONS
            .iter()
            .map(|&s| DistanceData::with_selection(links.len(), &scene, s).unwrap())
            .collect();
        for (k, cutoff) in [0.0, 0.05, 0.12, 0.4, f64::INFINITY]
            .into_iter()
            .enumerate()
        {
            check(&scene, &links, cutoff, &mut data[(case + k) % 4], "fresh");
        }
        // Move a third of the obstacles far (the tree keeps its shape and loosens), give
        // every cloud new points (fewer, more, none).
        for i in 0..scene.len() {
            if rng.chance(0.33) {
                let pose = Isometry3::from_parts(
                    Translation3::from(Vector3::new(rng.normal(), rng.normal(), rng.normal())),
                    rotation(&mut rng),
                );
                scene.set_pose(i, pose).unwrap();
            }
            if scene.obstacles()[i].is_point_cloud() {
                let m = [0, 5, 500, 2500][rng.int(0, 3)];
                let pts = cloud_points(&mut rng, m);
                scene.set_points(i, &pts).unwrap();
            }
        }
        for (k, cutoff) in [0.0, 0.12, f64::INFINITY].into_iter().enumerate() {
            check(
                &scene,
                &links,
                cutoff,
                &mut data[(case + k + 1) % 4],
                "moved",
            );
        }
        scene.rebuild_index();
        check(&scene, &links, 0.12, &mut data[case % 4], "rebuilt");
        // The links move too: every workspace's last minimum is now a stale seed.
        let moved: Vec<LinkShape> = (0..links.len())
            .map(|_| random_links(&mut rng).swap_remove(0))
            .collect();
        for d in &mut data {
            check(&scene, &moved, 0.0, d, "links moved");
        }
    }
}

#[test]
fn far_scene_finds_the_minimum_beyond_the_cutoff() {
    // Nothing within the cutoff: the minimum comes from the nearest search.
    let mut rng = Rng::new(3);
    let mut obstacles: Vec<Obstacle> = (0..500)
        .map(|_| {
            let c = Point3::new(
                rng.uniform(2.0, 4.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(0.0, 1.0),
            );
            Obstacle::sphere(c, 0.05).unwrap()
        })
        .collect();
    let far: Vec<Point3<f64>> = (0..1000)
        .map(|_| Point3::new(rng.uniform(-4.0, -2.0), rng.uniform(-1.0, 1.0), 0.5))
        .collect();
    obstacles.push(Obstacle::point_cloud(far, 0.0).unwrap());
    let scene = Scene::new(obstacles);
    let links = vec![
        LinkShape::segment(Point3::new(0.0, 0.0, 0.0), Point3::new(0.0, 0.0, 0.45)),
        LinkShape::capsule(
            Point3::new(0.0, 0.0, 0.45),
            Point3::new(0.3, 0.0, 0.8),
            0.04,
        ),
    ];
    for sel in SELECTIONS {
        let mut data = DistanceData::with_selection(links.len(), &scene, sel).unwrap();
        check(&scene, &links, 0.12, &mut data, "far");
        check(&scene, &links, 0.0, &mut data, "far");
    }
}

#[test]
fn point_cloud_errors_leave_the_scene_unchanged() {
    let mut scene = Scene::new(vec![
        Obstacle::sphere(Point3::origin(), 0.1).unwrap(),
        Obstacle::point_cloud(vec![Point3::new(1.0, 0.0, 0.0)], 0.0).unwrap(),
    ]);
    let before = scene.obstacles()[1].shape().clone();
    let nan = [Point3::new(f64::NAN, 0.0, 0.0)];
    assert!(matches!(
        scene.set_points(0, &[Point3::origin()]),
        Err(aloa_core::SceneError::NotAPointCloud { obstacle: 0 })
    ));
    assert!(matches!(
        scene.set_points(1, &nan),
        Err(aloa_core::SceneError::NonFinite { .. })
    ));
    assert!(matches!(
        scene.set_points(7, &[]),
        Err(aloa_core::SceneError::IndexOutOfRange { index: 7, len: 2 })
    ));
    assert_eq!(scene.obstacles()[1].shape(), &before);
    assert!(Obstacle::point_cloud(vec![Point3::origin()], -0.1).is_err());
    assert!(Obstacle::point_cloud(nan.to_vec(), 0.0).is_err());
    // An empty cloud is a valid obstacle that is never near anything.
    let empty = Obstacle::point_cloud(Vec::new(), 0.0).unwrap();
    let link = LinkShape::segment(Point3::origin(), Point3::new(0.0, 0.0, 1.0));
    assert_eq!(empty.distance(&link), f64::INFINITY);
    let scene = Scene::new(vec![empty]);
    let mut data = DistanceData::new(1, &scene);
    data.compute(&scene, std::slice::from_ref(&link), f64::INFINITY)
        .unwrap();
    assert!(data.pairs().is_empty() && data.min_pair().is_none());
    // A selection out of range is refused by name.
    let bad = PairSelection {
        max_pairs: Some(0),
        ..PairSelection::default()
    };
    assert!(DistanceData::with_selection(1, &scene, bad).is_err());
}

/// Found by the random-scene property test: two balls, one capsule link, nothing within
/// the cutoff. The nearer ball's own box bound (0.22 m away) is under the cutoff of
/// 0.12 m, but the bound of a tree box that holds it is not, so the first traversal never
/// measured it; the minimum search then took it as measured and skipped it, reporting
/// the farther ball (0.61 m) as the minimum.
#[test]
fn the_minimum_beyond_the_cutoff_is_the_true_minimum_when_a_box_bound_is_not_monotone() {
    let scene = Scene::new(vec![
        Obstacle::sphere(
            Point3::new(
                0.07587063801084375,
                0.20498336161208217,
                -0.15826989279480916,
            ),
            0.08480045915076853,
        )
        .unwrap(),
        Obstacle::sphere(
            Point3::new(
                0.5333098961066873,
                -0.043081700325721305,
                -0.1584103203913407,
            ),
            0.21272891205814243,
        )
        .unwrap(),
    ]);
    let link = LinkShape::from(Capsule::new(
        Point3::new(0.5424847124056044, -0.20268334003203145, 0.5902994800763887),
        Point3::new(0.2956694803977071, -0.5485777360420897, -0.1866671335709035),
        0.046065386320915745,
    ));
    let brute = scene
        .obstacles()
        .iter()
        .map(|o| o.distance(&link))
        .fold(f64::INFINITY, f64::min);
    for cutoff in [0.0, 0.05, 0.12, 0.2, 0.3, f64::INFINITY] {
        let mut data = DistanceData::new(1, &scene);
        data.compute(&scene, std::slice::from_ref(&link), cutoff)
            .unwrap();
        assert_eq!(data.min_distance(), brute, "cutoff {cutoff}");
    }
}
