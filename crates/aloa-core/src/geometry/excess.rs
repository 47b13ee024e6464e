//! The excess of a shape over a mesh: the largest distance by which the shape's surface
//! lies outside the mesh's solid — how much fatter than the link a convex piece makes it.
//! This is the one place it is measured ([`excess`]); link shapes report it
//! ([`LinkGeometry::excesses`](crate::robot::LinkGeometry::excesses)) and the convex
//! decomposition ([`decompose()`](super::decompose())) splits until it is small.
//!
//! # What is computed
//! For a surface `S` (outward triangles, grown by `grow`) and a solid `M`
//! ([`MeshSolid`]: inside where the winding number is at least ½), the value `E` with
//!
//! `max_{x ∈ S ⊕ grow} dist(x, M)  ≤  E  ≤  max(true excess + tolerance, floor)`
//!
//! — an upper bound, exact to `tolerance` above the floor. It is found by branch and
//! bound over the surface's triangles, with two bounds of `dist(·, M)` over a triangle
//! `T`: it is 1-Lipschitz, so it is at most its largest value at the corners plus `T`'s
//! covering radius (every point of a triangle lies within ⅔ of its longest edge of a
//! corner); and for any convex part `S` of `M` it is at most `dist(x, S)`, a convex
//! function whose maximum over `T` is at a corner, so with `S_j` the mesh triangle nearest
//! corner `j` (or the corner itself when inside) it is at most `min_j max_i dist(v_i, S_j)`
//! — tight over a hollow whose floor is one triangle, where the corners share it. Triangles whose bound is highest are split in four until no bound
//! exceeds the largest value found by more than `tolerance` (or is below `floor`). A triangle lying in the plane of the mesh's
//! own triangles and covered by them (their areas of overlap sum to its area) is on the
//! mesh (within [`COPLANAR`], which the value then includes), and a triangle whose corners
//! are inside the solid and which meets none of the mesh's triangles is inside it: either
//! way it is not split further.
//! Growing by `grow` adds at most `grow`.
//!
//! For a closed mesh `dist(·, M)` is the distance to its triangles outside the solid, and
//! the bound holds as stated. For an open mesh (holes), the solid is where the winding
//! number is at least ½, and outside it the distance is taken to the triangles: across a
//! hole the value is the distance to the hole's rim, so a shape spanning a hole counts as
//! outside there (conservative).

use std::collections::{BinaryHeap, HashMap};

use nalgebra::{Point3, Vector3};

use super::mesh_solid::MeshSolid;
use crate::distance::closest_point_triangle_point;

/// How far from a surface triangle's plane (m) the mesh's triangles may lie and still
/// count as covering it (a mesh's vertices are single-precision floats: a planar quad's
/// two triangles are a few 1e-8 m out of one plane).
pub const COPLANAR: f64 = 1e-6;

/// How finely [`excess`] resolves.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ExcessOptions {
    /// The value returned is at most this above the true excess (m).
    pub tolerance: f64,
    /// Excess below this is not resolved (m): a value under it means "at most this".
    pub floor: f64,
    /// Most points of the surface evaluated; past it the bound reached is returned (still
    /// an upper bound, looser).
    pub max_evaluations: usize,
}

impl ExcessOptions {
    /// What link shapes report: 0.25 mm above the excess, resolved down to 0.5 mm.
    pub const REPORT: Self = Self {
        tolerance: 2.5e-4,
        floor: 5e-4,
        max_evaluations: 200_000,
    };
    /// What a mesh's hull standing in for its pieces in the self-collision pairs reports
    /// (often centimetres out, where 1 mm tells enough): 1 mm above the excess, resolved
    /// down to 1.5 mm.
    pub const STAND_IN: Self = Self {
        tolerance: 1e-3,
        floor: 1.5e-3,
        max_evaluations: 20_000,
    };
    /// What the decomposition's search compares cuts by: 1 mm, resolved down to 1.5 mm.
    pub const SEARCH: Self = Self {
        tolerance: 1e-3,
        floor: 1.5e-3,
        max_evaluations: 800,
    };
}

/// The measured excess of a shape (module docs).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Excess {
    /// The upper bound `E` (m), `grow` included.
    pub value: f64,
    /// The largest excess found at a point, without `grow` (a lower bound of the excess of
    /// the surface before growing), and that point.
    pub found: f64,
    pub witness: Point3<f64>,
    /// Points of the surface evaluated.
    pub evaluations: usize,
}

type Tri = [Point3<f64>; 3];

/// A triangle of the surface still to resolve, ordered by its bound.
struct Cell {
    bound: f64,
    tri: Tri,
    values: [f64; 3],
    /// A convex part of the solid nearest each corner.
    nearest: [Anchor; 3],
    /// Mesh triangles in its plane (indices), inherited by its parts.
    coplanar: std::rc::Rc<Vec<u32>>,
}

