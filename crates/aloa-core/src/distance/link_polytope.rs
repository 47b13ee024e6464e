//! A link shaped as a convex polytope: a URDF box, or the convex hull of a collision mesh.
//!
//! The polytope itself ([`ConvexModel`]: parry's shape, its candidate separating axes and
//! bounding sphere) is built once and shared (`Arc`) by every placement of the link; a
//! [`LinkPolytope`] adds the pose of the model in the frame it is given in, and the axes
//! rotated into that frame, so placing a link at its body pose rewrites a pose and a few
//! vectors in place and never allocates.
//!
//! Its queries against the obstacles: GJK while apart, the separating-axis penetration once
//! overlapping ([`Obstacle::contact`](super::Obstacle::contact)); against point, segment,
//! window, sphere and capsule obstacles they are capsule–polytope queries with the roles
//! swapped, against boxes and hulls polytope–polytope ones.

use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::{ConvexPolyhedron, Cuboid};

use super::aabb::Aabb;
use super::convert::{
    point_from_glam, point_to_glam, pose_to_glam, vector_from_glam, vector_to_glam,
};
use super::error::SceneError;
pub(crate) use super::hull_vertices::HullVertices;
use super::placed_axes::{Features, PlacedAxes};
use super::polytope_features::{box_features, box_triangles, EdgeAxis, Plane, SatAxes};
use crate::geometry::hull::{convex_hull, simplify, FlatHull, Hull, HullError, SolidHull};

/// parry's shape behind a polytope.
#[derive(Debug, Clone)]
pub(crate) enum PolytopeKind {
    Cuboid(Cuboid),
    Polyhedron(ConvexPolyhedron),
    /// Coplanar points: no polyhedron exists, but the support map is the same.
    Flat(HullVertices),
}

/// Most vertices a link hull keeps: a mesh's hull with more is simplified (see
/// [`LinkPolytope::convex_hull`]), as every support query costs one pass over them.
pub const MAX_HULL_VERTICES: usize = 64;

/// A convex polytope in its own frame, with what the queries need.
#[derive(Debug, Clone)]
pub struct ConvexModel {
    pub(crate) kind: PolytopeKind,
    /// Candidate separating axes: face normals and edge directions.
    pub(crate) faces: Vec<Vector3<f64>>,
    pub(crate) edges: Vec<Vector3<f64>>,
    /// The same as supporting planes and edges with their faces, and the boundary
    /// triangles: what the capsule queries need (they run with the roles swapped against
    /// point, segment, window, sphere and capsule obstacles).
    features: Features,
    /// The vertices (a box's 8 corners).
    points: Vec<Point3<f64>>,
    /// A bounding sphere; its centre (the centroid) is inside the polytope.
    center: Point3<f64>,
    radius: f64,
    /// How far the polytope is grown so that it contains the hull it simplifies (0 if it
    /// is that hull).
    margin: f64,
}

impl PartialEq for ConvexModel {
    fn eq(&self, other: &Self) -> bool {
        self.points == other.points
    }
}

impl ConvexModel {
    fn with_points(
        kind: PolytopeKind,
        faces: Vec<Vector3<f64>>,
        edges: Vec<Vector3<f64>>,
        points: Vec<Point3<f64>>,
        features: Features,
    ) -> Self {
        let sum = points.iter().fold(Vector3::zeros(), |s, p| s + p.coords);
        let center = Point3::from(sum / points.len().max(1) as f64);
        let radius = points
            .iter()
            .map(|p| (p - center).norm())
            .fold(0.0, f64::max);
        Self {
            kind,
            faces,
            edges,
            features,
            points,
            center,
            radius,
            margin: 0.0,
        }
    }

    /// The vertices in the model's frame.
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// Number of candidate face normals and edge directions of the separating-axis search.
    pub fn axis_counts(&self) -> (usize, usize) {
        (self.faces.len(), self.edges.len())
    }

    /// How far the polytope is grown to contain the hull it simplifies (m).
    pub fn margin(&self) -> f64 {
        self.margin
    }
}

