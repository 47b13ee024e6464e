//! The distance workspace: the link–obstacle pairs of one control step, found through the
//! scene's broad phase and selected by the [`PairSelection`] rule, in buffers sized once.

use std::cmp::Ordering;

use nalgebra::{Point3, Vector3};

use crate::memory::{try_product, try_with_capacity};

use super::bvh::Frontier;
use super::cloud_points::CloudHit;
use super::error::SceneError;
use super::link::LinkShape;
use super::link_motion::LinkMotion;
use super::pair::{nearest, remeasure, Pair};
use super::proximity::Proximity;
use super::scene::Scene;
use super::selection::{select, PairSelection};

/// Workspace for the link–obstacle distances of a fixed number of links and obstacles.
///
/// [`compute`](Self::compute) finds the pairs through the scene's broad phase (a tree of
/// the obstacles' boxes, and each point cloud's own tree of its points): a link visits only
/// the obstacles whose box may come within the cutoff, and computes those exactly. It keeps:
/// * [`pairs`](Self::pairs): the pairs with `distance < cutoff` — the *active* pairs of
///   SPEC §1 when `cutoff = d_outer` — one per (link, obstacle), one per cluster of a point
///   cloud, at most [`PairSelection::max_pairs`], by the rule and with the guarantees
///   documented in [`selection`](super::selection);
/// * [`min_distance`](Self::min_distance) / [`min_pair`](Self::min_pair): the true minimum
///   over *all* pairs, listed or not (the recorded `d_m`). When no pair is below the
///   cutoff it comes from a branch-and-bound search of the same trees, which skips only
///   boxes whose lower bound exceeds the best distance found, so it is exact.
///
/// # Performance
/// No allocation after [`new`](Self::new). PA10's four links against the window (16
/// segment–segment closed forms): a few hundred ns. Against `N` obstacles or cloud points
/// away from the arm: `O(log N)` per link (see `benches/RESULTS.md` for the growth).
#[derive(Debug)]
pub struct DistanceData {
    pub(super) n_links: usize,
    pub(super) n_obstacles: usize,
    pub(super) n_clouds: usize,
    pub(super) selection: PairSelection,
    pub(super) pairs: Vec<Pair>,
    /// One flag per link, for the selection.
    pub(super) seen: Vec<bool>,
    /// The cloud points picked for one (link, cloud), in the cloud's frame.
    pub(super) taken: Vec<Point3<f64>>,
    pub(super) min: Option<Pair>,
    /// The robot's own link pairs `(a, b)`, `a < b`, measured with the obstacle pairs.
    pub(super) self_pairs: Vec<(usize, usize)>,
    /// The nearest of them at the last step.
    pub(super) self_min: Option<Pair>,
    /// The last minimum's (link, obstacle, point): measured again first, its distance bounds
    /// the next minimum search (the arm moves little between steps).
    pub(super) previous: Option<(usize, usize, Option<usize>)>,
    /// The barrier rule ([`for_barriers`](Self::for_barriers)): every candidate listed, no
    /// cap; clouds' points ranked by the links' motions.
    pub(super) barrier: bool,
    /// One per link, read under the barrier rule ([`link_motions_mut`](Self::link_motions_mut)).
    pub(super) motions: Vec<LinkMotion>,
    /// The cloud points picked for one (link, cloud) under the barrier rule, with their
    /// pair's normal, in the cloud's frame: the tangent planes behind which the others are
    /// covered.
    pub(super) covers: Vec<(Point3<f64>, Vector3<f64>)>,
    /// The points picked for one (link, cloud) under the barrier rule, with their pairs'
    /// proximities.
    pub(super) picks: Vec<(CloudHit, Proximity)>,
    /// The queue of the best-first traversal that picks them, given room for the largest
    /// cloud on first use.
    pub(super) frontier: Frontier,
    /// Candidates the cap dropped at the last step.
    pub(super) dropped: usize,
    /// Links measured against the self pairs only, never against the obstacles (empty: none).
    pub(super) self_only: Vec<bool>,
}

