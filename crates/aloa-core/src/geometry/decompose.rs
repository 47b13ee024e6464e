//! Convex decomposition of a mesh by cutting planes, until every piece lies within a bound
//! of the mesh ([`decompose`]).
//!
//! # The method (after CoACD, Wei et al. 2022, without its tree search)
//! A *part* is the mesh's solid cut by some half-spaces; its convex piece is the hull of
//! the part's surface (the mesh's triangles clipped by the half-spaces), which contains the
//! part. The parts of a cut partition the solid, so the pieces together contain the whole
//! mesh. Starting from the whole mesh:
//!
//! 1. the part whose piece has the largest [`excess`] (measured with
//!    [`ExcessOptions::SEARCH`]) is cut, if that excess is above the bound and the piece
//!    budget ([`DecomposeOptions::max_pieces`]) allows;
//! 2. the cut is the plane, among candidates, whose two pieces have the smallest larger
//!    excess: planes normal to the part's principal axes and to the mesh frame's axes, at
//!    [`OFFSETS`] evenly spaced offsets and through the mesh point nearest the deepest
//!    point of the piece's excess; and the planes through that point that bisect the
//!    crease the piece bridges there (the two surfaces meeting at a concave edge, found by
//!    splitting the normals of the mesh's triangles around it in two), so that two
//!    interpenetrating cylinders are cut along their seam; then the best refined by
//!    halving its offset step twice;
//! 3. a cut is taken if its worse piece is less far out than the part, or as far out but
//!    both pieces markedly smaller (a seam between two surfaces needs to be cut short
//!    before a plane lowers its excess); a part no candidate cut improves is kept as it is.
//!
//! Each final piece is simplified to at most [`DecomposeOptions::max_vertices`] vertices
//! and grown to contain the part again ([`simplify`]), and its excess is measured once more
//! with [`ExcessOptions::REPORT`], growth included: that is the number reported. If it is
//! still above the bound, its part is cut again while the budget allows.
//!
//! Deterministic: the same mesh and options give the same pieces.

use std::ops::ControlFlow;

use nalgebra::{Matrix3, Point3, Vector3};

use super::excess::{excess, Excess, ExcessOptions};
use super::hull::{centroid, convex_hull, simplify, Hull, SolidHull};
use super::mesh_solid::MeshSolid;

/// Offsets tried along each candidate normal.
pub const OFFSETS: usize = 5;

/// How far to decompose.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct DecomposeOptions {
    /// The excess every piece should stay within (m). Default 3 mm.
    pub bound: f64,
    /// Most pieces of one mesh (each costs a distance query per obstacle and per
    /// self-collision partner, every control step). Default 8.
    pub max_pieces: usize,
    /// Most vertices of one piece (each support query of a distance costs one pass over
    /// them); doubled, twice at most, for a piece whose growth would put it past the
    /// bound. Default 64.
    pub max_vertices: usize,
}

impl Default for DecomposeOptions {
    fn default() -> Self {
        Self {
            bound: 3e-3,
            max_pieces: 8,
            max_vertices: 64,
        }
    }
}

/// One convex piece: a polyhedron, the growth that makes it contain its part of the mesh,
/// and its measured excess ([`Excess::value`], growth included).
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexPiece {
    pub hull: SolidHull,
    pub margin: f64,
    pub excess: f64,
}

/// The decomposition stopped: the progress callback asked it to.
#[derive(Copy, Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the convex decomposition was interrupted")]
pub struct Interrupted;

/// A half-space `n·x ≤ d`.
type Plane = (Vector3<f64>, f64);

struct Part {
    /// The mesh's triangles clipped to the part (convex polygons).
    polygons: Vec<Vec<Point3<f64>>>,
    hull: SolidHull,
    excess: Excess,
    /// No candidate cut improved it.
    stuck: bool,
}

fn triangles_of(hull: &SolidHull) -> Vec<[Point3<f64>; 3]> {
    hull.triangles
        .iter()
        .map(|t| t.map(|i| hull.vertices[i as usize]))
        .collect()
}

/// The part of convex polygon `poly` with `n·x ≤ d`.
fn clip(poly: &[Point3<f64>], (n, d): &Plane) -> Vec<Point3<f64>> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (sp, sq) = (n.dot(&p.coords) - d, n.dot(&q.coords) - d);
        if sp <= 0.0 {
            out.push(p);
        }
        if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
            out.push(p + (q - p) * (sp / (sp - sq)));
        }
    }
    out
}

