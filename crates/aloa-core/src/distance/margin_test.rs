//! Does every pair keep its margin? [`DistanceData::first_pair_within`] answers that for
//! a validity check, stopping at the first pair found closer, and measures nothing it does
//! not need: no minimum beyond the margins, no penetration depth.
//!
//! [`DistanceData::compute`] finds the same pairs through the same broad phase (a link
//! visits the obstacles whose box may come within the margin), but measures each exactly,
//! and with nothing within the cutoff searches on for the true minimum; a planner asks
//! for thousands of states whose minimum it never reads.

use std::cmp::Ordering;

use super::data::DistanceData;
use super::error::SceneError;
use super::link::LinkShape;
use super::query::within_margin::is_within_link_link;
use super::scene::Scene;

/// The first pair found closer than its margin by [`DistanceData::first_pair_within`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairWithin {
    /// Link `link` and obstacle `obstacle`.
    Obstacle { link: usize, obstacle: usize },
    /// The self pair of links `link < other_link`.
    SelfPair { link: usize, other_link: usize },
}

impl DistanceData {
    /// The first pair closer than its margin: a link and an obstacle closer than
    /// `clearance`, then two links of a self pair closer than `self_clearance`; `None`
    /// when every pair keeps its margin (proved, not sampled: a pair is passed over only
    /// when a lower bound on its distance reaches the margin). Reads the scene and links
    /// as [`compute`](Self::compute) does, and leaves its results untouched.
    ///
    /// # Errors
    /// As [`compute`](Self::compute): a scene or links of other sizes, a link not finite.
    ///
    /// # Performance
    /// A traversal of the scene's tree per link with the margin as cutoff and a decision
    /// per candidate (GJK stopped at the margin for two polytopes), then a box gap per
    /// self pair and a decision for those within the self margin; no allocation.
    pub fn first_pair_within(
        &self,
        scene: &Scene,
        links: &[LinkShape],
        clearance: f64,
        self_clearance: f64,
    ) -> Result<Option<PairWithin>, SceneError> {
        self.check_inputs(scene, links)?;
        let (tree, boxes) = scene.index();
        let obstacles = scene.obstacles();
        for (li, link) in links.iter().enumerate() {
            if !self.faces_obstacles(li) {
                continue;
            }
            let bound = link.box_bound();
            let mut found = None;
            tree.visit_within(
                |b| bound.box_lower_bound(b),
                clearance,
                |range| {
                    for pos in range {
                        let lower = bound.box_lower_bound(&boxes[pos]);
                        if found.is_some() || lower.partial_cmp(&clearance) != Some(Ordering::Less)
                        {
                            continue;
                        }
                        let oi = tree.order()[pos] as usize;
                        if obstacles[oi].is_within(link, clearance) {
                            found = Some(oi);
                        }
                    }
                },
            );
            if let Some(obstacle) = found {
                return Ok(Some(PairWithin::Obstacle { link: li, obstacle }));
            }
        }
        for &(a, b) in &self.self_pairs {
            let gap = links[a].aabb().gap(&links[b].aabb());
            if gap.partial_cmp(&self_clearance) != Some(Ordering::Less) {
                continue;
            }
            if is_within_link_link(&links[a], &links[b], self_clearance) {
                return Ok(Some(PairWithin::SelfPair {
                    link: a,
                    other_link: b,
                }));
            }
        }
        Ok(None)
    }
}
