//! QP stage: the warm-started eq.-19 solver against Clarabel on the QPs recorded along the
//! paper's fig3 and fig7 ALOA runs at dt = 1 ms (10 001 QPs each, from
//! `Controller::last_qp`), and on a seeded synthetic sequence that mimics a control run
//! (n = 8, 3 equalities, 0–6 keyed rows switching on and off; see `tests/common`).
//!
//! Group `hard`: the hard-QP collection (`assets/hard_qps/`, 1 109 QPs of real arms in
//! hostile states, their relaxed forms, synthetic families), solved cold (a solver reset
//! before each QP), warm along the recorded runs, and by Clarabel.
//!
//! Besides criterion's per-solve timings (one solve per criterion iteration, walking the
//! periodic sequence, so every solve is warm-started from the previous QP), it prints the
//! distribution over one pass of the sequence: per-solve time (median, p99, max) of both
//! solvers, their ratio, the eq.-19 solver's work (projection steps, active-set solves),
//! and the same for the paper's iteration alone (`polish = false`).

#[path = "../tests/common/mod.rs"]
mod common;

use common::qp_collection::{load_collection, HardQp};
use std::collections::HashMap;

use std::hint::black_box;
use std::time::Instant;

use aloa_core::{
    scenario, ClarabelOracle, Controller, Path, PcSettings, PcSolver, QpProblem, QpStatus, Robot,
};
use criterion::{criterion_group, criterion_main, Criterion};

const STEPS: usize = 2000;
const SEED: u64 = 0xB5E9_0001;

fn percentile<T: Copy + PartialOrd>(sorted: &[T], f: f64) -> T {
    sorted[((sorted.len() - 1) as f64 * f).round() as usize]
}

fn describe<T: Copy + PartialOrd + std::fmt::Debug>(name: &str, mut v: Vec<T>) -> T {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let med = percentile(&v, 0.5);
    println!(
        "  {name}: median {med:?} p99 {:?} max {:?}",
        percentile(&v, 0.99),
        v[v.len() - 1]
    );
    med
}

/// The QPs of a scenario's run at dt = 1 ms, in step order.
fn recorded_sequence(name: &str) -> Vec<QpProblem> {
    let robot = Robot::pa10();
    let sc = scenario(name).unwrap();
    let path = sc.path.curve();
    let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), sc.settings()).unwrap();
    let (mut q, mut dq) = (robot.home().as_slice().to_vec(), vec![0.0; robot.dof()]);
    let start = ctrl.kinematics_at(&q).tip_position();
    let dt = 1e-3;
    let mut seq = Vec::with_capacity(10_001);
    for k in 0..=10_000 {
        let p = path.evaluate(k as f64 * dt, &start);
        ctrl.step(&q, &dq, &p.r, &p.dr, &p.ddr).unwrap();
        seq.push(ctrl.last_qp().clone());
        aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
    }
    seq
}

/// One timed pass over the sequence with each solver, after a warm-up pass.
fn report(seq: &[QpProblem]) {
    let mut pc = PcSolver::for_problem(&seq[0], PcSettings::default()).unwrap();
    let mut oracle = ClarabelOracle::for_problem(&seq[0]);
    for qp in seq {
        pc.solve(qp);
    }
    let mut pc_ns = Vec::with_capacity(seq.len());
    let mut cl_ns = Vec::with_capacity(seq.len());
    let mut steps = Vec::with_capacity(seq.len());
    let mut solves = Vec::with_capacity(seq.len());
    let mut total = Vec::with_capacity(seq.len());
    let mut worst_gap: f64 = 0.0;
    let mut rows = Vec::with_capacity(seq.len());
    let mut binding_rows = 0;
    let mut binding_bounds = 0;
    for qp in seq {
        let t0 = Instant::now();
        let info = pc.solve(black_box(qp));
        pc_ns.push(t0.elapsed().as_nanos() as u64);
        assert_eq!(info.status, QpStatus::Solved);
        let stats = pc.last_stats();
        steps.push(stats.projection_steps);
        solves.push(stats.polish_solves);
        total.push(info.iterations);
        rows.push(qp.n_ineq);
        binding_rows += usize::from(pc.nu().iter().any(|&v| v > 0.0));
        binding_bounds +=
            usize::from((0..qp.n()).any(|i| pc.x()[i] == qp.lower[i] || pc.x()[i] == qp.upper[i]));
        let t0 = Instant::now();
        let info_cl = oracle.solve(black_box(qp));
        cl_ns.push(t0.elapsed().as_nanos() as u64);
        assert_eq!(info_cl.status, QpStatus::Solved);
        worst_gap = worst_gap.max(common::max_abs_diff(pc.x(), oracle.x()));
    }
    println!(
        "qp sequence: {} QPs, {} with a binding row, {} with a binding bound, \
         max |x_pc - x_clarabel| = {worst_gap:.1e}",
        seq.len(),
        binding_rows,
        binding_bounds
    );
    let pc_med = describe("PC time (ns)", pc_ns);
    let cl_med = describe("Clarabel time (ns)", cl_ns);
    println!(
        "  median ratio Clarabel / PC: {:.1}",
        cl_med as f64 / pc_med as f64
    );
    describe("PC projection steps", steps);
    describe("PC active-set solves", solves);
    describe("PC iterations (sum)", total);
    describe("active rows", rows);

    // The paper's iteration alone, warm-started the same way, for comparison.
    let mut pure = PcSolver::for_problem(&seq[0], PcSettings::pure()).unwrap();
    for qp in seq {
        pure.solve(qp);
    }
    let mut pure_ns = Vec::with_capacity(seq.len());
    let mut pure_steps = Vec::with_capacity(seq.len());
    let mut unsolved = 0;
    for qp in seq {
        let t0 = Instant::now();
        let info = pure.solve(black_box(qp));
        pure_ns.push(t0.elapsed().as_nanos() as u64);
        unsolved += usize::from(info.status != QpStatus::Solved);
        pure_steps.push(info.iterations);
    }
    println!(
        "pure eq. 19 (polish = false), warm-started, cap {}: {unsolved} not solved",
        PcSettings::pure().max_iter
    );
    describe("time (ns)", pure_ns);
    describe("projection steps", pure_steps);
}

