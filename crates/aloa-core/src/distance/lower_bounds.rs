//! Per-link and per-self-pair distance lower bounds, measured exactly only where the
//! boxes' bound falls short of what the caller needs: [`DistanceData::lower_bounds`].
//!
//! A motion certificate needs, at each state it bisects at, a lower bound on every
//! link's distance to the obstacles and on every self pair's distance, and only as large
//! as its two halves need to pass. Most links are far enough that their boxes' gap
//! already settles that; the exact queries (GJK between hulls) are spent on the rest.

use std::cmp::Ordering;

use super::data::DistanceData;
use super::error::SceneError;
use super::link::LinkShape;
use super::query::contact_link_link_within;
use super::scene::Scene;

impl DistanceData {
    /// Writes into `out` (one slot per link, then one per self pair, as
    /// [`self_pairs`](Self::self_pairs)) a lower bound on each link's smallest distance to
    /// the obstacles and on each self pair's distance, both capped at `cutoff`.
    ///
    /// A slot gets the bound of the boxes (the link's box bound against the obstacles'
    /// boxes within the cutoff; the links' box gap) when that reaches `needs[slot]`, and
    /// otherwise the exact distance (the cutoff when nothing is nearer). A link measured
    /// against the self pairs only gets the cutoff.
    ///
    /// # Errors
    /// As [`compute`](Self::compute), and [`SceneError::SizeMismatch`] for `needs` or
    /// `out` of another width.
    ///
    /// # Performance
    /// Per link, one traversal of the scene's tree for the boxes' bound and a second one
    /// with exact queries only if it falls short; per self pair, a box gap and an exact
    /// query only if that falls short. No allocation.
    pub fn lower_bounds(
        &self,
        scene: &Scene,
        links: &[LinkShape],
        cutoff: f64,
        needs: &[f64],
        out: &mut [f64],
    ) -> Result<(), SceneError> {
        self.check_inputs(scene, links)?;
        let width = self.n_links + self.self_pairs.len();
        for (what, got) in [("needs", needs.len()), ("out", out.len())] {
            if got != width {
                return Err(SceneError::SizeMismatch {
                    what,
                    expected: width,
                    got,
                });
            }
        }
        let (tree, boxes) = scene.index();
        let obstacles = scene.obstacles();
        let below = |x: f64, limit: f64| x.partial_cmp(&limit) == Some(Ordering::Less);
        for (li, link) in links.iter().enumerate() {
            out[li] = cutoff;
            if !self.faces_obstacles(li) {
                continue;
            }
            let bound = link.box_bound();
            let mut by_boxes = cutoff;
            tree.visit_within(
                |b| bound.box_lower_bound(b),
                cutoff,
                |range| {
                    for pos in range {
                        by_boxes = by_boxes.min(bound.box_lower_bound(&boxes[pos]));
                    }
                },
            );
            if !below(by_boxes, needs[li]) {
                out[li] = by_boxes;
                continue;
            }
            let mut exact = cutoff;
            tree.visit_within(
                |b| bound.box_lower_bound(b),
                cutoff,
                |range| {
                    for pos in range {
                        if !below(bound.box_lower_bound(&boxes[pos]), cutoff) {
                            continue;
                        }
                        let oi = tree.order()[pos] as usize;
                        if let Some(p) = obstacles[oi].contact_within(link, cutoff) {
                            exact = exact.min(p.distance);
                        }
                    }
                },
            );
            out[li] = exact;
        }
        for (p, &(a, b)) in self.self_pairs.iter().enumerate() {
            let slot = self.n_links + p;
            // Boxes that touch bound nothing: the two may overlap.
            let gap = links[a].aabb().gap(&links[b].aabb()).min(cutoff);
            out[slot] = if gap <= 0.0 || below(gap, needs[slot]) {
                contact_link_link_within(&links[a], &links[b], cutoff)
                    .map_or(cutoff, |c| c.distance.min(cutoff))
            } else {
                gap
            };
        }
        Ok(())
    }
}
