//! The certifying motion validator: a joint-space segment `q0 → q1` is proved clear from a
//! lower bound on the distance along it, never from sampled points (which can step over a
//! thin obstacle).
//!
//! Over a sub-segment `[a, b]`, link `k` moves by at most `λ_k` ([`SweptRadii`]), so its
//! distance to anything fixed is at least `max(d_k(a) − λ_k τ, d_k(b) − λ_k (1 − τ))` at
//! the fraction `τ` of the way, hence at least `(d_k(a) + d_k(b) − λ_k) / 2` everywhere on
//! it (Schwarzer, Saha & Latombe 2005). A self-collision pair `(k, l)` moves apart or
//! together by at most what the joints after the lower of their bodies move them
//! ([`SweptRadii::relative_displacement_bound`]; at most `λ_k + λ_l`). Both take each
//! joint's radius at the piece's ends where that is smaller than the configuration-free
//! one ([`SweptRadii::displacement_bound_at`]): every checked state keeps its row of
//! radii. The sub-segment is certified when every link's bound is at least the checker's
//! clearance and every self pair's at least the self clearance;
//! otherwise it is bisected, the midpoint checked (a violation there ends the search: the
//! segment has a state that is not valid), and both halves tried again, breadth first
//! (the segment sampled coarse to fine, so that a collision anywhere along it is met
//! early), until the budget of bisections is spent.
//!
//! `d_k` is link `k`'s smallest distance to any obstacle, exact up to the checker's
//! [`bound_cutoff`](super::CheckerSettings::bound_cutoff) and taken as the cutoff beyond
//! it (a lower bound). The joint limits need no bisection: the bounds form a box, and a
//! segment between two states inside it stays inside.

use super::checker::{LimitScan, StateChecker, StateVerdict, Violation};
use super::state_cache::StateCache;
use super::swept::SweptRadii;
use crate::error::AloaError;

/// The budget of a certificate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CertifySettings {
    /// Most midpoints checked for one segment before it is left undecided. Default 1000.
    pub max_bisections: usize,
}

impl Default for CertifySettings {
    fn default() -> Self {
        Self {
            max_bisections: 1000,
        }
    }
}

/// Largest [`CertifySettings::max_bisections`] (the workspace holds one distance row per
/// checked state).
pub const MAX_BISECTIONS: usize = 1 << 20;

/// What a certificate established.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CertificateStatus {
    /// Every state of the segment keeps the checker's margins (proved, not sampled).
    Certified,
    /// A state of the segment violates them: [`SegmentCertificate::at`] says where and
    /// [`SegmentCertificate::verdict`] why.
    Collision,
    /// The budget ran out before either was shown; [`SegmentCertificate::at`] is where the
    /// piece left undecided starts.
    Undecided,
}

impl CertificateStatus {
    /// `"certified"`, `"collision"` or `"undecided"`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Certified => "certified",
            Self::Collision => "collision",
            Self::Undecided => "undecided",
        }
    }
}

/// The outcome for one segment, with the numbers behind it. `Copy`: no allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentCertificate {
    /// Certified, collision found, or undecided.
    pub status: CertificateStatus,
    /// Certified: a proved lower bound on every link–obstacle distance along the segment
    /// (at least the clearance; the cutoff at most). Otherwise NaN.
    pub distance_bound: f64,
    /// Certified: the same for the self-collision pairs (`f64::INFINITY` without them).
    pub self_distance_bound: f64,
    /// Collision: the fraction of the way (0 = `q0`, 1 = `q1`) of the state found;
    /// undecided: where the piece left undecided starts; certified: NaN.
    pub at: f64,
    /// Collision: the verdict of the state at `at`. Otherwise the verdict at `q0`.
    pub verdict: StateVerdict,
    /// States checked (both ends included, unless an end was the end of a segment the
    /// validator certified lately: it keeps the last ones).
    pub evaluations: usize,
    /// Certified pieces (1 when the whole segment was certified at once).
    pub pieces: usize,
    /// The shortest certified piece, as a fraction of the segment.
    pub shortest_piece: f64,
}