/// A copy with buffers of the same capacity: [`compute`](DistanceData::compute) lists only
/// what fits in the buffers it was sized with, and a derived `Clone` would size them to
/// their current length (often none), so that a copy listed no pair at all.
impl Clone for DistanceData {
    fn clone(&self) -> Self {
        let mut pairs = Vec::with_capacity(self.pairs.capacity());
        pairs.extend_from_slice(&self.pairs);
        let mut taken = Vec::with_capacity(self.taken.capacity());
        taken.extend_from_slice(&self.taken);
        Self {
            n_links: self.n_links,
            n_obstacles: self.n_obstacles,
            n_clouds: self.n_clouds,
            selection: self.selection,
            pairs,
            seen: self.seen.clone(),
            taken,
            min: self.min,
            self_pairs: self.self_pairs.clone(),
            self_min: self.self_min,
            previous: self.previous,
            barrier: self.barrier,
            motions: self.motions.clone(),
            covers: {
                let mut covers = Vec::with_capacity(self.covers.capacity());
                covers.extend_from_slice(&self.covers);
                covers
            },
            picks: Vec::with_capacity(self.picks.capacity()),
            frontier: Frontier::with_capacity(self.frontier.capacity()),
            dropped: self.dropped,
            self_only: self.self_only.clone(),
        }
    }
}

impl DistanceData {
    /// A workspace for `n_links` links against the obstacles of `scene` that lists every
    /// pair below the cutoff ([`PairSelection::uncapped`]).
    ///
    /// # Arguments
    /// * `n_links` — number of link shapes that [`compute`](Self::compute) will receive.
    /// * `scene` — the scene; only its numbers of obstacles and point clouds are kept.
    pub fn new(n_links: usize, scene: &Scene) -> Self {
        Self::with_selection(n_links, scene, PairSelection::uncapped())
            .expect("the uncapped selection is valid")
    }

    /// A workspace listing pairs by `selection`.
    ///
    /// # Returns
    /// The workspace, or [`SceneError::InvalidSelection`], or [`SceneError::OutOfMemory`]
    /// (the buffers are sized by the caller's scene, so they are allocated fallibly). Its
    /// pair buffer holds `2·max_pairs + n_links` pairs with a cap, else one per (link,
    /// obstacle) and `pairs_per_cloud` per (link, cloud).
    pub fn with_selection(
        n_links: usize,
        scene: &Scene,
        selection: PairSelection,
    ) -> Result<Self, SceneError> {
        const WHAT: &str = "link-obstacle pairs";
        selection.validate()?;
        let n_clouds = scene.point_clouds();
        let per_link = (scene.len() - n_clouds)
            .saturating_add(n_clouds.saturating_mul(selection.pairs_per_cloud));
        let all = try_product::<Pair>(n_links, per_link, WHAT)?;
        let capacity = match selection.max_pairs {
            // Pruned to `cap + n_links` whenever full (see `push`).
            Some(cap) => all.min(cap.saturating_mul(2).saturating_add(n_links)),
            None => all,
        };
        Ok(Self {
            n_links,
            n_obstacles: scene.len(),
            n_clouds,
            selection,
            pairs: try_with_capacity(capacity.max(1), WHAT)?,
            seen: vec![false; n_links],
            taken: try_with_capacity(selection.pairs_per_cloud, "cloud points of one pair")?,
            min: None,
            self_pairs: Vec::new(),
            self_min: None,
            previous: None,
            barrier: false,
            motions: vec![LinkMotion::default(); n_links],
            covers: Vec::new(),
            picks: Vec::new(),
            frontier: Frontier::new(),
            dropped: 0,
            self_only: Vec::new(),
        })
    }

