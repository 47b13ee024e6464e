//! [`PcSolver`]: the paper's projection iteration (eq. 18–19, sign fixed as in SPEC §2),
//! accelerated by exact active-set solves that are accepted only when they satisfy the
//! same stopping test.
//!
//! # Method
//!
//! The QP's KKT conditions are the piecewise-linear equation `e(y) = 0`, with
//! `e(y) = y - P_Ω(y - (W y + q))` (see [`kkt`](super::kkt)). The paper solves it by the
//! projection–contraction step of eq. 19,
//!
//! ```text
//! rho = |e|² / |(Wᵀ + I) e|²,   y ← P_Ω(y - rho (Wᵀ e + W y + q)),
//! ```
//!
//! which converges from any start but slowly (hundreds of steps at `tol = 1e-9` even
//! warm-started). `e` is linear on each region where the set of clipped components is
//! fixed, so once the iteration has found that *active set*, the zero of `e` on it is one
//! small linear solve: the KKT system of the QP with the active bounds fixed and the active
//! rows as equalities. With `polish` on (the default), each solve therefore:
//!
//! 1. starts from the previous solve's `y` (duals carried over by row key, see below);
//! 2. reads the active set off the projection `y - (W y + q)`: a bound is active where the
//!    `x` part is clipped, a row where the `nu` part stays positive;
//! 3. solves that equality-constrained KKT system (dense LU of the regularized, reduced
//!    system plus iterative refinement against the unregularized one, all preallocated);
//! 4. accepts the candidate only if its own `|e(y)|₂ ≤ tol` — the full KKT test of SPEC §2:
//!    primal feasibility, dual signs, complementarity; if not, re-reads the active set from
//!    the candidate and repeats (a primal–dual active-set step), up to `polish_max_steps`;
//! 5. otherwise runs eq.-19 steps and retries after `polish_every` steps: the first retry
//!    runs the exact engine below, warm-started from the active set read off the current
//!    iterate; later ones (if the engine had no verified answer) guess again from the
//!    iterate as in 2–4, the interval doubling after each failed retry (up to 64×), and
//!    skipping a retry whose active set was already tried.
//!
//! # The exact engine
//!
//! Steps 2–5 guess active sets; they are fast when the guess is nearly right (the common
//! case: one KKT solve per control tick) but have no bound on the guesses they need. Two
//! QPs of the fig8 run showed where that fails: an infeasible step QP, on which eq. 19 needs
//! ~10⁵ steps before its duals diverge far enough to certify infeasibility, and the
//! relaxed fallback QP, whose optimum has a large dual (`nu ≈ 46`) on one of two nearly
//! parallel obstacle rows — eq. 19 contracts along that direction at a rate of order the
//! rows' angle, and a guessed active set rarely lands on the right one of the pair, so
//! the solve took ~7·10⁴ steps and ~900 KKT solves (pure eq. 19: no convergence in
//! 2·10⁶ steps).
//!
//! The engine is the Goldfarb–Idnani dual active-set method ([`dual`](super::dual), the
//! algorithm of quadprog). It needs `Q` positive definite (`Q = I` in eq. 14 and in the
//! relaxed QP; for a singular `Q` it declines and eq. 19 carries on alone). It treats the
//! equalities as always active and each finite bound as a one-sided constraint, starts
//! from the unconstrained minimum and adds violated constraints one at a time, dropping
//! any whose multiplier would turn negative; the dual objective rises with each addition,
//! so no active set repeats and it ends after finitely many steps (a handful on these
//! problems, n ≤ 11, ≤ 30 constraints). Its outcome is used only if it passes a check
//! independent of the engine:
//!
//! - an optimum becomes `y = [x; mu; nu]` (its multipliers, signs of SPEC §2) and must pass
//!   `|e(y)|₂ ≤ tol`; if rounding leaves it just above, one KKT solve with refinement on
//!   the engine's active set (step 3) must pass instead;
//! - a violated constraint whose normal is a non-positive combination of the active ones
//!   gives Farkas multipliers, which must pass the same certificate test as eq. 19's
//!   diverging duals (below) before the solve reports `Infeasible`.
//!
//! Otherwise eq. 19 simply continues, so the engine can save time but never changes what
//! an answer means. It runs after eq. 19 has had `polish_every` steps, not instead of them:
//! on the paper's runs the warm-started guess of step 2 almost always succeeds, and the
//! engine is the bounded fallback for the few ticks where it does not.
//!
//! A candidate is never trusted for having come out of a linear solve: it is returned only
//! after passing the same test as a plain eq.-19 iterate, so the answer is the QP's optimum
//! to the same tolerance either way. With `polish = false` the solver is the paper's
//! iteration alone.
//!
//! No internal scaling: the residual is measured on the problem as given, and the caller
//! normalizes obstacle rows (SPEC §1), which is what conditions eq. 19.
//!
//! # Warm start
//!
//! `y = [x; mu; nu]` is kept between solves. Before a solve, each inequality row looks up
//! its [`row_keys`](QpProblem::row_keys) entry among the previous solve's rows: a row seen
//! before keeps its `nu`, a new row starts at `nu = 0`, and a row that is gone drops its
//! `nu`. After an `Infeasible` or `NumericalError` outcome the next solve starts cold, as
//! does the first solve after [`PcSolver::reset`].
//!
//! # Infeasibility
//!
//! Crossed bounds are reported at once. Otherwise, every `check_every` steps the solver
//! tests whether its duals — or their growth since the last check — form a Farkas
//! certificate: `(mu, nu ≥ 0)` with
//! `min over the box of (Aᵀnu - Jᵀmu)ᵀx + muᵀd - nuᵀb > 0`, which no feasible point allows.
//! An infeasible QP makes eq. 19 drift off along such a direction, so the test fires;
//! with `polish` on, the exact engine usually supplies a certificate much sooner (it is
//! checked by the same test). When neither fires, the solve ends at the cap with
//! `MaxIterations`.
//!
//! # Performance
//!
//! Everything is allocated in [`PcSolver::new`]; [`PcSolver::solve`] allocates nothing.
//!
//! Measured on the fig3 QP sequence at dt = 1 ms (10 001 warm-started solves, release
//! build, `benches/qp.rs`): one KKT solve per QP at the median and the p99, 2.3–2.9 µs
//! median and 2.8–4.1 µs p99 per QP depending on machine load; the engine never runs
//! there. On the 16 fig8 ticks at dt = 10 ms
//! where the step QP is infeasible, the step QP and the relaxed QP together take 26
//! iterations at the median and 51 at most, ~35 µs per tick. Before the engine, the
//! step QP ran into the 2·10⁴ cap there, and from tick 409 the relaxed QP did too, so
//! the arm braked off the reference trajectory: 158 unsolved ticks of ~12 ms each.

