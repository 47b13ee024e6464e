//! The separating-axis features of a convex polytope (a box, a hull; a link's or an
//! obstacle's): its supporting face planes, its edges, its boundary triangles and its
//! distinct edge directions, in the polytope's frame and moved into the world with it.
//!
//! Every penetration query of a polytope reads them
//! ([`contact_capsule_polytope`](super::query::contact_capsule_polytope),
//! [`contact_polytope_polytope`](super::query::contact_polytope_polytope)): the depth of a
//! convex polytope is exact over the normals of the faces of a Minkowski difference, and
//! those normals come from these planes and edges.

use nalgebra::{Isometry3, Point3, Vector3};

/// A supporting plane of a polytope: `normal · x <= offset` for every point `x` of it, with
/// equality on a face. `normal` is unit and outward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Plane {
    pub normal: Vector3<f64>,
    pub offset: f64,
}

impl Plane {
    /// The plane moved by `pose`.
    pub fn transformed(&self, pose: &Isometry3<f64>) -> Self {
        let normal = pose.rotation * self.normal;
        Self {
            normal,
            offset: self.offset + normal.dot(&pose.translation.vector),
        }
    }
}

/// A polytope edge as a candidate separating axis `±(dir × d)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EdgeAxis {
    /// The edge's direction (any length).
    pub dir: Vector3<f64>,
    /// A point of the edge.
    pub point: Point3<f64>,
    /// The outward normals of the two faces that meet at the edge.
    pub faces: [Vector3<f64>; 2],
    /// Points out of the polytope across the edge: picks the sign of the axis.
    pub outward: Vector3<f64>,
    /// `false` if the faces are not known (a hull whose topology rounding broke): the
    /// support along the axis is then searched, both signs.
    pub exact: bool,
}

impl EdgeAxis {
    /// The edge moved by `pose`.
    pub fn transformed(&self, pose: &Isometry3<f64>) -> Self {
        let r = &pose.rotation;
        Self {
            dir: r * self.dir,
            point: pose * self.point,
            faces: [r * self.faces[0], r * self.faces[1]],
            outward: r * self.outward,
            exact: self.exact,
        }
    }
}

/// The candidate separating axes of a polytope, and its boundary triangles, in world
/// coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SatAxes<'a> {
    pub planes: &'a [Plane],
    pub edges: &'a [EdgeAxis],
    pub triangles: &'a [[Point3<f64>; 3]],
    /// The distinct edge directions, for the edge–edge axes of two polytopes
    /// ([`polytope_polytope`](super::polytope_polytope)).
    pub edge_dirs: &'a [Vector3<f64>],
}

/// Where a query finds a polytope's [`SatAxes`]: placed already (an obstacle's, fixed
/// until it moves), or a link polytope's, moved to its pose by the first query that reads
/// them ([`PlacedAxes`](super::placed_axes::PlacedAxes)): a query that ends with GJK never
/// asks.
#[derive(Clone, Copy)]
pub(crate) enum AxesSource<'a> {
    Placed(SatAxes<'a>),
    Link(&'a super::link_polytope::LinkPolytope),
}

impl<'a> AxesSource<'a> {
    /// The axes, placing a link's now if they are not yet.
    #[inline]
    pub fn get(self) -> SatAxes<'a> {
        match self {
            Self::Placed(axes) => axes,
            Self::Link(link) => link.axes(),
        }
    }
}

/// The 12 boundary triangles of a box of `half_extents` centred at its frame's origin.
pub(crate) fn box_triangles(h: &Vector3<f64>) -> [[Point3<f64>; 3]; 12] {
    let corner = |k: usize| {
        let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
        Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
    };
    // Two triangles per face; each face's four corners by the bits of the other two axes.
    let mut out = [[Point3::origin(); 3]; 12];
    for axis in 0..3 {
        let (u, v) = (1 << ((axis + 1) % 3), 1 << ((axis + 2) % 3));
        for side in 0..2 {
            let base = side << axis;
            let quad = [base, base | u, base | u | v, base | v].map(corner);
            let k = 4 * axis + 2 * side;
            out[k] = [quad[0], quad[1], quad[2]];
            out[k + 1] = [quad[0], quad[2], quad[3]];
        }
    }
    out
}

