//! Native peers, one process, one run: aloa's eq.-19 solver against DAQP (C), OSQP (C,
//! through the `osqp` crate) and Clarabel.rs on the same QP sequences:
//!
//! - fig3 and fig7: the 10 001 QPs of the paper's ALOA runs at dt = 1 ms
//!   (`Controller::last_qp`), in step order;
//! - the hard collection (`assets/hard_qps/`), the recorded runs in step order;
//! - QPs of `cbf` steps (the first level's: tracking exact, barrier rows, viable bounds):
//!   fig3 and fig7 under `cbf` at dt = 1 ms, and a hostile PA10 run (the elbow started
//!   0.2 rad past its limit, two joints faster than allowed) along fig5's path, 4 001 steps.
//!
//! Each pass runs every solver over the whole sequence in turn (its own state stays in
//! cache, as in a control loop; the turns alternate pass by pass, so that load on the
//! machine falls on all of them alike); a QP's time is the fastest of `PASSES` passes (the
//! one least disturbed by the rest of the machine), and the tables give the median, p99,
//! p99.9 and max over QPs of those times. Every solver's workspace is allocated outside
//! the timed solves where its API allows (aloa's solvers, OSQP's objects); DAQP's
//! `daqp_quadprog` allocates inside, as it is made to. Inputs are converted to each solver's own format
//! before timing. Answers are compared with aloa's (`|Δx|∞ / max(1, |x|∞)`).
//!
//!   cargo run --release --manifest-path benches/peers/Cargo.toml [-- --write] [--quick]
//!
//! `--write` puts the tables into `benches/RESULTS.md` between the `native:begin` and
//! `native:end` markers.

#[path = "../../../crates/aloa-core/tests/common/qp_collection.rs"]
mod qp_collection;

use std::collections::HashMap;
use std::hint::black_box;
use std::time::Instant;

use aloa_core::{
    scenario, Controller, ControllerSettings, Path, PcSettings, PcSolver, QpProblem, QpStatus,
    Robot, Scheme,
};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};

extern "C" {
    fn aloa_daqp_quadprog(
        n: i32,
        m: i32,
        ms: i32,
        h: *mut f64,
        f: *mut f64,
        a: *mut f64,
        bupper: *mut f64,
        blower: *mut f64,
        sense: *mut i32,
        x: *mut f64,
        lam: *mut f64,
        iterations: *mut i32,
    ) -> i32;
}

const PASSES: usize = 5;

/// A QP and where it belongs: its sequence (warm starts run along one).
struct Item {
    problem: QpProblem,
    sequence: usize,
}

/// One set of QPs to time.
struct Set {
    name: &'static str,
    items: Vec<Item>,
}

fn recorded(name: &'static str) -> Set {
    let robot = Robot::pa10();
    let home = robot.home().as_slice().to_vec();
    let settings = scenario(name).unwrap().settings();
    record(name, name, settings, home, vec![0.0; robot.dof()], 10_001)
}

/// fig3, fig7 under `cbf`, and the hostile PA10 run along fig5's path (module docs).
fn recorded_cbf() -> [Set; 3] {
    let robot = Robot::pa10();
    let cbf = ControllerSettings {
        scheme: Scheme::Cbf,
        dt: 1e-3,
        ..ControllerSettings::default()
    };
    let home = robot.home().as_slice().to_vec();
    let lim = robot.limits();
    let mut beyond = home.clone();
    beyond[3] = lim.q_max[3] + 0.2;
    let mut fast = vec![0.0; robot.dof()];
    fast[1] = 1.3 * lim.dq_max[1];
    fast[5] = -1.2 * lim.dq_max[5];
    let rest = vec![0.0; robot.dof()];
    [
        record("cbf fig3", "fig3", cbf.clone(), home.clone(), rest.clone(), 10_001),
        record("cbf fig7", "fig7", cbf.clone(), home, rest, 10_001),
        record("cbf hostile", "fig5", cbf, beyond, fast, 4_001),
    ]
}