use super::dense::{lu_factor, lu_solve};
use super::dual::{DualActiveSet, DualOutcome};
use super::kkt::{self, Dims};
use super::{QpError, QpInfo, QpProblem, QpStatus};

/// Settings of [`PcSolver`]. A plain struct; `Default` gives the documented values.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PcSettings {
    /// Stop when `|e(y)|₂ ≤ tol` (SPEC §2). Default `1e-9`.
    pub tol: f64,
    /// Cap on eq.-19 projection steps per solve. Default `100_000`.
    pub max_iter: u32,
    /// Accelerate with verified active-set solves and the exact dual active-set engine
    /// (module docs). `false` runs the paper's eq.-19 iteration alone. Default `true`.
    pub polish: bool,
    /// Eq.-19 steps before the first active-set retry; the interval doubles after each
    /// failed retry, up to 64 times this. Default `10`.
    pub polish_every: u32,
    /// Active-set solves per attempt (each re-reads the active set from the last
    /// candidate). Default `8`.
    pub polish_max_steps: u32,
    /// Eq.-19 steps between infeasibility-certificate tests. Default `10`.
    pub check_every: u32,
    /// A Farkas certificate counts when its margin exceeds `infeasibility_tol` times the
    /// magnitude of the terms it sums (guards against rounding). Default `1e-9`.
    pub infeasibility_tol: f64,
}

impl Default for PcSettings {
    fn default() -> Self {
        Self {
            tol: 1e-9,
            max_iter: 100_000,
            polish: true,
            polish_every: 10,
            polish_max_steps: 8,
            check_every: 10,
            infeasibility_tol: 1e-9,
        }
    }
}

impl PcSettings {
    /// The paper's method alone: default settings with `polish = false`.
    pub fn pure() -> Self {
        Self {
            polish: false,
            ..Self::default()
        }
    }

