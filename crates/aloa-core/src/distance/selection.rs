//! Which pairs a step lists — and so which pairs get a row in the QP: one per (link,
//! obstacle), one per cluster of a point cloud's points, and a cap on the total (the
//! paper's scheme); every pair, and a cloud's points by how soon they can be reached, under
//! `cbf` (the barrier rule, below).
//!
//! # The rule
//!
//! Every pair below the cutoff is a *candidate*:
//!
//! 1. **One pair per link and obstacle**, at the obstacle's nearest point (a window's
//!    nearest edge: the paper's rule).
//! 2. **A point cloud gives one pair per cluster.** For one link and one cloud, the
//!    candidates are picked greedily, nearest first: the cloud's nearest point, then the
//!    nearest point at least [`cluster_radius`](PairSelection::cluster_radius) away from
//!    every point already picked, and so on, up to
//!    [`pairs_per_cloud`](PairSelection::pairs_per_cloud) points (below the cutoff).
//! 3. **A cap on the total**, [`max_pairs`](PairSelection::max_pairs). If there are more
//!    candidates, the list keeps each link's nearest candidate (the nearest links' first, if
//!    there are more links than the cap allows), then the nearest of the others.
//!
//! The listed pairs are ordered link-major, then by obstacle, then by cloud point.
//!
//! **Self-collision pairs** (two links of the robot,
//! [`DistanceData::with_self_pairs`](super::DistanceData::with_self_pairs)) are candidates
//! like the others, below the same cutoff, each counted as a pair of its first link: the
//! cap, the "each link's nearest" rule and the guarantees below treat them as obstacle
//! pairs. They are listed after their first link's obstacle pairs.
//!
//! # What it guarantees
//!
//! At every step, for the links and obstacles given:
//!
//! * **The minimum is exact**: [`DistanceData::min_distance`](super::DistanceData::min_distance)
//!   is the smallest distance over every link, obstacle and cloud point, listed or not.
//! * **The nearest pair is listed** whenever it is below the cutoff, and, if the cap is at
//!   least the number of links, so is *every link's* nearest pair: no link near something
//!   is left without a row.
//! * **A cloud point left out is represented.** A point of a cloud within the cutoff of a
//!   link that gives it no pair is either within `cluster_radius` of a picked point at
//!   most as far from the link, or at least as far as every one of the
//!   `pairs_per_cloud` points picked. By the triangle inequality, a barrier that keeps
//!   every picked point at `d ≥ d_safe` keeps the represented ones at
//!   `d ≥ d_safe − cluster_radius`.
//! * **The cap drops the farthest.** A candidate left out by the cap is at least as far as
//!   every listed pair that is not its link's nearest.
//!
//! What it does not guarantee: a pair left out gets no row, so a scheme whose rows act
//! only on the pairs they see (eq. 4/5's "do not accelerate towards", or a barrier) does
//! not constrain it at this step. It is checked again the next step, and enters as soon as
//! it is among the nearest; the cutoff, not this rule, decides how early a fast approach is
//! seen. With the defaults and the paper's scenes (four links, one obstacle) nothing is
//! ever left out.
//!
//! # Under the `cbf` scheme: the barrier rule
//!
//! Whether a `cbf` barrier row can bind depends on the pair's approach speed and on how
//! hard the joints can push it apart ([`barrier`](crate::scheme::barrier)), which this
//! module does not know. So `cbf` lists with an infinite cutoff
//! ([`pair_cutoff`](crate::scheme::pair_cutoff)) under the **barrier rule**
//! ([`DistanceData::for_barriers`](super::DistanceData::for_barriers)):
//!
//! 1. **Every link–obstacle pair is listed**, self-collision pairs included: no cap here.
//!    The barrier rows pick themselves among them by whether they can bind within the
//!    joint bounds, and when more can bind than `max_pairs` rows, the rows kept are those
//!    of the **smallest barrier margin `h`** — the quantity the barrier reads, not the raw
//!    distance ([`push_barrier_rows`](crate::scheme::barrier_rows::push_barrier_rows)).
//!    The pairs that could bind and got no row are counted, and the step reports them
//!    ([`StepOutput::pairs_without_row`](crate::StepOutput::pairs_without_row)): the cap is
//!    never silent.
//! 2. **A point cloud gives each link the points it can reach soonest.** Each point is a
//!    ball of the cloud's radius, and its pair and row are exactly the same ball's as a
//!    sphere obstacle's ([`contact_features`](super::contact_features)): a cloud is kept off
//!    as the same points given as balls. What a cloud saves is the listing: not one pair per
//!    point, but for one link and one cloud the points picked greedily by the
//!    **braking-aware distance** `d − T·v` — `d` the distance, `v` the speed at which the
//!    link approaches the point, `T` the link's braking time ([`LinkMotion`](super::LinkMotion)),
//!    so that `d − T·v` bounds the pair's margin `h` from below — each among the points that
//!    no point picked before **covers**. A picked point `q` whose pair has the normal `n`
//!    covers the points behind the tangent plane of its ball,
//!    `n·(P − q) ≤` [`plane_tolerance`](PairSelection::plane_tolerance): they are at least
//!    as far from the link as `q` (within the tolerance), and they were no more urgent than
//!    `q` when it was picked. Up to
//!    [`barrier_pairs_per_cloud`](PairSelection::barrier_pairs_per_cloud) points are picked,
//!    and one more is listed, [`Pair::beyond_budget`](super::Pair::beyond_budget): if its row
//!    could bind, the budget left a point that needs a row, and the step reports it.
//!
//! Why not the nearest points (the paper's rule, and `cbf`'s before): the nearest point of
//! a flat cloud under a sliding link changes every few ticks, and each one alone is being
//! left behind — its ball's `d̈` counts on the link passing it, which it does, while the next
//! point is as near. Its row never bound, and a cloud 15 cm above the PA10's tip was run
//! through as if absent (down to 4.53 cm, every step `solved`). The point the link heads to
//! is the one whose row brakes it.
//!
//! What this guarantees, at each step: every pair that can bind has its row, or is counted
//! in `pairs_without_row`, except a cloud's points covered by a picked one, which are at
//! least as far as it (within `plane_tolerance`) and were no more urgent. The same points
//! given as balls ([`ObstacleShape::Sphere`](super::ObstacleShape::Sphere)) are listed pair
//! by pair and ranked by the same margin (tested side by side: the runs' minimum distances
//! within 5 mm, both above `d_inner`).
//!
//! **Cost**: every obstacle is measured once per link, and every listed pair gets its
//! barrier's point Jacobian, so a `cbf` step grows linearly with the number of obstacles; a
//! cloud costs one best-first traversal of its tree per link (the picks reached in order of
//! urgency), not a pair per point — though a traversal that ends with fewer picks than the
//! budget reads every box that no single tangent plane covers, most of a nearby cloud's
//! tree (`benches/RESULTS.md`).