/// The distinct points of `polygons` (neighbouring polygons share their corners).
fn points_of(polygons: &[Vec<Point3<f64>>]) -> Vec<Point3<f64>> {
    let mut seen = std::collections::HashSet::new();
    polygons
        .iter()
        .flatten()
        .filter(|p| seen.insert([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]))
        .copied()
        .collect()
}

/// The solid hull of `polygons`' points, if they span a volume.
fn solid_of(polygons: &[Vec<Point3<f64>>]) -> Option<SolidHull> {
    let pts = points_of(polygons);
    if pts.len() < 4 {
        return None;
    }
    match convex_hull(&pts).ok()? {
        Hull::Solid(s) => Some(s),
        _ => None,
    }
}

fn make_part(solid: &MeshSolid, polygons: Vec<Vec<Point3<f64>>>) -> Option<Part> {
    let hull = solid_of(&polygons)?;
    let excess = excess(&triangles_of(&hull), 0.0, solid, &ExcessOptions::SEARCH);
    Some(Part {
        polygons,
        hull,
        excess,
        stuck: false,
    })
}

/// `part` cut by `plane` into (below, above), or `None` if either side spans no volume.
fn split(solid: &MeshSolid, part: &Part, (n, d): Plane) -> Option<(Part, Part)> {
    let (mut below, mut above) = (Vec::new(), Vec::new());
    for poly in &part.polygons {
        let b = clip(poly, &(n, d));
        if b.len() >= 3 {
            below.push(b);
        }
        let a = clip(poly, &(-n, -d));
        if a.len() >= 3 {
            above.push(a);
        }
    }
    Some((make_part(solid, below)?, make_part(solid, above)?))
}

/// The candidate normals of a part: its principal axes and the frame's axes, without
/// near-repeats.
fn normals(points: &[Point3<f64>]) -> Vec<Vector3<f64>> {
    let c = centroid(points);
    let cov = points.iter().fold(Matrix3::zeros(), |m, p| {
        let d = p - c;
        m + d * d.transpose()
    });
    let eig = cov.symmetric_eigen();
    let mut out: Vec<Vector3<f64>> = Vec::new();
    let mut order: Vec<usize> = (0..3).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let principal = order
        .iter()
        .map(|&k| eig.eigenvectors.column(k).into_owned());
    for n in principal.chain([Vector3::x(), Vector3::y(), Vector3::z()]) {
        let Some(n) = n.try_normalize(1e-12) else {
            continue;
        };
        if out.iter().all(|m| m.dot(&n).abs() < 0.97) {
            out.push(n);
        }
    }
    out
}

/// The normals of the planes bisecting the crease of the mesh near `at`: the mesh's
/// triangles within `radius` (three times it if too few) split by their normals into two
/// groups (2-means on the sphere, seeded with the two most different normals); the plane
/// normal to the difference of the groups' mean normals contains the crease and bisects
/// its angle. Empty where the surface there is one smooth sheet.
fn crease_normals(solid: &MeshSolid, at: &Point3<f64>, radius: f64) -> Vec<Vector3<f64>> {
    let mut near: Vec<(Vector3<f64>, f64)> = Vec::new();
    let mut ids = Vec::new();
    for r in [radius, 3.0 * radius, 9.0 * radius] {
        ids.clear();
        let h = Vector3::repeat(r);
        solid.triangles_in_box(&(at.coords - h), &(at.coords + h), &mut ids);
        near = ids
            .iter()
            .filter_map(|&k| {
                let [a, b, c] = solid.triangle(k as usize);
                let n = (b - a).cross(&(c - a));
                let area = n.norm();
                (area > 0.0).then(|| (n / area, area))
            })
            .collect();
        if near.len() >= 4 {
            break;
        }
    }
    if near.len() < 2 {
        return Vec::new();
    }
    // Seeds: the pair of normals farthest apart.
    let (mut m1, mut m2) = (near[0].0, near[0].0);
    let mut widest = 2.0;
    for (i, a) in near.iter().enumerate() {
        for b in &near[i + 1..] {
            let d = a.0.dot(&b.0);
            if d < widest {
                (widest, m1, m2) = (d, a.0, b.0);
            }
        }
    }
    if widest > 0.9 {
        return Vec::new(); // one smooth sheet
    }
    for _ in 0..8 {
        let (mut s1, mut s2) = (Vector3::zeros(), Vector3::zeros());
        for (n, w) in &near {
            if n.dot(&m1) >= n.dot(&m2) {
                s1 += *n * *w;
            } else {
                s2 += *n * *w;
            }
        }
        match (s1.try_normalize(1e-12), s2.try_normalize(1e-12)) {
            (Some(a), Some(b)) => (m1, m2) = (a, b),
            _ => break,
        }
    }
    [m1 - m2, m1 + m2]
        .iter()
        .filter_map(|n| n.try_normalize(1e-9))
        .collect()
}