    /// Checks every field's range.
    ///
    /// # Errors
    /// [`QpError::InvalidSetting`] for the first bad field.
    pub fn validate(&self) -> Result<(), QpError> {
        let bad = |name, reason| Err(QpError::InvalidSetting { name, reason });
        if !(self.tol > 0.0 && self.tol.is_finite()) {
            return bad("tol", "must be positive and finite");
        }
        if self.polish_every == 0 {
            return bad("polish_every", "must be at least 1");
        }
        if self.polish_max_steps == 0 {
            return bad("polish_max_steps", "must be at least 1");
        }
        if self.check_every == 0 {
            return bad("check_every", "must be at least 1");
        }
        if !(self.infeasibility_tol > 0.0 && self.infeasibility_tol.is_finite()) {
            return bad("infeasibility_tol", "must be positive and finite");
        }
        Ok(())
    }
}

/// Work split of the last solve (its sum is [`QpInfo::iterations`]).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct PcStats {
    /// Eq.-19 projection steps.
    pub projection_steps: u32,
    /// Active-set KKT solves.
    pub polish_solves: u32,
    /// Constraint additions and drops of the dual active-set method (module docs).
    pub dual_steps: u32,
}

/// Regularization of the active-set KKT solve, relative to the largest entry of the
/// system; refinement against the unregularized system removes its effect.
const KKT_REG: f64 = 1e-9;
/// Iterative-refinement rounds of the active-set KKT solve.
const KKT_REFINE: usize = 6;

/// Where a variable sits in an active-set guess.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Bound {
    Free,
    Lower,
    Upper,
}

/// The eq.-19 solver with verified active-set acceleration (module docs).
#[derive(Clone, Debug)]
pub struct PcSolver {
    settings: PcSettings,
    n: usize,
    m: usize,
    cap: usize,
    /// Iterate `y = [x; mu; nu]` and its companions, each `n + m + cap` long.
    y: Vec<f64>,
    r: Vec<f64>,
    e: Vec<f64>,
    t: Vec<f64>,
    /// Iterate at the last infeasibility check (also the last finite iterate).
    y_ref: Vec<f64>,
    /// Active-set candidate and its `W y + q`, `e` (these steer the next active-set guess).
    yc: Vec<f64>,
    rc: Vec<f64>,
    ec: Vec<f64>,
    /// The candidate projected onto Ω and its `W y + q`, `e` (this is what is accepted).
    yp: Vec<f64>,
    rp: Vec<f64>,
    ep: Vec<f64>,
    /// Warm start: previous solve's row keys and duals.
    prev_keys: Vec<u64>,
    prev_nu: Vec<f64>,
    prev_k: usize,
    warm: bool,
    /// Active-set guess being solved, and the last one that failed.
    bound: Vec<Bound>,
    row_on: Vec<bool>,
    tried_bound: Vec<Bound>,
    tried_row_on: Vec<bool>,
    tried_valid: bool,
    free_idx: Vec<usize>,
    row_idx: Vec<usize>,
    /// Active-set KKT system: matrix, factors, pivots, rhs, solution, residual.
    kmat: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    rhs: Vec<f64>,
    sol: Vec<f64>,
    res: Vec<f64>,
    /// Farkas certificate work vector (n).
    cert: Vec<f64>,
    /// The exact fallback of the polish (module docs).
    dual: DualActiveSet,
    stats: PcStats,
}

impl PcSolver {
    /// A solver for problems with `n` unknowns, `m_eq` equalities and up to `max_ineq`
    /// active inequality rows. Allocates every buffer a solve needs.
    ///
    /// # Errors
    /// [`QpError::InvalidSetting`] if `settings` do not [`validate`](PcSettings::validate).
    pub fn new(
        n: usize,
        m_eq: usize,
        max_ineq: usize,
        settings: PcSettings,
    ) -> Result<Self, QpError> {
        settings.validate()?;
        let len = n + m_eq + max_ineq;
        let v = || vec![0.0; len];
        Ok(Self {
            settings,
            n,
            m: m_eq,
            cap: max_ineq,
            y: v(),
            r: v(),
            e: v(),
            t: v(),
            y_ref: v(),
            yc: v(),
            rc: v(),
            ec: v(),
            yp: v(),
            rp: v(),
            ep: v(),
            prev_keys: vec![0; max_ineq],
            prev_nu: vec![0.0; max_ineq],
            prev_k: 0,
            warm: false,
            bound: vec![Bound::Free; n],
            row_on: vec![false; max_ineq],
            tried_bound: vec![Bound::Free; n],
            tried_row_on: vec![false; max_ineq],
            tried_valid: false,
            free_idx: vec![0; n],
            row_idx: vec![0; max_ineq],
            kmat: vec![0.0; len * len],
            lu: vec![0.0; len * len],
            piv: vec![0; len],
            rhs: v(),
            sol: v(),
            res: v(),
            cert: vec![0.0; n],
            dual: DualActiveSet::new(n, m_eq, max_ineq),
            stats: PcStats::default(),
        })
    }

