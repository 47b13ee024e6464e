//! [`DualActiveSet`]: the Goldfarb–Idnani dual active-set method (the algorithm of
//! quadprog) on a [`QpProblem`] with positive definite `Q`, allocation-free. It is the
//! exact, finite fallback of the eq.-19 solver (see [`pc`](super::pc)); its answers are
//! verified there, never trusted as they come out.
//!
//! Every constraint is written as `nᵀx ≥ c`:
//!
//! | index | constraint | `n`, `c` |
//! |---|---|---|
//! | `0..m` | `J_i x = d_i` (always active) | `J_i`, `d_i` |
//! | `m..m+k` | `A_j x ≤ b_j` | `-A_j`, `-b_j` |
//! | `m+k..m+k+n` | `x_i ≥ lower_i` (if finite) | `e_i`, `lower_i` |
//! | `m+k+n..m+k+2n` | `x_i ≤ upper_i` (if finite) | `-e_i`, `-upper_i` |
//!
//! The method starts at the unconstrained minimum `-Q⁻¹p`, adds the equalities, then
//! repeatedly picks a violated constraint and adds it, dropping active constraints whose
//! multiplier would turn negative. The dual objective rises strictly with every addition,
//! so no active set repeats and the method ends in finitely many steps: at the optimum, or
//! at a violated constraint whose normal is a non-positive combination of the active ones,
//! which is a Farkas certificate of infeasibility. `Q = L Lᵀ` is factored once per solve;
//! `J = L⁻ᵀ Q_r` and the triangular `R` of `L⁻¹ N_active = Q_r R` are updated by Givens
//! rotations (Goldfarb & Idnani 1983; Powell's implementation in quadprog).
//!
//! Warm start: the caller marks constraints it expects to be active (the active set of the
//! previous solve, read off the eq.-19 iterate); among violated constraints these are
//! added first, so an unchanged active set is recovered in as many additions as it has
//! members.

use super::kkt::Dims;
use super::size::filled;
use super::{QpError, QpProblem};

/// How a [`DualActiveSet::solve`] ended.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum DualOutcome {
    /// No constraint is violated: `x` with the active set and multipliers is the optimum.
    Optimal,
    /// A violated constraint cannot be added: [`DualActiveSet::certificate`] holds the
    /// multipliers of a Farkas combination.
    Infeasible,
    /// `Q` (plus the proximal weight, if any) is not positive definite.
    NotDefinite,
    /// The step cap or the deadline was reached, or rounding broke the factorization:
    /// the method has no verdict.
    Failed,
}