/// The diagonal of a hull's bounding box (m).
fn diagonal(hull: &SolidHull) -> f64 {
    let (lo, hi) = hull.vertices.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
    );
    (hi - lo).norm()
}

/// `true` if both pieces of a cut are markedly smaller than the part: a cut that leaves
/// the excess where it was but halves the problem, which seams between two surfaces
/// (interpenetrating cylinders) need before any single plane lowers their excess.
fn shrinks(part: &Part, pair: &(Part, Part)) -> bool {
    let d = diagonal(&part.hull);
    diagonal(&pair.0.hull) <= 0.8 * d && diagonal(&pair.1.hull) <= 0.8 * d
}

/// How good a cut is: the larger excess of its two pieces, then their sum.
fn score(pair: &(Part, Part)) -> (f64, f64) {
    let (a, b) = (pair.0.excess.value, pair.1.excess.value);
    (a.max(b), a + b)
}

fn better(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// A cut's two pieces, its normal, offset and offset step.
type Cut = ((Part, Part), Vector3<f64>, f64, f64);

/// The best cut of `part` found among the candidates (module docs), with its normal, offset
/// and offset step; `None` if none gives two solid pieces.
fn best_cut(
    solid: &MeshSolid,
    part: &Part,
    progress: &mut dyn FnMut() -> ControlFlow<()>,
) -> Result<Option<(Part, Part)>, Interrupted> {
    let points = points_of(&part.polygons);
    let witness = solid.closest_point(&part.excess.witness).1;
    let mut best: Option<Cut> = None;
    let mut consider =
        |n: Vector3<f64>, d: f64, step: f64, best: &mut Option<Cut>| -> Result<(), Interrupted> {
            if progress().is_break() {
                return Err(Interrupted);
            }
            if let Some(pair) = split(solid, part, (n, d)) {
                if best
                    .as_ref()
                    .is_none_or(|b| better(score(&pair), score(&b.0)))
                {
                    *best = Some((pair, n, d, step));
                }
            }
            Ok(())
        };
    let mut directions = normals(&points);
    let creases = crease_normals(solid, &witness, part.excess.value.max(1e-3));
    for n in &creases {
        if directions.iter().all(|m| m.dot(n).abs() < 0.999) {
            directions.push(*n);
        }
    }
    for n in directions {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let t = n.dot(&p.coords);
                (lo.min(t), hi.max(t))
            });
        let step = (hi - lo) / (OFFSETS + 1) as f64;
        if step <= 1e-9 {
            continue;
        }
        for k in 1..=OFFSETS {
            consider(n, lo + step * k as f64, step, &mut best)?;
        }
        // Through the mesh point nearest the deepest point of the excess: a hollow's edge.
        let through = n.dot(&witness.coords);
        let inset = 1e-6 * (hi - lo).max(1e-3);
        if through > lo + inset && through < hi - inset {
            consider(n, through, step, &mut best)?;
        }
    }
    // Refine the best offset: half and a quarter of its step either side.
    if let Some((_, n, d, step)) = best.as_ref().map(|b| ((), b.1, b.2, b.3)) {
        for delta in [-0.5, 0.5, -0.25, 0.25] {
            consider(n, d + delta * step, step, &mut best)?;
        }
    }
    Ok(best.map(|b| b.0))
}

/// The final piece of a part: simplified, grown, measured.
fn piece_of(solid: &MeshSolid, part: &Part, options: &DecomposeOptions) -> ConvexPiece {
    piece_of_hull(solid, &part.hull, options)
}

/// `hull` simplified to `budget` vertices within a sixth of the bound (so that growing
/// costs little of it), with the growth that contains it again; as it is, not grown, where
/// it cannot be simplified.
pub(crate) fn simplified_hull(
    hull: &SolidHull,
    budget: usize,
    options: &DecomposeOptions,
) -> (SolidHull, f64) {
    match simplify(hull, budget, options.bound / 6.0) {
        Some(s) => (s.hull, s.margin),
        None => (hull.clone(), 0.0),
    }
}