fn polyhedron_model(poly: ConvexPolyhedron) -> ConvexModel {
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
    let verts: Vec<Point3<f64>> = poly
        .points()
        .iter()
        .map(|p| Point3::new(p.x, p.y, p.z))
        .collect();
    let (mesh_points, triangles) = poly.to_trimesh();
    let mesh_points: Vec<Point3<f64>> = mesh_points.iter().map(|p| point_from_glam(*p)).collect();
    let inside = crate::geometry::hull::centroid(&mesh_points);
    let (planes, edge_axes) =
        super::polytope_features::polyhedron_features(&mesh_points, &triangles, &inside);
    let features = Features {
        planes,
        edges: edge_axes,
        triangles: triangles
            .iter()
            .map(|t| t.map(|i| mesh_points[i as usize]))
            .collect(),
    };
    ConvexModel::with_points(
        PolytopeKind::Polyhedron(poly),
        faces,
        edges,
        verts,
        features,
    )
}

/// A convex polytope link: a shared [`ConvexModel`] and its pose in the frame of this
/// description (its body's frame in a robot's geometry, the world once placed).
#[derive(Debug, Clone)]
pub struct LinkPolytope {
    model: Arc<ConvexModel>,
    pose: Isometry3<f64>,
    /// All points within `radius` of the polytope belong to the link (0: the polytope).
    radius: f64,
    parry_pose: Pose,
    /// The model's edge directions and features moved by `pose`, when a query needs them
    /// (boxed: a link shape stays small; made once, rewritten in place).
    axes: Box<PlacedAxes>,
    /// The box of the vertices moved by `pose` (the broad phase asks for it per link and
    /// per self pair: made once per placement).
    vertex_box: Aabb,
}

impl PartialEq for LinkPolytope {
    fn eq(&self, other: &Self) -> bool {
        self.pose == other.pose
            && self.radius == other.radius
            && (Arc::ptr_eq(&self.model, &other.model) || self.model == other.model)
    }
}

/// The box of `model`'s vertices moved by `pose`: one rotation matrix for them all (a
/// placement runs this over every hull vertex, and a matrix product is cheaper than a
/// quaternion rotation).
fn vertex_box(model: &ConvexModel, pose: &Isometry3<f64>) -> Aabb {
    let rotation = pose.rotation.to_rotation_matrix();
    let (r, t) = (rotation.matrix(), pose.translation.vector);
    let mut b = Aabb::EMPTY;
    for v in &model.points {
        let w = r * v.coords + t;
        b.min.coords = b.min.coords.inf(&w);
        b.max.coords = b.max.coords.sup(&w);
    }
    b
}

fn finite(p: &Point3<f64>) -> bool {
    p.coords.iter().all(|x| x.is_finite())
}

impl LinkPolytope {
    fn new(model: ConvexModel, pose: Isometry3<f64>) -> Self {
        let model = Arc::new(model);
        Self {
            axes: Box::default(),
            vertex_box: vertex_box(&model, &pose),
            parry_pose: pose_to_glam(&pose),
            pose,
            radius: 0.0,
            model,
        }
    }

    /// A box centred at `pose`'s origin, aligned with its axes.
    ///
    /// # Errors
    /// [`SceneError::NonFinite`] / [`SceneError::Negative`] for bad numbers.
    pub fn cuboid(pose: Isometry3<f64>, half_extents: Vector3<f64>) -> Result<Self, SceneError> {
        if !half_extents.iter().all(|h| h.is_finite()) || !super::validation::pose_is_finite(&pose)
        {
            return Err(SceneError::NonFinite { what: "link box" });
        }
        if let Some(&h) = half_extents.iter().find(|h| **h < 0.0) {
            return Err(SceneError::Negative {
                what: "link box half extent",
                value: h,
            });
        }
        let axes = vec![Vector3::x(), Vector3::y(), Vector3::z()];
        let h = half_extents;
        let points = [-1.0, 1.0]
            .iter()
            .flat_map(|&x| [-1.0, 1.0].map(move |y| (x, y)))
            .flat_map(|(x, y)| [-1.0, 1.0].map(move |z| Point3::new(x * h.x, y * h.y, z * h.z)))
            .collect();
        let (planes, edge_axes) = box_features(&half_extents);
        let features = Features {
            planes: planes.to_vec(),
            edges: edge_axes.to_vec(),
            triangles: box_triangles(&half_extents).to_vec(),
        };
        let model = ConvexModel::with_points(
            PolytopeKind::Cuboid(Cuboid::new(vector_to_glam(&half_extents))),
            axes.clone(),
            axes,
            points,
            features,
        );
        Ok(Self::new(model, pose))
    }

