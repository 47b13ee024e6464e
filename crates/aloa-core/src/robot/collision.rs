//! The URDF's `<collision>` elements of the robot's links — the chain's and every link
//! hanging from it ([`body`](super::urdf::body)) — in the frames of the bodies they move with.
//!
//! | URDF | aloa | excess |
//! |---|---|---|
//! | `<sphere>` | a capsule of length 0 | 0 |
//! | `<capsule>` | a capsule (axis along the element's z) | 0 |
//! | `<cylinder>` | the capsule around its axis: it contains the cylinder, overhanging each flat end by up to the radius | the radius |
//! | `<box>` | a box | 0 |
//! | `<mesh>` | convex pieces within a bound of it ([`MeshShape::Pieces`], the default), its convex hull ([`MeshShape::Hull`]), or the capsule fitted around its vertices ([`MeshShape::Capsule`]) | measured ([`geometry::excess`](crate::geometry::excess)); not measured for a fitted capsule |
//!
//! A fitted capsule's axis is the vertices' principal axis through their centroid; its
//! radius is the largest distance of a vertex from that axis, and its end points are the
//! closest pair that keeps every vertex inside. It contains the mesh; it is not the smallest
//! capsule that does.

use std::ops::ControlFlow;

use super::mesh::MeshResolver;
use super::mesh_shape::{mesh_shapes, BuiltMesh, MeshShape};
use super::urdf::body::LinkFrame;
use super::urdf::chain::MAX_LENGTH;
use super::urdf::document::{CollisionElement, Geometry};
use super::urdf::tree::Tree;
use super::{LinkGeometry, ShapeUse};
use crate::distance::{LinkPolytope, LinkShape};
use crate::error::UrdfError;
use crate::geometry::{DecomposeOptions, SolidHull};
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

/// The collision shapes of the robot's links, and the links whose meshes were skipped.
pub(crate) struct BodyCollision {
    pub geometry: LinkGeometry,
    pub skipped_meshes: Vec<String>,
}

/// How collision meshes are made into shapes.
pub(crate) struct MeshOptions<'a> {
    pub shape: MeshShape,
    pub decompose: DecomposeOptions,
    pub resolver: &'a MeshResolver,
}

fn bad(link: &str, what: impl Into<String>) -> UrdfError {
    UrdfError::BadGeometry {
        link: link.to_string(),
        what: what.into(),
    }
}

fn size_ok(v: f64) -> bool {
    v.is_finite() && (0.0..=MAX_LENGTH).contains(&v)
}

/// The mesh elements among `frames`' links (what loading's progress counts).
pub(crate) fn mesh_count(tree: &Tree<'_>, frames: &[LinkFrame]) -> usize {
    frames
        .iter()
        .flat_map(|f| &tree.doc.links[f.link].collisions)
        .filter(|c| matches!(c.geometry, Geometry::Mesh { .. }))
        .count()
}

/// Reads the collision elements of each link of `frames`; `progress(done, total)` is called
/// with the mesh elements made into shapes so far (and while one is decomposed), and
/// stops the load with [`UrdfError::Interrupted`] on `Break`.
pub(crate) fn read(
    tree: &Tree<'_>,
    frames: &[LinkFrame],
    meshes: &MeshOptions<'_>,
    progress: &mut dyn FnMut(usize, usize) -> ControlFlow<()>,
) -> Result<BodyCollision, UrdfError> {
    let mut out = BodyCollision {
        geometry: LinkGeometry::new(),
        skipped_meshes: Vec::new(),
    };
    let total = if meshes.shape == MeshShape::Skip {
        0
    } else {
        mesh_count(tree, frames)
    };
    let mut done = 0;
    for frame in frames {
        let name = tree.link_name(frame.link);
        for col in &tree.doc.links[frame.link].collisions {
            let is_mesh = matches!(col.geometry, Geometry::Mesh { .. });
            let mut tick = || progress(done, total);
            let shapes = shapes(name, frame.pose, col, meshes, &mut tick)?;
            if is_mesh && meshes.shape != MeshShape::Skip {
                done += 1;
                if progress(done, total).is_break() {
                    return Err(UrdfError::Interrupted);
                }
            }
            if shapes.is_empty() && !out.skipped_meshes.iter().any(|l| l == name) {
                out.skipped_meshes.push(name.to_string());
            }
            for (shape, excess, usage) in shapes {
                out.geometry
                    .push_used(name, frame.body, shape, excess, frame.frozen, usage);
            }
        }
    }
    Ok(out)
}