impl PartialEq for Cell {
    fn eq(&self, other: &Self) -> bool {
        self.bound == other.bound
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Cell {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.bound.total_cmp(&other.bound)
    }
}

fn longest_edge(t: &Tri) -> f64 {
    (t[1] - t[0])
        .norm()
        .max((t[2] - t[1]).norm())
        .max((t[0] - t[2]).norm())
}

fn area_normal(t: &Tri) -> Vector3<f64> {
    0.5 * (t[1] - t[0]).cross(&(t[2] - t[0]))
}

/// A convex part of the solid near a point: the point itself (inside), or the mesh
/// triangle nearest it.
#[derive(Copy, Clone, Debug)]
enum Anchor {
    Point(Point3<f64>),
    Triangle(u32),
}

impl Anchor {
    fn distance(&self, solid: &MeshSolid, x: &Point3<f64>) -> f64 {
        match self {
            Self::Point(q) => (x - q).norm(),
            Self::Triangle(k) => {
                let [a, b, c] = solid.triangle(*k as usize);
                (closest_point_triangle_point(x, &a, &b, &c) - x).norm()
            }
        }
    }
}

/// A bound of the excess over `tri` (module docs): the Lipschitz bound and the nearest
/// parts' convex bound, the smaller.
fn cell_bound(solid: &MeshSolid, tri: &Tri, values: &[f64; 3], nearest: &[Anchor; 3]) -> f64 {
    let lipschitz = values.iter().fold(0.0f64, |m, v| m.max(*v)) + 2.0 / 3.0 * longest_edge(tri);
    let convex = nearest
        .iter()
        .map(|q| {
            tri.iter()
                .map(|v| q.distance(solid, v))
                .fold(0.0f64, f64::max)
        })
        .fold(f64::INFINITY, f64::min);
    lipschitz.min(convex)
}

/// The mesh triangles lying in the plane of `t` (within `tol`), among those near it.
fn coplanar_triangles(solid: &MeshSolid, t: &Tri, tol: f64, scratch: &mut Vec<u32>) -> Vec<u32> {
    let Some(n) = area_normal(t).try_normalize(0.0) else {
        return Vec::new();
    };
    let offset = n.dot(&t[0].coords);
    let lo = t[0].coords.inf(&t[1].coords).inf(&t[2].coords) - Vector3::repeat(tol);
    let hi = t[0].coords.sup(&t[1].coords).sup(&t[2].coords) + Vector3::repeat(tol);
    scratch.clear();
    solid.triangles_in_box(&lo, &hi, scratch);
    scratch
        .iter()
        .copied()
        .filter(|&k| {
            let s = solid.triangle(k as usize);
            s.iter().all(|p| (n.dot(&p.coords) - offset).abs() <= tol)
        })
        .collect()
}

/// The area of the part of triangle `t` (normal `n`) inside triangle `s` (in its plane).
fn overlap_area(t: &Tri, s: &Tri, n: &Vector3<f64>) -> f64 {
    let ns = (s[1] - s[0]).cross(&(s[2] - s[0]));
    if ns.norm_squared() == 0.0 {
        return 0.0;
    }
    let mut poly: Vec<Point3<f64>> = t.to_vec();
    for i in 0..3 {
        let (a, b) = (s[i], s[(i + 1) % 3]);
        // Points of `s`'s plane on the inner side of edge a→b.
        let inward = ns.cross(&(b - a));
        let side = |p: &Point3<f64>| (p - a).dot(&inward);
        let mut next = Vec::with_capacity(poly.len() + 1);
        for k in 0..poly.len() {
            let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
            let (sp, sq) = (side(&p), side(&q));
            if sp >= 0.0 {
                next.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                next.push(p + (q - p) * (sp / (sp - sq)));
            }
        }
        poly = next;
        if poly.len() < 3 {
            return 0.0;
        }
    }
    let mut sum = Vector3::zeros();
    for k in 1..poly.len() - 1 {
        sum += (poly[k] - poly[0]).cross(&(poly[k + 1] - poly[0]));
    }
    0.5 * sum.dot(n).abs()
}

/// `true` if triangles `a` and `b` share no point, by the separating-axis test (their
/// normals and the cross products of their edges); touching counts as meeting.
fn apart(a: &Tri, b: &Tri) -> bool {
    let edges = |t: &Tri| [t[1] - t[0], t[2] - t[1], t[0] - t[2]];
    let (ea, eb) = (edges(a), edges(b));
    let mut axes = vec![ea[0].cross(&ea[1]), eb[0].cross(&eb[1])];
    for u in &ea {
        for v in &eb {
            axes.push(u.cross(v));
        }
    }
    axes.iter().any(|n| {
        if n.norm_squared() < 1e-30 {
            return false;
        }
        let span = |t: &Tri| {
            t.iter()
                .map(|p| n.dot(&p.coords))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                })
        };
        let ((alo, ahi), (blo, bhi)) = (span(a), span(b));
        ahi < blo || bhi < alo
    })
}

