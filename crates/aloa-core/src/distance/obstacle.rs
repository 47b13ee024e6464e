//! Obstacles: a shape in its own frame plus a pose, with the world-space data the queries
//! need cached in buffers sized at construction, so moving an obstacle never allocates.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Segment, SupportMap};

use super::capsule_convex::{distance_capsule_support_map, ConvexScratch};
use super::capsule_primitive::{
    distance_capsule_ball, distance_capsule_capsule, distance_capsule_point,
    distance_capsule_polyline, distance_capsule_segment,
};
use super::convert::{point_from_glam, point_to_glam, pose_to_glam, vector_to_glam};
use super::error::SceneError;
use super::link::LinkCapsule;
use super::proximity::Proximity;

/// The shape of an obstacle, in the obstacle's own frame (its [`Obstacle::pose`] places it in
/// the world).
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleShape {
    /// A single point.
    Point(Point3<f64>),
    /// A line segment of zero thickness.
    Segment {
        /// First end point.
        a: Point3<f64>,
        /// Second end point.
        b: Point3<f64>,
    },
    /// A closed frame of edge segments (the paper's window), treated as one obstacle: its
    /// distance is that of the nearest edge. Vertices in order around the frame, at least 2
    /// (two vertices make a single edge).
    Window {
        /// The frame's corners, in order.
        vertices: Vec<Point3<f64>>,
    },
    /// A ball centred at the frame's origin.
    Sphere {
        /// Radius, `>= 0`.
        radius: f64,
    },
    /// A box centred at the frame's origin, aligned with its axes.
    Box {
        /// Half side lengths, each `>= 0`.
        half_extents: Vector3<f64>,
    },
    /// All points within `radius` of the segment `a`–`b`.
    Capsule {
        /// First end of the axis.
        a: Point3<f64>,
        /// Second end of the axis.
        b: Point3<f64>,
        /// Radius, `>= 0`.
        radius: f64,
    },
    /// The convex hull of a non-empty set of points. Point sets that span no volume (fewer
    /// than four points, or all coplanar) are still accepted: the hull is then flat or a
    /// segment or a point, queried through the same support map.
    ConvexHull {
        /// The points whose hull is the obstacle.
        points: Vec<Point3<f64>>,
    },
}

/// The parry shapes and world-space caches behind an obstacle.
#[derive(Debug, Clone)]
enum Geometry {
    Point {
        world: Point3<f64>,
    },
    Segment {
        local: Segment,
        world: [Point3<f64>; 2],
    },
    /// World vertices; the local ones live in the `ObstacleShape`. Same length, so a pose
    /// change rewrites it in place.
    Window {
        world: Vec<Point3<f64>>,
    },
    Sphere {
        ball: Ball,
        center: Point3<f64>,
    },
    Capsule {
        local: Capsule,
        world: [Point3<f64>; 2],
    },
    Box {
        cuboid: Cuboid,
    },
    Hull {
        hull: Hull,
    },
}

#[derive(Debug, Clone)]
enum Hull {
    Polyhedron(ConvexPolyhedron),
    /// Points spanning no volume: no polyhedron exists, but the support map is the same.
    Flat(PointCloud),
}

#[derive(Debug, Clone)]
struct PointCloud(Vec<Vector>);

impl SupportMap for PointCloud {
    #[inline]
    fn local_support_point(&self, dir: Vector) -> Vector {
        parry3d_f64::utils::point_cloud_support_point(dir, &self.0)
    }
}

/// One obstacle of a [`Scene`](super::Scene): its shape, its pose in the world, and cached
/// world-space data.
#[derive(Debug, Clone)]
pub struct Obstacle {
    shape: ObstacleShape,
    pose: Isometry3<f64>,
    parry_pose: Pose,
    geometry: Geometry,
    bound_local: Point3<f64>,
    bound_radius: f64,
    bound_world: Point3<f64>,
}