/// The QPs (`Controller::last_qp`) of a run of `steps` steps along `scenario`'s path and
/// scene with `settings`, from `(q, dq)`, at dt = 1 ms.
fn record(
    name: &'static str,
    scenario_name: &str,
    settings: ControllerSettings,
    mut q: Vec<f64>,
    mut dq: Vec<f64>,
    steps: usize,
) -> Set {
    let robot = Robot::pa10();
    let sc = scenario(scenario_name).unwrap();
    let path = sc.path.curve();
    let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), settings).unwrap();
    let start = ctrl.kinematics_at(&q).tip_position();
    let dt = 1e-3;
    let mut items = Vec::with_capacity(steps);
    for k in 0..steps {
        let p = path.evaluate(k as f64 * dt, &start);
        ctrl.step(&q, &dq, &p.r, &p.dr, &p.ddr).unwrap();
        items.push(Item {
            problem: ctrl.last_qp().clone(),
            sequence: 0,
        });
        aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), dt);
    }
    Set { name, items }
}

fn hard() -> Set {
    let mut names: HashMap<String, usize> = HashMap::new();
    let items = qp_collection::load_collection()
        .into_iter()
        .map(|h| {
            let key = h.sequence.map_or(h.name.clone(), |(run, _)| run);
            let next = names.len();
            let sequence = *names.entry(key).or_insert(next);
            Item {
                problem: h.problem,
                sequence,
            }
        })
        .collect();
    Set {
        name: "hard collection",
        items,
    }
}

/// An outcome: solved (with `x`) or not, and the solver's own status word.
struct Outcome {
    solved: bool,
    x: Vec<f64>,
    status: String,
}

trait Peer {
    fn name(&self) -> String;
    /// Prepares `item` (conversion to the solver's format, not timed).
    fn prepare(&mut self, items: &[Item]);
    /// Solves item `i` (timed).
    fn solve(&mut self, i: usize, items: &[Item]) -> Outcome;
    /// Reads item `i`'s inputs in the solver's format (not timed), so that no solver
    /// pays for bringing them into the cache and the others not.
    fn touch(&self, i: usize, items: &[Item]) -> f64;
}

fn sum(v: &[f64]) -> f64 {
    v.iter().sum()
}

/// aloa's `PcSolver`, warm-started along each sequence (`warm`) or reset before each QP.
struct Aloa {
    warm: bool,
    solvers: HashMap<(usize, usize, usize, usize), PcSolver>,
}

impl Peer for Aloa {
    fn name(&self) -> String {
        if self.warm {
            "aloa PcSolver, warm (row keys)".into()
        } else {
            "aloa PcSolver, cold (reset)".into()
        }
    }
    fn prepare(&mut self, items: &[Item]) {
        // Every solver is allocated here, outside the timed solves.
        self.solvers.clear();
        for it in items {
            let p = &it.problem;
            let key = (it.sequence, p.n(), p.m_eq(), p.max_ineq());
            self.solvers
                .entry(key)
                .or_insert_with(|| PcSolver::for_problem(p, PcSettings::default()).unwrap());
        }
    }
    fn touch(&self, i: usize, items: &[Item]) -> f64 {
        let p = &items[i].problem;
        sum(p.Q.as_slice()) + sum(p.J.as_slice()) + sum(p.A.as_slice()) + sum(p.b.as_slice())
            + sum(p.lower.as_slice()) + sum(p.upper.as_slice()) + sum(p.d.as_slice())
            + sum(p.p.as_slice())
    }
    fn solve(&mut self, i: usize, items: &[Item]) -> Outcome {
        let it = &items[i];
        let p = &it.problem;
        let key = (it.sequence, p.n(), p.m_eq(), p.max_ineq());
        let pc = self.solvers.get_mut(&key).expect("allocated in prepare");
        if !self.warm {
            pc.reset();
        }
        let info = pc.solve(black_box(p));
        Outcome {
            solved: info.status == QpStatus::Solved,
            x: pc.x().to_vec(),
            status: info.status.as_str().into(),
        }
    }
}

