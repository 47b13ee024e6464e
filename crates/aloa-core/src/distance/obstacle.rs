//! Obstacles: a shape in its own frame plus a pose, with the world-space data the queries
//! need cached in buffers sized at construction, so moving an obstacle never allocates.

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::{Ball, Capsule as ParryCapsule, ConvexPolyhedron, Cuboid, Segment};

use super::capsule_convex::{box_axes, contact_capsule_polytope, SatAxes};
use super::capsule_primitive::{
    contact_capsule_ball, contact_capsule_capsule, contact_capsule_point, contact_capsule_polyline,
    contact_capsule_segment,
};
use super::convert::{
    point_from_glam, point_to_glam, pose_to_glam, vector_from_glam, vector_to_glam,
};
use super::error::SceneError;
use super::link::{Capsule, LinkShape};
use super::link_polytope::{LinkPolytope, PointCloud, PolytopeKind};
use super::motion::ObstacleMotion;
use super::polytope_polytope::{contact_polytope_polytope, swapped, PlacedPolytope};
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
    /// The convex hull of a non-empty set of points. Point sets that span no volume are
    /// accepted too: their hull is a flat polygon, a segment or a point, and is queried as
    /// such.
    ConvexHull {
        /// The points whose hull is the obstacle.
        points: Vec<Point3<f64>>,
    },
}

/// The parry shapes and world-space caches behind an obstacle.
#[derive(Debug, Clone)]
enum Geometry {
    Point {
        local: Point3<f64>,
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
        local: ParryCapsule,
        world: [Point3<f64>; 2],
    },
    /// Box and hulls with volume or flat: GJK outside, separating axes inside.
    Polytope(Box<Polytope>),
}

#[derive(Debug, Clone)]
struct Polytope {
    shape: PolytopeShape,
    /// Candidate separating axes in the obstacle's frame (face normals, edge directions)
    /// and their world-frame copies, rewritten in place on a pose change.
    local_faces: Vec<Vector3<f64>>,
    local_edges: Vec<Vector3<f64>>,
    world_faces: Vec<Vector3<f64>>,
    world_edges: Vec<Vector3<f64>>,
}

#[derive(Debug, Clone)]
enum PolytopeShape {
    Cuboid(Cuboid),
    Polyhedron(ConvexPolyhedron),
    /// Coplanar hull points: no polyhedron exists, but the support map is the same.
    Flat(PointCloud),
}

impl Polytope {
    fn new(shape: PolytopeShape, faces: Vec<Vector3<f64>>, edges: Vec<Vector3<f64>>) -> Self {
        Self {
            shape,
            world_faces: faces.clone(),
            world_edges: edges.clone(),
            local_faces: faces,
            local_edges: edges,
        }
    }

    fn update_world(&mut self, pose: &Isometry3<f64>) {
        for (w, l) in self.world_faces.iter_mut().zip(&self.local_faces) {
            *w = pose.rotation * l;
        }
        for (w, l) in self.world_edges.iter_mut().zip(&self.local_edges) {
            *w = pose.rotation * l;
        }
    }

    fn axes(&self) -> SatAxes<'_> {
        SatAxes {
            faces: &self.world_faces,
            edges: &self.world_edges,
        }
    }
}