use super::error::SceneError;
use super::Pair;

/// How many pairs a step lists and how a point cloud is clustered (module documentation).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PairSelection {
    /// Most pairs listed: the QP's rows. `None`: no cap. Default 64 — far above the paper's
    /// scenes (at most 4) and a typical cell, small enough that the QP's buffers (sized
    /// `(n + 3 + rows)²`) stay small for a scene of any size.
    pub max_pairs: Option<usize>,
    /// Smallest distance (m) between the points of one cloud that give one link its pairs
    /// (used when `pairs_per_cloud > 1`). Default 0.05, the paper's `d_inner`.
    pub cluster_radius: f64,
    /// Most pairs of one link with one point cloud. Default 1: the cloud is one obstacle
    /// with one pair per link, its nearest point, as the paper's window is one obstacle
    /// whose nearest edge gives the pair. More suits barrier rows, each of which keeps its
    /// point away; under the paper's scheme, whose rows forbid only accelerating towards a
    /// point, extra rows reshape the motion without bounding the approach speed (measured
    /// in `benches/RESULTS.md`: with the window as a 10 000-point cloud on fig3 and fig5,
    /// 1 pair per cloud reproduces the window's runs, and 2–8 pairs at 2–8 cm end inside
    /// `d_inner` in 11 of 24 settings).
    pub pairs_per_cloud: usize,
    /// Most pairs of one link with one point cloud under the barrier rule (the `cbf`
    /// scheme, [`DistanceData::for_barriers`](super::DistanceData::for_barriers)): the
    /// cloud's points ranked by how soon the link can reach them, each one not already
    /// covered by a picked point's tangent plane (module documentation). Default 8: a flat
    /// cloud under a moving link needs a few (the points it heads to), a corner a few per
    /// wall; the step reports when the budget leaves a point whose row could bind.
    pub barrier_pairs_per_cloud: usize,
    /// How far (m) in front of a picked cloud point's tangent plane another point may lie
    /// and still count as covered by it under the barrier rule (it is then at least as far
    /// from the link, to this). Default 0.001, the default barrier margin.
    pub plane_tolerance: f64,
}