fn finite_point(p: &Point3<f64>, what: &'static str) -> Result<(), SceneError> {
    if p.coords.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(SceneError::NonFinite { what })
    }
}

fn valid_radius(r: f64, what: &'static str) -> Result<(), SceneError> {
    if !r.is_finite() {
        Err(SceneError::NonFinite { what })
    } else if r < 0.0 {
        Err(SceneError::Negative { what, value: r })
    } else {
        Ok(())
    }
}

pub(crate) fn pose_is_finite(pose: &Isometry3<f64>) -> bool {
    pose.translation.vector.iter().all(|x| x.is_finite())
        && pose.rotation.coords.iter().all(|x| x.is_finite())
}

/// A sphere around `points`, centred at their centroid: the centroid lies inside their
/// convex hull, so it also serves as an interior point of hull obstacles.
fn bounding_sphere(points: &[Point3<f64>]) -> (Point3<f64>, f64) {
    let sum = points.iter().fold(Vector3::zeros(), |s, p| s + p.coords);
    let c = Point3::from(sum / points.len() as f64);
    let r = points.iter().map(|p| (p - c).norm()).fold(0.0, f64::max);
    (c, r)
}

impl Obstacle {
    /// An obstacle of `shape` placed at `pose`.
    ///
    /// # Arguments
    /// * `shape` — the shape in the obstacle's own frame.
    /// * `pose` — the frame's pose in the world.
    ///
    /// # Returns
    /// The obstacle, or a [`SceneError`] if a number is not finite, a radius or half extent is
    /// negative, a window has fewer than 2 vertices, or a hull has no point.
    ///
    /// # Performance
    /// Allocates the world-space buffers (and builds the convex polyhedron of a hull) once;
    /// later pose changes reuse them.
    pub fn new(shape: ObstacleShape, pose: Isometry3<f64>) -> Result<Self, SceneError> {
        if !pose_is_finite(&pose) {
            return Err(SceneError::NonFinite { what: "pose" });
        }
        let (geometry, (bound_local, bound_radius)) = match &shape {
            ObstacleShape::Point(p) => {
                finite_point(p, "point")?;
                (Geometry::Point { world: *p }, (*p, 0.0))
            }
            ObstacleShape::Segment { a, b } => {
                finite_point(a, "segment end")?;
                finite_point(b, "segment end")?;
                let local = Segment::new(point_to_glam(a), point_to_glam(b));
                (
                    Geometry::Segment {
                        local,
                        world: [*a, *b],
                    },
                    (nalgebra::center(a, b), 0.5 * (b - a).norm()),
                )
            }
            ObstacleShape::Window { vertices } => {
                if vertices.len() < 2 {
                    return Err(SceneError::TooFewVertices {
                        got: vertices.len(),
                    });
                }
                for v in vertices {
                    finite_point(v, "window vertex")?;
                }
                (
                    Geometry::Window {
                        world: vertices.clone(),
                    },
                    bounding_sphere(vertices),
                )
            }
            ObstacleShape::Sphere { radius } => {
                valid_radius(*radius, "sphere radius")?;
                (
                    Geometry::Sphere {
                        ball: Ball::new(*radius),
                        center: Point3::origin(),
                    },
                    (Point3::origin(), *radius),
                )
            }
            ObstacleShape::Box { half_extents } => {
                for h in half_extents.iter() {
                    valid_radius(*h, "box half extent")?;
                }
                (
                    Geometry::Box {
                        cuboid: Cuboid::new(vector_to_glam(half_extents)),
                    },
                    (Point3::origin(), half_extents.norm()),
                )
            }
            ObstacleShape::Capsule { a, b, radius } => {
                finite_point(a, "capsule end")?;
                finite_point(b, "capsule end")?;
                valid_radius(*radius, "capsule radius")?;
                let local = Capsule::new(point_to_glam(a), point_to_glam(b), *radius);
                (
                    Geometry::Capsule {
                        local,
                        world: [*a, *b],
                    },
                    (nalgebra::center(a, b), 0.5 * (b - a).norm() + radius),
                )
            }
            ObstacleShape::ConvexHull { points } => {
                if points.is_empty() {
                    return Err(SceneError::EmptyHull);
                }
                for p in points {
                    finite_point(p, "hull point")?;
                }
                let glam: Vec<Vector> = points.iter().map(point_to_glam).collect();
                let hull = match ConvexPolyhedron::from_convex_hull(&glam) {
                    Some(poly) => Hull::Polyhedron(poly),
                    None => Hull::Flat(PointCloud(glam)),
                };
                (Geometry::Hull { hull }, bounding_sphere(points))
            }
        };
        let mut obstacle = Self {
            shape,
            pose,
            parry_pose: pose_to_glam(&pose),
            geometry,
            bound_local,
            bound_radius,
            bound_world: bound_local,
        };
        obstacle.update_world();
        Ok(obstacle)
    }

