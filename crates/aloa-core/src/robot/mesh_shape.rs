//! What a collision mesh becomes ([`MeshShape`]): convex pieces within a bound of it (the
//! default), its one convex hull, or a fitted capsule — built once per file, scale and
//! options in a process (a cache keyed by the file's path, size and modification time), in
//! the mesh's own frame.
//!
//! Pieces and hulls come with their measured excess ([`geometry::excess`]): how far they
//! lie outside the mesh's solid. A hull is simplified to at most
//! [`DecomposeOptions::max_vertices`] vertices and grown to contain the mesh again; the
//! growth counts in its excess.

use std::collections::HashMap;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use nalgebra::{Point3, Vector3};

use super::mesh::{read_mesh, MeshData};
use crate::error::UrdfError;
use crate::geometry::decompose::{measured_piece, piece_of_hull, simplified_hull};
use crate::geometry::{
    convex_hull, decompose, ConvexPiece, DecomposeOptions, ExcessOptions, Hull, MeshSolid,
};

/// What a `<mesh>` collision element becomes.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum MeshShape {
    /// Convex pieces, each within [`DecomposeOptions::bound`] of the mesh where the budget
    /// of pieces allows ([`geometry::decompose`](crate::geometry::decompose())): the default.
    #[default]
    Pieces,
    /// The mesh's one convex hull (simplified and grown as a piece is): fast to build and
    /// to query, but as far out as the mesh is concave.
    Hull,
    /// A capsule fitted around the mesh's vertices (closed-form distances).
    Capsule,
    /// Meshes are not read: links whose collision geometry is a mesh get no shape from it
    /// (no file is opened), e.g. to load a URDF for its kinematics without its mesh files.
    Skip,
}

/// A mesh made into convex shapes, in the mesh's frame.
#[derive(Clone, Debug)]
pub(crate) enum BuiltMesh {
    /// Polyhedra with their growth and excess; with more than one, the mesh's hull (with
    /// its growth and excess), which stands for it in the self-collision pairs.
    Pieces(Vec<ConvexPiece>, Option<ConvexPiece>),
    /// The mesh spans no volume (a flat or degenerate mesh, or a capsule was asked for):
    /// its points, made into a flat hull or a capsule by the caller.
    Points(Vec<Point3<f64>>),
}

/// The cache key: the file as it is now, its scale and what it is made into.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct Key {
    path: PathBuf,
    len: u64,
    modified: Option<std::time::SystemTime>,
    scale: [u64; 3],
    shape: MeshShape,
    bound: u64,
    max_pieces: usize,
    max_vertices: usize,
}

/// Most meshes kept in the process cache; past it the cache starts again.
const CACHE_SIZE: usize = 512;

fn cache() -> &'static Mutex<HashMap<Key, Arc<BuiltMesh>>> {
    static CACHE: OnceLock<Mutex<HashMap<Key, Arc<BuiltMesh>>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

fn key(path: &Path, scale: &Vector3<f64>, shape: MeshShape, options: &DecomposeOptions) -> Key {
    let meta = std::fs::metadata(path).ok();
    Key {
        path: std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
        len: meta.as_ref().map_or(0, |m| m.len()),
        modified: meta.and_then(|m| m.modified().ok()),
        scale: [scale.x.to_bits(), scale.y.to_bits(), scale.z.to_bits()],
        shape,
        bound: options.bound.to_bits(),
        max_pieces: options.max_pieces,
        max_vertices: options.max_vertices,
    }
}

/// The shapes of the mesh file at `path` scaled by `scale` (module docs), from the cache if
/// it was built before in this process.
///
/// # Errors
/// The file cannot be read as a mesh ([`read_mesh`]); [`UrdfError::Interrupted`] if
/// `progress` stopped the decomposition (meshes finished before stay cached).
pub(crate) fn mesh_shapes(
    link: &str,
    path: &Path,
    scale: &Vector3<f64>,
    shape: MeshShape,
    options: &DecomposeOptions,
    progress: &mut dyn FnMut() -> ControlFlow<()>,
) -> Result<Arc<BuiltMesh>, UrdfError> {
    let key = key(path, scale, shape, options);
    if let Some(hit) = cache().lock().ok().and_then(|c| c.get(&key).cloned()) {
        return Ok(hit);
    }
    let mut mesh = read_mesh(link, path, scale)?;
    // A mirroring scale turns the triangles inside out: turn them back.
    if scale.x * scale.y * scale.z < 0.0 {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }
    let built = Arc::new(build(mesh, shape, options, progress)?);
    if let Ok(mut c) = cache().lock() {
        if c.len() >= CACHE_SIZE {
            c.clear();
        }
        c.insert(key, Arc::clone(&built));
    }
    Ok(built)
}

/// `mesh`'s vertices with exact repeats merged (an STL file repeats every vertex of every
/// triangle), and its triangles renumbered.
fn welded(mesh: MeshData) -> MeshData {
    let mut index: HashMap<[u64; 3], u32> = HashMap::with_capacity(mesh.vertices.len());
    let mut vertices = Vec::new();
    let renumber: Vec<u32> = mesh
        .vertices
        .iter()
        .map(|p| {
            let k = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
            *index.entry(k).or_insert_with(|| {
                vertices.push(*p);
                (vertices.len() - 1) as u32
            })
        })
        .collect();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| renumber[i as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[2] != t[0])
        .collect();
    MeshData {
        vertices,
        triangles,
    }
}

fn build(
    mesh: MeshData,
    shape: MeshShape,
    options: &DecomposeOptions,
    progress: &mut dyn FnMut() -> ControlFlow<()>,
) -> Result<BuiltMesh, UrdfError> {
    let mesh = welded(mesh);
    let interrupted = |_| UrdfError::Interrupted;
    let solid = MeshSolid::new(mesh.vertices.clone(), mesh.triangles.clone());
    let hull = match (shape, convex_hull(&mesh.vertices)) {
        (MeshShape::Capsule, _) | (_, Ok(Hull::Point(_) | Hull::Segment(..) | Hull::Flat(_))) => {
            return Ok(BuiltMesh::Points(mesh.vertices));
        }
        (_, Ok(Hull::Solid(h))) => h,
        (_, Err(_)) => return Ok(BuiltMesh::Points(mesh.vertices)),
    };
    let Some(solid) = solid else {
        // Vertices without triangles: the hull, its excess not measurable.
        let (hull, margin) = simplified_hull(&hull, options.max_vertices, options);
        return Ok(BuiltMesh::Pieces(
            vec![ConvexPiece {
                hull,
                margin,
                excess: f64::NAN,
            }],
            None,
        ));
    };
    match shape {
        MeshShape::Pieces => match decompose(&solid, options, progress).map_err(interrupted)? {
            Some(pieces) if pieces.len() > 1 => {
                // The hull that stands for the pieces in the self pairs, often centimetres
                // out: measured to 1 mm.
                let (whole, margin) = simplified_hull(&hull, options.max_vertices, options);
                let whole = measured_piece(&solid, whole, margin, &ExcessOptions::STAND_IN);
                Ok(BuiltMesh::Pieces(pieces, Some(whole)))
            }
            Some(pieces) => Ok(BuiltMesh::Pieces(pieces, None)),
            None => Ok(BuiltMesh::Points(mesh.vertices)),
        },
        _ => {
            let piece = piece_of_hull(&solid, &hull, options);
            if progress().is_break() {
                return Err(UrdfError::Interrupted);
            }
            Ok(BuiltMesh::Pieces(vec![piece], None))
        }
    }
}
