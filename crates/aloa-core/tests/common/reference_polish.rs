//! Clarabel's answer made exact, independently of the crate's solvers: the equality-
//! constrained QP on the active set that Clarabel's point shows, solved densely (SVD), and
//! repaired by primal–dual active-set steps until its point is a verified KKT point.
//!
//! An interior-point answer stops short where strict complementarity fails (an active
//! constraint with a zero multiplier: `x` converges like the square root of the gap) and
//! where the solution is large (`|x| ~ 10⁴`); there Clarabel's `x` is off by more than
//! 1e-6 relative. The polished point is accepted only if it satisfies every constraint and
//! every multiplier sign, so it is the optimum (the QP is convex), whoever found its
//! active set.
#![allow(dead_code, non_snake_case)]
#![allow(clippy::needless_range_loop)]

use aloa_core::QpProblem;
use nalgebra::{DMatrix, DVector};

/// One constraint of the active set, written `nᵀx = c` (equality) or `nᵀx ≤ c`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Con {
    Eq(usize),
    Row(usize),
    Lower(usize),
    Upper(usize),
}

fn normal(p: &QpProblem, c: Con) -> (Vec<f64>, f64) {
    let n = p.n();
    match c {
        Con::Eq(i) => ((0..n).map(|j| p.J[(i, j)]).collect(), p.d[i]),
        Con::Row(i) => ((0..n).map(|j| p.A[(i, j)]).collect(), p.b[i]),
        Con::Lower(i) => {
            let mut v = vec![0.0; n];
            v[i] = -1.0;
            (v, -p.lower[i])
        }
        Con::Upper(i) => {
            let mut v = vec![0.0; n];
            v[i] = 1.0;
            (v, p.upper[i])
        }
    }
}

/// `(slack, size)` of constraint `c` at `x`: `c - nᵀx` and the size of its terms.
fn slack(p: &QpProblem, c: Con, x: &[f64]) -> (f64, f64) {
    let (nv, rhs) = normal(p, c);
    let s = rhs - nv.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
    let size = rhs.abs() + nv.iter().zip(x).map(|(a, b)| (a * b).abs()).sum::<f64>();
    (s, size)
}

fn inequalities(p: &QpProblem) -> Vec<Con> {
    let mut out: Vec<Con> = (0..p.n_ineq).map(Con::Row).collect();
    for i in 0..p.n() {
        if p.lower[i].is_finite() {
            out.push(Con::Lower(i));
        }
        if p.upper[i].is_finite() {
            out.push(Con::Upper(i));
        }
    }
    out
}

/// Minimizer of `½xᵀQx + pᵀx` on `{n_cᵀx = c_c : c ∈ active}` and its multipliers
/// (`Q x + p + Σ λ_c n_c = 0`), by an SVD of the KKT matrix (dependent rows allowed).
fn solve_on(p: &QpProblem, active: &[Con]) -> (Vec<f64>, Vec<f64>) {
    let n = p.n();
    let a = active.len();
    let mut K = DMatrix::zeros(n + a, n + a);
    let mut rhs = DVector::zeros(n + a);
    for i in 0..n {
        for j in 0..n {
            K[(i, j)] = p.Q[(i, j)];
        }
        rhs[i] = -p.p[i];
    }
    for (t, &c) in active.iter().enumerate() {
        let (nv, cc) = normal(p, c);
        for j in 0..n {
            K[(n + t, j)] = nv[j];
            K[(j, n + t)] = nv[j];
        }
        rhs[n + t] = cc;
    }
    let scale = K.amax().max(1.0);
    let sol = K
        .svd(true, true)
        .solve(&rhs, 1e-13 * scale)
        .unwrap_or_else(|_| DVector::zeros(n + a));
    (
        sol.rows(0, n).iter().copied().collect(),
        sol.rows(n, a).iter().copied().collect(),
    )
}

/// The optimum, polished from Clarabel's `x_clarabel`; `None` if the active-set steps do
/// not reach a verified KKT point in 40 steps, or reach one far from Clarabel's.
pub fn polish(p: &QpProblem, x_clarabel: &[f64]) -> Option<Vec<f64>> {
    let xs = x_clarabel.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let x = kkt_point(p, x_clarabel)?;
    // It must be where Clarabel was (to its own accuracy), or the active set wandered.
    let gap = x
        .iter()
        .zip(x_clarabel)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    (gap <= 1e-3 * xs).then_some(x)
}

/// A verified KKT point of `p` (its optimum: the QP is convex), found by primal–dual
/// active-set steps from the constraints that are tight at `seed`; `None` if 40 steps do
/// not reach one.
pub fn kkt_point(p: &QpProblem, seed: &[f64]) -> Option<Vec<f64>> {
    let ineq = inequalities(p);
    let mut active: Vec<Con> = (0..p.m_eq()).map(Con::Eq).collect();
    for &c in &ineq {
        let (s, size) = slack(p, c, seed);
        if s <= 1e-6 * (1.0 + size) {
            active.push(c);
        }
    }
    for _ in 0..40 {
        let (x, lambda) = solve_on(p, &active);
        if x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let lmax = lambda.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        // The most negative multiplier of an active inequality, then the most violated
        // inactive constraint: drop the one, add the other.
        let drop = active
            .iter()
            .zip(&lambda)
            .filter(|(c, _)| !matches!(c, Con::Eq(_)))
            .map(|(c, l)| (*c, *l))
            .filter(|(_, l)| *l < -1e-10 * lmax)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((c, _)) = drop {
            active.retain(|&a| a != c);
            continue;
        }
        let add = ineq
            .iter()
            .filter(|c| !active.contains(c))
            .map(|&c| {
                let (s, size) = slack(p, c, &x);
                // Relative to the row's own terms: a row scaled by 1e-6 is held to the
                // same accuracy as any other.
                (c, s / size.max(1e-300))
            })
            .filter(|(_, s)| *s < -1e-11)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((c, _)) = add {
            active.push(c);
            continue;
        }
        // A KKT point: feasible and signs right (above); stationarity and the equalities
        // hold if the KKT system was consistent, which the SVD solve does not promise.
        let n = p.n();
        let mut worst = 0.0f64;
        for i in 0..n {
            let mut g = p.p[i];
            let mut size = p.p[i].abs();
            for j in 0..n {
                g += p.Q[(i, j)] * x[j];
                size += (p.Q[(i, j)] * x[j]).abs();
            }
            for (&c, &l) in active.iter().zip(&lambda) {
                let t = normal(p, c).0[i] * l;
                g += t;
                size += t.abs();
            }
            worst = worst.max(g.abs() / (1.0 + size));
        }
        for i in 0..p.m_eq() {
            let (s, size) = slack(p, Con::Eq(i), &x);
            worst = worst.max(s.abs() / (1.0 + size));
        }
        // The active inequalities hold as equalities (the SVD solve truncates what it
        // cannot resolve), relative to their own terms.
        for &c in active.iter().filter(|c| !matches!(c, Con::Eq(_))) {
            let (s, size) = slack(p, c, &x);
            worst = worst.max(-s / size.max(1e-300));
        }
        if worst > 1e-11 {
            return None;
        }
        return Some(x);
    }
    None
}