/// The 6 face planes and 12 edges of a box of `half_extents` centred at the origin of its
/// frame.
pub(crate) fn box_features(half_extents: &Vector3<f64>) -> ([Plane; 6], [EdgeAxis; 12]) {
    let axis = |i: usize| Vector3::ith(i, 1.0);
    let planes = std::array::from_fn(|k| {
        let (i, s) = (k / 2, if k % 2 == 0 { 1.0 } else { -1.0 });
        Plane {
            normal: axis(i) * s,
            offset: half_extents[i],
        }
    });
    let edges = std::array::from_fn(|k| {
        let i = k / 4;
        let (j, l) = ((i + 1) % 3, (i + 2) % 3);
        let sj = if k % 2 == 0 { 1.0 } else { -1.0 };
        let sl = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
        let (fj, fl) = (axis(j) * sj, axis(l) * sl);
        EdgeAxis {
            dir: axis(i),
            point: Point3::from(fj * half_extents[j] + fl * half_extents[l]),
            faces: [fj, fl],
            outward: fj + fl,
            exact: true,
        }
    });
    (planes, edges)
}

/// The directions of `edges` with parallel ones kept once (unit length).
pub(crate) fn distinct_directions(edges: &[EdgeAxis]) -> Vec<Vector3<f64>> {
    let mut dirs: Vec<Vector3<f64>> = Vec::new();
    for e in edges {
        let Some(d) = e.dir.try_normalize(1e-300) else {
            continue;
        };
        if !dirs.iter().any(|u| u.cross(&d).norm_squared() < 1e-18) {
            dirs.push(d);
        }
    }
    dirs
}

/// The face planes and edges of the hull with `vertices` and outward `triangles` (its own
/// frame). Triangles rather than parry's merged faces: merging keeps one triangle's normal
/// for faces up to ~1e-4 rad apart, which would cost the depth its exactness. An edge
/// whose two triangles are not both known (rounding can break a hull's topology) is marked
/// inexact, and its support is searched instead. `inside` is a point strictly inside.
pub(crate) fn polyhedron_features(
    points: &[Point3<f64>],
    triangles: &[[u32; 3]],
    inside: &Point3<f64>,
) -> (Vec<Plane>, Vec<EdgeAxis>) {
    let mut planes = Vec::with_capacity(triangles.len());
    let mut normals = Vec::with_capacity(triangles.len());
    // (low vertex, high vertex, triangle) for each side of each triangle.
    let mut sides: Vec<(u32, u32, usize)> = Vec::with_capacity(3 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|i| points[i as usize]);
        let normal = (b - a).cross(&(c - a)).try_normalize(0.0);
        if let Some(normal) = normal {
            let offset = [a, b, c]
                .iter()
                .map(|p| normal.dot(&p.coords))
                .fold(f64::NEG_INFINITY, f64::max);
            planes.push(Plane { normal, offset });
        }
        normals.push(normal);
        for k in 0..3 {
            let (v, w) = (tri[k], tri[(k + 1) % 3]);
            sides.push((v.min(w), v.max(w), t));
        }
    }
    sides.sort_unstable();
    let mut edges = Vec::with_capacity(sides.len() / 2);
    let mut k = 0;
    while k < sides.len() {
        let (a, b, t1) = sides[k];
        let run = sides[k..]
            .iter()
            .take_while(|s| (s.0, s.1) == (a, b))
            .count();
        let t2 = if run == 2 { sides[k + 1].2 } else { t1 };
        let (pa, pb) = (points[a as usize], points[b as usize]);
        let (f1, f2) = (normals[t1], normals[t2]);
        let exact = run == 2 && f1.is_some() && f2.is_some();
        let faces = [f1.unwrap_or_default(), f2.unwrap_or_default()];
        edges.push(EdgeAxis {
            dir: pb - pa,
            point: pa,
            faces,
            // From a point inside to the edge: on the outward side of every supporting
            // plane through the edge, even where the two faces are nearly opposite.
            outward: pa - inside,
            exact,
        });
        k += run;
    }
    (planes, edges)
}