/// DAQP's layout of one QP: bounds first (`ms = n`), then `J` (equalities, sense 5) and
/// `A`, row-major; infinities as DAQP's 1e30.
struct DaqpQp {
    n: usize,
    m: usize,
    h: Vec<f64>,
    f: Vec<f64>,
    a: Vec<f64>,
    bu: Vec<f64>,
    bl: Vec<f64>,
    sense: Vec<i32>,
}

fn daqp_layout(p: &QpProblem) -> DaqpQp {
    let (n, me, k) = (p.n(), p.m_eq(), p.n_ineq);
    let inf = |v: f64| v.clamp(-1e30, 1e30);
    let mut h = Vec::with_capacity(n * n);
    for r in 0..n {
        for c in 0..n {
            h.push(p.Q[(r, c)]);
        }
    }
    let mut a = Vec::with_capacity((me + k) * n);
    let (mut bu, mut bl) = (Vec::new(), Vec::new());
    for i in 0..n {
        bu.push(inf(p.upper[i]));
        bl.push(inf(p.lower[i]));
    }
    for r in 0..me {
        a.extend((0..n).map(|c| p.J[(r, c)]));
        bu.push(p.d[r]);
        bl.push(p.d[r]);
    }
    for r in 0..k {
        a.extend((0..n).map(|c| p.A[(r, c)]));
        bu.push(p.b[r]);
        bl.push(-1e30);
    }
    let mut sense = vec![0; n + me + k];
    sense[n..n + me].fill(5);
    DaqpQp {
        n,
        m: n + me + k,
        h,
        f: p.p.iter().copied().collect(),
        a,
        bu,
        bl,
        sense,
    }
}

/// DAQP's `daqp_quadprog` (set up, solve, free: DAQP's one-shot call, as the Python
/// `daqp.solve`), cold, or warm-started with the previous QP's active set in `sense` (as
/// DAQP's `daqp_dual_init_active` sets it from the last multipliers).
struct Daqp {
    warm: bool,
    qps: Vec<DaqpQp>,
    x: Vec<f64>,
    lam: Vec<f64>,
    /// Sense bits (active, lower) of the last solve's active set.
    last_active: Vec<i32>,
}

impl Peer for Daqp {
    fn name(&self) -> String {
        if self.warm {
            "DAQP, warm (last active set)".into()
        } else {
            "DAQP, cold".into()
        }
    }
    fn prepare(&mut self, items: &[Item]) {
        self.qps = items.iter().map(|it| daqp_layout(&it.problem)).collect();
        let width = self.qps.iter().map(|q| q.m.max(q.n)).max().unwrap_or(0);
        self.x = vec![0.0; width];
        self.lam = vec![0.0; width];
        self.last_active.clear();
    }
    fn touch(&self, i: usize, _: &[Item]) -> f64 {
        let q = &self.qps[i];
        sum(&q.h) + sum(&q.f) + sum(&q.a) + sum(&q.bu) + sum(&q.bl)
    }
    fn solve(&mut self, i: usize, items: &[Item]) -> Outcome {
        let q = &mut self.qps[i];
        let n_eq = items[i].problem.m_eq();
        for (j, s) in q.sense.iter_mut().enumerate() {
            *s = if j >= q.n && j < q.n + n_eq { 5 } else { 0 };
        }
        // The same constraint indices mean the same constraints for bounds and equalities,
        // and for rows in the same order; good enough along a run.
        if self.warm && self.last_active.len() == q.m {
            for (s, &a) in q.sense.iter_mut().zip(&self.last_active) {
                if *s & 4 == 0 {
                    *s |= a;
                }
            }
        }
        let mut iterations = 0;
        let flag = unsafe {
            aloa_daqp_quadprog(
                q.n as i32,
                q.m as i32,
                q.n as i32,
                q.h.as_mut_ptr(),
                q.f.as_mut_ptr(),
                q.a.as_mut_ptr(),
                q.bu.as_mut_ptr(),
                q.bl.as_mut_ptr(),
                q.sense.as_mut_ptr(),
                self.x.as_mut_ptr(),
                self.lam.as_mut_ptr(),
                &mut iterations,
            )
        };
        if self.warm {
            self.last_active.clear();
            self.last_active.extend(self.lam[..q.m].iter().map(|&l| {
                if l > 1e-12 {
                    1
                } else if l < -1e-12 {
                    3
                } else {
                    0
                }
            }));
        }
        Outcome {
            solved: flag == 1 || flag == 2,
            x: self.x[..q.n].to_vec(),
            status: format!("exitflag {flag}"),
        }
    }
}