    /// A point obstacle at `p` (world coordinates, identity pose).
    pub fn point(p: Point3<f64>) -> Result<Self, SceneError> {
        Self::new(ObstacleShape::Point(p), Isometry3::identity())
    }

    /// A segment obstacle `a`–`b` (world coordinates, identity pose).
    pub fn segment(a: Point3<f64>, b: Point3<f64>) -> Result<Self, SceneError> {
        Self::new(ObstacleShape::Segment { a, b }, Isometry3::identity())
    }

    /// A window frame through `vertices`, in order (world coordinates, identity pose).
    pub fn window(vertices: Vec<Point3<f64>>) -> Result<Self, SceneError> {
        Self::new(ObstacleShape::Window { vertices }, Isometry3::identity())
    }

    /// A ball of `radius` centred at `center` (its pose is the translation to `center`).
    pub fn sphere(center: Point3<f64>, radius: f64) -> Result<Self, SceneError> {
        Self::new(
            ObstacleShape::Sphere { radius },
            Isometry3::translation(center.x, center.y, center.z),
        )
    }

    /// A box with the given half extents, centred and oriented by `pose`.
    pub fn cuboid(pose: Isometry3<f64>, half_extents: Vector3<f64>) -> Result<Self, SceneError> {
        Self::new(ObstacleShape::Box { half_extents }, pose)
    }

    /// A capsule of `radius` around `a`–`b` (world coordinates, identity pose).
    pub fn capsule(a: Point3<f64>, b: Point3<f64>, radius: f64) -> Result<Self, SceneError> {
        Self::new(
            ObstacleShape::Capsule { a, b, radius },
            Isometry3::identity(),
        )
    }

    /// The convex hull of `points` (world coordinates, identity pose).
    pub fn convex_hull(points: Vec<Point3<f64>>) -> Result<Self, SceneError> {
        Self::new(ObstacleShape::ConvexHull { points }, Isometry3::identity())
    }

    /// The shape, in the obstacle's own frame.
    pub fn shape(&self) -> &ObstacleShape {
        &self.shape
    }

    /// The pose of the obstacle's frame in the world.
    pub fn pose(&self) -> &Isometry3<f64> {
        &self.pose
    }

    /// A sphere containing the obstacle, world coordinates: `(centre, radius)`.
    pub fn bounding_sphere(&self) -> (Point3<f64>, f64) {
        (self.bound_world, self.bound_radius)
    }

    /// The window's corners in world coordinates (`None` for other shapes).
    pub fn window_vertices(&self) -> Option<&[Point3<f64>]> {
        match &self.geometry {
            Geometry::Window { world } => Some(world),
            _ => None,
        }
    }

    /// `true` for shapes queried by GJK (box, hull), whose distance is worth culling.
    pub(crate) fn uses_gjk(&self) -> bool {
        matches!(self.geometry, Geometry::Box { .. } | Geometry::Hull { .. })
    }

