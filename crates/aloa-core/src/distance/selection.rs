//! Which pairs a step lists — and so which pairs get a row in the QP: one per (link,
//! obstacle), one per cluster of a point cloud's points, and a cap on the total.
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
//! # Under the `cbf` scheme
//!
//! Whether a `cbf` barrier row can bind depends on the pair's approach speed and on how
//! hard the joints can push it apart ([`barrier`](crate::scheme::barrier)), which this
//! module does not know; so `cbf` lists with an infinite cutoff
//! ([`pair_cutoff`](crate::scheme::pair_cutoff)): every pair is a candidate, and the rows
//! pick themselves among the listed pairs by whether they can bind within the joint
//! bounds. Hence:
//!
//! * **At most `max_pairs` candidates** (the default 64: e.g. PA10's 4 links against up to
//!   16 obstacles, every scene of the campaign): nothing is left out, and the barrier's
//!   guarantee holds as documented there — a capped run is the uncapped one, bit for bit
//!   (tested).
//! * **More candidates**: the cap keeps each link's nearest and then the nearest others,
//!   by distance; a farther pair rushing in gets no row at that step. The barrier's
//!   guarantee then needs `max_rows` at least the number of pairs that can bind (raise it
//!   for a crowded scene: a row costs O(n) to build and the QP grows with it). Ranking the
//!   cap by the braking-aware margin `h` — the quantity the barrier reads — is not done.
//! * **Cost**: with an infinite cutoff every obstacle is measured once per link (the broad
//!   phase still finds the exact minimum but prunes nothing from the list), so a `cbf`
//!   step grows linearly with the scene, where an ALOA step (cutoff `d_outer`) grows with
//!   the obstacles near the arm (measured for ALOA only, in `benches/RESULTS.md`).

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
}

impl Default for PairSelection {
    fn default() -> Self {
        Self {
            max_pairs: Some(64),
            cluster_radius: 0.05,
            pairs_per_cloud: 1,
        }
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
        if self.pairs_per_cloud == 0 {
            return Err(SceneError::InvalidSelection {
                what: "pairs_per_cloud must be at least 1",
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
/// # Performance
/// One in-place sort; no allocation.
pub(crate) fn prune(pairs: &mut Vec<Pair>, cap: usize, seen: &mut [bool]) {
    pairs.sort_unstable_by(nearer);
    seen.fill(false);
    let mut rank = 0;
    pairs.retain(|p| {
        let first = !std::mem::replace(&mut seen[p.link], true);
        rank += 1;
        first || rank <= cap
    });
}

/// The final selection of at most `cap` pairs (module documentation, rule 3), then the
/// listing order. `seen` has one flag per link.
///
/// # Performance
/// Two in-place sorts when over the cap, one otherwise; no allocation.
pub(crate) fn select(pairs: &mut Vec<Pair>, cap: Option<usize>, seen: &mut [bool]) {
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
}