    /// A solver sized for `problem` (its `n`, `m_eq` and row capacity).
    ///
    /// # Errors
    /// As [`PcSolver::new`].
    pub fn for_problem(problem: &QpProblem, settings: PcSettings) -> Result<Self, QpError> {
        Self::new(problem.n(), problem.m_eq(), problem.max_ineq(), settings)
    }

    /// The settings in use.
    pub fn settings(&self) -> &PcSettings {
        &self.settings
    }

    /// Replaces the settings; the warm start is kept.
    ///
    /// # Errors
    /// [`QpError::InvalidSetting`] if `settings` do not validate (nothing changes then).
    pub fn set_settings(&mut self, settings: PcSettings) -> Result<(), QpError> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// Forgets the warm start: the next solve starts from `y = 0` (projected onto Ω).
    pub fn reset(&mut self) {
        self.y.fill(0.0);
        self.prev_k = 0;
        self.warm = false;
        self.tried_valid = false;
    }

    /// The primal part `x` of the last iterate (the optimum when the last status was
    /// `Solved`).
    pub fn x(&self) -> &[f64] {
        &self.y[..self.n]
    }

    /// Duals `mu` of `J x = d` (sign convention of SPEC §2: `Q x + p - Jᵀmu + Aᵀnu` is the
    /// gradient that the bounds must balance).
    pub fn mu(&self) -> &[f64] {
        &self.y[self.n..self.n + self.m]
    }

    /// Duals `nu ≥ 0` of the active rows `A x ≤ b` of the last solve, in row order.
    pub fn nu(&self) -> &[f64] {
        &self.y[self.n + self.m..self.n + self.m + self.prev_k]
    }

    /// Work split of the last solve.
    pub fn last_stats(&self) -> PcStats {
        self.stats
    }

    /// Solves `problem` from the kept warm start. Allocates nothing and never panics.
    ///
    /// # Returns
    /// The status, the work done (eq.-19 steps plus active-set solves) and `|e(y)|₂` at
    /// the returned point. `Solved` means `|e(y)|₂ ≤ tol`. A problem whose `n` or `m_eq`
    /// differs from the solver's, with more active rows than the solver's capacity, or
    /// with inconsistent array sizes, ends as `NumericalError` without iterating.
    pub fn solve(&mut self, problem: &QpProblem) -> QpInfo {
        self.stats = PcStats::default();
        let info = self.solve_inner(problem);
        self.warm = matches!(info.status, QpStatus::Solved | QpStatus::MaxIterations);
        info
    }

    fn finish(&self, status: QpStatus, residual: f64) -> QpInfo {
        QpInfo {
            status,
            iterations: self
                .stats
                .projection_steps
                .saturating_add(self.stats.polish_solves)
                .saturating_add(self.stats.dual_steps),
            residual,
        }
    }

