//! A link polytope's separating-axis features (supporting planes, edges, boundary
//! triangles, distinct edge directions) moved into the frame the link is placed in, on the
//! first query that reads them.
//!
//! Placing a link happens for every state the controller steps through and every state a
//! planner checks. Moving all of a hull's features there costs about 1 500 vector rotations
//! for a 64-vertex hull, and it was most of a state check (measured on a UR5 of 64 convex
//! pieces: 80% of a check). Yet only penetration queries (two shapes that overlap) and the
//! capsule and cylinder queries read them: GJK, which measures every pair while it is
//! apart, reads only the pose. So a placement now resets the features, and the first query
//! that needs them moves them, once per placement.
//!
//! No allocation once warm: a reset keeps the moved features' buffers aside, and the next
//! query rewrites them in place. Queries take `&LinkPolytope` (and may run on several
//! threads), so the features sit in a [`OnceLock`]; the buffers kept aside in a [`Mutex`]
//! that only the first query after a placement locks.

use std::sync::{Mutex, OnceLock, PoisonError};

use nalgebra::{Isometry3, Point3, Vector3};

use super::polytope_features::{EdgeAxis, Plane, SatAxes};

/// A polytope's supporting planes, edges and boundary triangles (see [`SatAxes`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct Features {
    pub planes: Vec<Plane>,
    pub edges: Vec<EdgeAxis>,
    pub triangles: Vec<[Point3<f64>; 3]>,
}

impl Features {
    /// Rewrites `self` (of the same sizes) as `model` moved by `pose`.
    fn place(&mut self, model: &Features, pose: &Isometry3<f64>) {
        for (w, l) in self.planes.iter_mut().zip(&model.planes) {
            *w = l.transformed(pose);
        }
        for (w, l) in self.edges.iter_mut().zip(&model.edges) {
            *w = l.transformed(pose);
        }
        for (w, l) in self.triangles.iter_mut().zip(&model.triangles) {
            *w = l.map(|p| pose * p);
        }
    }
}

/// The features and distinct edge directions of a model, in one frame.
#[derive(Debug, Clone)]
struct Placed {
    features: Features,
    edge_dirs: Vec<Vector3<f64>>,
}

/// A model's features placed lazily (module documentation).
#[derive(Debug, Default)]
pub(crate) struct PlacedAxes {
    placed: OnceLock<Placed>,
    /// The buffers of the last placed features, reused by the next placement.
    spare: Mutex<Option<Placed>>,
}

impl Clone for PlacedAxes {
    /// A copy that places its features again on its first query (its pose may change
    /// before then).
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl PlacedAxes {
    /// Forgets the placed features: the link moved. No allocation.
    pub fn reset(&mut self) {
        if let Some(placed) = self.placed.take() {
            *self.spare.get_mut().unwrap_or_else(PoisonError::into_inner) = Some(placed);
        }
    }

    /// The axes of the model (`features`, `edge_dirs`: in the model's frame) moved by
    /// `pose`, placed now unless already placed since the last [`reset`](Self::reset).
    ///
    /// # Performance
    /// Once per placement: one rotation per plane, edge and edge direction, three per
    /// triangle; no allocation once a first placement has made the buffers. Then a load.
    pub fn get<'a>(
        &'a self,
        features: &Features,
        edge_dirs: &[Vector3<f64>],
        pose: &Isometry3<f64>,
    ) -> SatAxes<'a> {
        let placed = self.placed.get_or_init(|| {
            let spare = self
                .spare
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .take()
                // Buffers of another model's sizes are no use (a link never changes model
                // in place, but a wrong size must not leave features out).
                .filter(|p| {
                    p.features.planes.len() == features.planes.len()
                        && p.features.edges.len() == features.edges.len()
                        && p.features.triangles.len() == features.triangles.len()
                        && p.edge_dirs.len() == edge_dirs.len()
                });
            let mut out = spare.unwrap_or_else(|| Placed {
                features: features.clone(),
                edge_dirs: edge_dirs.to_vec(),
            });
            out.features.place(features, pose);
            for (w, l) in out.edge_dirs.iter_mut().zip(edge_dirs) {
                *w = pose.rotation * l;
            }
            out
        });
        SatAxes {
            planes: &placed.features.planes,
            edges: &placed.features.edges,
            triangles: &placed.features.triangles,
            edge_dirs: &placed.edge_dirs,
        }
    }
}