    /// The convex hull of `points` (at least 4 not coplanar, or coplanar ones spanning an
    /// area), in the frame they are given in, built by the crate's one hull builder
    /// ([`convex_hull`](crate::geometry::convex_hull)).
    ///
    /// A hull of more than [`MAX_HULL_VERTICES`] vertices is simplified: the hull of that
    /// many of its vertices ([`simplify`]), grown by the largest distance of a dropped vertex
    /// from it ([`ConvexModel::margin`]), so it still contains the original.
    ///
    /// # Errors
    /// [`SceneError::NonFinite`] for a non-finite point, [`SceneError::TooFewVertices`] if
    /// the points span no area (use a capsule for a segment or a point).
    pub fn convex_hull(points: &[Point3<f64>]) -> Result<Self, SceneError> {
        Self::convex_hull_within(points, MAX_HULL_VERTICES)
    }

    /// [`convex_hull`](Self::convex_hull) simplified to at most `max_vertices` vertices
    /// (at least 4).
    ///
    /// # Errors
    /// As [`convex_hull`](Self::convex_hull).
    pub fn convex_hull_within(
        points: &[Point3<f64>],
        max_vertices: usize,
    ) -> Result<Self, SceneError> {
        match convex_hull(points) {
            Err(HullError::NotFinite) => Err(SceneError::NonFinite {
                what: "link hull point",
            }),
            Err(HullError::Empty) | Ok(Hull::Point(_) | Hull::Segment(..)) => {
                Err(SceneError::TooFewVertices { got: points.len() })
            }
            Ok(Hull::Solid(solid)) => match simplify(&solid, max_vertices, 0.0) {
                Some(s) => Self::from_solid_hull(&s.hull, s.margin),
                None => Self::from_solid_hull(&solid, 0.0),
            },
            Ok(Hull::Flat(flat)) => Ok(Self::from_flat_hull(&flat)),
        }
    }

    /// The polytope of a polyhedron (outward triangles), grown by `margin` (its
    /// [`ConvexModel::margin`]: what makes a simplified hull contain what it stands for).
    ///
    /// # Errors
    /// [`SceneError::NonFinite`] for a non-finite vertex or margin,
    /// [`SceneError::TooFewVertices`] if parry cannot make a polyhedron of it.
    pub fn from_solid_hull(hull: &SolidHull, margin: f64) -> Result<Self, SceneError> {
        if !hull.vertices.iter().all(finite) || !margin.is_finite() {
            return Err(SceneError::NonFinite {
                what: "link hull point",
            });
        }
        let glam: Vec<Vector> = hull.vertices.iter().map(point_to_glam).collect();
        let triangles = hull.triangles.clone();
        let poly = std::panic::catch_unwind(|| {
            ConvexPolyhedron::from_convex_mesh(glam.clone(), &triangles)
                .or_else(|| ConvexPolyhedron::from_convex_hull(&glam))
        })
        .ok()
        .flatten()
        .ok_or(SceneError::TooFewVertices {
            got: hull.vertices.len(),
        })?;
        let mut model = polyhedron_model(poly);
        model.margin = margin.max(0.0);
        model.radius += model.margin;
        Ok(Self::new(model, Isometry3::identity()))
    }

    /// The polytope of a flat polygon: its plane both ways and its edges' in-plane normals
    /// as separating axes.
    fn from_flat_hull(flat: &FlatHull) -> Self {
        let (m, corners) = (flat.normal, &flat.corners);
        let level = m.dot(&flat.origin.coords);
        let mut planes = vec![
            Plane {
                normal: m,
                offset: level,
            },
            Plane {
                normal: -m,
                offset: -level,
            },
        ];
        let mut faces = vec![m];
        let mut edges = Vec::with_capacity(corners.len());
        let mut edge_axes = Vec::with_capacity(corners.len());
        for (i, p) in corners.iter().enumerate() {
            let e = corners[(i + 1) % corners.len()] - p;
            // The corners run counter-clockwise about m, so e × m points out of the polygon.
            let Some(normal) = e.cross(&m).try_normalize(0.0) else {
                continue;
            };
            planes.push(Plane {
                normal,
                offset: normal.dot(&p.coords),
            });
            faces.push(normal);
            edges.push(e);
            edge_axes.push(EdgeAxis {
                dir: e,
                point: *p,
                faces: [m, -m],
                outward: normal,
                exact: true,
            });
        }
        let points: Vec<Point3<f64>> = corners.iter().chain(&flat.off_plane).copied().collect();
        let features = Features {
            planes,
            edges: edge_axes,
            triangles: Vec::new(),
        };
        let model = ConvexModel::with_points(
            PolytopeKind::Flat(HullVertices(points.iter().map(point_to_glam).collect())),
            faces,
            edges,
            points,
            features,
        );
        Self::new(model, Isometry3::identity())
    }

