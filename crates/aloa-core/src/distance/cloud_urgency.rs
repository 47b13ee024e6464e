//! How soon a link can reach a point cloud's points: the braking-aware distance `d − T·v`
//! that the barrier rule ranks a cloud's points by ([`selection`](super::selection), "Under
//! the barrier rule"), its lower bound over a box of the cloud's tree, and the tangent
//! planes of the points already picked, behind which the others are covered.
//!
//! `d` is the signed distance from the link to the point's ball, `v` the speed at which the
//! link approaches the point (relative to the cloud, which may move), `T` the link's
//! braking time ([`LinkMotion`]). Everything is in the cloud's frame.

use nalgebra::{Point3, Vector3};

use super::aabb::Aabb;
use super::cloud_points::CloudPoints;
use super::link::LinkShape;
use super::link_motion::LinkMotion;
use super::link_polytope::LinkPolytope;
use super::obstacle::Obstacle;
use super::query::contact_polytope_ball;

/// One link's urgency towards one cloud's points (module documentation).
pub(crate) enum Urgency<'a> {
    /// A capsule link, brought into the cloud's frame: its axis `a + t·d`, the relative
    /// velocities `wa`, `wb` of its ends, `inflate` its radius plus the points'.
    Capsule {
        a: Point3<f64>,
        d: Vector3<f64>,
        dd: f64,
        wa: Vector3<f64>,
        wb: Vector3<f64>,
        inflate: f64,
        t_brake: f64,
    },
    /// A polytope link: each point measured by the polytope–ball contact, boxes bounded
    /// through the link's bounding sphere and its fastest point.
    Polytope {
        link: &'a LinkPolytope,
        obstacle: &'a Obstacle,
        motion: &'a LinkMotion,
        radius: f64,
        center: Point3<f64>,
        reach: f64,
        fastest: f64,
        t_brake: f64,
    },
}

impl<'a> Urgency<'a> {
    /// `link` (world coordinates) moving as `motion`, against the points of `cloud`, the
    /// geometry of `obstacle`.
    pub fn new(
        obstacle: &'a Obstacle,
        cloud: &CloudPoints,
        link: &'a LinkShape,
        motion: &'a LinkMotion,
    ) -> Self {
        let pose = obstacle.pose();
        // The link's velocity relative to the cloud at a world point, in the cloud's frame.
        let relative = |p: &Point3<f64>| {
            pose.rotation
                .inverse_transform_vector(&(motion.point_velocity(p) - obstacle.point_velocity(p)))
        };
        let t_brake = motion.braking_time.max(0.0);
        match link {
            LinkShape::Capsule(world) => {
                let a = pose.inverse_transform_point(&world.a);
                let d = pose.inverse_transform_point(&world.b) - a;
                Self::Capsule {
                    a,
                    d,
                    dd: d.norm_squared(),
                    wa: relative(&world.a),
                    wb: relative(&world.b),
                    inflate: world.radius + cloud.radius(),
                    t_brake,
                }
            }
            LinkShape::Polytope(p) => {
                let (center, radius) = p.bounding_sphere();
                let spin = (motion.angular_velocity - obstacle.motion().angular_velocity).norm();
                Self::Polytope {
                    link: p,
                    obstacle,
                    motion,
                    radius: cloud.radius(),
                    center: pose.inverse_transform_point(&center),
                    reach: radius + cloud.radius(),
                    fastest: relative(&center).norm() + spin * radius,
                    t_brake,
                }
            }
        }
    }