impl SegmentCertificate {
    /// `true` if the segment is certified.
    pub fn is_certified(&self) -> bool {
        self.status == CertificateStatus::Certified
    }
}

/// One piece waiting in the queue: its ends and where their distance rows are.
#[derive(Clone, Copy, Debug)]
struct Piece {
    a: f64,
    b: f64,
    row_a: usize,
    row_b: usize,
}

/// A state placed and decided ([`MotionValidator::decide`]).
enum Decided {
    /// Placed, with its limit scan and whether it passes a margin (to be measured).
    Placed { limits: LimitScan, violated: bool },
    /// The verdict that ends its evaluation.
    Ended(StateVerdict),
}

/// The certifying motion validator. See the module documentation.
#[derive(Clone, Debug)]
pub struct MotionValidator {
    checker: StateChecker,
    radii: SweptRadii,
    settings: CertifySettings,
    /// The checker's self pairs `(a, b)`, sorted (as [`DistanceData::self_pairs`](crate::DistanceData::self_pairs)).
    self_pairs: Vec<(usize, usize)>,
    n_links: usize,
    /// One row of `n_links + self_pairs.len()` distance lower bounds per checked state.
    rows: Vec<f64>,
    /// One row of `n_links · n_joints` radii ([`SweptRadii::radii_at`]) per checked state.
    radii_rows: Vec<f64>,
    /// The segment ends and single states checked last.
    cache: StateCache,
    /// The pieces still to certify, coarsest first.
    queue: std::collections::VecDeque<Piece>,
    q: Vec<f64>,
    dq: Vec<f64>,
    /// Half of a piece's joint displacement (the halves a midpoint ends).
    dq_half: Vec<f64>,
    /// What a midpoint's row must reach for both its halves to pass, slot by slot.
    needs: Vec<f64>,
}

impl MotionValidator {
    /// A validator certifying against `checker`'s scene and margins.
    ///
    /// # Errors
    /// [`AloaError::InvalidSetting`] for `max_bisections` beyond [`MAX_BISECTIONS`];
    /// [`AloaError::OutOfMemory`] if its rows cannot be allocated.
    pub fn new(checker: StateChecker, settings: CertifySettings) -> Result<Self, AloaError> {
        if settings.max_bisections > MAX_BISECTIONS {
            return Err(AloaError::InvalidSetting {
                name: "max_bisections",
                reason: format!("at most {MAX_BISECTIONS}"),
            });
        }
        let radii = SweptRadii::new(checker.robot(), checker.link_geometry());
        let self_pairs = checker.distances().self_pairs().to_vec();
        let n_links = checker.link_geometry().len();
        let width = n_links + self_pairs.len();
        let states = settings.max_bisections + 2;
        let len = crate::memory::try_product::<f64>(states, width.max(1), "certificate rows")?;
        let mut rows = crate::memory::try_with_capacity(len, "certificate rows")?;
        rows.resize(len, 0.0);
        let radii_width = n_links * radii.n_joints();
        let radii_len =
            crate::memory::try_product::<f64>(states, radii_width.max(1), "certificate radii")?;
        let mut radii_rows = crate::memory::try_with_capacity(radii_len, "certificate radii")?;
        radii_rows.resize(radii_len, 0.0);
        let n = checker.robot().dof();
        let cache = StateCache::new(n, width, radii_width);
        Ok(Self {
            checker,
            radii,
            settings,
            self_pairs,
            n_links,
            rows,
            radii_rows,
            cache,
            // A queue, not a stack: breadth first, a segment through an obstacle is
            // sampled coarse to fine and its collision found early.
            queue: crate::memory::try_with_capacity(states, "certificate pieces")?.into(),
            q: vec![0.0; n],
            dq: vec![0.0; n],
            dq_half: vec![0.0; n],
            needs: crate::memory::try_filled(width, 0.0, "certificate needs")?,
        })
    }