impl PairSelection {
    /// The defaults (a `const`, for tables of selections).
    pub const DEFAULT: Self = Self {
        max_pairs: Some(64),
        cluster_radius: 0.05,
        pairs_per_cloud: 1,
        barrier_pairs_per_cloud: 8,
        plane_tolerance: 0.001,
    };
}

impl Default for PairSelection {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl PairSelection {
    /// Every candidate listed (no cap), clouds clustered as by default.
    pub fn uncapped() -> Self {
        Self {
            max_pairs: None,
            ..Self::default()
        }
    }

    /// Checks the settings: a cap of at least 1, a finite radius `≥ 0`, at least one pair
    /// per cloud.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.max_pairs == Some(0) {
            return Err(SceneError::InvalidSelection {
                what: "max_pairs must be at least 1 (or no cap)",
            });
        }
        if !(self.cluster_radius.is_finite() && self.cluster_radius >= 0.0) {
            return Err(SceneError::InvalidSelection {
                what: "cluster_radius must be finite and >= 0",
            });
        }
        if self.pairs_per_cloud == 0 || self.barrier_pairs_per_cloud == 0 {
            return Err(SceneError::InvalidSelection {
                what: "pairs_per_cloud and barrier_pairs_per_cloud must be at least 1",
            });
        }
        if !(self.plane_tolerance.is_finite() && self.plane_tolerance >= 0.0) {
            return Err(SceneError::InvalidSelection {
                what: "plane_tolerance must be finite and >= 0",
            });
        }
        Ok(())
    }
}

/// The order of "nearer": distance, then link, obstacle and cloud point (so ties resolve
/// the same way whatever the order of discovery).
#[inline]
pub(crate) fn nearer(a: &Pair, b: &Pair) -> std::cmp::Ordering {
    a.proximity
        .distance
        .total_cmp(&b.proximity.distance)
        .then_with(|| key_order(a, b))
}

/// The listing order: link, obstacle, cloud point, second link (a self-collision pair's
/// obstacle is [`Pair::NO_OBSTACLE`]: after the link's obstacle pairs).
#[inline]
pub(crate) fn key_order(a: &Pair, b: &Pair) -> std::cmp::Ordering {
    (a.link, a.obstacle, a.point, a.other_link).cmp(&(b.link, b.obstacle, b.point, b.other_link))
}

/// Keeps the candidates the cap can still select: each link's nearest, and the `cap`
/// nearest overall (the final selection is always among these, so pruning early loses
/// nothing). `seen` has one flag per link. Leaves `pairs` sorted nearest first.
///
/// Returns how many candidates it dropped.
///
/// # Performance
/// One in-place sort; no allocation.
pub(crate) fn prune(pairs: &mut Vec<Pair>, cap: usize, seen: &mut [bool]) -> usize {
    let before = pairs.len();
    pairs.sort_unstable_by(nearer);
    seen.fill(false);
    let mut rank = 0;
    pairs.retain(|p| {
        let first = !std::mem::replace(&mut seen[p.link], true);
        rank += 1;
        first || rank <= cap
    });
    before - pairs.len()
}

/// The final selection of at most `cap` pairs (module documentation, rule 3), then the
/// listing order. `seen` has one flag per link. Returns how many candidates it dropped.
///
/// # Performance
/// Two in-place sorts when over the cap, one otherwise; no allocation.
pub(crate) fn select(pairs: &mut Vec<Pair>, cap: Option<usize>, seen: &mut [bool]) -> usize {
    let before = pairs.len();
    if let Some(cap) = cap.filter(|&c| pairs.len() > c) {
        prune(pairs, cap, seen);
        // `pairs` is sorted nearest first; count the links' nearest.
        seen.fill(false);
        let firsts = pairs
            .iter()
            .filter(|p| !std::mem::replace(&mut seen[p.link], true))
            .count();
        let others = cap.saturating_sub(firsts);
        let (mut firsts_kept, mut others_kept) = (0, 0);
        seen.fill(false);
        pairs.retain(|p| {
            if !std::mem::replace(&mut seen[p.link], true) {
                firsts_kept += 1;
                firsts_kept <= cap
            } else {
                others_kept += 1;
                others_kept <= others
            }
        });
    }
    pairs.sort_unstable_by(key_order);
    before - pairs.len()
}