/// The shapes of one element in the body frame, with their excess and what they are
/// checked against; none for a skipped mesh.
fn shapes(
    link: &str,
    frame: Isometry3<f64>,
    col: &CollisionElement,
    meshes: &MeshOptions<'_>,
    progress: &mut dyn FnMut() -> ControlFlow<()>,
) -> Result<Vec<(LinkShape, f64, ShapeUse)>, UrdfError> {
    if !col.origin.is_finite()
        || col.origin.max_abs_xyz() > MAX_LENGTH
        || col.origin.rpy.iter().any(|r| r.abs() > MAX_LENGTH)
    {
        return Err(bad(link, "collision origin is not finite or beyond ±1e6"));
    }
    let t = frame * col.origin.isometry();
    let capsule = |half: f64, radius: f64| {
        LinkShape::capsule(
            t * Point3::new(0.0, 0.0, -half),
            t * Point3::new(0.0, 0.0, half),
            radius,
        )
    };
    Ok(match &col.geometry {
        Geometry::Sphere { radius } => {
            if !size_ok(*radius) {
                return Err(bad(
                    link,
                    format!("sphere radius {radius} is negative, non-finite or huge"),
                ));
            }
            vec![(capsule(0.0, *radius), 0.0, ShapeUse::Both)]
        }
        Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => {
            if !size_ok(*radius) || !size_ok(*length) {
                return Err(bad(
                    link,
                    format!("radius {radius} / length {length} is negative, non-finite or huge"),
                ));
            }
            // A cylinder's capsule overhangs each flat end by its radius.
            let excess = match col.geometry {
                Geometry::Cylinder { .. } => *radius,
                _ => 0.0,
            };
            vec![(capsule(0.5 * length, *radius), excess, ShapeUse::Both)]
        }
        Geometry::Box { size } => {
            if !size.iter().all(|s| size_ok(*s)) {
                return Err(bad(
                    link,
                    format!("box size {size:?} is negative, non-finite or huge"),
                ));
            }
            let cuboid = LinkPolytope::cuboid(t, Vector3::from(*size) * 0.5)
                .map_err(|e| bad(link, e.to_string()))?;
            vec![(cuboid.into(), 0.0, ShapeUse::Both)]
        }
        Geometry::Mesh { filename, scale } => {
            if meshes.shape == MeshShape::Skip {
                return Ok(Vec::new());
            }
            if !scale.iter().all(|s| s.is_finite() && s.abs() <= MAX_LENGTH) {
                return Err(bad(
                    link,
                    format!("mesh scale {scale:?} is non-finite or huge"),
                ));
            }
            let path = meshes.resolver.resolve(link, filename)?;
            let built = mesh_shapes(
                link,
                &path,
                &Vector3::from(*scale),
                meshes.shape,
                &meshes.decompose,
                progress,
            )?;
            let reach = |pts: &[Point3<f64>]| pts.iter().any(|p| p.coords.amax() > MAX_LENGTH);
            let placed = |hull: &SolidHull, margin: f64| -> Result<LinkShape, UrdfError> {
                let hull = SolidHull {
                    vertices: hull.vertices.iter().map(|p| t * p).collect(),
                    triangles: hull.triangles.clone(),
                };
                if reach(&hull.vertices) {
                    return Err(bad(
                        link,
                        format!("mesh {} reaches beyond ±1e6 m", path.display()),
                    ));
                }
                LinkPolytope::from_solid_hull(&hull, margin)
                    .map(LinkShape::from)
                    .map_err(|e| bad(link, e.to_string()))
            };
            let out = match built.as_ref() {
                BuiltMesh::Pieces(pieces, whole) => {
                    let usage = match whole {
                        Some(_) => ShapeUse::Obstacles,
                        None => ShapeUse::Both,
                    };
                    let mut out = Vec::with_capacity(pieces.len() + 1);
                    for piece in pieces {
                        out.push((placed(&piece.hull, piece.margin)?, piece.excess, usage));
                    }
                    if let Some(whole) = whole {
                        let shape = placed(&whole.hull, whole.margin)?;
                        out.push((shape, whole.excess, ShapeUse::SelfCollision));
                    }
                    out
                }
                BuiltMesh::Points(points) => {
                    let placed: Vec<Point3<f64>> = points.iter().map(|p| t * p).collect();
                    if reach(&placed) {
                        return Err(bad(
                            link,
                            format!("mesh {} reaches beyond ±1e6 m", path.display()),
                        ));
                    }
                    let shape = match meshes.shape {
                        MeshShape::Capsule => fitted_capsule(&placed),
                        // A mesh spanning no volume: its flat hull, or its fitted capsule if
                        // it spans no area (a line, a point).
                        _ => LinkPolytope::convex_hull(&placed)
                            .map(LinkShape::from)
                            .unwrap_or_else(|_| fitted_capsule(&placed)),
                    };
                    vec![(shape, f64::NAN, ShapeUse::Both)]
                }
            };
            out
        }
    })
}

/// A capsule containing every point (see the module documentation).
pub(crate) fn fitted_capsule(points: &[Point3<f64>]) -> LinkShape {
    let n = points.len() as f64;
    let centroid = Point3::from(points.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n);
    let cov = points.iter().fold(Matrix3::zeros(), |m, p| {
        let d = p - centroid;
        m + d * d.transpose()
    });
    let eig = nalgebra::SymmetricEigen::new(cov);
    let k = eig.eigenvalues.imax();
    let axis = eig.eigenvectors.column(k).into_owned();
    let axis = axis.try_normalize(1e-300).unwrap_or_else(Vector3::z);
    // Axial coordinate and distance from the axis of each point.
    let split = |p: &Point3<f64>| {
        let d = p - centroid;
        let t = d.dot(&axis);
        (t, (d - axis * t).norm())
    };
    let radius = points.iter().map(|p| split(p).1).fold(0.0, f64::max);
    // Every point p needs an axis point within `radius`: t_p - h_p <= b and a <= t_p + h_p.
    let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        let (t, rho) = split(p);
        let h = (radius * radius - rho * rho).max(0.0).sqrt();
        a = a.min(t + h);
        b = b.max(t - h);
    }
    if a <= b {
        return LinkShape::capsule(centroid + axis * a, centroid + axis * b, radius);
    }
    // Shorter than it is wide: a ball around the middle.
    let c = centroid + axis * (0.5 * (a + b));
    let radius = points.iter().map(|p| (p - c).norm()).fold(0.0, f64::max);
    LinkShape::capsule(c, c, radius)
}