/// `true` if `t` meets none of the mesh's triangles.
fn clear_of_surface(solid: &MeshSolid, t: &Tri, scratch: &mut Vec<u32>) -> bool {
    let lo = t[0].coords.inf(&t[1].coords).inf(&t[2].coords);
    let hi = t[0].coords.sup(&t[1].coords).sup(&t[2].coords);
    scratch.clear();
    solid.triangles_in_box(&lo, &hi, scratch);
    scratch
        .iter()
        .all(|&k| apart(t, &solid.triangle(k as usize)))
}

/// `true` if every point of `t` is inside the solid: its corners are (`values` all 0,
/// none on the surface) and it meets no triangle of the mesh.
fn inside(solid: &MeshSolid, t: &Tri, values: &[f64; 3], scratch: &mut Vec<u32>) -> bool {
    values.iter().all(|&v| v == 0.0) && clear_of_surface(solid, t, scratch)
}

/// `true` if the mesh triangles `coplanar` cover `t`.
fn covered(solid: &MeshSolid, t: &Tri, coplanar: &[u32]) -> bool {
    let normal = area_normal(t);
    let area = normal.norm();
    if coplanar.is_empty() || area == 0.0 {
        return area == 0.0;
    }
    let n = normal / area;
    let mut sum = 0.0;
    for &k in coplanar {
        sum += overlap_area(t, &solid.triangle(k as usize), &n);
        if sum >= area * (1.0 - 1e-9) {
            return true;
        }
    }
    false
}

/// The excess of the surface `triangles` (outward, each given by its corners) grown by
/// `grow` over `solid` (module docs for what is bounded and how).
///
/// # Performance
/// One surface distance and one winding number per point evaluated: a covered triangle
/// costs none, a triangle bridging a hollow of the mesh as many as its bound needs.
pub fn excess(triangles: &[Tri], grow: f64, solid: &MeshSolid, options: &ExcessOptions) -> Excess {
    let mut scratch = Vec::new();
    let mut probe = Probe {
        solid,
        found: 0.0,
        witness: triangles.first().map_or(Point3::origin(), |t| t[0]),
        evaluations: 0,
        seen: HashMap::new(),
    };
    let mut used_coverage = false;
    let mut heap = BinaryHeap::new();
    for t in triangles {
        let coplanar = std::rc::Rc::new(coplanar_triangles(solid, t, COPLANAR, &mut scratch));
        if covered(solid, t, &coplanar) {
            used_coverage = true;
            continue;
        }
        let evaluated = t.map(|p| probe.eval(&p, &[]));
        let values = evaluated.map(|e| e.0);
        if inside(solid, t, &values, &mut scratch) {
            continue;
        }
        let nearest = evaluated.map(|e| e.1);
        heap.push(Cell {
            bound: cell_bound(solid, t, &values, &nearest),
            tri: *t,
            values,
            nearest,
            coplanar,
        });
    }
    let mut value = probe.found;
    while let Some(cell) = heap.pop() {
        value = probe.found.max(cell.bound);
        let resolved = cell.bound <= (probe.found + options.tolerance).max(options.floor);
        if resolved || probe.evaluations >= options.max_evaluations {
            break;
        }
        value = probe.found;
        let [a, b, c] = cell.tri;
        let mids = [
            nalgebra::center(&a, &b),
            nalgebra::center(&b, &c),
            nalgebra::center(&c, &a),
        ];
        let [ea, eb, ec] = [0, 1, 2].map(|k| (cell.values[k], cell.nearest[k]));
        let m = mids.map(|p| probe.eval(&p, &cell.nearest));
        let children = [
            [a, mids[0], mids[2]],
            [mids[0], b, mids[1]],
            [mids[2], mids[1], c],
            [mids[0], mids[1], mids[2]],
        ];
        let evals = [
            [ea, m[0], m[2]],
            [m[0], eb, m[1]],
            [m[2], m[1], ec],
            [m[0], m[1], m[2]],
        ];
        for (tri, e) in children.into_iter().zip(evals) {
            let values = e.map(|x| x.0);
            if covered(solid, &tri, &cell.coplanar) {
                used_coverage = true;
                continue;
            }
            if inside(solid, &tri, &values, &mut scratch) {
                continue;
            }
            let nearest = e.map(|x| x.1);
            heap.push(Cell {
                bound: cell_bound(solid, &tri, &values, &nearest),
                tri,
                values,
                nearest,
                coplanar: std::rc::Rc::clone(&cell.coplanar),
            });
        }
    }
    if heap.is_empty() {
        value = value.max(probe.found);
    }
    // A covered triangle lies within COPLANAR of the mesh's own.
    if used_coverage {
        value = value.max(COPLANAR);
    }
    Excess {
        value: value + grow,
        found: probe.found,
        witness: probe.witness,
        evaluations: probe.evaluations,
    }
}