/// OSQP, one object per QP shape (n, constraints) kept between solves: `update_P`,
/// `update_A`, `update_lin_cost`, `update_bounds`, then `solve`, as a control loop would;
/// dense sparsity patterns so that every QP of a shape fits the object.
struct Osqp {
    settings: osqp::Settings,
    problems: HashMap<(usize, usize), osqp::Problem>,
    data: Vec<OsqpQp>,
}

struct OsqpQp {
    n: usize,
    p: osqp::CscMatrix<'static>,
    q: Vec<f64>,
    a: osqp::CscMatrix<'static>,
    l: Vec<f64>,
    u: Vec<f64>,
}

/// OSQP's infinity (`OSQP_INFTY`).
const OSQP_INF: f64 = 1e30;

fn osqp_layout(p: &QpProblem) -> OsqpQp {
    let (n, me, k) = (p.n(), p.m_eq(), p.n_ineq);
    let rows = me + k + n;
    // Upper triangle of Q, every entry stored (also zeros): one pattern per n.
    let mut indptr = vec![0];
    let mut indices = Vec::new();
    let mut data = Vec::new();
    for c in 0..n {
        for r in 0..=c {
            indices.push(r);
            data.push(p.Q[(r, c)]);
        }
        indptr.push(indices.len());
    }
    let pm = osqp::CscMatrix {
        nrows: n,
        ncols: n,
        indptr: indptr.into(),
        indices: indices.into(),
        data: data.into(),
    };
    let mut dense = Vec::with_capacity(rows * n);
    for r in 0..me {
        dense.extend((0..n).map(|c| p.J[(r, c)]));
    }
    for r in 0..k {
        dense.extend((0..n).map(|c| p.A[(r, c)]));
    }
    for r in 0..n {
        dense.extend((0..n).map(|c| if c == r { 1.0 } else { 0.0 }));
    }
    let am = osqp::CscMatrix::from_row_iter_dense(rows, n, dense);
    let inf = |v: f64| v.clamp(-OSQP_INF, OSQP_INF);
    let mut l: Vec<f64> = p.d.iter().copied().collect();
    let mut u = l.clone();
    l.extend(std::iter::repeat_n(-OSQP_INF, k));
    u.extend(p.b.iter().take(k));
    l.extend(p.lower.iter().map(|&v| inf(v)));
    u.extend(p.upper.iter().map(|&v| inf(v)));
    OsqpQp {
        n,
        p: pm,
        q: p.p.iter().copied().collect(),
        a: am,
        l,
        u,
    }
}

