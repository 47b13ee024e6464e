//! How a step's candidate pairs are gathered (part of [`DistanceData::compute`]): a link
//! against one obstacle, a point cloud's clustered points or, under the barrier rule, its
//! most urgent points, and the robot's own link pairs.

use std::cmp::Ordering;

use super::cloud_points::CloudPoints;
use super::data::DistanceData;
use super::link::LinkShape;
use super::obstacle::Obstacle;
use super::pair::{cloud_pair, Pair};
use super::query::contact_link_link_within;
use super::selection::prune;

impl DistanceData {
    /// The candidates of link `li` and obstacle `oi` (box within the cutoff): the exact
    /// pair, or a cloud's clustered points; updates the minimum.
    pub(super) fn candidates(
        &mut self,
        li: usize,
        link: &LinkShape,
        oi: usize,
        obstacle: &Obstacle,
        cutoff: f64,
        best: &mut Option<Pair>,
    ) {
        let Some(cloud) = obstacle.cloud() else {
            // A pair proved beyond the cutoff is neither listed nor, unless it is the
            // nearest of all, the minimum: `compute`'s search beyond the cutoff measures it
            // then.
            let Some(proximity) = obstacle.contact_within(link, cutoff) else {
                return;
            };
            let pair = Pair::new(li, oi, None, proximity);
            if pair.beats(best) {
                *best = Some(pair);
            }
            if pair.proximity.distance < cutoff {
                self.push(pair);
            }
            return;
        };
        if self.barrier {
            self.barrier_cloud_candidates(li, link, oi, obstacle, cloud, best);
            return;
        }
        // Points up to the cutoff only: the first is the cloud's nearest if any is that
        // near; otherwise the minimum search below measures the cloud again.
        let threshold = cutoff;
        self.taken.clear();
        let suppress = self.selection.cluster_radius;
        for _ in 0..self.selection.pairs_per_cloud {
            let Some(hit) = obstacle.cloud_nearest(cloud, link, threshold, &self.taken, suppress)
            else {
                break;
            };
            let pair = cloud_pair(li, oi, obstacle, link, &hit);
            if pair.beats(best) {
                *best = Some(pair);
            }
            if pair.proximity.distance.partial_cmp(&cutoff) != Some(Ordering::Less) {
                break;
            }
            self.push(pair);
            self.taken.push(hit.point);
        }
    }

    /// A cloud's candidates for link `li` under the barrier rule: the exact nearest point for
    /// the minimum, then the budget's points by braking-aware distance, each outside every
    /// tangent plane of the ones before covers it, and one beyond the budget.
    fn barrier_cloud_candidates(
        &mut self,
        li: usize,
        link: &LinkShape,
        oi: usize,
        obstacle: &Obstacle,
        cloud: &CloudPoints,
        best: &mut Option<Pair>,
    ) {
        if let Some(hit) = obstacle.cloud_nearest(cloud, link, f64::INFINITY, &[], 0.0) {
            let pair = cloud_pair(li, oi, obstacle, link, &hit);
            if pair.beats(best) {
                *best = Some(pair);
            }
        }
        let motion = self.motions[li];
        let budget = self.selection.barrier_pairs_per_cloud;
        self.covers.clear();
        self.picks.clear();
        obstacle.cloud_urgent_picks(
            cloud,
            link,
            &motion,
            self.selection.plane_tolerance,
            budget.saturating_add(1),
            &mut self.frontier,
            &mut self.covers,
            &mut self.picks,
        );
        for k in 0..self.picks.len() {
            let (hit, proximity) = self.picks[k];
            let mut pair = Pair::new(li, oi, Some(hit.index as usize), proximity);
            pair.beyond_budget = k == budget;
            self.push(pair);
        }
    }

    /// The self-collision candidates below the cutoff, and the nearest self pair (exact:
    /// a pair is skipped only when its boxes' gap, a lower bound on its distance, is at
    /// least both the cutoff and the nearest distance found).
    pub(super) fn self_candidates(&mut self, links: &[LinkShape], cutoff: f64) {
        let mut best: Option<Pair> = None;
        for k in 0..self.self_pairs.len() {
            let (a, b) = self.self_pairs[k];
            let lower = links[a].aabb().gap(&links[b].aabb());
            let limit = best.map_or(f64::INFINITY, |p| p.proximity.distance);
            if !(lower < cutoff || lower < limit) {
                continue;
            }
            // Proved at least as far as both: neither listed nor the nearest.
            let Some(proximity) = contact_link_link_within(&links[a], &links[b], cutoff.max(limit))
            else {
                continue;
            };
            let pair = Pair::between_links(a, b, proximity);
            if pair.beats(&best) {
                best = Some(pair);
            }
            if pair.proximity.distance < cutoff {
                self.push(pair);
            }
        }
        self.self_min = best;
    }

    /// Appends a candidate; when the buffer is full (only with a cap), prunes it to what
    /// the cap can still select.
    #[inline]
    pub(super) fn push(&mut self, pair: Pair) {
        if self.pairs.len() == self.pairs.capacity() && !self.barrier {
            if let Some(cap) = self.selection.max_pairs {
                self.dropped += prune(&mut self.pairs, cap, &mut self.seen);
            }
        }
        // Without a cap the buffer has room for every candidate; a scene that changed its
        // composition is refused by `compute`'s checks.
        if self.pairs.len() < self.pairs.capacity() {
            self.pairs.push(pair);
        }
    }
}
