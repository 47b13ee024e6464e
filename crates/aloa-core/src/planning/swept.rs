//! Swept-radius bounds (Schwarzer, Saha & Latombe 2005): how far any point of a link can
//! move when the joints move, whatever the configuration.
//!
//! Along a joint-space segment `q(t) = q0 + t (q1 − q0)`, a point `p` of link `k` moves
//! with `ṗ = Σ_j J_j(p) q̇_j`, where `|J_j(p)|` is the distance of `p` from joint `j`'s
//! axis (revolute) or 1 (prismatic). Its path is therefore no longer than
//! `λ_k = Σ_j r_jk |Δq_j|` with `r_jk` a bound on `|J_j(p)|` over every configuration and
//! every point of the link: the largest displacement of link `k` over the segment. A
//! coupled (mimic) joint adds `|multiplier|` times its bound to its variable's term.
//!
//! `r_jk` comes from the chain's fixed offsets by the triangle inequality. For a link on
//! body `b` with points `P` (its capsule ends or hull vertices, in body `b`'s frame) and
//! radius `ρ`:
//! * the joint of body `b` itself: `max_p |p_⊥| + ρ`, `p_⊥` the part of `p` normal to the
//!   axis (exact: the axis is fixed in body `b`);
//! * an earlier joint `j`: `|t_⊥| + D_{j+2}`, where `t` is the next joint's origin in body
//!   `j+1`'s frame (fixed, so its part normal to axis `j` is constant) and `D_i` bounds the
//!   distance of the link's points from body `i`'s origin: `D_b = max_p |p| + ρ`,
//!   `D_i = |t_i| + travel_i + D_{i+1}` (`travel`: the largest slide of a prismatic joint
//!   within its limits; infinite without limits, which makes the bound infinite).
//!
//! Two links of the same chain move together under the joints that carry both: those
//! joints move the pair rigidly, and a rigid motion keeps their distance. Seen from the
//! body nearer the base, only the joints after it move the other link, so the pair's
//! distance changes by at most `Σ_{j ≥ b_min} (r_ja + r_jb) |Δq_j|`, `b_min` the lower of
//! their bodies (the joints that move body `b_min` and everything before it are left
//! out). For a hand and an upper arm that drops the shoulder's terms, the largest.
//!
//! `r_jk` holds for every configuration: for the base joint it is the arm stretched out.
//! At a given state the link's points are nearer the axis: within `r_jk(q)`, the distance
//! from joint `j`'s world axis to a capsule containing the link ([`radii_at`](SweptRadii::radii_at)).
//! Along a piece starting there, the link moves relative to that axis only by the joints
//! after `j`, so on the whole piece its points stay within
//! `r_jk(q) + Σ_{i > j} r_ik |Δq_i|` of it. The bound over a piece takes, per joint, the
//! smallest of `r_jk` and that from either end
//! ([`displacement_bound_at`](SweptRadii::displacement_bound_at)).

use crate::distance::LinkShape;
use crate::kinematics::KinematicsData;
use crate::robot::{JointKind, LinkGeometry, Robot};
use nalgebra::{Point3, Vector3};

/// The bounds `r_jk` of a robot's link shapes (one row of chain joints per shape).
#[derive(Clone, Debug, PartialEq)]
pub struct SweptRadii {
    /// `r[k * n_joints + j]`: link `k`, chain joint `j` (0 for joints after the link's body).
    radii: Vec<f64>,
    /// `(variable, |multiplier|)` of each chain joint.
    coupling: Vec<(usize, f64)>,
    /// The body of each link shape (chain joint `j` moves body `j + 1` and the ones after).
    bodies: Vec<usize>,
    /// `true` for a prismatic chain joint (its bound is 1 at every state).
    prismatic: Vec<bool>,
    n_joints: usize,
}