impl Peer for Osqp {
    fn name(&self) -> String {
        "OSQP (objects kept per shape, updated)".into()
    }
    fn prepare(&mut self, items: &[Item]) {
        // One object per shape, set up here (outside the timed solves) on the first QP
        // of that shape that OSQP accepts.
        self.problems.clear();
        self.data = items.iter().map(|it| osqp_layout(&it.problem)).collect();
        for d in &self.data {
            let key = (d.n, d.l.len());
            if self.problems.contains_key(&key) || d.l.iter().zip(&d.u).any(|(l, u)| l > u) {
                continue;
            }
            if let Ok(pr) = osqp::Problem::new(&d.p, &d.q, &d.a, &d.l, &d.u, &self.settings) {
                self.problems.insert(key, pr);
            }
        }
    }
    fn touch(&self, i: usize, _: &[Item]) -> f64 {
        let d = &self.data[i];
        sum(&d.p.data) + sum(&d.q) + sum(&d.a.data) + sum(&d.l) + sum(&d.u)
    }
    fn solve(&mut self, i: usize, _: &[Item]) -> Outcome {
        let d = &self.data[i];
        // OSQP refuses crossed bounds at set-up (and panics in the crate's update).
        if d.l.iter().zip(&d.u).any(|(l, u)| l > u) {
            return Outcome {
                solved: false,
                x: vec![f64::NAN; d.n],
                status: "refused (l > u)".into(),
            };
        }
        let key = (d.n, d.l.len());
        let problem = match self.problems.entry(key) {
            std::collections::hash_map::Entry::Occupied(e) => {
                let pr = e.into_mut();
                pr.update_P(&d.p);
                pr.update_A(&d.a);
                pr.update_lin_cost(&d.q);
                pr.update_bounds(&d.l, &d.u);
                pr
            }
            std::collections::hash_map::Entry::Vacant(e) => {
                match osqp::Problem::new(&d.p, &d.q, &d.a, &d.l, &d.u, &self.settings) {
                    Ok(pr) => e.insert(pr),
                    Err(err) => {
                        return Outcome {
                            solved: false,
                            x: vec![f64::NAN; d.n],
                            status: format!("setup: {err:?}"),
                        }
                    }
                }
            }
        };
        match problem.solve() {
            osqp::Status::Solved(s) => Outcome {
                solved: true,
                x: s.x().to_vec(),
                status: "solved".into(),
            },
            other => Outcome {
                solved: false,
                x: other.x().map_or_else(|| vec![f64::NAN; d.n], <[f64]>::to_vec),
                status: format!("{other:?}")
                    .split(['(', ' '])
                    .next()
                    .unwrap_or("?")
                    .to_string(),
            },
        }
    }
}

/// Clarabel.rs: `DefaultSolver::new` + `solve` per QP (it has no warm start), at its
/// default tolerances.
struct Clarabel {
    data: Vec<ClarabelQp>,
}