    /// Moves the obstacle; the caller has checked that `pose` is finite.
    pub(crate) fn set_pose_unchecked(&mut self, pose: Isometry3<f64>) {
        self.pose = pose;
        self.parry_pose = pose_to_glam(&pose);
        self.update_world();
    }

    /// Rewrites the world-space caches from the local shape and the pose, in place.
    fn update_world(&mut self) {
        let pose = &self.pose;
        self.bound_world = pose * self.bound_local;
        match (&mut self.geometry, &self.shape) {
            (Geometry::Point { world }, ObstacleShape::Point(p)) => *world = pose * p,
            (Geometry::Segment { local, world }, _) => {
                *world = [
                    pose * point_from_glam(local.a),
                    pose * point_from_glam(local.b),
                ];
            }
            (Geometry::Window { world }, ObstacleShape::Window { vertices }) => {
                for (w, v) in world.iter_mut().zip(vertices) {
                    *w = pose * v;
                }
            }
            (Geometry::Sphere { center, .. }, _) => *center = Point3::from(pose.translation.vector),
            (Geometry::Capsule { local, world }, _) => {
                *world = [
                    pose * point_from_glam(local.segment.a),
                    pose * point_from_glam(local.segment.b),
                ];
            }
            // Box and hull are queried in their own frame through `parry_pose`.
            _ => {}
        }
    }

    /// Signed distance from `link` to this obstacle, with witnesses.
    ///
    /// # Arguments
    /// * `link` — the link capsule, world coordinates.
    /// * `scratch` — GJK/EPA buffers, used by boxes and hulls only.
    ///
    /// # Returns
    /// The [`Proximity`]: closed forms for point, segment, window, sphere and capsule; GJK
    /// (EPA on penetration) for box and hull.
    ///
    /// # Performance
    /// Closed forms: 5–20 ns per segment pair (one per window edge). GJK: a few hundred ns.
    /// Never allocates, except possibly EPA's first penetration (see [`ConvexScratch`]).
    pub fn distance_to_link(&self, link: &LinkCapsule, scratch: &mut ConvexScratch) -> Proximity {
        match &self.geometry {
            Geometry::Point { world } => distance_capsule_point(link, world),
            Geometry::Segment { world, .. } => distance_capsule_segment(link, &world[0], &world[1]),
            Geometry::Window { world } => distance_capsule_polyline(link, world, true),
            Geometry::Sphere { ball, center } => distance_capsule_ball(link, center, ball.radius),
            Geometry::Capsule { local, world } => {
                distance_capsule_capsule(link, &world[0], &world[1], local.radius)
            }
            Geometry::Box { cuboid } => distance_capsule_support_map(
                link,
                cuboid,
                &self.parry_pose,
                &self.bound_world,
                scratch,
            ),
            Geometry::Hull {
                hull: Hull::Polyhedron(poly),
            } => distance_capsule_support_map(
                link,
                poly,
                &self.parry_pose,
                &self.bound_world,
                scratch,
            ),
            Geometry::Hull {
                hull: Hull::Flat(cloud),
            } => distance_capsule_support_map(
                link,
                cloud,
                &self.parry_pose,
                &self.bound_world,
                scratch,
            ),
        }
    }

    /// Runs one penetrating query so that EPA's buffers are warm (box and hull only).
    pub(crate) fn warm_up(&self, scratch: &mut ConvexScratch) {
        use super::capsule_convex::warm_up;
        match &self.geometry {
            Geometry::Box { cuboid } => {
                warm_up(cuboid, &self.parry_pose, &self.bound_world, scratch)
            }
            Geometry::Hull {
                hull: Hull::Polyhedron(p),
            } => warm_up(p, &self.parry_pose, &self.bound_world, scratch),
            Geometry::Hull {
                hull: Hull::Flat(c),
            } => warm_up(c, &self.parry_pose, &self.bound_world, scratch),
            _ => {}
        }
    }
}