    /// The state checker it certifies against.
    pub fn checker(&self) -> &StateChecker {
        &self.checker
    }
    /// The state checker, to check single states (and move obstacles). Forgets the states
    /// checked so far (the scene may change through it).
    pub fn checker_mut(&mut self) -> &mut StateChecker {
        self.cache.clear();
        &mut self.checker
    }

    /// The verdict on `q`, as [`StateChecker::check`] gives it: the one kept if `q` is
    /// the end of a segment certified lately (a tree planner checks motions from the same
    /// states again and again), else checked now.
    ///
    /// A state checked here is not kept: most states a planner checks are never a motion's
    /// end (they are invalid, or the motion to them is not asked), and a kept state needs
    /// the distances out to [`bound_cutoff`](super::CheckerSettings::bound_cutoff), which
    /// cost more than the verdict's (measured on the reach problems: keeping them made
    /// plans slower).
    ///
    /// # Errors
    /// [`AloaError::SizeMismatch`] for a wrong length.
    ///
    /// # Performance
    /// One state check with the clearance as cutoff, none if `q` is kept; no allocation.
    pub fn check(&mut self, q: &[f64]) -> Result<StateVerdict, AloaError> {
        self.checker.check_size(q)?;
        match self.cache.find(q) {
            Some(i) => Ok(self.cache.get(i).0),
            None => self.checker.check(q),
        }
    }

    /// `true` if `q` is valid (see [`check`](Self::check)); a wrong size is not.
    ///
    /// # Performance
    /// The kept verdict if `q` is kept, else [`StateChecker::is_valid`] (decided at the
    /// first margin passed, no distance measured); no allocation.
    pub fn is_valid(&mut self, q: &[f64]) -> bool {
        if self.checker.check_size(q).is_err() {
            return false;
        }
        match self.cache.find(q) {
            Some(i) => self.cache.get(i).0.is_valid(),
            None => self.checker.is_valid(q),
        }
    }
    /// The swept-radius bounds of the checker's link shapes.
    pub fn swept_radii(&self) -> &SweptRadii {
        &self.radii
    }
    /// The budget.
    pub fn settings(&self) -> &CertifySettings {
        &self.settings
    }

    /// `true` if the segment `q0 → q1` is certified (see [`certify`](Self::certify)); a
    /// wrong size or a non-finite state is not.
    ///
    /// The certificate's verdicts are not measured: a state that passes a margin is
    /// recognised as such at the first pair found ([`StateChecker::is_valid`]).
    pub fn check_motion(&mut self, q0: &[f64], q1: &[f64]) -> bool {
        self.certify_with(q0, q1, false)
            .is_ok_and(|c| c.is_certified())
    }

    /// Certifies the straight joint-space segment `q0 → q1` (module documentation).
    ///
    /// # Errors
    /// [`AloaError::SizeMismatch`] for a wrong length, [`AloaError::NotFinite`] for a
    /// non-finite entry.
    ///
    /// # Performance
    /// One state check (with [`bound_cutoff`](super::CheckerSettings::bound_cutoff) as
    /// the cutoff) per end and per bisection; no allocation.
    pub fn certify(&mut self, q0: &[f64], q1: &[f64]) -> Result<SegmentCertificate, AloaError> {
        self.certify_with(q0, q1, true)
    }

