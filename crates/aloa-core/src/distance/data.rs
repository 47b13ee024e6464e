//! The distance workspace: all link–obstacle pairs of one control step, in buffers sized once.

use crate::memory::{try_product, try_with_capacity, OutOfMemory};

use super::error::SceneError;
use super::link::LinkShape;
use super::proximity::Proximity;
use super::scene::Scene;

/// The distance between one link and one obstacle, with the witnesses the obstacle
/// inequality (eq. 4/5) is built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Index of the link in the slice passed to [`DistanceData::compute`].
    pub link: usize,
    /// Index of the obstacle in the [`Scene`].
    pub obstacle: usize,
    /// Signed distance, critical point `C` on the link, closest obstacle point `O` and the
    /// unit normal from `O` towards `C` (see [`Proximity`] for the conventions).
    pub proximity: Proximity,
}

impl Pair {
    #[inline]
    fn new(link: usize, obstacle: usize, proximity: Proximity) -> Self {
        Self {
            link,
            obstacle,
            proximity,
        }
    }
}

/// Workspace for the link–obstacle distances of a fixed number of links and obstacles.
///
/// [`compute`](Self::compute) evaluates every (link, obstacle) pair — one pair per
/// combination; for a window, its nearest edge — and keeps:
/// * [`pairs`](Self::pairs): the pairs with `distance < cutoff` (the *active* pairs of
///   SPEC §1 when `cutoff = d_outer`), link-major, then by obstacle;
/// * [`min_distance`](Self::min_distance) / [`min_pair`](Self::min_pair): the true minimum
///   over *all* pairs, active or not (the recorded `d_m`).
///
/// Closed-form obstacles (point, segment, window, sphere, capsule) are always computed
/// exactly: they cost nanoseconds. Box and hull pairs (GJK) whose bounding-sphere lower
/// bound already reaches `cutoff` are deferred, and computed afterwards only if that bound
/// is below the minimum found so far, so the minimum stays exact.
///
/// # Performance
/// No allocation after [`new`](Self::new). PA10's four links against the window (16
/// segment–segment closed forms): a few hundred ns.
#[derive(Clone, Debug)]
pub struct DistanceData {
    n_links: usize,
    n_obstacles: usize,
    pairs: Vec<Pair>,
    /// Culled GJK pairs: (link, obstacle, lower bound on the distance).
    deferred: Vec<(usize, usize, f64)>,
    min: Option<Pair>,
}

impl DistanceData {
    /// A workspace for `n_links` links against the obstacles of `scene`.
    ///
    /// # Arguments
    /// * `n_links` — number of link shapes that [`compute`](Self::compute) will receive.
    /// * `scene` — the scene; only its number of obstacles is kept.
    ///
    /// # Returns
    /// The workspace, with room for `n_links × scene.len()` pairs.
    pub fn new(n_links: usize, scene: &Scene) -> Self {
        let n = n_links * scene.len();
        Self {
            n_links,
            n_obstacles: scene.len(),
            pairs: Vec::with_capacity(n),
            deferred: Vec::with_capacity(n),
            min: None,
        }
    }

    /// As [`new`](Self::new), with the buffers allocated fallibly: for sizes chosen by a
    /// caller.
    ///
    /// # Errors
    /// [`OutOfMemory`] if `n_links × scene.len()` pairs cannot be allocated.
    pub fn try_new(n_links: usize, scene: &Scene) -> Result<Self, OutOfMemory> {
        const WHAT: &str = "link-obstacle pairs";
        let n = try_product::<Pair>(n_links, scene.len(), WHAT)?;
        Ok(Self {
            n_links,
            n_obstacles: scene.len(),
            pairs: try_with_capacity(n, WHAT)?,
            deferred: try_with_capacity(n, WHAT)?,
            min: None,
        })
    }

    /// Number of links the workspace was sized for.
    pub fn n_links(&self) -> usize {
        self.n_links
    }

    /// Number of obstacles the workspace was sized for.
    pub fn n_obstacles(&self) -> usize {
        self.n_obstacles
    }

    /// Computes all link–obstacle distances for the current link shapes.
    ///
    /// # Arguments
    /// * `scene` — the obstacles at their current poses; must have as many obstacles as the
    ///   scene the workspace was built for.
    /// * `links` — one shape per link, world coordinates; `links.len()` must be `n_links`.
    /// * `cutoff` — pairs with `distance < cutoff` are listed in [`pairs`](Self::pairs);
    ///   `f64::INFINITY` lists every pair.
    ///
    /// # Returns
    /// `Ok(())`, or a [`SceneError`] (size mismatch, non-finite link or negative radius);
    /// on error the pair list is empty and no minimum is set.
    ///
    /// # Performance
    /// No allocation (the checks included). Cost: one closed form per pair and window edge,
    /// GJK for boxes and hulls that are not culled.
    pub fn compute(
        &mut self,
        scene: &Scene,
        links: &[LinkShape],
        cutoff: f64,
    ) -> Result<(), SceneError> {
        self.pairs.clear();
        self.deferred.clear();
        self.min = None;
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
        if let Some(link) = links.iter().position(|l| !l.is_valid()) {
            return Err(SceneError::InvalidLink { link });
        }

        let mut min: Option<Pair> = None;
        for (li, link) in links.iter().enumerate() {
            for (oi, obstacle) in scene.obstacles().iter().enumerate() {
                if obstacle.uses_gjk() {
                    let (c, r) = obstacle.bounding_sphere();
                    let lower = link.distance_lower_bound(&c, r);
                    if lower >= cutoff {
                        self.deferred.push((li, oi, lower));
                        continue;
                    }
                }
                let pair = Pair::new(li, oi, obstacle.contact(link));
                if pair.proximity.distance < cutoff {
                    self.pairs.push(pair);
                }
                if min.is_none_or(|m| pair.proximity.distance < m.proximity.distance) {
                    min = Some(pair);
                }
            }
        }
        // A deferred pair matters for the minimum only if its bound undercuts it.
        for &(li, oi, lower) in &self.deferred {
            if min.is_none_or(|m| lower < m.proximity.distance) {
                let p = scene.obstacles()[oi].contact(&links[li]);
                let pair = Pair::new(li, oi, p);
                if min.is_none_or(|m| pair.proximity.distance < m.proximity.distance) {
                    min = Some(pair);
                }
            }
        }
        self.min = min;
        Ok(())
    }

    /// The pairs with `distance < cutoff` from the last [`compute`](Self::compute),
    /// link-major then by obstacle; at most one per (link, obstacle).
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }

    /// The minimum signed distance over all pairs, including those beyond the cutoff;
    /// `f64::INFINITY` when there is no pair (no link or no obstacle) or before the first
    /// successful [`compute`](Self::compute).
    pub fn min_distance(&self) -> f64 {
        self.min.map_or(f64::INFINITY, |p| p.proximity.distance)
    }

    /// The pair achieving [`min_distance`](Self::min_distance) (the first one on ties).
    pub fn min_pair(&self) -> Option<&Pair> {
        self.min.as_ref()
    }
}