/// The geometry of the hull of `points` (non-empty, finite), by the dimension they span:
/// a point, a segment between the extreme points, a flat polygon, or a polyhedron.
fn hull_geometry(points: &[Point3<f64>]) -> Geometry {
    let p0 = points[0];
    let far = points
        .iter()
        .max_by(|a, b| {
            (*a - p0)
                .norm_squared()
                .total_cmp(&(*b - p0).norm_squared())
        })
        .copied()
        .unwrap_or(p0);
    let u = far - p0;
    let scale = u.norm();
    if scale <= 1e-12 {
        return Geometry::Point {
            local: p0,
            world: p0,
        };
    }
    let u = u / scale;
    let off_line = points
        .iter()
        .map(|p| (p - p0).cross(&u))
        .max_by(|a, b| a.norm_squared().total_cmp(&b.norm_squared()))
        .unwrap_or_else(Vector3::zeros);
    if off_line.norm() <= 1e-12 * scale.max(1.0) {
        // Collinear: the segment between the extreme projections on the line.
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let t = (p - p0).dot(&u);
                (lo.min(t), hi.max(t))
            });
        let (a, b) = (p0 + u * lo, p0 + u * hi);
        return Geometry::Segment {
            local: Segment::new(point_to_glam(&a), point_to_glam(&b)),
            world: [a, b],
        };
    }
    let glam: Vec<Vector> = points.iter().map(point_to_glam).collect();
    if let Some(poly) = ConvexPolyhedron::from_convex_hull(&glam) {
        let faces = poly
            .faces()
            .iter()
            .map(|f| vector_from_glam(f.normal))
            .collect();
        let edges = poly
            .edges()
            .iter()
            .map(|e| vector_from_glam(e.dir))
            .collect();
        return Geometry::Polytope(Box::new(Polytope::new(
            PolytopeShape::Polyhedron(poly),
            faces,
            edges,
        )));
    }
    // Flat (or too thin for a polyhedron): the polygon's edges are among the pairwise
    // differences, so those and their in-plane normals cover its separating axes.
    let m = u.cross(&off_line).normalize();
    let mut faces = vec![m];
    let mut edges = Vec::new();
    for (i, p) in points.iter().enumerate() {
        for q in &points[i + 1..] {
            let e = q - p;
            if e.norm_squared() > 0.0 {
                faces.push(m.cross(&e));
                edges.push(e);
            }
        }
    }
    Geometry::Polytope(Box::new(Polytope::new(
        PolytopeShape::Flat(PointCloud(glam)),
        faces,
        edges,
    )))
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
    motion: ObstacleMotion,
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
                (
                    Geometry::Point {
                        local: *p,
                        world: *p,
                    },
                    (*p, 0.0),
                )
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
                let axes = box_axes(&UnitQuaternion::identity()).to_vec();
                let cuboid = PolytopeShape::Cuboid(Cuboid::new(vector_to_glam(half_extents)));
                (
                    Geometry::Polytope(Box::new(Polytope::new(cuboid, axes.clone(), axes))),
                    (Point3::origin(), half_extents.norm()),
                )
            }
            ObstacleShape::Capsule { a, b, radius } => {
                finite_point(a, "capsule end")?;
                finite_point(b, "capsule end")?;
                valid_radius(*radius, "capsule radius")?;
                let local = ParryCapsule::new(point_to_glam(a), point_to_glam(b), *radius);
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
                (hull_geometry(points), bounding_sphere(points))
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
            motion: ObstacleMotion::default(),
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

    /// How the obstacle moves now (at rest unless set by
    /// [`Scene::set_velocity`](super::Scene::set_velocity) /
    /// [`Scene::set_acceleration`](super::Scene::set_acceleration)).
    pub fn motion(&self) -> &ObstacleMotion {
        &self.motion
    }

    /// Velocity of the world point `p` moving with the obstacle.
    pub fn point_velocity(&self, p: &Point3<f64>) -> Vector3<f64> {
        self.motion
            .point_velocity(&Point3::from(self.pose.translation.vector), p)
    }

    /// Acceleration of the world point `p` moving with the obstacle.
    pub fn point_acceleration(&self, p: &Point3<f64>) -> Vector3<f64> {
        self.motion
            .point_acceleration(&Point3::from(self.pose.translation.vector), p)
    }

    /// Sets the motion; the caller has checked that it is finite.
    pub(crate) fn set_motion_unchecked(&mut self, motion: ObstacleMotion) {
        self.motion = motion;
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
        matches!(self.geometry, Geometry::Polytope(_))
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
            (Geometry::Point { local, world }, _) => *world = pose * *local,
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
            (Geometry::Polytope(poly), _) => poly.update_world(pose),
            (Geometry::Window { .. }, _) => unreachable!("a window's shape is a window"),
        }
    }

    /// Signed distance from `link` to this obstacle, with witnesses.
    ///
    /// # Arguments
    /// * `link` — the link's shape, world coordinates.
    ///
    /// # Returns
    /// The [`Proximity`]: closed forms for point, segment, window, sphere and capsule; GJK,
    /// and a separating-axis search when penetrating, for box and hull (see
    /// [`contact_capsule_cuboid`](super::contact_capsule_cuboid)).
    ///
    /// # Performance
    /// Closed forms: 5–20 ns per segment pair (one per window edge). GJK: a few hundred ns.
    /// Never allocates.
    #[inline]
    pub fn contact(&self, link: &LinkShape) -> Proximity {
        match link {
            LinkShape::Capsule(c) => self.contact_capsule(c),
            LinkShape::Polytope(p) => self.contact_polytope(p),
        }
    }

    /// A polytope link: capsule–polytope queries with the roles swapped for the obstacles
    /// with a point or segment core, polytope–polytope ones for boxes and hulls.
    fn contact_polytope(&self, link: &LinkPolytope) -> Proximity {
        let p = self.contact_bare_polytope(link);
        // A grown polytope: the same witnesses, the link's surface `radius` nearer.
        let r = link.total_radius();
        Proximity {
            distance: p.distance - r,
            link_point: p.link_point - p.normal * r,
            ..p
        }
    }

    fn contact_bare_polytope(&self, link: &LinkPolytope) -> Proximity {
        let center = link.pose() * link.model_center();
        let (pose, axes) = (link.parry_pose(), link.axes());
        let around = |core: &Capsule| -> Proximity {
            let p = match link.kind() {
                PolytopeKind::Cuboid(s) => contact_capsule_polytope(core, s, pose, &center, axes),
                PolytopeKind::Polyhedron(s) => {
                    contact_capsule_polytope(core, s, pose, &center, axes)
                }
                PolytopeKind::Flat(s) => contact_capsule_polytope(core, s, pose, &center, axes),
            };
            swapped(p)
        };
        match &self.geometry {
            Geometry::Point { world, .. } => around(&Capsule::segment(*world, *world)),
            Geometry::Segment { world, .. } => around(&Capsule::segment(world[0], world[1])),
            Geometry::Window { world } => {
                let n = world.len();
                let edges = if n == 2 { 1 } else { n };
                (0..edges)
                    .map(|i| around(&Capsule::segment(world[i], world[(i + 1) % n])))
                    .min_by(|a, b| a.distance.total_cmp(&b.distance))
                    .expect("a window has at least one edge")
            }
            Geometry::Sphere { ball, center } => {
                around(&Capsule::new(*center, *center, ball.radius))
            }
            Geometry::Capsule { local, world } => {
                around(&Capsule::new(world[0], world[1], local.radius))
            }
            Geometry::Polytope(poly) => {
                let obstacle_center = self.bound_world;
                let link_center = center;
                macro_rules! pair {
                    ($l:expr, $o:expr) => {
                        contact_polytope_polytope(
                            &PlacedPolytope {
                                shape: $l,
                                pose,
                                center: link_center,
                                axes,
                            },
                            &PlacedPolytope {
                                shape: $o,
                                pose: &self.parry_pose,
                                center: obstacle_center,
                                axes: poly.axes(),
                            },
                        )
                    };
                }
                match (link.kind(), &poly.shape) {
                    (PolytopeKind::Cuboid(l), PolytopeShape::Cuboid(o)) => pair!(l, o),
                    (PolytopeKind::Cuboid(l), PolytopeShape::Polyhedron(o)) => pair!(l, o),
                    (PolytopeKind::Cuboid(l), PolytopeShape::Flat(o)) => pair!(l, o),
                    (PolytopeKind::Polyhedron(l), PolytopeShape::Cuboid(o)) => pair!(l, o),
                    (PolytopeKind::Polyhedron(l), PolytopeShape::Polyhedron(o)) => pair!(l, o),
                    (PolytopeKind::Polyhedron(l), PolytopeShape::Flat(o)) => pair!(l, o),
                    (PolytopeKind::Flat(l), PolytopeShape::Cuboid(o)) => pair!(l, o),
                    (PolytopeKind::Flat(l), PolytopeShape::Polyhedron(o)) => pair!(l, o),
                    (PolytopeKind::Flat(l), PolytopeShape::Flat(o)) => pair!(l, o),
                }
            }
        }
    }

    /// The signed distance of [`contact`](Self::contact) alone.
    #[inline]
    pub fn distance(&self, link: &LinkShape) -> f64 {
        self.contact(link).distance
    }

    fn contact_capsule(&self, link: &Capsule) -> Proximity {
        match &self.geometry {
            Geometry::Point { world, .. } => contact_capsule_point(link, world),
            Geometry::Segment { world, .. } => contact_capsule_segment(link, &world[0], &world[1]),
            Geometry::Window { world } => contact_capsule_polyline(link, world, true),
            Geometry::Sphere { ball, center } => contact_capsule_ball(link, center, ball.radius),
            Geometry::Capsule { local, world } => {
                contact_capsule_capsule(link, &world[0], &world[1], local.radius)
            }
            Geometry::Polytope(poly) => {
                let (pose, center, axes) = (&self.parry_pose, &self.bound_world, poly.axes());
                match &poly.shape {
                    PolytopeShape::Cuboid(s) => {
                        contact_capsule_polytope(link, s, pose, center, axes)
                    }
                    PolytopeShape::Polyhedron(s) => {
                        contact_capsule_polytope(link, s, pose, center, axes)
                    }
                    PolytopeShape::Flat(s) => contact_capsule_polytope(link, s, pose, center, axes),
                }
            }
        }
    }
}