    fn solve_inner(&mut self, problem: &QpProblem) -> QpInfo {
        if !kkt::sizes_consistent(problem)
            || problem.n() != self.n
            || problem.m_eq() != self.m
            || problem.n_ineq > self.cap
        {
            return self.finish(QpStatus::NumericalError, f64::NAN);
        }
        let dims = Dims::of(problem);
        if kkt::has_bad_input(problem, dims) {
            return self.finish(QpStatus::NumericalError, f64::NAN);
        }
        if kkt::has_crossed_bounds(problem) {
            self.prev_k = 0;
            return self.finish(QpStatus::Infeasible, f64::NAN);
        }
        self.warm_start(problem, dims);
        let len = dims.len();
        kkt::project(problem, dims, &mut self.y);
        self.y_ref[..len].copy_from_slice(&self.y[..len]);
        self.tried_valid = false;
        let s = self.settings;
        let tol2 = s.tol * s.tol;

        let mut e2 = kkt::natural_residual(problem, dims, &self.y, &mut self.r, &mut self.e);
        if !e2.is_finite() {
            return self.finish(QpStatus::NumericalError, f64::NAN);
        }
        if e2 <= tol2 {
            return self.finish(QpStatus::Solved, e2.sqrt());
        }
        if s.polish {
            if let Some(ec2) = self.polish(problem, dims) {
                return self.finish(QpStatus::Solved, ec2.sqrt());
            }
        }
        let mut iter = 0u32;
        // Retries back off geometrically (up to 64× `polish_every`) while they keep
        // failing, so a hard solve spends its time mostly in eq.-19 steps.
        let mut interval = s.polish_every;
        let mut next_polish = s.polish_every;
        let mut dual_tried = false;
        while iter < s.max_iter {
            // One eq.-19 step from y, where r = W y + q and e = e(y) are current.
            kkt::apply_wt(problem, dims, &self.e, &mut self.t);
            let mut num = 0.0;
            let mut den = 0.0;
            for i in 0..len {
                num += self.e[i] * self.e[i];
                let s_i = self.t[i] + self.e[i];
                den += s_i * s_i;
            }
            let rho = num / den;
            if !(rho.is_finite() && rho > 0.0) {
                return self.numerical_error(len);
            }
            // phi = Wᵀe + W y + q, then y ← P_Ω(y - rho·phi).
            for (ti, ri) in self.t[..len].iter_mut().zip(&self.r[..len]) {
                *ti += ri;
            }
            kkt::step_and_project(problem, dims, &mut self.y, rho, &self.t);
            iter += 1;
            self.stats.projection_steps = iter;
            e2 = kkt::natural_residual(problem, dims, &self.y, &mut self.r, &mut self.e);
            if !e2.is_finite() {
                return self.numerical_error(len);
            }
            if e2 <= tol2 {
                return self.finish(QpStatus::Solved, e2.sqrt());
            }
            if iter.is_multiple_of(s.check_every) {
                if self.certifies_infeasible(problem, dims) {
                    return self.finish(QpStatus::Infeasible, e2.sqrt());
                }
                self.y_ref[..len].copy_from_slice(&self.y[..len]);
            }
            if s.polish && iter == next_polish {
                // The first retry runs the exact engine (cheaper than a round of guessed
                // KKT solves and bounded); later retries, if it had no verified answer,
                // go back to guessing from the eq.-19 iterate.
                if !dual_tried {
                    dual_tried = true;
                    match self.dual_solve(problem, dims) {
                        Some(QpStatus::Solved) => {
                            let ec2 = self.e[..len].iter().map(|v| v * v).sum::<f64>();
                            return self.finish(QpStatus::Solved, ec2.sqrt());
                        }
                        Some(status) => return self.finish(status, e2.sqrt()),
                        None => {}
                    }
                } else if let Some(ec2) = self.polish(problem, dims) {
                    return self.finish(QpStatus::Solved, ec2.sqrt());
                }
                interval = interval
                    .saturating_mul(2)
                    .min(s.polish_every.saturating_mul(64));
                next_polish = iter.saturating_add(interval);
            }
        }
        self.finish(QpStatus::MaxIterations, e2.sqrt())
    }

    /// Restores the last finite iterate and reports `NumericalError`.
    fn numerical_error(&mut self, len: usize) -> QpInfo {
        self.y[..len].copy_from_slice(&self.y_ref[..len]);
        self.finish(QpStatus::NumericalError, f64::NAN)
    }

    /// Carries `nu` over by row key (module docs) and records this solve's keys.
    fn warm_start(&mut self, problem: &QpProblem, dims: Dims) {
        let Dims { n, m, k, .. } = dims;
        if !self.warm {
            self.y.fill(0.0);
            self.prev_k = 0;
        }
        // prev_nu holds the previous duals while y's nu block is rewritten.
        let off = n + m;
        let pk = self.prev_k;
        self.prev_nu[..pk].copy_from_slice(&self.y[off..off + pk]);
        for j in 0..k {
            let key = problem.row_keys[j];
            let found = self.prev_keys[..pk].iter().position(|&pkey| pkey == key);
            self.y[off + j] = found.map_or(0.0, |i| self.prev_nu[i]);
        }
        self.y[off + k..].fill(0.0);
        self.prev_keys[..k].copy_from_slice(&problem.row_keys[..k]);
        self.prev_k = k;
    }

    /// Tests the duals of `y`, and their growth since `y_ref`, as Farkas certificates.
    fn certifies_infeasible(&mut self, problem: &QpProblem, dims: Dims) -> bool {
        let tol = self.settings.infeasibility_tol;
        farkas(problem, dims, &self.y, None, &mut self.cert, tol)
            || farkas(
                problem,
                dims,
                &self.y,
                Some(&self.y_ref),
                &mut self.cert,
                tol,
            )
    }