impl SweptRadii {
    /// The bounds of `links` (shapes on `robot`'s bodies, e.g. [`Robot::link_geometry`]).
    ///
    /// # Performance
    /// One pass over each shape's points and the chain; allocates the table.
    pub fn new(robot: &Robot, links: &LinkGeometry) -> Self {
        let joints = robot.joints();
        let n_joints = joints.len();
        let mut radii = vec![0.0; links.len() * n_joints];
        // The largest slide of each prismatic joint within its variable's limits.
        let lim = robot.limits();
        let travel: Vec<f64> = joints
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => 0.0,
                JointKind::Prismatic => {
                    let c = &j.coupling;
                    let ends = [lim.q_min[c.variable], lim.q_max[c.variable]];
                    ends.iter()
                        .map(|&q| (c.multiplier * q + c.offset).abs())
                        .fold(0.0, f64::max)
                }
            })
            .collect();
        for (k, (_, body, shape)) in links.iter().enumerate() {
            if body == 0 {
                continue; // fixed on the base: nothing moves it
            }
            let (points, rho) = shape_points(shape);
            let row = &mut radii[k * n_joints..(k + 1) * n_joints];
            // The joint of the link's own body: its axis through body `body`'s origin.
            let own = &joints[body - 1];
            let axis = own.axis.into_inner();
            row[body - 1] = match own.kind {
                JointKind::Prismatic => 1.0,
                JointKind::Revolute => {
                    points
                        .iter()
                        .map(|p| normal_part(p, &axis))
                        .fold(0.0, f64::max)
                        + rho
                }
            };
            // D: a bound on the points' distance from the origin of body `i`, from the
            // link's body down to the base.
            let mut reach = points.iter().map(|p| p.norm()).fold(0.0, f64::max) + rho;
            for j in (0..body - 1).rev() {
                // Joint j moves body j+1; the next joint's origin `t` is fixed in body j+1.
                let next = &joints[j + 1];
                let t = next.origin.translation.vector;
                let slide = travel[j + 1];
                let axis = joints[j].axis.into_inner();
                row[j] = match joints[j].kind {
                    JointKind::Prismatic => 1.0,
                    JointKind::Revolute => normal_part(&t, &axis) + slide + reach,
                };
                reach += t.norm() + slide;
            }
        }
        let coupling = joints
            .iter()
            .map(|j| (j.coupling.variable, j.coupling.multiplier.abs()))
            .collect();
        Self {
            radii,
            coupling,
            bodies: links.bodies().to_vec(),
            prismatic: joints
                .iter()
                .map(|j| j.kind == JointKind::Prismatic)
                .collect(),
            n_joints,
        }
    }

    /// Number of link shapes.
    pub fn n_links(&self) -> usize {
        self.radii.len().checked_div(self.n_joints).unwrap_or(0)
    }

    /// `r_jk`: the bound on the speed of link `k`'s points per unit speed of chain joint
    /// `j` (m/rad, or 1 for a prismatic joint).
    pub fn radius(&self, link: usize, joint: usize) -> f64 {
        self.radii[link * self.n_joints + joint]
    }

    /// `λ_k = Σ_j r_jk |multiplier_j| |Δq_var(j)|`: the largest displacement of any point
    /// of link `k` when the configuration moves along the straight segment `Δq`
    /// ([`Robot::dof`] entries).
    ///
    /// # Performance
    /// O(chain joints); no allocation.
    #[inline]
    pub fn displacement_bound(&self, link: usize, dq: &[f64]) -> f64 {
        self.bound_from(link, 0, dq)
    }

    /// The largest change of the distance between links `a` and `b` along the straight
    /// segment `Δq`: `Σ_{j ≥ b_min} (r_ja + r_jb) |multiplier_j| |Δq_var(j)|`, the joints
    /// that carry both left out (module documentation). At most
    /// `displacement_bound(a) + displacement_bound(b)`.
    ///
    /// # Performance
    /// O(chain joints); no allocation.
    #[inline]
    pub fn relative_displacement_bound(&self, a: usize, b: usize, dq: &[f64]) -> f64 {
        // Chain joint j moves body j + 1: joints 0..b_min move body b_min too.
        let first = self.first_joint_between(a, b);
        self.bound_from(a, first, dq) + self.bound_from(b, first, dq)
    }

    /// Number of chain joints (the width of a row of [`radii_at`](Self::radii_at)).
    pub fn n_joints(&self) -> usize {
        self.n_joints
    }

    /// `r_jk(q)` at one state, never above `r_jk`: writes `out[k * n_joints + j]` for
    /// every link shape `k` and chain joint `j` (module documentation).
    ///
    /// # Arguments
    /// * `kin` — kinematics updated at the state (its joint axes in the world).
    /// * `placed` — the link shapes placed at the state, one per link.
    /// * `out` — `n_links · n_joints` entries.
    ///
    /// # Panics
    /// If `placed` or `out` has the wrong length, or `kin` is of another robot (callers in
    /// this crate size them at construction).
    ///
    /// # Performance
    /// Two point–line distances per link and joint; no allocation.
    pub fn radii_at(&self, kin: &KinematicsData, placed: &[LinkShape], out: &mut [f64]) {
        let n = self.n_joints;
        assert_eq!(placed.len() * n, out.len(), "radii_at: one row per link");
        let (axes, points) = (kin.joint_axes(), kin.joint_axis_points());
        for (k, shape) in placed.iter().enumerate() {
            let (a, b, radius) = shape.bounding_capsule();
            let fixed = &self.radii[k * n..(k + 1) * n];
            for (j, (slot, &bound)) in out[k * n..(k + 1) * n].iter_mut().zip(fixed).enumerate() {
                *slot = if bound == 0.0 || self.prismatic[j] {
                    bound
                } else {
                    // The distance to a line is convex along a segment: largest at an end.
                    let (axis, o) = (&axes[j], &points[j]);
                    let off = |p: &Point3<f64>| {
                        let d = p.coords - o;
                        (d - axis * axis.dot(&d)).norm()
                    };
                    (off(&a).max(off(&b)) + radius).min(bound)
                };
            }
        }
    }

    /// `λ_k` over a piece with joint displacement `dq` whose ends have the radii `at_a` and
    /// `at_b` (link `k`'s rows of [`radii_at`](Self::radii_at)): `Σ_{j ≥ first} w_j
    /// min(r_jk, min(r_jk(a), r_jk(b)) + Σ_{i > j} r_ik w_i)`, `w_j = |multiplier_j|
    /// |Δq_var(j)|`. With `first = 0`, at most [`displacement_bound`](Self::displacement_bound);
    /// with the lower body of a pair as `first`, the link's share of
    /// [`relative_displacement_bound`](Self::relative_displacement_bound).
    ///
    /// # Performance
    /// O(chain joints); no allocation.
    #[inline]
    pub fn displacement_bound_at(
        &self,
        link: usize,
        first: usize,
        dq: &[f64],
        at_a: &[f64],
        at_b: &[f64],
    ) -> f64 {
        let n = self.n_joints;
        let row = &self.radii[link * n..(link + 1) * n];
        let (mut sum, mut tail) = (0.0, 0.0);
        for j in (first..n).rev() {
            let r = row[j];
            if r == 0.0 {
                continue;
            }
            let (variable, m) = self.coupling[j];
            let w = m * dq[variable].abs();
            sum += w * r.min(at_a[j].min(at_b[j]) + tail);
            tail += r * w;
        }
        sum
    }

    /// The lower of the two links' bodies: the first chain joint that can change their
    /// distance (see [`relative_displacement_bound`](Self::relative_displacement_bound)).
    pub fn first_joint_between(&self, a: usize, b: usize) -> usize {
        self.bodies[a].min(self.bodies[b])
    }

    /// `Σ_{j ≥ first} r_j,link |multiplier_j| |Δq_var(j)|`.
    #[inline]
    fn bound_from(&self, link: usize, first: usize, dq: &[f64]) -> f64 {
        let row = &self.radii[link * self.n_joints..(link + 1) * self.n_joints];
        let mut sum = 0.0;
        for (r, &(variable, m)) in row.iter().zip(&self.coupling).skip(first) {
            if *r != 0.0 {
                sum += r * m * dq[variable].abs();
            }
        }
        sum
    }
}

/// The norm of the part of `p` normal to the unit `axis`.
fn normal_part(p: &Vector3<f64>, axis: &Vector3<f64>) -> f64 {
    (p - axis * axis.dot(p)).norm()
}

/// The points whose hull is the shape's core (capsule ends, polytope vertices) in its
/// frame, and the radius around them.
fn shape_points(shape: &LinkShape) -> (Vec<Vector3<f64>>, f64) {
    match shape {
        LinkShape::Capsule(c) => (vec![c.a.coords, c.b.coords], c.radius),
        LinkShape::Polytope(p) => (
            p.vertices()
                .iter()
                .map(|v: &Point3<f64>| v.coords)
                .collect(),
            p.total_radius(),
        ),
    }
}