/// What [`DualActiveSet::solve`] minimizes over the constraints.
#[derive(Copy, Clone, Debug)]
pub(crate) enum Objective<'a> {
    /// The QP's own `½xᵀQx + pᵀx`.
    Qp,
    /// `½xᵀQx + pᵀx + ½·reg·|x - center|²`, strictly convex for any positive semidefinite
    /// `Q`: one step of the proximal-point method on the QP.
    Proximal { reg: f64, center: &'a [f64] },
    /// `½|x - point|²` over the rows and the bounds only (the equalities left out): the
    /// projection of `point` onto `{A x ≤ b, lower ≤ x ≤ upper}`.
    Projection { point: &'a [f64] },
}

/// `√(a² + b²)` for a Givens rotation: the plain formula (libm's `hypot` guards against
/// overflow at several times the cost), and `hypot` only where the squares over- or
/// underflow.
#[inline]
fn hypot(a: f64, b: f64) -> f64 {
    let h = (a * a + b * b).sqrt();
    if h.is_finite() && (h > 1e-150 || (a == 0.0 && b == 0.0)) {
        h
    } else {
        a.hypot(b)
    }
}

/// The work a [`DualActiveSet::solve`] may do (additions and drops, a deadline) and what
/// it may leave undone: a constraint violated by at most `negligible` that cannot be
/// added (it depends on the active ones, none of which may be dropped: at a vertex, a
/// violation at rounding level) is left out rather than reported as infeasibility. The
/// caller verifies the answer against its own stopping test, so this never passes off a
/// wrong point.
#[derive(Copy, Clone, Debug)]
pub(crate) struct DualBudget {
    pub max_steps: u32,
    pub deadline: Option<std::time::Instant>,
    pub negligible: f64,
}

impl DualBudget {
    fn expired(&self) -> bool {
        self.deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
    }
}

/// Workspace of the dual active-set method, sized once for `n` unknowns, `m` equalities
/// and up to `cap` inequality rows.
#[derive(Clone, Debug)]
pub(crate) struct DualActiveSet {
    n: usize,
    /// Cholesky factor of `Q`, row-major lower triangle.
    chol: Vec<f64>,
    /// `J` (n×n), column-major: column `j` is `jm[j*n..(j+1)*n]`.
    jm: Vec<f64>,
    /// `R` (n×n upper triangular), column-major.
    rm: Vec<f64>,
    x: Vec<f64>,
    z: Vec<f64>,
    dv: Vec<f64>,
    r: Vec<f64>,
    np: Vec<f64>,
    /// Multipliers of the active constraints (slot `iq` is the one being added).
    u: Vec<f64>,
    /// Active constraint indices (equalities first, never dropped).
    act: Vec<usize>,
    iq: usize,
    /// Active equalities (the first `iq_eq` of `act`).
    iq_eq: usize,
    active: Vec<bool>,
    /// Constraints to add first when violated (warm start).
    prefer: Vec<bool>,
    /// Farkas multipliers over all constraints (valid after `Infeasible`).
    cert: Vec<f64>,
    /// Equalities skipped as implied by the others (rank-deficient `J`).
    redundant: Vec<bool>,
    /// Constraints left out as negligibly violated (see [`DualBudget`]).
    skipped: Vec<bool>,
    /// Additions (the equalities' included) and drops of the last solve.
    pub steps: u32,
}

impl DualActiveSet {
    /// The buffers for these sizes, the three `n²` ones allocated fallibly (the caller has
    /// checked the sizes against [`MAX_WORKSPACE_BYTES`](super::MAX_WORKSPACE_BYTES)).
    pub fn new(n: usize, m: usize, cap: usize) -> Result<Self, QpError> {
        let nc = m + cap + 2 * n;
        Ok(Self {
            n,
            chol: filled(n * n, 0.0)?,
            jm: filled(n * n, 0.0)?,
            rm: filled(n * n, 0.0)?,
            x: vec![0.0; n],
            z: vec![0.0; n],
            dv: vec![0.0; n],
            r: vec![0.0; n + 1],
            np: vec![0.0; n],
            u: vec![0.0; n + 1],
            act: vec![0; n + 1],
            iq: 0,
            iq_eq: 0,
            active: vec![false; nc],
            prefer: vec![false; nc],
            cert: vec![0.0; nc],
            redundant: vec![false; m],
            skipped: vec![false; nc],
            steps: 0,
        })
    }

    /// `x` of the last solve.
    pub fn x(&self) -> &[f64] {
        &self.x[..self.n]
    }

    /// The active constraints of the last solve and their multipliers (`u ≥ 0` for
    /// inequalities).
    pub fn active_set(&self) -> (&[usize], &[f64]) {
        (&self.act[..self.iq], &self.u[..self.iq])
    }

    /// Farkas multipliers `λ` (one per constraint index, `λ ≥ 0` off the equalities) with
    /// `Σ λ_c n_c = 0` and `Σ λ_c c_c > 0`, valid after [`DualOutcome::Infeasible`].
    pub fn certificate(&self) -> &[f64] {
        &self.cert
    }

    /// Clears the warm-start marks.
    pub fn clear_preferences(&mut self) {
        self.prefer.fill(false);
    }

    /// Marks constraint `c` as expected active.
    pub fn prefer(&mut self, c: usize) {
        if let Some(p) = self.prefer.get_mut(c) {
            *p = true;
        }
    }

    /// Fills `self.np` with the normal of constraint `c` and returns its right-hand side
    /// (`None` for an absent, infinite bound).
    fn normal(&mut self, problem: &QpProblem, dims: Dims, c: usize) -> Option<f64> {
        let Dims { n, m, k, cap, .. } = dims;
        if c < m {
            let jm = problem.J.as_slice();
            for (j, v) in self.np.iter_mut().enumerate() {
                *v = jm[j * m + c];
            }
            Some(problem.d[c])
        } else if c < m + k {
            let row = c - m;
            let a = problem.A.as_slice();
            for (j, v) in self.np.iter_mut().enumerate() {
                *v = -a[j * cap + row];
            }
            Some(-problem.b[row])
        } else if c < m + k + n {
            let i = c - m - k;
            let l = problem.lower[i];
            if !l.is_finite() {
                return None;
            }
            self.np.fill(0.0);
            self.np[i] = 1.0;
            Some(l)
        } else {
            let i = c - m - k - n;
            let u = problem.upper[i];
            if !u.is_finite() {
                return None;
            }
            self.np.fill(0.0);
            self.np[i] = -1.0;
            Some(-u)
        }
    }

    /// Slack `nᵀx - c` of constraint `c` at `self.x` and the scale of its terms (`None`
    /// for an absent bound).
    fn slack(&self, problem: &QpProblem, dims: Dims, c: usize) -> Option<(f64, f64)> {
        let Dims { n, m, k, cap, .. } = dims;
        let x = &self.x[..n];
        if c < m {
            let jm = problem.J.as_slice();
            let d = problem.d.as_slice()[c];
            let (mut s, mut mag) = (-d, d.abs());
            for (j, xj) in x.iter().enumerate() {
                let t = jm[j * m + c] * xj;
                s += t;
                mag += t.abs();
            }
            Some((s, mag))
        } else if c < m + k {
            let row = c - m;
            let a = problem.A.as_slice();
            let b = problem.b.as_slice()[row];
            let (mut s, mut mag) = (b, b.abs());
            for (j, xj) in x.iter().enumerate() {
                let t = a[j * cap + row] * xj;
                s -= t;
                mag += t.abs();
            }
            Some((s, mag))
        } else if c < m + k + n {
            let i = c - m - k;
            let l = problem.lower.as_slice()[i];
            l.is_finite().then(|| (x[i] - l, x[i].abs() + l.abs()))
        } else {
            let i = c - m - k - n;
            let u = problem.upper.as_slice()[i];
            u.is_finite().then(|| (u - x[i], x[i].abs() + u.abs()))
        }
    }

    /// Factors `H = Q + reg·I`, sets `J = L⁻ᵀ` and `x = -H⁻¹(p - reg·center)`, the
    /// unconstrained minimum of the (proximal) objective. `false` if `H` is not positive
    /// definite (to rounding).
    fn start(&mut self, problem: &QpProblem, diagonal_q: bool, objective: Objective) -> bool {
        let n = self.n;
        if let Objective::Projection { point } = objective {
            // ½|x - point|²: H = I, the unconstrained minimum is the point itself.
            self.jm.fill(0.0);
            for i in 0..n {
                self.chol[i * n + i] = 1.0;
                self.jm[i * n + i] = 1.0;
            }
            self.x[..n].copy_from_slice(&point[..n]);
            self.rm.fill(0.0);
            self.iq = 0;
            return point[..n].iter().all(|v| v.is_finite());
        }
        let prox = match objective {
            Objective::Proximal { reg, center } => Some((reg, center)),
            _ => None,
        };
        let q = problem.Q.as_slice();
        let l = &mut self.chol;
        let reg = prox.map_or(0.0, |(r, _)| r);
        let qmax = q.iter().fold(0.0f64, |a, v| a.max(v.abs())) + reg;
        if diagonal_q {
            // L = diag(√(q_ii + reg)) and J = L⁻ᵀ = diag(1/√(q_ii + reg)): no factorization.
            self.jm.fill(0.0);
            for i in 0..n {
                let s = q[i * n + i] + reg;
                if s.is_nan() || s <= 1e-12 * qmax || !s.is_finite() {
                    return false;
                }
                let li = s.sqrt();
                l[i * n + i] = li;
                self.jm[i * n + i] = 1.0 / li;
                let pi = problem.p.as_slice()[i] - prox.map_or(0.0, |(r, c)| r * c[i]);
                self.x[i] = -pi / s;
            }
            self.rm.fill(0.0);
            self.iq = 0;
            return true;
        }
        for i in 0..n {
            for j in 0..=i {
                // Q is symmetric; read it column-major as stored.
                let mut s = q[j * n + i];
                if i == j {
                    s += reg;
                }
                for t in 0..j {
                    s -= l[i * n + t] * l[j * n + t];
                }
                if i == j {
                    if s.is_nan() || s <= 1e-12 * qmax || !s.is_finite() {
                        return false;
                    }
                    l[i * n + i] = s.sqrt();
                } else {
                    l[i * n + j] = s / l[j * n + j];
                }
            }
        }
        // J = L⁻ᵀ: solve Lᵀ J = I column by column (J is upper triangular).
        self.jm.fill(0.0);
        for c in 0..n {
            let col = &mut self.jm[c * n..(c + 1) * n];
            for i in (0..=c).rev() {
                let mut s = if i == c { 1.0 } else { 0.0 };
                for t in i + 1..=c {
                    s -= l[t * n + i] * col[t];
                }
                col[i] = s / l[i * n + i];
            }
        }
        // The linear term: p, or p - reg·center for the proximal objective.
        for (i, np) in self.np.iter_mut().enumerate() {
            *np = problem.p[i] - prox.map_or(0.0, |(r, c)| r * c[i]);
        }
        // x = -H⁻¹p' = -J Jᵀ p'.
        for j in 0..n {
            let col = &self.jm[j * n..(j + 1) * n];
            self.dv[j] = col.iter().zip(&self.np).map(|(a, b)| a * b).sum();
        }
        self.x.fill(0.0);
        for j in 0..n {
            let dj = self.dv[j];
            for (xi, jij) in self.x.iter_mut().zip(&self.jm[j * n..(j + 1) * n]) {
                *xi -= jij * dj;
            }
        }
        self.rm.fill(0.0);
        self.iq = 0;
        true
    }

    /// `d = Jᵀ np`, `z = J₂ d₂`, `r = R⁻¹ d₁` for the current active set.
    fn directions(&mut self) {
        let n = self.n;
        let iq = self.iq;
        for j in 0..n {
            let col = &self.jm[j * n..(j + 1) * n];
            self.dv[j] = col.iter().zip(&self.np).map(|(a, b)| a * b).sum();
        }
        self.z.fill(0.0);
        for j in iq..n {
            let dj = self.dv[j];
            for (zi, jij) in self.z.iter_mut().zip(&self.jm[j * n..(j + 1) * n]) {
                *zi += jij * dj;
            }
        }
        for i in (0..iq).rev() {
            let mut s = self.dv[i];
            for j in i + 1..iq {
                s -= self.rm[j * n + i] * self.r[j];
            }
            self.r[i] = s / self.rm[i * n + i];
        }
    }

    /// Adds the constraint whose `d = Jᵀ np` is in `dv` to the factorization. `false` if
    /// it is linearly dependent on the active ones (to rounding).
    fn add_constraint(&mut self, rnorm: &mut f64) -> bool {
        let n = self.n;
        let iq = self.iq;
        for j in (iq + 1..n).rev() {
            let (mut cc, mut ss) = (self.dv[j - 1], self.dv[j]);
            let h = hypot(cc, ss);
            if h == 0.0 {
                continue;
            }
            self.dv[j] = 0.0;
            ss /= h;
            cc /= h;
            if cc < 0.0 {
                cc = -cc;
                ss = -ss;
                self.dv[j - 1] = -h;
            } else {
                self.dv[j - 1] = h;
            }
            let xny = ss / (1.0 + cc);
            let (left, right) = self.jm.split_at_mut(j * n);
            let a = &mut left[(j - 1) * n..];
            let b = &mut right[..n];
            for (ak, bk) in a.iter_mut().zip(b.iter_mut()) {
                let (t1, t2) = (*ak, *bk);
                *ak = t1 * cc + t2 * ss;
                *bk = xny * (t1 + *ak) - t2;
            }
        }
        self.iq = iq + 1;
        self.rm[iq * n..iq * n + iq + 1].copy_from_slice(&self.dv[..iq + 1]);
        let diag = self.dv[iq].abs();
        if diag.is_nan() || diag <= f64::EPSILON * *rnorm {
            return false;
        }
        *rnorm = rnorm.max(diag);
        true
    }

    /// Drops active constraint `l` (an inequality) and restores `R` to triangular form.
    fn delete_constraint(&mut self, l: usize) {
        let n = self.n;
        let iq = self.iq;
        let Some(qq) = self.act[..iq].iter().position(|&a| a == l) else {
            return;
        };
        self.active[l] = false;
        for i in qq..iq - 1 {
            self.act[i] = self.act[i + 1];
            self.u[i] = self.u[i + 1];
            self.rm.copy_within((i + 1) * n..(i + 2) * n, i * n);
        }
        self.act[iq - 1] = self.act[iq];
        self.u[iq - 1] = self.u[iq];
        self.u[iq] = 0.0;
        self.rm[(iq - 1) * n..iq * n].fill(0.0);
        self.iq = iq - 1;
        let iq = self.iq;
        for j in qq..iq {
            let (mut cc, mut ss) = (self.rm[j * n + j], self.rm[j * n + j + 1]);
            let h = hypot(cc, ss);
            if h == 0.0 {
                continue;
            }
            cc /= h;
            ss /= h;
            self.rm[j * n + j + 1] = 0.0;
            if cc < 0.0 {
                self.rm[j * n + j] = -h;
                cc = -cc;
                ss = -ss;
            } else {
                self.rm[j * n + j] = h;
            }
            let xny = ss / (1.0 + cc);
            for k in j + 1..iq {
                let (t1, t2) = (self.rm[k * n + j], self.rm[k * n + j + 1]);
                let a = t1 * cc + t2 * ss;
                self.rm[k * n + j] = a;
                self.rm[k * n + j + 1] = xny * (t1 + a) - t2;
            }
            let (left, right) = self.jm.split_at_mut((j + 1) * n);
            let a = &mut left[j * n..];
            let b = &mut right[..n];
            for (ak, bk) in a.iter_mut().zip(b.iter_mut()) {
                let (t1, t2) = (*ak, *bk);
                *ak = t1 * cc + t2 * ss;
                *bk = xny * (*ak + t1) - t2;
            }
        }
    }

    /// Runs the method on `problem` (module docs). A constraint counts as violated when its
    /// slack is below `-viol_tol`, or below the rounding level of its terms if that is
    /// larger; at most `budget.max_steps` additions and drops, and no step after
    /// `budget.deadline`.
    ///
    /// The objective is the QP's, or one of the variants of [`Objective`].
    pub fn solve(
        &mut self,
        problem: &QpProblem,
        dims: Dims,
        viol_tol: f64,
        budget: DualBudget,
        objective: Objective,
    ) -> DualOutcome {
        let Dims { n, m, k, .. } = dims;
        self.steps = 0;
        let nc = m + k + 2 * n;
        self.active[..nc].fill(false);
        self.redundant[..m].fill(false);
        self.skipped[..nc].fill(false);
        if n != self.n {
            return DualOutcome::Failed;
        }
        if !self.start(problem, dims.diagonal_q, objective) {
            return DualOutcome::NotDefinite;
        }
        if matches!(objective, Objective::Projection { .. }) {
            // The equalities take no part in a projection onto the rows and the box.
            self.redundant[..m].fill(true);
        }
        let mut rnorm = 1.0f64;
        // Equalities: full steps onto each, multipliers free. An equality that depends
        // on those already added (a rank-deficient J) is implied by them if consistent,
        // and proves infeasibility if not.
        for c in 0..m {
            if self.redundant[c] {
                continue;
            }
            if self.steps >= budget.max_steps {
                return DualOutcome::Failed;
            }
            let Some(rhs) = self.normal(problem, dims, c) else {
                return DualOutcome::Failed;
            };
            self.directions();
            let zn: f64 = self.z.iter().zip(&self.np).map(|(a, b)| a * b).sum();
            let dd: f64 = self.dv.iter().map(|v| v * v).sum();
            let s: f64 = self.np.iter().zip(&self.x).map(|(a, b)| a * b).sum::<f64>() - rhs;
            if zn.is_nan() || !s.is_finite() {
                return DualOutcome::Failed;
            }
            if zn <= 1e-14 * dd {
                let Some((_, mag)) = self.slack(problem, dims, c) else {
                    return DualOutcome::Failed;
                };
                if s.abs() <= budget.negligible.max(1e3 * f64::EPSILON * mag) {
                    self.redundant[c] = true;
                    continue;
                }
                // n_c = N_active r: λ_c = ∓1, λ_active = ±r, signed so Σ λ c > 0.
                let sign = if s < 0.0 { 1.0 } else { -1.0 };
                self.cert[..nc].fill(0.0);
                for j in 0..self.iq {
                    self.cert[self.act[j]] = -sign * self.r[j];
                }
                self.cert[c] = sign;
                return DualOutcome::Infeasible;
            }
            let t = -s / zn;
            for (xi, zi) in self.x.iter_mut().zip(&self.z) {
                *xi += t * zi;
            }
            let iq = self.iq;
            for i in 0..iq {
                self.u[i] -= t * self.r[i];
            }
            self.u[iq] = t;
            self.act[iq] = c;
            self.steps += 1;
            if !self.add_constraint(&mut rnorm) {
                return DualOutcome::Failed;
            }
            self.active[c] = true;
        }
        self.iq_eq = self.iq;
        let floor = 16.0 * f64::EPSILON;
        loop {
            // Pick a violated constraint: preferred ones first, most violated within.
            let mut pick: Option<(usize, f64, bool)> = None;
            for c in m..nc {
                if self.active[c] || self.skipped[c] {
                    continue;
                }
                let Some((s, mag)) = self.slack(problem, dims, c) else {
                    continue;
                };
                if !s.is_finite() {
                    return DualOutcome::Failed;
                }
                if s >= -(viol_tol.max(floor * mag)) {
                    continue;
                }
                let pref = self.prefer[c];
                let better = match pick {
                    None => true,
                    Some((_, sb, pb)) => (pref && !pb) || (pref == pb && s < sb),
                };
                if better {
                    pick = Some((c, s, pref));
                }
            }
            let Some((p, mut sp, _)) = pick else {
                return DualOutcome::Optimal;
            };
            if self.normal(problem, dims, p).is_none() {
                return DualOutcome::Failed;
            }
            let iq0 = self.iq;
            self.u[iq0] = 0.0;
            self.act[iq0] = p;
            loop {
                if self.steps >= budget.max_steps
                    || (self.steps.is_multiple_of(4) && budget.expired())
                {
                    return DualOutcome::Failed;
                }
                self.steps += 1;
                self.directions();
                let iq = self.iq;
                // Partial step: the first active inequality whose multiplier hits zero.
                let mut t1 = f64::INFINITY;
                let mut drop = None;
                // An r_j at rounding level of the largest is no dependence: at a degenerate
                // vertex (nearly opposite rows) it gave a partial step of 1e23.
                let r_floor =
                    1e3 * f64::EPSILON * self.r[..iq].iter().fold(0.0f64, |a, v| a.max(v.abs()));
                // The active equalities come first, and there are fewer than m of them when
                // some are implied (a rank-deficient J) or left out (a projection).
                for j in self.iq_eq..iq {
                    if self.r[j] > r_floor {
                        let t = self.u[j] / self.r[j];
                        if t < t1 {
                            t1 = t;
                            drop = Some(self.act[j]);
                        }
                    }
                }
                // Full step: onto constraint p.
                let zn: f64 = self.z.iter().zip(&self.np).map(|(a, b)| a * b).sum();
                let dd: f64 = self.dv.iter().map(|v| v * v).sum();
                let t2 = if zn > 1e-20 * dd {
                    -sp / zn
                } else {
                    f64::INFINITY
                };
                let t = t1.min(t2);
                if t == f64::INFINITY && -sp <= budget.negligible {
                    // n_p = N_active r: the multiplier p gathered in partial steps folds
                    // back onto the active constraints, which keeps the gradient's
                    // representation; then p is left out.
                    let up = self.u[iq];
                    for j in 0..iq {
                        self.u[j] += up * self.r[j];
                    }
                    self.u[iq] = 0.0;
                    self.skipped[p] = true;
                    break;
                }
                if t == f64::INFINITY {
                    // n_p = N_active r with r ≤ 0 on the inequalities: a Farkas combination.
                    self.cert[..nc].fill(0.0);
                    for j in 0..iq {
                        self.cert[self.act[j]] = -self.r[j];
                    }
                    self.cert[p] = 1.0;
                    return DualOutcome::Infeasible;
                }
                if !t.is_finite() {
                    return DualOutcome::Failed;
                }
                for j in 0..iq {
                    self.u[j] -= t * self.r[j];
                }
                self.u[iq] += t;
                if t2.is_finite() {
                    for (xi, zi) in self.x.iter_mut().zip(&self.z) {
                        *xi += t * zi;
                    }
                }
                if t == t2 {
                    if !self.add_constraint(&mut rnorm) {
                        return DualOutcome::Failed;
                    }
                    self.active[p] = true;
                    break;
                }
                if let Some(l) = drop {
                    self.delete_constraint(l);
                }
                match self.slack(problem, dims, p) {
                    Some((s, _)) if s.is_finite() => sp = s,
                    _ => return DualOutcome::Failed,
                }
            }
        }
    }
}