    /// [`certify`](Self::certify), with the verdict of a state found invalid measured
    /// (`explain`, as `certify` does) or only its first violation named (its distances
    /// NaN: what [`check_motion`](Self::check_motion) and a search that keeps only the
    /// certified segments need, without a penetration depth per failure).
    ///
    /// # Errors
    /// As [`certify`](Self::certify).
    pub fn certify_with(
        &mut self,
        q0: &[f64],
        q1: &[f64],
        explain: bool,
    ) -> Result<SegmentCertificate, AloaError> {
        self.checker.check_size(q0)?;
        self.checker.check_size(q1)?;
        if !(q0.iter().chain(q1).all(|x| x.is_finite())) {
            return Err(AloaError::NotFinite {
                what: "segment ends",
            });
        }
        let mut evaluations = 0;
        let first = self.end_row(0, q0, explain, &mut evaluations);
        let mut out = SegmentCertificate {
            status: CertificateStatus::Collision,
            distance_bound: f64::NAN,
            self_distance_bound: f64::NAN,
            at: 0.0,
            verdict: first,
            evaluations,
            pieces: 0,
            shortest_piece: f64::NAN,
        };
        if !first.is_valid() {
            return Ok(out);
        }
        let last = self.end_row(1, q1, explain, &mut out.evaluations);
        if !last.is_valid() {
            out.at = 1.0;
            out.verdict = last;
            return Ok(out);
        }
        let (clearance, self_clearance) = {
            let s = self.checker.settings();
            (s.clearance, s.self_clearance)
        };
        let (mut bound, mut self_bound) = (f64::INFINITY, f64::INFINITY);
        let mut shortest: f64 = 1.0;
        let mut bisections = 0;
        self.queue.clear();
        self.queue.push_back(Piece {
            a: 0.0,
            b: 1.0,
            row_a: 0,
            row_b: 1,
        });
        while let Some(piece) = self.queue.pop_front() {
            let width = piece.b - piece.a;
            for (d, (x0, x1)) in self.dq.iter_mut().zip(q0.iter().zip(q1)) {
                *d = width * (x1 - x0);
            }
            let (lo, self_lo) = self.piece_bounds(&piece);
            if lo >= clearance && self_lo >= self_clearance {
                bound = bound.min(lo);
                self_bound = self_bound.min(self_lo);
                out.pieces += 1;
                shortest = shortest.min(width);
                continue;
            }
            if bisections == self.settings.max_bisections {
                out.status = CertificateStatus::Undecided;
                out.at = piece.a;
                return Ok(out);
            }
            bisections += 1;
            let mid = 0.5 * (piece.a + piece.b);
            for ((x, x0), x1) in self.q.iter_mut().zip(q0).zip(q1) {
                *x = x0 + mid * (x1 - x0);
            }
            // Rows 0 and 1 hold the ends.
            let row = bisections + 1;
            let q = std::mem::take(&mut self.q);
            let verdict = self.evaluate_midpoint(row, &q, explain, &piece);
            self.q = q;
            out.evaluations += 1;
            if !verdict.is_valid() {
                out.at = mid;
                out.verdict = verdict;
                return Ok(out);
            }
            self.queue.push_back(Piece {
                a: piece.a,
                b: mid,
                row_a: piece.row_a,
                row_b: row,
            });
            self.queue.push_back(Piece {
                a: mid,
                b: piece.b,
                row_a: row,
                row_b: piece.row_b,
            });
        }
        out.status = CertificateStatus::Certified;
        out.at = f64::NAN;
        out.distance_bound = bound;
        out.self_distance_bound = self_bound;
        out.shortest_piece = shortest;
        Ok(out)
    }