struct ClarabelQp {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

fn clarabel_layout(p: &QpProblem) -> ClarabelQp {
    let (n, me, k) = (p.n(), p.m_eq(), p.n_ineq);
    let mut pc = vec![0];
    let mut pr = Vec::new();
    let mut pv = Vec::new();
    for c in 0..n {
        for r in 0..=c {
            if p.Q[(r, c)] != 0.0 {
                pr.push(r);
                pv.push(p.Q[(r, c)]);
            }
        }
        pc.push(pr.len());
    }
    let upper: Vec<usize> = (0..n).filter(|&i| p.upper[i].is_finite()).collect();
    let lower: Vec<usize> = (0..n).filter(|&i| p.lower[i].is_finite()).collect();
    let rows = me + k + upper.len() + lower.len();
    let mut ac = vec![0];
    let mut ar = Vec::new();
    let mut av = Vec::new();
    for c in 0..n {
        for r in 0..me {
            if p.J[(r, c)] != 0.0 {
                ar.push(r);
                av.push(p.J[(r, c)]);
            }
        }
        for r in 0..k {
            if p.A[(r, c)] != 0.0 {
                ar.push(me + r);
                av.push(p.A[(r, c)]);
            }
        }
        if let Some(t) = upper.iter().position(|&i| i == c) {
            ar.push(me + k + t);
            av.push(1.0);
        }
        if let Some(t) = lower.iter().position(|&i| i == c) {
            ar.push(me + k + upper.len() + t);
            av.push(-1.0);
        }
        ac.push(ar.len());
    }
    let mut b: Vec<f64> = p.d.iter().copied().collect();
    b.extend(p.b.iter().take(k));
    b.extend(upper.iter().map(|&i| p.upper[i]));
    b.extend(lower.iter().map(|&i| -p.lower[i]));
    let mut cones = Vec::new();
    if me > 0 {
        cones.push(ZeroConeT(me));
    }
    if rows > me {
        cones.push(NonnegativeConeT(rows - me));
    }
    ClarabelQp {
        p: CscMatrix::new(n, n, pc, pr, pv),
        q: p.p.iter().copied().collect(),
        a: CscMatrix::new(rows, n, ac, ar, av),
        b,
        cones,
    }
}

impl Peer for Clarabel {
    fn name(&self) -> String {
        "Clarabel.rs (default settings)".into()
    }
    fn prepare(&mut self, items: &[Item]) {
        self.data = items.iter().map(|it| clarabel_layout(&it.problem)).collect();
    }
    fn touch(&self, i: usize, _: &[Item]) -> f64 {
        let d = &self.data[i];
        sum(&d.p.nzval) + sum(&d.q) + sum(&d.a.nzval) + sum(&d.b)
    }
    fn solve(&mut self, i: usize, items: &[Item]) -> Outcome {
        let d = &self.data[i];
        let n = items[i].problem.n();
        let settings = DefaultSettings {
            verbose: false,
            ..DefaultSettings::default()
        };
        let Ok(mut solver) = DefaultSolver::new(&d.p, &d.q, &d.a, &d.b, &d.cones, settings) else {
            return Outcome {
                solved: false,
                x: vec![f64::NAN; n],
                status: "setup error".into(),
            };
        };
        solver.solve();
        let s = &solver.solution;
        Outcome {
            solved: matches!(s.status, SolverStatus::Solved),
            x: s.x.clone(),
            status: format!("{:?}", s.status),
        }
    }
}

/// One solver's numbers on one set.
struct Row {
    name: String,
    /// The slowest QP's index (before sorting).
    slowest: usize,
    times_ns: Vec<u64>,
    worst_gap: f64,
    off: usize,
    statuses: HashMap<String, usize>,
}

fn pct(sorted: &[u64], f: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * f).round() as usize] as f64 / 1e3
}

fn run_set(set: &Set, peers: &mut [Box<dyn Peer>], passes: usize) -> Vec<Row> {
    let items = &set.items;
    let mut best = vec![vec![u64::MAX; items.len()]; peers.len()];
    let mut rows: Vec<Row> = peers
        .iter()
        .map(|p| Row {
            name: p.name(),
            slowest: 0,
            times_ns: Vec::new(),
            worst_gap: 0.0,
            off: 0,
            statuses: HashMap::new(),
        })
        .collect();
    // aloa's answers (pass 1), which the others are compared with.
    let mut reference: Vec<Option<Vec<f64>>> = vec![None; items.len()];
    for pass in 0..=passes {
        // Each solver runs the whole sequence in turn (its own state stays in cache, as
        // in a control loop), and the turns alternate pass by pass, so that load on the
        // machine falls on all of them alike.
        for (s, peer) in peers.iter_mut().enumerate() {
            peer.prepare(items);
            for i in 0..items.len() {
                black_box(peer.touch(i, items));
                let t0 = Instant::now();
                let out = peer.solve(i, items);
                let ns = t0.elapsed().as_nanos() as u64;
                // Pass 0 warms caches and branch predictors; it is not timed.
                if pass == 0 {
                    continue;
                }
                best[s][i] = best[s][i].min(ns);
                if pass == 1 {
                    *rows[s].statuses.entry(out.status.clone()).or_default() += 1;
                    if s == 0 {
                        reference[i] = out.solved.then(|| out.x.clone());
                    } else if let (Some(r), true) = (&reference[i], out.solved) {
                        let scale = r.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                        let gap = r
                            .iter()
                            .zip(&out.x)
                            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                            / scale;
                        rows[s].worst_gap = rows[s].worst_gap.max(gap);
                        rows[s].off += usize::from(gap > 1e-6);
                    }
                }
            }
        }
    }
    for (row, b) in rows.iter_mut().zip(best) {
        row.slowest = (0..b.len()).max_by_key(|&i| b[i]).unwrap_or(0);
        row.times_ns = b;
        row.times_ns.sort_unstable();
    }
    rows
}