    /// Classifies variables and rows from `(y, r = W y + q)`: the active set that the
    /// projection `P_Ω(y - r)` identifies.
    fn classify(&mut self, problem: &QpProblem, dims: Dims, from_candidate: bool) {
        let Dims { n, m, k, .. } = dims;
        let (y, r) = if from_candidate {
            (&self.yc, &self.rc)
        } else {
            (&self.y, &self.r)
        };
        for i in 0..n {
            let (l, u) = (problem.lower[i], problem.upper[i]);
            let z = y[i] - r[i];
            self.bound[i] = if l == u || z <= l {
                Bound::Lower
            } else if z >= u {
                Bound::Upper
            } else {
                Bound::Free
            };
        }
        for j in 0..k {
            self.row_on[j] = y[n + m + j] - r[n + m + j] > 0.0;
        }
    }

    fn same_as_tried(&self, k: usize) -> bool {
        self.tried_valid
            && self.bound == self.tried_bound
            && self.row_on[..k] == self.tried_row_on[..k]
    }

    /// Primal–dual active-set attempt from the current iterate. On success the candidate
    /// becomes the iterate and `Some(|e|²)` is returned.
    fn polish(&mut self, problem: &QpProblem, dims: Dims) -> Option<f64> {
        let k = dims.k;
        let len = dims.len();
        let tol2 = self.settings.tol * self.settings.tol;
        self.classify(problem, dims, false);
        if self.same_as_tried(k) {
            return None;
        }
        for step in 0..self.settings.polish_max_steps {
            if step > 0 {
                self.tried_bound.copy_from_slice(&self.bound);
                self.tried_row_on[..k].copy_from_slice(&self.row_on[..k]);
                self.tried_valid = true;
                self.classify(problem, dims, true);
                if self.same_as_tried(k) {
                    break;
                }
            }
            self.stats.polish_solves = self.stats.polish_solves.saturating_add(1);
            if !self.solve_active_set(problem, dims) {
                break;
            }
            // The candidate's projection onto Ω (no negative duals, no rounding outside
            // the box) is what must pass the test; the candidate's own residual steers
            // the next guess.
            self.yp[..len].copy_from_slice(&self.yc[..len]);
            kkt::project(problem, dims, &mut self.yp);
            let ep2 = kkt::natural_residual(problem, dims, &self.yp, &mut self.rp, &mut self.ep);
            if ep2 <= tol2 {
                self.y[..len].copy_from_slice(&self.yp[..len]);
                self.r[..len].copy_from_slice(&self.rp[..len]);
                self.e[..len].copy_from_slice(&self.ep[..len]);
                return Some(ep2);
            }
            kkt::natural_residual(problem, dims, &self.yc, &mut self.rc, &mut self.ec);
        }
        self.tried_bound.copy_from_slice(&self.bound);
        self.tried_row_on[..k].copy_from_slice(&self.row_on[..k]);
        self.tried_valid = true;
        None
    }

    /// The exact fallback: the dual active-set method, warm-started from the active set
    /// read off the iterate. `Some(Solved)` when its optimum (or the KKT solve on its
    /// active set) passes `|e(y)|₂ ≤ tol`, which then is the iterate; `Some(Infeasible)`
    /// when its Farkas combination passes [`farkas`]; `None` otherwise (the iterate is
    /// left as it was).
    fn dual_solve(&mut self, problem: &QpProblem, dims: Dims) -> Option<QpStatus> {
        let Dims { n, m, k, .. } = dims;
        let len = dims.len();
        let tol = self.settings.tol;
        self.classify(problem, dims, false);
        self.dual.clear_preferences();
        for i in 0..n {
            match self.bound[i] {
                Bound::Lower => self.dual.prefer(m + k + i),
                Bound::Upper => self.dual.prefer(m + k + n + i),
                Bound::Free => {}
            }
        }
        for j in 0..k {
            if self.row_on[j] {
                self.dual.prefer(m + j);
            }
        }
        // Each step adds or drops one of m + k + 2n constraints; the method is finite,
        // and a cap this generous only guards against rounding-induced cycling.
        let cap = 8 * (m + k + 2 * n) as u32 + 16;
        let outcome = self.dual.solve(problem, dims, 1e-3 * tol, cap);
        self.stats.dual_steps = self.stats.dual_steps.saturating_add(self.dual.steps);
        match outcome {
            DualOutcome::Optimal => {
                // y = [x; mu; nu] from its multipliers (mu = u on J x = d, nu = u on
                // A x ≤ b, with the signs of SPEC §2), then the same test as any iterate.
                self.yc[..len].fill(0.0);
                self.yc[..n].copy_from_slice(self.dual.x());
                self.bound.fill(Bound::Free);
                self.row_on[..k].fill(false);
                let (act, u) = self.dual.active_set();
                for (&c, &uc) in act.iter().zip(u) {
                    if c < m + k {
                        self.yc[n + c] = uc;
                    }
                    if c >= m && c < m + k {
                        self.row_on[c - m] = true;
                    } else if c >= m + k && c < m + k + n {
                        self.bound[c - m - k] = Bound::Lower;
                    } else if c >= m + k + n {
                        self.bound[c - m - k - n] = Bound::Upper;
                    }
                }
                if self.accept_candidate(problem, dims) {
                    return Some(QpStatus::Solved);
                }
                // Rounding in the updates can leave the residual just above tol; the KKT
                // solve with refinement on the same active set removes it.
                self.stats.polish_solves = self.stats.polish_solves.saturating_add(1);
                if self.solve_active_set(problem, dims) && self.accept_candidate(problem, dims) {
                    return Some(QpStatus::Solved);
                }
                None
            }
            DualOutcome::Infeasible => {
                let lambda = self.dual.certificate();
                self.yc[..len].fill(0.0);
                self.yc[n..n + m + k].copy_from_slice(&lambda[..m + k]);
                let proved = farkas(
                    problem,
                    dims,
                    &self.yc,
                    None,
                    &mut self.cert,
                    self.settings.infeasibility_tol,
                );
                proved.then_some(QpStatus::Infeasible)
            }
            DualOutcome::Failed => None,
        }
    }