    /// The same polytope moved by `pose` (its model shared, not copied).
    pub fn transformed(&self, pose: &Isometry3<f64>) -> Self {
        let mut out = self.clone();
        self.transform_into(pose, &mut out);
        out
    }

    /// Writes this polytope moved by `pose` into `out`, reusing `out`'s buffers when it
    /// already holds the same model (no allocation then).
    pub fn transform_into(&self, pose: &Isometry3<f64>, out: &mut LinkPolytope) {
        if !Arc::ptr_eq(&self.model, &out.model) {
            *out = self.clone();
        }
        out.pose = pose * self.pose;
        out.parry_pose = pose_to_glam(&out.pose);
        out.radius = self.radius;
        out.axes.reset();
        out.vertex_box = vertex_box(&out.model, &out.pose);
    }

    /// The radius around the polytope (0 unless set by [`with_radius`](Self::with_radius)),
    /// on top of the model's [`margin`](ConvexModel::margin).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Everything the queries add around the polytope: the radius and the model's margin.
    pub fn total_radius(&self) -> f64 {
        self.radius + self.model.margin
    }

    /// The same polytope with its model's [`margin`](ConvexModel::margin) set (a simplified
    /// hull read back from data); the model must not be shared yet.
    #[cfg(feature = "serde")]
    pub(crate) fn with_model_margin(mut self, margin: f64) -> Self {
        if let Some(model) = Arc::get_mut(&mut self.model) {
            // The bounding sphere holds the grown polytope.
            model.radius += margin - model.margin;
            model.margin = margin;
        }
        self
    }

    /// The same polytope grown by `radius`: every point within `radius` of it.
    pub fn with_radius(mut self, radius: f64) -> Self {
        self.radius = radius;
        self
    }

    /// The shared model.
    pub fn model(&self) -> &ConvexModel {
        &self.model
    }

    /// Pose of the model in this description's frame.
    pub fn pose(&self) -> &Isometry3<f64> {
        &self.pose
    }

    /// The vertices in this description's frame.
    pub fn vertices(&self) -> Vec<Point3<f64>> {
        self.model.points.iter().map(|p| self.pose * p).collect()
    }

    /// The box's half extents, if the polytope is a box.
    pub fn half_extents(&self) -> Option<Vector3<f64>> {
        match &self.model.kind {
            PolytopeKind::Cuboid(c) => Some(vector_from_glam(c.half_extents)),
            _ => None,
        }
    }

    /// `true` if the link lies within the working range
    /// ([`MAX_COORDINATE`](super::MAX_COORDINATE)): its pose's translation and its bounding
    /// radius, as for capsule links and obstacles.
    pub fn is_valid(&self) -> bool {
        super::validation::check_pose(&self.pose).is_ok()
            && self.radius >= 0.0
            && self.model.radius + self.radius <= super::MAX_COORDINATE
    }

    /// The box of the vertices in this description's frame (the radius not added).
    pub(crate) fn vertex_box(&self) -> &Aabb {
        &self.vertex_box
    }

    /// The bounding sphere in this description's frame: centre (inside the polytope) and
    /// radius (the grown radius included).
    pub fn bounding_sphere(&self) -> (Point3<f64>, f64) {
        (
            self.pose * self.model.center,
            self.model.radius + self.radius,
        )
    }

    /// The bounding sphere's centre in the model frame (inside the polytope).
    pub(crate) fn model_center(&self) -> Point3<f64> {
        self.model.center
    }

    pub(crate) fn parry_pose(&self) -> &Pose {
        &self.parry_pose
    }

    /// The separating axes and boundary triangles at the current pose: moved there by the
    /// first call after a placement ([`PlacedAxes`]).
    pub(crate) fn axes(&self) -> SatAxes<'_> {
        self.axes
            .get(&self.model.features, &self.model.edges, &self.pose)
    }

    pub(crate) fn kind(&self) -> &PolytopeKind {
        &self.model.kind
    }
}