    /// The same workspace under the barrier rule of the `cbf` scheme
    /// ([`selection`](super::selection), "Under the barrier rule"): every link–obstacle pair
    /// is listed (no cap: the scheme ranks its rows by barrier margin), and each point
    /// cloud gives each link up to
    /// [`barrier_pairs_per_cloud`](PairSelection::barrier_pairs_per_cloud) points, picked by
    /// the braking-aware distance from the link's motion
    /// ([`link_motions_mut`](Self::link_motions_mut)) among those no picked point's tangent
    /// tangent plane covers, and one more, [`Pair::beyond_budget`], to tell whether the budget
    /// left a point that can bind.
    ///
    /// # Errors
    /// [`SceneError::OutOfMemory`] if the buffers (one pair per link and obstacle, and the
    /// clouds' budgets) cannot be allocated.
    pub fn for_barriers(mut self) -> Result<Self, SceneError> {
        const WHAT: &str = "link-obstacle pairs";
        let per_cloud = self.selection.barrier_pairs_per_cloud.saturating_add(1);
        let per_link = (self.n_obstacles - self.n_clouds)
            .saturating_add(self.n_clouds.saturating_mul(per_cloud));
        let all = try_product::<Pair>(self.n_links, per_link, WHAT)?
            .saturating_add(self.self_pairs.len());
        self.pairs = try_with_capacity(all.max(1), WHAT)?;
        self.covers = try_with_capacity(per_cloud, "cloud points of one pair")?;
        self.picks = try_with_capacity(per_cloud, "cloud points of one pair")?;
        self.barrier = true;
        Ok(self)
    }

    /// `true` under the barrier rule ([`for_barriers`](Self::for_barriers)).
    pub fn is_for_barriers(&self) -> bool {
        self.barrier
    }

    /// The links' motions the barrier rule ranks cloud points by (one per link, at rest until
    /// set): the caller writes them before each [`compute`](Self::compute).
    pub fn link_motions_mut(&mut self) -> &mut [LinkMotion] {
        &mut self.motions
    }

    /// How many candidates the cap ([`PairSelection::max_pairs`]) dropped at the last
    /// [`compute`](Self::compute) (0 under the barrier rule, which lists every candidate and
    /// leaves the ranking to the scheme).
    pub fn dropped_by_cap(&self) -> usize {
        self.dropped
    }

    /// The same workspace measuring the links flagged in `self_only` against the self pairs
    /// only (a link's coarse hull kept for self-collision while its convex pieces face the
    /// obstacles); `self_only` has one flag per link, or is empty.
    ///
    /// # Errors
    /// [`SceneError::SizeMismatch`] for a mask of another length.
    pub fn with_self_only_links(mut self, self_only: &[bool]) -> Result<Self, SceneError> {
        if !self_only.is_empty() && self_only.len() != self.n_links {
            return Err(SceneError::SizeMismatch {
                what: "self-only link flags",
                expected: self.n_links,
                got: self_only.len(),
            });
        }
        self.self_only = if self_only.iter().any(|&f| f) {
            self_only.to_vec()
        } else {
            Vec::new()
        };
        Ok(self)
    }

    /// `true` if link `li` is measured against the obstacles.
    #[inline]
    pub(super) fn faces_obstacles(&self, li: usize) -> bool {
        !self.self_only.get(li).copied().unwrap_or(false)
    }

    /// The same workspace that also measures the robot's own link pairs `pairs` (link
    /// indices `(a, b)`, in either order, each pair once) at every
    /// [`compute`](Self::compute), listing them with the obstacle pairs under the same
    /// cutoff and cap ([`selection`](super::selection): a self pair counts as a candidate
    /// of its first link).
    ///
    /// Which pairs to give is the robot's business
    /// ([`SelfCollision`](crate::robot::SelfCollision): adjacent links and the SRDF's
    /// disabled pairs left out). An arm has tens of them, so they have no tree of their
    /// own: each is pre-tested by the gap between the two links' boxes, which bounds its
    /// distance from below, and measured exactly ([`contact_link_link`](super::contact_link_link))
    /// when that gap is below the cutoff or below the nearest self pair found so far.
    ///
    /// # Errors
    /// [`SceneError::InvalidSelfPair`] for a link index out of range or a link paired with
    /// itself, [`SceneError::OutOfMemory`] if the buffers cannot grow.
    pub fn with_self_pairs(mut self, pairs: &[(usize, usize)]) -> Result<Self, SceneError> {
        let mut list: Vec<(usize, usize)> = try_with_capacity(pairs.len(), "self-collision pairs")?;
        for &(a, b) in pairs {
            if a == b || a >= self.n_links || b >= self.n_links {
                return Err(SceneError::InvalidSelfPair {
                    a,
                    b,
                    links: self.n_links,
                });
            }
            let key = (a.min(b), a.max(b));
            if !list.contains(&key) {
                list.push(key);
            }
        }
        list.sort_unstable();
        let extra = list.len();
        let capacity = self.pairs.capacity().max(1).saturating_add(extra);
        self.pairs = try_with_capacity(capacity, "link-obstacle pairs")?;
        self.self_pairs = list;
        Ok(self)
    }