/// `hull` (grown by `margin`) as a piece, with its excess over `solid` measured to
/// `resolution`.
pub(crate) fn measured_piece(
    solid: &MeshSolid,
    hull: SolidHull,
    margin: f64,
    resolution: &ExcessOptions,
) -> ConvexPiece {
    let e = excess(&triangles_of(&hull), margin, solid, resolution);
    ConvexPiece {
        hull,
        margin,
        excess: e.value,
    }
}

/// `hull` simplified to the vertex budget (within a sixth of the bound, so that growing
/// costs little of it), grown and measured; if the growth puts it past the bound, the
/// budget is doubled, twice at most (a curved piece needs more vertices than a flat one).
pub(crate) fn piece_of_hull(
    solid: &MeshSolid,
    hull: &SolidHull,
    options: &DecomposeOptions,
) -> ConvexPiece {
    let mut budget = options.max_vertices;
    loop {
        let (kept, margin) = simplified_hull(hull, budget, options);
        let piece = measured_piece(solid, kept, margin, &ExcessOptions::REPORT);
        if piece.excess <= options.bound
            || margin == 0.0
            || budget >= 4 * options.max_vertices
            || piece.excess - margin > options.bound
        {
            return piece;
        }
        budget *= 2;
    }
}

/// The convex pieces of `solid`'s mesh (module docs for the method).
///
/// # Arguments
/// * `solid` — the mesh, in the frame the pieces are wanted in.
/// * `options` — the bound, the budget of pieces and of vertices per piece.
/// * `progress` — called after every candidate cut; `Break` stops with [`Interrupted`].
///
/// # Returns
/// The pieces (at least one), or `Ok(None)` if the mesh's points span no volume (a flat or
/// degenerate mesh, which has no convex pieces), or [`Interrupted`].
///
/// # Performance
/// Each cut evaluates about thirty candidates, each two hulls and their excess; a convex
/// mesh costs one hull and one measure. The mesh's size enters through the hulls and the
/// clipped triangles, not through the number of cuts.
pub fn decompose(
    solid: &MeshSolid,
    options: &DecomposeOptions,
    progress: &mut dyn FnMut() -> ControlFlow<()>,
) -> Result<Option<Vec<ConvexPiece>>, Interrupted> {
    let polygons: Vec<Vec<Point3<f64>>> = (0..solid.triangles().len())
        .map(|t| solid.triangle(t).to_vec())
        .collect();
    let Some(root) = make_part(solid, polygons) else {
        return Ok(None);
    };
    let mut parts = vec![root];
    let mut pieces: Vec<Option<ConvexPiece>> = vec![None];
    let budget = options.max_pieces.max(1);
    loop {
        // The worst part still above the bound: by its search measure until it is below,
        // then by its reported piece.
        let mut worst: Option<(usize, f64)> = None;
        for (k, part) in parts.iter().enumerate() {
            if part.stuck {
                continue;
            }
            let e = match &pieces[k] {
                Some(p) => p.excess,
                None => part.excess.value,
            };
            if e > options.bound && worst.is_none_or(|w| e > w.1) {
                worst = Some((k, e));
            }
        }
        let Some((k, _)) = worst else {
            // Every part is within the bound by its search measure (or stuck): measure the
            // pieces not measured yet; those that come out above it are cut again.
            let mut all_measured = true;
            for (k, part) in parts.iter().enumerate() {
                if pieces[k].is_none() {
                    pieces[k] = Some(piece_of(solid, part, options));
                    all_measured = false;
                }
                if progress().is_break() {
                    return Err(Interrupted);
                }
            }
            if all_measured {
                break;
            }
            continue;
        };
        if parts.len() >= budget {
            // No room to cut: measure what is left and stop.
            for (k, part) in parts.iter().enumerate() {
                if pieces[k].is_none() {
                    pieces[k] = Some(piece_of(solid, part, options));
                }
            }
            break;
        }
        // A cut is taken if its worse piece is better than the part as it is.
        let now = match &pieces[k] {
            Some(p) => p.excess.min(parts[k].excess.value),
            None => parts[k].excess.value,
        };
        let cut = best_cut(solid, &parts[k], progress)?;
        match cut {
            Some(pair)
                if score(&pair).0 < now || (score(&pair).0 <= now && shrinks(&parts[k], &pair)) =>
            {
                let (a, b) = pair;
                parts[k] = a;
                pieces[k] = None;
                parts.push(b);
                pieces.push(None);
            }
            _ => {
                parts[k].stuck = true;
                if pieces[k].is_none() {
                    pieces[k] = Some(piece_of(solid, &parts[k], options));
                }
            }
        }
    }
    let mut pieces: Vec<ConvexPiece> = pieces.into_iter().flatten().collect();
    cover_vertices(solid, &mut pieces);
    Ok(Some(pieces))
}