    /// Projects the candidate `yc` onto Ω and makes it the iterate if it passes
    /// `|e(y)|₂ ≤ tol`.
    fn accept_candidate(&mut self, problem: &QpProblem, dims: Dims) -> bool {
        let len = dims.len();
        let tol2 = self.settings.tol * self.settings.tol;
        self.yp[..len].copy_from_slice(&self.yc[..len]);
        kkt::project(problem, dims, &mut self.yp);
        let ep2 = kkt::natural_residual(problem, dims, &self.yp, &mut self.rp, &mut self.ep);
        if ep2 <= tol2 {
            self.y[..len].copy_from_slice(&self.yp[..len]);
            self.r[..len].copy_from_slice(&self.rp[..len]);
            self.e[..len].copy_from_slice(&self.ep[..len]);
            return true;
        }
        false
    }

    /// Solves the KKT system of the QP with the classified bounds fixed and the classified
    /// rows as equalities; writes the candidate `y` into `yc`. `false` if the system could
    /// not be factored or the result is not finite.
    ///
    /// Unknowns `[x_F; w; nu_S]` with `w = -mu`, so the system is symmetric:
    ///
    /// ```text
    /// [ Q_FF  J_Fᵀ  A_SFᵀ ] [x_F ]   [ -p_F - Q_FB x_B ]
    /// [ J_F   0     0     ] [ w  ] = [ d - J_B x_B     ]
    /// [ A_SF  0     0     ] [nu_S]   [ b_S - A_SB x_B  ]
    /// ```
    fn solve_active_set(&mut self, problem: &QpProblem, dims: Dims) -> bool {
        let Dims { n, m, k, .. } = dims;
        let mut nf = 0;
        for i in 0..n {
            match self.bound[i] {
                Bound::Free => {
                    self.free_idx[nf] = i;
                    nf += 1;
                    self.yc[i] = 0.0;
                }
                Bound::Lower => self.yc[i] = problem.lower[i],
                Bound::Upper => self.yc[i] = problem.upper[i],
            }
        }
        let mut ns = 0;
        for j in 0..k {
            if self.row_on[j] {
                self.row_idx[ns] = j;
                ns += 1;
            }
        }
        let big_n = nf + m + ns;
        let kmat = &mut self.kmat[..big_n * big_n];
        kmat.fill(0.0);
        let rhs = &mut self.rhs[..big_n];
        // x_B is in yc[..n] with zeros at free positions, so full-row products give the
        // fixed parts of the right-hand side directly.
        let xb = &self.yc[..n];
        for a in 0..nf {
            let fa = self.free_idx[a];
            for b in 0..nf {
                kmat[a * big_n + b] = problem.Q[(fa, self.free_idx[b])];
            }
            let mut s = -problem.p[fa];
            for (c, xc) in xb.iter().enumerate() {
                s -= problem.Q[(fa, c)] * xc;
            }
            rhs[a] = s;
        }
        for i in 0..m {
            let row = nf + i;
            for a in 0..nf {
                let v = problem.J[(i, self.free_idx[a])];
                kmat[row * big_n + a] = v;
                kmat[a * big_n + row] = v;
            }
            let mut s = problem.d[i];
            for (c, xc) in xb.iter().enumerate() {
                s -= problem.J[(i, c)] * xc;
            }
            rhs[row] = s;
        }
        for t in 0..ns {
            let j = self.row_idx[t];
            let row = nf + m + t;
            for a in 0..nf {
                let v = problem.A[(j, self.free_idx[a])];
                kmat[row * big_n + a] = v;
                kmat[a * big_n + row] = v;
            }
            let mut s = problem.b[j];
            for (c, xc) in xb.iter().enumerate() {
                s -= problem.A[(j, c)] * xc;
            }
            rhs[row] = s;
        }
        let scale = kmat.iter().fold(1.0f64, |acc, v| acc.max(v.abs()));
        let delta = KKT_REG * scale;
        let lu = &mut self.lu[..big_n * big_n];
        lu.copy_from_slice(kmat);
        for i in 0..big_n {
            lu[i * big_n + i] += if i < nf { delta } else { -delta };
        }
        let piv = &mut self.piv[..big_n];
        if !lu_factor(lu, big_n, piv) {
            return false;
        }
        let sol = &mut self.sol[..big_n];
        sol.copy_from_slice(rhs);
        lu_solve(lu, big_n, piv, sol);
        let res = &mut self.res[..big_n];
        let rhs_norm = rhs.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        for _ in 0..KKT_REFINE {
            let mut worst = 0.0f64;
            for i in 0..big_n {
                let row = &kmat[i * big_n..(i + 1) * big_n];
                let ri = rhs[i] - row.iter().zip(sol.iter()).map(|(a, b)| a * b).sum::<f64>();
                res[i] = ri;
                worst = worst.max(ri.abs());
            }
            if worst <= 1e-15 * (scale + rhs_norm) {
                break;
            }
            lu_solve(lu, big_n, piv, res);
            let mut step = 0.0f64;
            let mut size = 1.0f64;
            for (s, d) in sol.iter_mut().zip(res.iter()) {
                *s += d;
                step = step.max(d.abs());
                size = size.max(s.abs());
            }
            // Stop once corrections are at rounding level: the residual itself cannot
            // fall below ~N·eps·|K||z|.
            if step <= 1e-14 * size {
                break;
            }
        }
        for (&fa, &v) in self.free_idx[..nf].iter().zip(sol.iter()) {
            self.yc[fa] = v;
        }
        for i in 0..m {
            self.yc[n + i] = -sol[nf + i];
        }
        self.yc[n + m..n + m + k].fill(0.0);
        for t in 0..ns {
            self.yc[n + m + self.row_idx[t]] = sol[nf + m + t];
        }
        sol.iter().all(|v| v.is_finite())
    }
}