    /// The proved lower bounds over `piece` (with `self.dq` its joint displacement): on
    /// the link–obstacle distances and on the self-pair distances.
    fn piece_bounds(&self, piece: &Piece) -> (f64, f64) {
        let (w, wr) = self.row_widths();
        let ra = &self.rows[piece.row_a * w..(piece.row_a + 1) * w];
        let rb = &self.rows[piece.row_b * w..(piece.row_b + 1) * w];
        let nj = self.radii.n_joints();
        let (radii_a, radii_b) = (
            &self.radii_rows[piece.row_a * wr..(piece.row_a + 1) * wr],
            &self.radii_rows[piece.row_b * wr..(piece.row_b + 1) * wr],
        );
        let bound = |link: usize, first: usize| {
            let at = link * nj..(link + 1) * nj;
            self.radii.displacement_bound_at(
                link,
                first,
                &self.dq,
                &radii_a[at.clone()],
                &radii_b[at],
            )
        };
        let mut lo = f64::INFINITY;
        for k in 0..self.n_links {
            lo = lo.min(0.5 * (ra[k] + rb[k] - bound(k, 0)));
        }
        let mut self_lo = f64::INFINITY;
        for (p, &(a, b)) in self.self_pairs.iter().enumerate() {
            let first = self.radii.first_joint_between(a, b);
            let lambda = bound(a, first) + bound(b, first);
            let i = self.n_links + p;
            self_lo = self_lo.min(0.5 * (ra[i] + rb[i] - lambda));
        }
        (lo, self_lo)
    }

    /// The widths of a state's distance row (links, then self pairs) and radii row
    /// (links × chain joints).
    fn row_widths(&self) -> (usize, usize) {
        (
            self.n_links + self.self_pairs.len(),
            self.n_links * self.radii.n_joints(),
        )
    }

    /// Row `row` for the segment end `q`: copied from the cache if `q` was checked lately,
    /// else evaluated (counted in `evaluations`) and kept there if valid.
    fn end_row(
        &mut self,
        row: usize,
        q: &[f64],
        explain: bool,
        evaluations: &mut usize,
    ) -> StateVerdict {
        let (w, wr) = self.row_widths();
        if let Some(i) = self.cache.find(q) {
            let (verdict, distances, radii) = self.cache.get(i);
            self.rows[row * w..(row + 1) * w].copy_from_slice(distances);
            self.radii_rows[row * wr..(row + 1) * wr].copy_from_slice(radii);
            return verdict;
        }
        *evaluations += 1;
        let verdict = self.evaluate_row(row, q, explain);
        // An invalid end has no row, and its verdict may be unmeasured.
        if verdict.is_valid() {
            self.cache.insert(
                q,
                verdict,
                &self.rows[row * w..(row + 1) * w],
                &self.radii_rows[row * wr..(row + 1) * wr],
            );
        }
        verdict
    }

    /// Places `q` and decides it at its first margin passed ([`StateChecker::is_valid`]'s
    /// test): its limit scan and whether a margin is passed, or the verdict that ends the
    /// evaluation (not finite, or passed and not to be `explain`ed: named, not measured).
    fn decide(&mut self, q: &[f64], explain: bool) -> Decided {
        let Some(limits) = self.checker.place(q) else {
            return Decided::Ended(StateVerdict::not_finite());
        };
        match limits.violation.or_else(|| self.checker.placed_violation()) {
            Some(violation) if !explain => Decided::Ended(limits.unmeasured(violation)),
            violation => Decided::Placed {
                limits,
                violated: violation.is_some(),
            },
        }
    }