/// Grows the margins so that the pieces together contain every vertex of the mesh: a
/// vertex outside all of them (a sliver the cuts left between two pieces) grows the
/// nearest piece by its distance, and that piece's excess by the same (growing a shape by
/// `δ` moves it at most `δ` further out of the mesh), so "the pieces contain the mesh" is
/// true of its vertices, not only up to the simplification.
fn cover_vertices(solid: &MeshSolid, pieces: &mut [ConvexPiece]) {
    if pieces.is_empty() {
        return;
    }
    let planes: Vec<_> = pieces.iter().map(|p| p.hull.planes()).collect();
    for v in solid.vertices() {
        let mut nearest = (f64::INFINITY, 0);
        for (k, p) in pieces.iter().enumerate() {
            let out = p.hull.distance_to_point(v, &planes[k]) - p.margin;
            if out < nearest.0 {
                nearest = (out, k);
            }
            if out <= 0.0 {
                break;
            }
        }
        let (out, k) = nearest;
        if out > 0.0 {
            pieces[k].margin += out;
            pieces[k].excess += out;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A U (three boxes) extruded: a hollow its hull bridges by a full 1.0.
    fn u_shape() -> MeshSolid {
        // Outline counter-clockwise: (0,0)-(3,0)-(3,2)-(2,2)-(2,1)-(1,1)-(1,2)-(0,2).
        let outline = [
            (0.0, 0.0),
            (3.0, 0.0),
            (3.0, 2.0),
            (2.0, 2.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ];
        let n = outline.len() as u32;
        let mut v = Vec::new();
        for z in [0.0, 0.5] {
            for (x, y) in outline {
                v.push(Point3::new(x * 0.1, y * 0.1, z * 0.1));
            }
        }
        let mut t: Vec<[u32; 3]> = Vec::new();
        for i in 0..n {
            let j = (i + 1) % n;
            t.push([i, j, j + n]);
            t.push([i, j + n, i + n]);
        }
        // Caps: the bottom bar 0-1-4-5 ... as three rectangles: [0,1,(3,1)->?]. Triangulate
        // the U as rectangles (0,0)-(3,0)-(3,1)-(0,1) split at the inner corners 4, 5, plus
        // the two posts.
        let quads = [[0u32, 1, 4, 5], [1, 2, 3, 4], [0, 5, 6, 7]];
        for [a, b, c, d] in quads {
            t.push([a, c, b]);
            t.push([a, d, c]);
            t.push([a + n, b + n, c + n]);
            t.push([a + n, c + n, d + n]);
        }
        MeshSolid::new(v, t).unwrap()
    }

    #[test]
    fn a_u_is_cut_into_pieces_within_the_bound_that_contain_it() {
        let solid = u_shape();
        let options = DecomposeOptions {
            bound: 1e-3,
            ..DecomposeOptions::default()
        };
        let pieces = decompose(&solid, &options, &mut || ControlFlow::Continue(()))
            .unwrap()
            .unwrap();
        assert!(pieces.len() >= 3 && pieces.len() <= 12, "{}", pieces.len());
        for p in &pieces {
            assert!(p.excess <= 1e-3, "{p:?}");
        }
        // Every vertex of the mesh lies in some piece (grown by its margin).
        for v in solid.vertices() {
            let inside = pieces.iter().any(|p| {
                let planes = p.hull.planes();
                p.hull.distance_to_point(v, &planes) <= p.margin + 1e-9
            });
            assert!(inside, "{v}");
        }
    }

    #[test]
    fn the_progress_callback_stops_it() {
        let solid = u_shape();
        let mut calls = 0;
        let out = decompose(&solid, &DecomposeOptions::default(), &mut || {
            calls += 1;
            if calls > 2 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        assert_eq!(out, Err(Interrupted));
    }
}