    /// The robot's own link pairs this workspace measures (see
    /// [`with_self_pairs`](Self::with_self_pairs)), `(a, b)` with `a < b`, sorted.
    pub fn self_pairs(&self) -> &[(usize, usize)] {
        &self.self_pairs
    }

    /// Number of links the workspace was sized for.
    pub fn n_links(&self) -> usize {
        self.n_links
    }

    /// Number of obstacles the workspace was sized for.
    pub fn n_obstacles(&self) -> usize {
        self.n_obstacles
    }

    /// The selection rule.
    pub fn selection(&self) -> &PairSelection {
        &self.selection
    }

    /// The most pairs [`pairs`](Self::pairs) can hold: the QP rows to size for.
    pub fn max_pairs(&self) -> usize {
        let per_cloud = if self.barrier {
            self.selection.barrier_pairs_per_cloud
        } else {
            self.selection.pairs_per_cloud
        };
        let all = self.n_links * (self.n_obstacles - self.n_clouds + self.n_clouds * per_cloud)
            + self.self_pairs.len();
        self.selection.max_pairs.map_or(all, |cap| cap.min(all))
    }

    /// Computes the link–obstacle pairs and the minimum distance for the current link
    /// shapes.
    ///
    /// # Arguments
    /// * `scene` — the obstacles at their current poses; must have as many obstacles (and
    ///   point clouds) as the scene the workspace was built for.
    /// * `links` — one shape per link, world coordinates; `links.len()` must be `n_links`.
    /// * `cutoff` — pairs with `distance < cutoff` are listed in [`pairs`](Self::pairs)
    ///   (by the selection rule); `f64::INFINITY` makes every pair a candidate.
    ///
    /// # Returns
    /// `Ok(())`, or a [`SceneError`] (size mismatch, non-finite link or negative radius);
    /// on error the pair list is empty and no minimum is set.
    ///
    /// # Performance
    /// No allocation (the checks included). Cost: a traversal of the scene's tree per link,
    /// one exact query per obstacle whose box comes within the cutoff (one per pair picked
    /// for a cloud), and, if nothing is within the cutoff, a nearest search per link.
    pub fn compute(
        &mut self,
        scene: &Scene,
        links: &[LinkShape],
        cutoff: f64,
    ) -> Result<(), SceneError> {
        self.pairs.clear();
        self.min = None;
        self.self_min = None;
        self.dropped = 0;
        self.check_inputs(scene, links)?;

        let (tree, boxes) = scene.index();
        let obstacles = scene.obstacles();
        let mut best: Option<Pair> = None;
        // Candidates: every obstacle whose box may come within the cutoff, exactly.
        for (li, link) in links.iter().enumerate() {
            if !self.faces_obstacles(li) {
                continue;
            }
            let bound = link.box_bound();
            tree.visit_within(
                |b| bound.box_lower_bound(b),
                cutoff,
                |range| {
                    for pos in range {
                        if bound.box_lower_bound(&boxes[pos]) < cutoff {
                            let oi = tree.order()[pos] as usize;
                            self.candidates(li, link, oi, &obstacles[oi], cutoff, &mut best);
                        }
                    }
                },
            );
        }
        // Nothing within the cutoff: the minimum lies beyond it, among the obstacles not
        // computed exactly yet.
        if best
            .as_ref()
            .is_none_or(|b| b.proximity.distance.partial_cmp(&cutoff) != Some(Ordering::Less))
        {
            // Last step's nearest pair, measured now, is an upper bound on the minimum: the
            // searches below skip everything farther from the start.
            if let Some((li, oi, point)) = self.previous {
                if let (Some(link), Some(obstacle)) = (links.get(li), obstacles.get(oi)) {
                    if let Some(p) = remeasure(li, link, oi, obstacle, point) {
                        if p.beats(&best) {
                            best = Some(p);
                        }
                    }
                }
            }
            for (li, link) in links.iter().enumerate() {
                if !self.faces_obstacles(li) {
                    continue;
                }
                let bound = link.box_bound();
                let threshold = best.map_or(f64::INFINITY, |b| b.proximity.distance);
                tree.visit_nearest(
                    |b| bound.box_lower_bound(b),
                    threshold,
                    |range| {
                        for pos in range {
                            let lower = bound.box_lower_bound(&boxes[pos]);
                            let limit = best.map_or(f64::INFINITY, |b| b.proximity.distance);
                            let oi = tree.order()[pos] as usize;
                            // An obstacle whose own box bound is under the cutoff may have
                            // been measured above, or not: the first traversal prunes by
                            // the bounds of the tree's boxes, and the axis bound of a box
                            // that holds another can be the larger. So it is measured
                            // again (it is at least the cutoff away, and rarely nearest).
                            if lower > limit {
                                continue;
                            }
                            if let Some(p) = nearest(li, link, oi, &obstacles[oi], limit) {
                                if p.beats(&best) {
                                    best = Some(p);
                                }
                            }
                        }
                        best.map_or(f64::INFINITY, |b| b.proximity.distance)
                    },
                );
            }
        }
        self.self_candidates(links, cutoff);
        let cap = self.selection.max_pairs.filter(|_| !self.barrier);
        self.dropped += select(&mut self.pairs, cap, &mut self.seen);
        self.min = best;
        self.previous = best.map(|b| (b.link, b.obstacle, b.point));
        Ok(())
    }