    /// [`evaluate_row`](Self::evaluate_row) for the midpoint `q` of `piece` (with
    /// `self.dq` the piece's displacement): each slot of its row is measured exactly only
    /// where the boxes' bound falls short of what the two halves it ends need to pass
    /// ([`DistanceData::lower_bounds`](crate::DistanceData::lower_bounds)). A half that
    /// another slot makes fail is bisected again; a slot left at the boxes' bound then
    /// costs at most a further bisection, never a wrong certificate. Not kept (a midpoint
    /// is rarely a later segment's end), so its verdict's distances are not measured.
    fn evaluate_midpoint(
        &mut self,
        row: usize,
        q: &[f64],
        explain: bool,
        piece: &Piece,
    ) -> StateVerdict {
        let (limits, violated) = match self.decide(q, explain) {
            Decided::Placed { limits, violated } => (limits, violated),
            Decided::Ended(verdict) => return verdict,
        };
        if violated {
            let verdict = self
                .checker
                .measure(limits, self.checker.settings().bound_cutoff);
            if !verdict.is_valid() {
                return verdict;
            }
        }
        let (w, wr) = self.row_widths();
        let nj = self.radii.n_joints();
        self.radii.radii_at(
            self.checker.kinematics(),
            self.checker.placed_links(),
            &mut self.radii_rows[row * wr..(row + 1) * wr],
        );
        for (h, d) in self.dq_half.iter_mut().zip(&self.dq) {
            *h = 0.5 * d;
        }
        let (clearance, self_clearance, cutoff) = {
            let s = self.checker.settings();
            (s.clearance, s.self_clearance, s.bound_cutoff)
        };
        let radii =
            |r: usize, link: usize| &self.radii_rows[r * wr + link * nj..r * wr + (link + 1) * nj];
        // Half [a, mid] passes slot k if d(a) + d(mid) − λ ≥ 2c: d(mid) ≥ 2c + λ − d(a).
        let need = |k: usize, first: usize, links: &[usize], margin: f64| {
            let mut most = f64::NEG_INFINITY;
            for &other in &[piece.row_a, piece.row_b] {
                let lambda: f64 = links
                    .iter()
                    .map(|&l| {
                        self.radii.displacement_bound_at(
                            l,
                            first,
                            &self.dq_half,
                            radii(other, l),
                            radii(row, l),
                        )
                    })
                    .sum();
                most = most.max(2.0 * margin + lambda - self.rows[other * w + k]);
            }
            most
        };
        let mut needs = std::mem::take(&mut self.needs);
        for (k, slot) in needs.iter_mut().enumerate().take(self.n_links) {
            *slot = need(k, 0, &[k], clearance);
        }
        for (p, &(a, b)) in self.self_pairs.iter().enumerate() {
            let first = self.radii.first_joint_between(a, b);
            needs[self.n_links + p] = need(self.n_links + p, first, &[a, b], self_clearance);
        }
        let measured = self.checker.distances().lower_bounds(
            self.checker.scene(),
            self.checker.placed_links(),
            cutoff,
            &needs,
            &mut self.rows[row * w..(row + 1) * w],
        );
        self.needs = needs;
        if measured.is_err() {
            return StateVerdict::not_finite();
        }
        limits.unmeasured(Violation::None)
    }

    /// Checks `q` and, if it is valid, writes its distance lower bounds into row `row`:
    /// per link, its smallest obstacle distance (the cutoff if none is below it); per self
    /// pair, its distance (the cutoff if not below it).
    ///
    /// A state is first decided at its first margin passed
    /// ([`StateChecker::is_valid`]'s test); an invalid one is measured only to `explain`
    /// it, and counts as valid only if that measure finds it so (a pair within GJK's
    /// tolerance of its margin).
    fn evaluate_row(&mut self, row: usize, q: &[f64], explain: bool) -> StateVerdict {
        let cutoff = self.checker.settings().bound_cutoff;
        let limits = match self.decide(q, explain) {
            Decided::Placed { limits, .. } => limits,
            Decided::Ended(verdict) => return verdict,
        };
        let verdict = self.checker.measure(limits, cutoff);
        if !verdict.is_valid() {
            return verdict;
        }
        let (w, wr) = self.row_widths();
        self.radii.radii_at(
            self.checker.kinematics(),
            self.checker.placed_links(),
            &mut self.radii_rows[row * wr..(row + 1) * wr],
        );
        let out = &mut self.rows[row * w..(row + 1) * w];
        out.fill(cutoff);
        for pair in self.checker.distances().pairs() {
            let d = pair.proximity.distance;
            let slot = match pair.other_link {
                None => Some(pair.link),
                Some(other) => self
                    .self_pairs
                    .binary_search(&(pair.link, other))
                    .ok()
                    .map(|i| self.n_links + i),
            };
            if let Some(i) = slot {
                out[i] = out[i].min(d);
            }
        }
        verdict
    }
}