    /// `d − T·v` of the point `p`.
    pub fn metric(&self, p: &Point3<f64>) -> f64 {
        match self {
            Self::Capsule {
                a,
                d,
                dd,
                wa,
                wb,
                inflate,
                t_brake,
            } => {
                let t = if *dd > 1e-24 {
                    ((p - a).dot(d) / dd).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let diff = a + d * t - p;
                let rho = diff.norm();
                let w = wa + (wb - wa) * t;
                let speed = if rho > 0.0 {
                    (-diff.dot(&w) / rho).max(0.0)
                } else {
                    w.norm()
                };
                rho - inflate - t_brake * speed
            }
            Self::Polytope {
                link,
                obstacle,
                motion,
                radius,
                t_brake,
                ..
            } => {
                let world = obstacle.pose() * p;
                let contact = contact_polytope_ball(link, &world, *radius);
                let w = motion.point_velocity(&contact.link_point)
                    - obstacle.point_velocity(&contact.link_point);
                contact.distance - t_brake * (-contact.normal.dot(&w)).max(0.0)
            }
        }
    }

    /// A lower bound of [`metric`](Self::metric) over the box `b`: its distance, less `T`
    /// times the largest approach speed towards it.
    pub fn bound(&self, b: &Aabb) -> f64 {
        match self {
            Self::Capsule {
                a,
                d,
                dd,
                wa,
                wb,
                inflate,
                t_brake,
            } => {
                let (center, half) = (b.center(), (b.max - b.min) * 0.5);
                let r = half.norm();
                // Every point of the box has its closest axis point in the box's clamped
                // projection [t₀, t₁]: the bounds need only that piece of the axis.
                let (t0, t1) = if *dd > 1e-24 {
                    let mid = (center - a).dot(d) / dd;
                    let spread = d.abs().dot(&half) / dd;
                    (
                        (mid - spread).clamp(0.0, 1.0),
                        (mid + spread).clamp(0.0, 1.0),
                    )
                } else {
                    (0.0, 0.0)
                };
                let (x0, x1) = (a + d * t0, a + d * t1);
                let (w0, w1) = (wa + (wb - wa) * t0, wa + (wb - wa) * t1);
                let core = b.segment_lower_bound(&x0, &x1, &Aabb::of_segment(&x0, &x1));
                // (P − X)·w(X) is linear along a rigid axis (d·(w_b − w_a) = 0) plus r|w|,
                // convex: its largest value over the box and the piece is at an end, and so
                // is |w|'s.
                let toward = ((center - x0).dot(&w0) + r * w0.norm())
                    .max((center - x1).dot(&w1) + r * w1.norm());
                let fastest = w0.norm().max(w1.norm());
                let speed = if toward <= 0.0 {
                    0.0
                } else if core > 0.0 {
                    (toward / core).min(fastest)
                } else {
                    fastest
                };
                core - inflate - t_brake * speed
            }
            Self::Polytope {
                center,
                reach,
                fastest,
                t_brake,
                ..
            } => b.distance_to_point(center) - reach - t_brake * fastest,
        }
    }
}

/// The tangent planes of the points picked for one link: a point `P` is covered by `(q, n)`
/// (`q` a picked point, `n` its pair's normal, in the cloud's frame) when
/// `n·(P − q) ≤ tolerance` — it lies behind, or at most `tolerance` in front of, the tangent
/// plane of `q`'s ball, so it is at least as far from the link as `q`, to the tolerance.
#[derive(Clone, Copy)]
pub(crate) struct Covers<'a> {
    pub planes: &'a [(Point3<f64>, Vector3<f64>)],
    pub tolerance: f64,
}