/// The points evaluated so far (a corner shared by cells is evaluated once): the largest
/// excess found, where, and how many.
struct Probe<'a> {
    solid: &'a MeshSolid,
    found: f64,
    witness: Point3<f64>,
    evaluations: usize,
    seen: HashMap<[u64; 3], (f64, Anchor)>,
}

impl Probe<'_> {
    /// The excess at `p` and the convex part of the solid nearest it; `near`, the parts
    /// nearest to points next to `p`, start the search.
    fn eval(&mut self, p: &Point3<f64>, near: &[Anchor]) -> (f64, Anchor) {
        let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        if let Some(&hit) = self.seen.get(&key) {
            return hit;
        }
        self.evaluations += 1;
        let hint = near.iter().find_map(|a| match a {
            Anchor::Triangle(t) => Some(*t as usize),
            Anchor::Point(_) => None,
        });
        let (f, triangle) = self.solid.outside_triangle(p, hint);
        let anchor = match triangle {
            Some(t) => Anchor::Triangle(t as u32),
            None => Anchor::Point(*p),
        };
        if f > self.found {
            self.found = f;
            self.witness = *p;
        }
        self.seen.insert(key, (f, anchor));
        (f, anchor)
    }
}

#[cfg(test)]
mod tests {
    use super::super::hull::{convex_hull, Hull};
    use super::*;

    /// An L-shaped prism (two boxes), closed and outward: its hull bridges the inner corner.
    fn l_shape() -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
        // The L in the xy-plane: (0,0)-(2,0)-(2,1)-(1,1)-(1,2)-(0,2), extruded z in [0, 1].
        let outline = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ];
        let mut v = Vec::new();
        for z in [0.0, 1.0] {
            for (x, y) in outline {
                v.push(Point3::new(x, y, z));
            }
        }
        let mut t: Vec<[u32; 3]> = Vec::new();
        // Sides: counter-clockwise outline, outward normals.
        for i in 0..6u32 {
            let j = (i + 1) % 6;
            t.push([i, j, j + 6]);
            t.push([i, j + 6, i + 6]);
        }
        // Bottom (normal -z) and top (+z), as two rectangles each: 0-1-2-3 and 0-3-4-5.
        for quad in [[0u32, 1, 2, 3], [0, 3, 4, 5]] {
            let [a, b, c, d] = quad;
            t.push([a, c, b]);
            t.push([a, d, c]);
            t.push([a + 6, b + 6, c + 6]);
            t.push([a + 6, c + 6, d + 6]);
        }
        (v, t)
    }

    #[test]
    fn the_hull_of_an_l_is_as_far_out_as_its_bridged_corner() {
        let (v, t) = l_shape();
        let solid = MeshSolid::new(v.clone(), t).unwrap();
        let Hull::Solid(hull) = convex_hull(&v).unwrap() else {
            panic!()
        };
        let tris: Vec<Tri> = hull
            .triangles
            .iter()
            .map(|t| t.map(|i| hull.vertices[i as usize]))
            .collect();
        let e = excess(&tris, 0.0, &solid, &ExcessOptions::REPORT);
        // The diagonal face from (2,1) to (1,2) at (2 - s, 1 + s) is min(s, 1 - s) from the
        // L's two bars: 0.5 at its middle.
        let exact = 0.5;
        assert!(e.value >= exact - 1e-9, "{e:?}");
        assert!(
            e.value <= exact + ExcessOptions::REPORT.tolerance + 1e-9,
            "{e:?}"
        );
        // Grown by 1 mm: 1 mm more.
        let grown = excess(&tris, 1e-3, &solid, &ExcessOptions::REPORT);
        assert!((grown.value - e.value - 1e-3).abs() < 1e-12);
    }

    #[test]
    fn a_convex_mesh_has_no_excess_and_costs_no_sample() {
        let (v, t) = super::super::mesh_solid::tests::box_mesh(Vector3::new(0.1, 0.2, 0.3), 3);
        let solid = MeshSolid::new(v.clone(), t).unwrap();
        let Hull::Solid(hull) = convex_hull(&v).unwrap() else {
            panic!()
        };
        let tris: Vec<Tri> = hull
            .triangles
            .iter()
            .map(|t| t.map(|i| hull.vertices[i as usize]))
            .collect();
        let e = excess(&tris, 0.0, &solid, &ExcessOptions::REPORT);
        // Covered by the mesh's own faces: at most their coplanarity slack, no sample.
        assert!(e.value <= COPLANAR, "{e:?}");
        assert_eq!(e.evaluations, 0);
    }
}