fn bench_qp(c: &mut Criterion) {
    let mut group = c.benchmark_group("qp");
    for name in ["fig3", "fig7"] {
        let seq = recorded_sequence(name);
        println!("== {name}, dt = 1 ms");
        report(&seq);
        let mut pc = PcSolver::for_problem(&seq[0], PcSettings::default()).unwrap();
        let mut i = 0;
        group.bench_function(format!("pc_warm_{name}"), |b| {
            b.iter(|| {
                let info = pc.solve(black_box(&seq[i]));
                i = (i + 1) % seq.len();
                info
            })
        });
        let mut oracle = ClarabelOracle::for_problem(&seq[0]);
        let mut j = 0;
        group.bench_function(format!("clarabel_{name}"), |b| {
            b.iter(|| {
                let info = oracle.solve(black_box(&seq[j]));
                j = (j + 1) % seq.len();
                info
            })
        });
    }

    let seq = common::control_like_sequence(SEED, STEPS);
    println!("== synthetic control-like sequence");
    report(&seq);
    let mut pc = PcSolver::for_problem(&seq[0], PcSettings::default()).unwrap();
    let mut i = 0;
    group.bench_function("pc_warm_synthetic", |b| {
        b.iter(|| {
            let info = pc.solve(black_box(&seq[i]));
            i = (i + 1) % seq.len();
            info
        })
    });
    let mut oracle = ClarabelOracle::for_problem(&seq[0]);
    let mut j = 0;
    group.bench_function("clarabel_synthetic", |b| {
        b.iter(|| {
            let info = oracle.solve(black_box(&seq[j]));
            j = (j + 1) % seq.len();
            info
        })
    });
    group.finish();
}

/// One solver per recorded run of the collection (a member outside a run gets its own),
/// in collection order: the key of each member's solver.
fn run_keys(all: &[HardQp]) -> Vec<usize> {
    let mut ids: HashMap<String, usize> = HashMap::new();
    all.iter()
        .map(|h| {
            let key = h.sequence.as_ref().map_or(h.name.clone(), |s| s.0.clone());
            let next = ids.len();
            *ids.entry(key).or_insert(next)
        })
        .collect()
}

fn bench_hard(c: &mut Criterion) {
    let all = load_collection();
    let keys = run_keys(&all);
    let mut solvers: Vec<PcSolver> = Vec::new();
    for (h, &k) in all.iter().zip(&keys) {
        if k == solvers.len() {
            solvers.push(PcSolver::for_problem(&h.problem, PcSettings::default()).unwrap());
        }
    }
    // One timed pass, per-solve distribution.
    let (mut cold, mut warm, mut clarabel) = (Vec::new(), Vec::new(), Vec::new());
    for (h, &k) in all.iter().zip(&keys) {
        let t0 = Instant::now();
        black_box(solvers[k].solve(black_box(&h.problem)));
        warm.push(t0.elapsed().as_nanos() as u64);
    }
    for (h, &k) in all.iter().zip(&keys) {
        solvers[k].reset();
        let t0 = Instant::now();
        black_box(solvers[k].solve(black_box(&h.problem)));
        cold.push(t0.elapsed().as_nanos() as u64);
        let mut oracle = ClarabelOracle::for_problem(&h.problem);
        let t0 = Instant::now();
        black_box(oracle.solve(black_box(&h.problem)));
        clarabel.push(t0.elapsed().as_nanos() as u64);
    }
    println!("== hard collection: {} QPs", all.len());
    for (name, mut v) in [("PC warm", warm), ("PC cold", cold), ("Clarabel", clarabel)] {
        v.sort_unstable();
        println!(
            "  {name} time (ns): median {} p99 {} p99.9 {} max {}",
            percentile(&v, 0.5),
            percentile(&v, 0.99),
            percentile(&v, 0.999),
            v[v.len() - 1]
        );
    }
    let mut group = c.benchmark_group("hard");
    let mut i = 0;
    group.bench_function("pc_warm_hard", |b| {
        b.iter(|| {
            let info = solvers[keys[i]].solve(black_box(&all[i].problem));
            i = (i + 1) % all.len();
            info
        })
    });
    let mut j = 0;
    group.bench_function("pc_cold_hard", |b| {
        b.iter(|| {
            solvers[keys[j]].reset();
            let info = solvers[keys[j]].solve(black_box(&all[j].problem));
            j = (j + 1) % all.len();
            info
        })
    });
    let mut l = 0;
    group.bench_function("clarabel_hard", |b| {
        b.iter(|| {
            let mut oracle = ClarabelOracle::for_problem(&all[l].problem);
            let info = oracle.solve(black_box(&all[l].problem));
            l = (l + 1) % all.len();
            info
        })
    });
    group.finish();
}

criterion_group!(benches, bench_qp, bench_hard);
criterion_main!(benches);