/// Farkas test of SPEC §2's duals: with `mu` and `nu⁺ = max(nu, 0)` taken from `y` (or
/// from `y - y_ref`, the growth direction), is
/// `h = min_{lower ≤ x ≤ upper} (Aᵀnu⁺ - Jᵀmu)ᵀx + muᵀd - nu⁺ᵀb` positive? For any
/// feasible `x`, `h ≤ -muᵀ(Jx - d) + nu⁺ᵀ(Ax - b) ≤ 0`, so `h > 0` proves infeasibility.
fn farkas(
    problem: &QpProblem,
    dims: Dims,
    y: &[f64],
    y_ref: Option<&[f64]>,
    c: &mut [f64],
    tol: f64,
) -> bool {
    let Dims { n, m, k, .. } = dims;
    let dual = |i: usize| match y_ref {
        Some(r) => y[i] - r[i],
        None => y[i],
    };
    let mut h = 0.0;
    let mut mag = 0.0;
    c.fill(0.0);
    for i in 0..m {
        let mu = dual(n + i);
        h += mu * problem.d[i];
        mag += (mu * problem.d[i]).abs();
        for (j, cj) in c.iter_mut().enumerate() {
            *cj -= problem.J[(i, j)] * mu;
        }
    }
    for i in 0..k {
        let nu = dual(n + m + i).max(0.0);
        h -= nu * problem.b[i];
        mag += (nu * problem.b[i]).abs();
        for (j, cj) in c.iter_mut().enumerate() {
            *cj += problem.A[(i, j)] * nu;
        }
    }
    for (j, &cj) in c.iter().enumerate() {
        let bound = if cj > 0.0 {
            problem.lower[j]
        } else if cj < 0.0 {
            problem.upper[j]
        } else {
            continue;
        };
        if !bound.is_finite() {
            return false;
        }
        h += cj * bound;
        mag += (cj * bound).abs();
    }
    h.is_finite() && h > tol * mag && mag > 0.0
}