impl Covers<'_> {
    /// `true` if a picked point covers `p`.
    pub fn point(&self, p: &Point3<f64>) -> bool {
        self.planes
            .iter()
            .any(|(q, n)| n.dot(&(p - q)) <= self.tolerance)
    }

    /// `true` if one picked point covers the whole box `b`.
    pub fn aabb(&self, b: &Aabb) -> bool {
        let (c, h) = (b.center(), (b.max - b.min) * 0.5);
        self.planes
            .iter()
            .any(|(q, n)| n.dot(&(c - q)) + n.abs().dot(&h) <= self.tolerance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distance::bvh::Frontier;
    use crate::distance::cloud_points::CloudHit;
    use crate::distance::link::Capsule;
    use crate::distance::motion::ObstacleMotion;
    use crate::distance::query::contact_capsule_ball;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
        fn vector(&mut self, s: f64) -> Vector3<f64> {
            Vector3::new(
                self.uniform(-s, s),
                self.uniform(-s, s),
                self.uniform(-s, s),
            )
        }
    }

    /// Clouds of the kinds a scene has: a blob, a plane grid, a line of points (the window
    /// as points), duplicated points.
    fn cloud_points(kind: usize, n: usize, rng: &mut Rng) -> Vec<Point3<f64>> {
        let tilt = UnitQuaternion::from_scaled_axis(rng.vector(1.5));
        let side = (n as f64).sqrt().ceil() as usize;
        (0..n)
            .map(|i| match kind {
                0 => Point3::from(rng.vector(0.3)),
                1 => {
                    let (u, v) = ((i % side) as f64, (i / side) as f64);
                    tilt * Point3::new(
                        0.6 * u / side as f64 - 0.3,
                        0.6 * v / side as f64 - 0.3,
                        0.0,
                    )
                }
                2 => tilt * Point3::new(0.8 * i as f64 / n as f64 - 0.4, 0.0, 0.0),
                _ => Point3::new(0.01 * (i % 3) as f64, 0.0, 0.0),
            })
            .collect()
    }

    /// A random link near the cloud: a capsule or a cuboid.
    fn link(kind: usize, rng: &mut Rng) -> LinkShape {
        let a = Point3::from(rng.vector(0.4));
        if kind.is_multiple_of(2) {
            LinkShape::capsule(a, a + rng.vector(0.2), rng.uniform(0.0, 0.05))
        } else {
            let pose = Isometry3::from_parts(
                Translation3::from(a.coords),
                UnitQuaternion::from_scaled_axis(rng.vector(2.0)),
            );
            let half = Vector3::new(rng.uniform(0.01, 0.1), rng.uniform(0.01, 0.1), 0.03);
            LinkShape::Polytope(LinkPolytope::cuboid(pose, half).unwrap())
        }
    }

    fn motion(rng: &mut Rng) -> LinkMotion {
        LinkMotion {
            origin: Point3::from(rng.vector(0.3)),
            velocity: rng.vector(1.0),
            angular_velocity: rng.vector(2.0),
            braking_time: rng.uniform(0.0, 0.3),
        }
    }

    fn obstacle(points: Vec<Point3<f64>>, rng: &mut Rng) -> Obstacle {
        let pose = Isometry3::from_parts(
            Translation3::from(rng.vector(0.1)),
            UnitQuaternion::from_scaled_axis(rng.vector(1.0)),
        );
        let moving = ObstacleMotion {
            linear_velocity: rng.vector(0.3),
            angular_velocity: rng.vector(0.5),
            ..ObstacleMotion::default()
        };
        let n = points.len();
        Obstacle::point_cloud_with_capacity(points, rng.uniform(0.0, 0.02), n, pose)
            .unwrap()
            .with_motion(moving)
            .unwrap()
    }

    #[test]
    fn a_capsules_metric_is_its_distance_less_the_braking_time_times_the_approach_speed() {
        // Against the exact distance, differentiated along the relative motion (static
        // cloud at the identity: the link's ends move at their own velocities).
        let mut rng = Rng(3);
        for _ in 0..300 {
            let points = cloud_points(0, 4, &mut rng);
            let o = Obstacle::point_cloud(points.clone(), rng.uniform(0.0, 0.02)).unwrap();
            let shape = link(0, &mut rng);
            let m = motion(&mut rng);
            let u = Urgency::new(&o, o.cloud().unwrap(), &shape, &m);
            let c = shape.as_capsule().unwrap();
            let r = o.cloud().unwrap().radius();
            let h = 1e-7;
            for p in &points {
                let d = contact_capsule_ball(c, p, r).distance;
                let (a1, b1) = (
                    c.a + m.point_velocity(&c.a) * h,
                    c.b + m.point_velocity(&c.b) * h,
                );
                let d1 = contact_capsule_ball(&Capsule::new(a1, b1, c.radius), p, r).distance;
                let approach = (-(d1 - d) / h).max(0.0);
                let expected = d - m.braking_time * approach;
                assert!(
                    (u.metric(p) - expected).abs() < 1e-5,
                    "{} vs {expected}",
                    u.metric(p)
                );
            }
        }
    }

    #[test]
    fn the_bound_over_a_box_is_below_the_metric_of_every_point_in_it() {
        let mut rng = Rng(11);
        for trial in 0..400 {
            let o = obstacle(cloud_points(0, 8, &mut rng), &mut rng);
            let shape = link(trial, &mut rng);
            let m = motion(&mut rng);
            let u = Urgency::new(&o, o.cloud().unwrap(), &shape, &m);
            let center = Point3::from(rng.vector(0.4));
            let half = rng.vector(0.1).abs();
            let b = Aabb {
                min: center - half,
                max: center + half,
            };
            let lower = u.bound(&b);
            for _ in 0..200 {
                let p = center + half.component_mul(&rng.vector(1.0));
                assert!(lower <= u.metric(&p) + 1e-12, "{lower} > {}", u.metric(&p));
            }
        }
    }

    /// The picks by brute force: each time the point of least metric (ties: the smaller
    /// index) among those no picked point's tangent plane covers.
    fn brute_force_picks(
        o: &Obstacle,
        shape: &LinkShape,
        m: &LinkMotion,
        tolerance: f64,
        count: usize,
    ) -> Vec<u32> {
        let cloud = o.cloud().unwrap();
        let u = Urgency::new(o, cloud, shape, m);
        let points = match o.shape() {
            crate::distance::ObstacleShape::PointCloud { points, .. } => points.clone(),
            _ => unreachable!(),
        };
        let mut planes: Vec<(Point3<f64>, Vector3<f64>)> = Vec::new();
        let mut picks = Vec::new();
        for _ in 0..count {
            let covers = Covers {
                planes: &planes,
                tolerance,
            };
            let best = (0..points.len())
                .filter(|&i| !covers.point(&points[i]))
                .min_by(|&i, &j| {
                    u.metric(&points[i])
                        .total_cmp(&u.metric(&points[j]))
                        .then(i.cmp(&j))
                });
            let Some(i) = best else { break };
            let hit = CloudHit {
                distance: u.metric(&points[i]),
                index: i as u32,
                point: points[i],
            };
            let normal = o
                .pose()
                .rotation
                .inverse_transform_vector(&o.cloud_contact(shape, &hit).normal);
            planes.push((points[i], normal));
            picks.push(i as u32);
        }
        picks
    }

    #[test]
    fn the_best_first_picks_are_the_brute_force_picks_and_the_searches_one_by_one() {
        let mut rng = Rng(5);
        let mut frontier = Frontier::new();
        for trial in 0..600 {
            let kind = trial % 4;
            let n = [1, 7, 60, 400][(trial / 4) % 4];
            let o = obstacle(cloud_points(kind, n, &mut rng), &mut rng);
            let shape = link(trial / 16, &mut rng);
            let m = motion(&mut rng);
            let tolerance = [0.0, 0.001, 0.01][trial % 3];
            let count = 1 + trial % 9;
            let cloud = o.cloud().unwrap();
            let mut planes = Vec::with_capacity(count);
            let mut picks = Vec::with_capacity(count);
            o.cloud_urgent_picks(
                cloud,
                &shape,
                &m,
                tolerance,
                count,
                &mut frontier,
                &mut planes,
                &mut picks,
            );
            let got: Vec<u32> = picks.iter().map(|(h, _)| h.index).collect();
            assert_eq!(
                got,
                brute_force_picks(&o, &shape, &m, tolerance, count),
                "trial {trial}"
            );
            // The searches from the root, one per pick, agree (the fallback path).
            let mut one_by_one = Vec::new();
            let mut seq_planes: Vec<(Point3<f64>, Vector3<f64>)> = Vec::new();
            for _ in 0..count {
                let covers = Covers {
                    planes: &seq_planes,
                    tolerance,
                };
                let Some(hit) = o.cloud_most_urgent(cloud, &shape, &m, covers) else {
                    break;
                };
                let normal = o
                    .pose()
                    .rotation
                    .inverse_transform_vector(&o.cloud_contact(&shape, &hit).normal);
                seq_planes.push((hit.point, normal));
                one_by_one.push(hit);
            }
            assert_eq!(got, one_by_one.iter().map(|h| h.index).collect::<Vec<_>>());
            for ((hit, proximity), seq) in picks.iter().zip(&one_by_one) {
                assert_eq!(hit.distance, seq.distance);
                assert_eq!(proximity.distance, o.cloud_contact(&shape, seq).distance);
            }
        }
    }
}