fn table(set: &Set, rows: &[Row], passes: usize) -> String {
    let items = &set.items;
    let (nmin, nmax) = items.iter().fold((usize::MAX, 0), |(a, b), it| {
        (a.min(it.problem.n()), b.max(it.problem.n()))
    });
    let kmax = items.iter().map(|it| it.problem.n_ineq).max().unwrap_or(0);
    let mut s = format!(
        "**{}**: {} QPs, n = {nmin}–{nmax}, 0–{kmax} rows. Times in µs (per QP the fastest of {} passes).\n\n",
        set.name,
        items.len(),
        passes
    );
    s += "| solver | median | p99 | p99.9 | max (QP) | median / aloa warm | max \\|Δx\\| vs aloa | > 1e-6 | outcomes |\n";
    s += "|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
    let base = pct(&rows[0].times_ns, 0.5);
    for r in rows {
        let t = &r.times_ns;
        let mut outcomes: Vec<_> = r.statuses.iter().collect();
        outcomes.sort_by(|a, b| b.1.cmp(a.1));
        let outcomes: Vec<String> = outcomes.iter().map(|(k, v)| format!("{k} {v}")).collect();
        s += &format!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} (#{}) | {:.2}x | {} | {} | {} |\n",
            r.name,
            pct(t, 0.5),
            pct(t, 0.99),
            pct(t, 0.999),
            pct(t, 1.0),
            r.slowest,
            pct(t, 0.5) / base,
            if r.name.starts_with("aloa PcSolver, warm") {
                "-".to_string()
            } else {
                format!("{:.1e}", r.worst_gap)
            },
            if r.name.starts_with("aloa PcSolver, warm") {
                "-".to_string()
            } else {
                r.off.to_string()
            },
            outcomes.join(", ")
        );
    }
    s
}

fn targets(name: &str, rows: &[Row]) -> String {
    let find = |p: &str| rows.iter().find(|r| r.name.starts_with(p)).unwrap();
    let aloa = find("aloa PcSolver, warm");
    let daqp = find("DAQP, cold");
    let clarabel = find("Clarabel");
    let (am, ax) = (pct(&aloa.times_ns, 0.5), pct(&aloa.times_ns, 1.0));
    let (dm, dx) = (pct(&daqp.times_ns, 0.5), pct(&daqp.times_ns, 1.0));
    // The cbf sets have no target of their own: said as ahead or behind.
    let verdict = |ok: bool| match (name.starts_with("cbf"), ok) {
        (false, true) => "met",
        (false, false) => "**missed**",
        (true, true) => "ahead (no target)",
        (true, false) => "behind (no target)",
    };
    if name == "hard collection" {
        let ap99 = pct(&aloa.times_ns, 0.99);
        let (cm, cx) = (pct(&clarabel.times_ns, 0.5), pct(&clarabel.times_ns, 1.0));
        format!(
            "| hard: aloa warm median within 2x of DAQP's | {am:.2} vs {dm:.2} µs: {:.2}x | {} |\n\
             | hard: aloa p99 ≤ Clarabel's median | {ap99:.2} vs {cm:.2} µs: {:.2}x | {} |\n\
             | hard: aloa max ≤ Clarabel's max | {ax:.2} vs {cx:.2} µs: {:.2}x | {} |\n",
            am / dm,
            verdict(am <= 2.0 * dm),
            ap99 / cm,
            verdict(ap99 <= cm),
            ax / cx,
            verdict(ax <= cx)
        )
    } else {
        format!(
            "| {name}: aloa warm median ≤ DAQP's | {am:.2} vs {dm:.2} µs: {:.2}x | {} |\n\
             | {name}: aloa warm max ≤ DAQP's | {ax:.2} vs {dx:.2} µs: {:.2}x | {} |\n",
            am / dm,
            verdict(am <= dm),
            ax / dx,
            verdict(ax <= dx)
        )
    }
}

