//! The motion validator's memory of the states it checked last: their verdicts, distance
//! rows and radii rows, found again by their exact joint values.
//!
//! A tree-growing planner asks about the same states again and again: RRT-Connect checks a
//! new state, then the motion to it from a tree node it checked before, then, connecting,
//! motions from that new state. Each end of a motion would otherwise be a full distance
//! pass; on the reach problems' certificates the ends were about half of all the states
//! checked. Entries are matched bit for bit (a state the planner copies is the same
//! numbers), and the oldest is overwritten first.

use super::checker::StateVerdict;

/// States the cache holds.
pub const CACHED_STATES: usize = 32;

/// Fixed-size storage of recent states (see the module documentation).
#[derive(Clone, Debug)]
pub(crate) struct StateCache {
    dof: usize,
    row_width: usize,
    radii_width: usize,
    len: usize,
    next: usize,
    qs: Vec<f64>,
    rows: Vec<f64>,
    radii: Vec<f64>,
    verdicts: Vec<Option<StateVerdict>>,
}

impl StateCache {
    /// Room for [`CACHED_STATES`] states of `dof` joints with distance rows of `row_width`
    /// and radii rows of `radii_width`.
    pub fn new(dof: usize, row_width: usize, radii_width: usize) -> Self {
        Self {
            dof,
            row_width,
            radii_width,
            len: 0,
            next: 0,
            qs: vec![0.0; CACHED_STATES * dof],
            rows: vec![0.0; CACHED_STATES * row_width],
            radii: vec![0.0; CACHED_STATES * radii_width],
            verdicts: vec![None; CACHED_STATES],
        }
    }

    /// Forgets every state (the scene or the margins changed).
    pub fn clear(&mut self) {
        self.len = 0;
        self.next = 0;
    }

    /// The slot holding exactly `q`, if any.
    pub fn find(&self, q: &[f64]) -> Option<usize> {
        (0..self.len).find(|&i| {
            self.qs[i * self.dof..(i + 1) * self.dof]
                .iter()
                .zip(q)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        })
    }

    /// Slot `i`'s verdict, distance row and radii row.
    pub fn get(&self, i: usize) -> (StateVerdict, &[f64], &[f64]) {
        let verdict = self.verdicts[i].expect("a filled slot");
        (
            verdict,
            &self.rows[i * self.row_width..(i + 1) * self.row_width],
            &self.radii[i * self.radii_width..(i + 1) * self.radii_width],
        )
    }

    /// Keeps `q` with its verdict and rows, over the oldest entry once full.
    pub fn insert(&mut self, q: &[f64], verdict: StateVerdict, row: &[f64], radii: &[f64]) {
        let i = self.next;
        self.qs[i * self.dof..(i + 1) * self.dof].copy_from_slice(q);
        self.rows[i * self.row_width..(i + 1) * self.row_width].copy_from_slice(row);
        self.radii[i * self.radii_width..(i + 1) * self.radii_width].copy_from_slice(radii);
        self.verdicts[i] = Some(verdict);
        self.next = (i + 1) % CACHED_STATES;
        self.len = (self.len + 1).min(CACHED_STATES);
    }
}