    /// Refuses a scene or a set of links other than the ones this workspace was sized for,
    /// and a link that is not finite.
    pub(super) fn check_inputs(
        &self,
        scene: &Scene,
        links: &[LinkShape],
    ) -> Result<(), SceneError> {
        if links.len() != self.n_links {
            return Err(SceneError::SizeMismatch {
                what: "links",
                expected: self.n_links,
                got: links.len(),
            });
        }
        if scene.len() != self.n_obstacles {
            return Err(SceneError::SizeMismatch {
                what: "obstacles",
                expected: self.n_obstacles,
                got: scene.len(),
            });
        }
        if scene.point_clouds() != self.n_clouds {
            return Err(SceneError::SizeMismatch {
                what: "point clouds",
                expected: self.n_clouds,
                got: scene.point_clouds(),
            });
        }
        if let Some(link) = links.iter().position(|l| !l.is_valid()) {
            return Err(SceneError::InvalidLink { link });
        }
        Ok(())
    }

    /// The listed pairs from the last [`compute`](Self::compute), link-major then by
    /// obstacle and cloud point; see [`selection`](super::selection) for which pairs.
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// The minimum signed distance over all pairs, including those beyond the cutoff or
    /// left out by the selection; `f64::INFINITY` when there is no pair (no link, no
    /// obstacle, only empty point clouds) or before the first successful
    /// [`compute`](Self::compute).
    pub fn min_distance(&self) -> f64 {
        self.min.map_or(f64::INFINITY, |p| p.proximity.distance)
    }

    /// The pair achieving [`min_distance`](Self::min_distance); on ties, the first by link,
    /// obstacle and cloud point.
    pub fn min_pair(&self) -> Option<&Pair> {
        self.min.as_ref()
    }

    /// The minimum signed distance over the self-collision pairs (exact, listed or not;
    /// not part of [`min_distance`](Self::min_distance), which is the link–obstacle `d_m`);
    /// `f64::INFINITY` without self pairs or before the first successful
    /// [`compute`](Self::compute).
    pub fn min_self_distance(&self) -> f64 {
        self.self_min
            .map_or(f64::INFINITY, |p| p.proximity.distance)
    }

    /// The self-collision pair achieving [`min_self_distance`](Self::min_self_distance).
    pub fn min_self_pair(&self) -> Option<&Pair> {
        self.self_min.as_ref()
    }
}