fn command_line(cmd: &str, args: &[&str]) -> String {
    std::process::Command::new(cmd)
        .args(args)
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let write = args.iter().any(|a| a == "--write");
    let quick = args.iter().any(|a| a == "--quick");
    let passes = if quick { 1 } else { PASSES };
    let load = |s: &str| format!("{s}: {}", std::fs::read_to_string("/proc/loadavg").unwrap_or_default().trim());
    let load_start = load("at start");
    let [cbf3, cbf7, cbf_hostile] = recorded_cbf();
    let sets = [
        recorded("fig3"),
        recorded("fig7"),
        hard(),
        cbf3,
        cbf7,
        cbf_hostile,
    ];
    let mut out = String::new();
    let mut goals = String::from("| target | measured | verdict |\n|---|---|---|\n");
    for set in &sets {
        let mut peers: Vec<Box<dyn Peer>> = vec![
            Box::new(Aloa {
                warm: true,
                solvers: HashMap::new(),
            }),
            Box::new(Aloa {
                warm: false,
                solvers: HashMap::new(),
            }),
            Box::new(Daqp {
                warm: false,
                qps: Vec::new(),
                x: Vec::new(),
                lam: Vec::new(),
                last_active: Vec::new(),
            }),
            Box::new(Daqp {
                warm: true,
                qps: Vec::new(),
                x: Vec::new(),
                lam: Vec::new(),
                last_active: Vec::new(),
            }),
            Box::new(Osqp {
                settings: osqp::Settings::default()
                    .verbose(false)
                    .eps_abs(1e-9)
                    .eps_rel(1e-9)
                    .polish(true)
                    .warm_start(false),
                problems: HashMap::new(),
                data: Vec::new(),
            }),
            Box::new(Clarabel { data: Vec::new() }),
        ];
        let rows = run_set(set, &mut peers, passes);
        let t = table(set, &rows, passes);
        println!("{t}");
        out += &t;
        out += "\n";
        goals += &targets(set.name, &rows);
    }
    let load_end = load("at end");
    let env = format!(
        "- machine: {} logical cores; load average (1, 5, 15 min) {load_start}; {load_end}\n\
         - rustc: {}\n\
         - aloa: `--release` (opt-level 3), no target-cpu flags; `PcSettings::default()` (tol 1e-9)\n\
         - DAQP {} (C, from the PyPI sdist): {} with `{}`; `daqp_quadprog` with `daqp_default_settings`\n\
         - OSQP (C, crate `osqp` 0.6 = OSQP 0.6.3, built by osqp-sys' CMake build (RelWithDebInfo, `-O2 -g`), QDLDL): eps_abs = eps_rel = 1e-9, polishing on, warm start off\n\
         - Clarabel.rs 0.11 (Rust, `--release`): default settings (tol 1e-8)\n\
         - ProxQP: not measured natively (no Rust binding on crates.io; its PyPI sdist builds through scikit-build and CMake with Eigen, which this harness does not attempt); the Python-level table above has it\n",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        command_line("rustc", &["--version"]),
        env!("DAQP_VERSION"),
        env!("DAQP_CC"),
        env!("DAQP_FLAGS"),
    );
    println!("{env}\n{goals}");
    if write {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../RESULTS.md");
        let text = std::fs::read_to_string(&path).expect("benches/RESULTS.md");
        let (begin, end) = ("<!-- native:begin -->", "<!-- native:end -->");
        let (Some(a), Some(b)) = (text.find(begin), text.find(end)) else {
            panic!("benches/RESULTS.md has no {begin} ... {end} section");
        };
        let body = format!(
            "{begin}\n### Native peers (written by `cargo run --release --manifest-path benches/peers/Cargo.toml -- --write`)\n\n{out}Build flags and settings:\n\n{env}\nTargets, this run:\n\n{goals}"
        );
        let new = format!("{}{}\n{}", &text[..a], body, &text[b..]);
        std::fs::write(&path, new).unwrap();
        println!("wrote {}", path.display());
    }
}
