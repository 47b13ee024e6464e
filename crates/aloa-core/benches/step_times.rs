//! Step-time distributions (p50, p99, p99.9, max) of whole control ticks and of the QP
//! solves of the hard collection, one run:
//!
//! - the paper's runs: the five ALOA scenarios at dt = 1 ms (10 001 steps each), under
//!   their scheme (`aloa`) and under `cbf` (the default scheme) on the same paths and
//!   scenes;
//! - real-robot runs: arms driven into hostile states at dt = 1 ms for 4 s — a joint
//!   started beyond its limit, joints started faster than their velocity limit, an
//!   obstacle on the path, and the three at once — on the embedded Panda and PA10 and,
//!   when `EXAMPLE_ROBOT_DATA` names example-robot-data's `robots/` directory, on nine of
//!   its URDF arms (the flange as the tip), each under `aloa` and `cbf`; the URDF arms have
//!   no acceleration limits, which `aloa` runs without and `cbf` needs: it gets ±10 rad/s²
//!   where a joint has none;
//! - the hard collection (`assets/hard_qps/`): each QP solved cold, and warm along the
//!   recorded runs.
//!
//! Each sequence is replayed `PASSES` times through a fresh controller (the same states in
//! the same order, so the warm starts are the same); a step's time is the fastest of its
//! replays, the one least disturbed by the rest of the machine.
//!
//!   cargo bench --bench step_times [-- --quick]

#[path = "../tests/common/qp_collection.rs"]
mod qp_collection;

use std::collections::HashMap;
use std::hint::black_box;
use std::time::Instant;

use aloa_core::{
    ClarabelOracle, Controller, ControllerSettings, CurveShape, LimitsUpdate, Obstacle, Path,
    PathPoint, PcSettings, PcSolver, PlanarCurve, Robot, Scene, Scheme, SCENARIOS,
};
use nalgebra::{Point3, Vector3};
// The campaign's own splitmix64: the same deterministic inputs every run.
use aloa_core::campaign::rng::SplitMix64 as Rng;

const PASSES: usize = 3;

/// `(name, URDF under robots/, base, tip)`, as in `tests/hard_qps/harvest.py`.
const URDF_ARMS: [(&str, &str, Option<&str>, &str); 9] = [
    ("ur5", "ur_description/urdf/ur5_robot.urdf", None, "tool0"),
    ("ur10", "ur_description/urdf/ur10_robot.urdf", None, "tool0"),
    (
        "panda_erd",
        "panda_description/urdf/panda.urdf",
        None,
        "panda_link8",
    ),
    (
        "kinova",
        "kinova_description/robots/kinova.urdf",
        None,
        "j2s6s200_end_effector",
    ),
    ("xarm7", "xarm_description/urdf/xarm7.urdf", None, "link7"),
    ("z1", "z1_description/urdf/z1.urdf", None, "link06"),
    (
        "talos_arm",
        "talos_data/robots/talos_left_arm.urdf",
        None,
        "arm_left_7_link",
    ),
    (
        "tiago",
        "tiago_description/robots/tiago_no_hand.urdf",
        Some("torso_lift_link"),
        "arm_7_link",
    ),
    (
        "so101",
        "so_arm_description/urdf/so101.urdf",
        None,
        "gripper_link",
    ),
];

/// One controller run to replay: the robot, scene, settings, start state, path.
struct Run {
    name: String,
    robot: Robot,
    scene: Scene,
    settings: ControllerSettings,
    q0: Vec<f64>,
    dq0: Vec<f64>,
    path: PlanarCurve,
    dt: f64,
    steps: usize,
}

/// The states `(q, dq, reference)` of `run`, by one controller run.
fn record(run: &Run) -> Vec<(Vec<f64>, Vec<f64>, PathPoint)> {
    let mut ctrl = Controller::new(&run.robot, &run.scene, run.settings.clone()).unwrap();
    let (mut q, mut dq) = (run.q0.clone(), run.dq0.clone());
    let start = ctrl.kinematics_at(&q).tip_position();
    let mut out = Vec::with_capacity(run.steps);
    for k in 0..run.steps {
        let p = run.path.evaluate(k as f64 * run.dt, &start);
        out.push((q.clone(), dq.clone(), p));
        ctrl.step(&q, &dq, &p.r, &p.dr, &p.ddr).unwrap();
        if ctrl.ddq().iter().any(|v| !v.is_finite()) {
            break;
        }
        aloa_core::sim::integrate(&mut q, &mut dq, ctrl.ddq(), run.dt);
    }
    out
}

/// Per-step times (fastest of `passes` replays) and the statuses of the first replay.
fn time_run(run: &Run, passes: usize) -> (Vec<u64>, HashMap<&'static str, usize>) {
    let states = record(run);
    let mut best = vec![u64::MAX; states.len()];
    let mut statuses = HashMap::new();
    for pass in 0..passes {
        let mut ctrl = Controller::new(&run.robot, &run.scene, run.settings.clone()).unwrap();
        for (k, (q, dq, p)) in states.iter().enumerate() {
            let t0 = Instant::now();
            let out = ctrl.step(black_box(q), dq, &p.r, &p.dr, &p.ddr).unwrap();
            best[k] = best[k].min(t0.elapsed().as_nanos() as u64);
            if pass == 0 {
                *statuses.entry(out.status.as_str()).or_default() += 1;
            }
        }
    }
    (best, statuses)
}

/// The paper's ALOA scenarios under `scheme` (`None`: their own).
fn paper_runs(scheme: Option<Scheme>) -> Vec<Run> {
    SCENARIOS
        .iter()
        .filter(|sc| sc.scheme == Scheme::Aloa)
        .map(|sc| {
            let robot = Robot::pa10();
            let settings = ControllerSettings {
                scheme: scheme.unwrap_or(sc.scheme),
                dt: 1e-3,
                ..sc.settings()
            };
            Run {
                name: format!("{} {}", sc.name, settings.scheme.as_str()),
                q0: robot.home().as_slice().to_vec(),
                dq0: vec![0.0; robot.dof()],
                scene: sc.obstacle.scene(),
                settings,
                path: sc.path.curve(),
                robot,
                dt: 1e-3,
                steps: 10_001,
            }
        })
        .collect()
}

/// `robot` with ±10 rad/s² on the joints without an acceleration limit (`cbf` needs one).
fn with_acceleration_limits(robot: &Robot) -> Robot {
    let lim = robot.limits();
    let fill = |v: &nalgebra::DVector<f64>, x: f64| -> Vec<f64> {
        v.iter()
            .map(|&l| if l.is_finite() { l } else { x })
            .collect()
    };
    robot
        .clone()
        .with_limits(&LimitsUpdate {
            ddq_min: Some(fill(&lim.ddq_min, -10.0)),
            ddq_max: Some(fill(&lim.ddq_max, 10.0)),
            ..LimitsUpdate::default()
        })
        .unwrap()
}

/// The hostile runs of one robot (the harvesting script's four variants) under `scheme`.
fn hostile_runs(name: &str, robot: &Robot, seed: u64, scheme: Scheme) -> Vec<Run> {
    let robot = &match scheme {
        Scheme::Cbf => with_acceleration_limits(robot),
        _ => robot.clone(),
    };
    let mut out = Vec::new();
    for (v, variant) in ["beyond_limit", "fast_start", "obstacle", "all"]
        .iter()
        .enumerate()
    {
        let mut rng = Rng::new(seed.wrapping_mul(31).wrapping_add(v as u64));
        let lim = robot.limits();
        let n = robot.dof();
        // Inside the limits (±π for an unlimited joint), away from their ends.
        let pi = std::f64::consts::PI;
        let mut q: Vec<f64> = (0..n)
            .map(|i| {
                let lo = if lim.q_min[i].is_finite() {
                    lim.q_min[i]
                } else {
                    -pi
                };
                let hi = if lim.q_max[i].is_finite() {
                    lim.q_max[i]
                } else {
                    pi
                };
                lo + (hi - lo) * rng.uniform(0.3, 0.7)
            })
            .collect();
        let mut dq = vec![0.0; n];
        if matches!(*variant, "beyond_limit" | "all") {
            let bounded: Vec<usize> = (0..n).filter(|&i| lim.q_max[i].is_finite()).collect();
            if let Some(&j) = bounded.get((rng.unit() * bounded.len() as f64) as usize) {
                let over = rng.uniform(0.05, 0.3);
                q[j] = if rng.unit() < 0.5 {
                    lim.q_max[j] + over
                } else {
                    lim.q_min[j] - over
                };
            }
        }
        if matches!(*variant, "fast_start" | "all") {
            for _ in 0..2 {
                let j = ((rng.unit() * n as f64) as usize).min(n - 1);
                let sign = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
                dq[j] = sign * rng.uniform(1.05, 1.5) * lim.dq_max[j].min(10.0);
            }
        }
        let path = PlanarCurve {
            duration: 4.0,
            ..PlanarCurve::new(CurveShape::Circle { radius: 0.15 })
        };
        let scene = if matches!(*variant, "obstacle" | "all") {
            // For the kinematics only (aloa needs no acceleration limits).
            let kinematics_only = ControllerSettings {
                scheme: Scheme::Aloa,
                ..ControllerSettings::default()
            };
            let mut ctrl = Controller::new(robot, &Scene::new(vec![]), kinematics_only).unwrap();
            let start = ctrl.kinematics_at(&q).tip_position();
            let on_path = path.evaluate(0.3 * path.duration, &start).r;
            let mid = &robot.chain_points()[robot.chain_points().len() / 2];
            let elbow = ctrl.kinematics().point_world(mid.body, &mid.local);
            let offset = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), 0.5);
            Scene::new(vec![
                Obstacle::sphere(Point3::from(on_path), rng.uniform(0.03, 0.06)).unwrap(),
                Obstacle::point(elbow + 0.1 * offset.normalize()).unwrap(),
            ])
        } else {
            Scene::new(vec![])
        };
        out.push(Run {
            name: format!("{name} {} {variant}", scheme.as_str()),
            robot: robot.clone(),
            scene,
            settings: ControllerSettings {
                scheme,
                dt: 1e-3,
                ..ControllerSettings::default()
            },
            q0: q,
            dq0: dq,
            path,
            dt: 1e-3,
            steps: 4001,
        });
    }
    out
}

fn robot_runs() -> (Vec<Run>, String) {
    let mut runs = Vec::new();
    for scheme in [Scheme::Aloa, Scheme::Cbf] {
        runs.extend(hostile_runs("pa10", &Robot::pa10(), 1, scheme));
        runs.extend(hostile_runs("panda", &Robot::panda(), 2, scheme));
    }
    let note = match std::env::var_os("EXAMPLE_ROBOT_DATA") {
        Some(dir) => {
            let dir = std::path::PathBuf::from(dir);
            for (i, (name, rel, base, tip)) in URDF_ARMS.iter().enumerate() {
                match Robot::from_urdf_file(dir.join(rel), *base, Some(tip)) {
                    Ok(robot) => {
                        for scheme in [Scheme::Aloa, Scheme::Cbf] {
                            runs.extend(hostile_runs(name, &robot, 10 + i as u64, scheme));
                        }
                    }
                    Err(e) => eprintln!("{name}: {e}"),
                }
            }
            "the PA10, the Panda and nine example-robot-data arms".to_string()
        }
        None => "the PA10 and the Panda (set EXAMPLE_ROBOT_DATA to add nine URDF arms)".into(),
    };
    (runs, note)
}

fn percentiles(mut t: Vec<u64>) -> [f64; 4] {
    t.sort_unstable();
    let q = |f: f64| t[((t.len() - 1) as f64 * f).round() as usize] as f64 / 1e3;
    [q(0.5), q(0.99), q(0.999), q(1.0)]
}

fn row(name: &str, count: usize, t: Vec<u64>, extra: &str) -> String {
    let [p50, p99, p999, max] = percentiles(t);
    format!("| {name} | {count} | {p50:.2} | {p99:.2} | {p999:.2} | {max:.2} | {extra} |\n")
}

fn statuses(s: &HashMap<&'static str, usize>) -> String {
    let mut v: Vec<_> = s.iter().collect();
    v.sort_by(|a, b| b.1.cmp(a.1));
    v.iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let passes = if quick { 1 } else { PASSES };
    println!(
        "load average at start: {}",
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
    let mut table = String::from(
        "| sequence | steps | p50 (µs) | p99 | p99.9 | max | statuses |\n|---|---:|---:|---:|---:|---:|---|\n",
    );
    // The paper's runs, under their scheme and under cbf.
    for scheme in [None, Some(Scheme::Cbf)] {
        let mut all_paper = Vec::new();
        for run in paper_runs(scheme) {
            let (t, s) = time_run(&run, passes);
            table += &row(
                &format!("paper {}", run.name),
                t.len(),
                t.clone(),
                &statuses(&s),
            );
            all_paper.extend(t);
        }
        let label = format!(
            "**paper, all five, {}**",
            scheme.map_or("aloa", Scheme::as_str)
        );
        table += &row(&label, all_paper.len(), all_paper, "");
    }
    // Real robots in hostile states.
    let (runs, note) = robot_runs();
    let mut all_robots = Vec::new();
    let mut by_robot: Vec<(String, Vec<u64>, HashMap<&'static str, usize>)> = Vec::new();
    let mut by_scheme: HashMap<&'static str, Vec<u64>> = HashMap::new();
    for run in &runs {
        let (t, s) = time_run(run, passes);
        by_scheme
            .entry(run.settings.scheme.as_str())
            .or_default()
            .extend(&t);
        // "robot scheme": the rows group a robot's four variants under one scheme.
        let robot = run.name.rsplit_once(' ').map_or("", |(r, _)| r).to_string();
        match by_robot.last_mut() {
            Some((r, times, st)) if *r == robot => {
                times.extend(&t);
                for (k, v) in s {
                    *st.entry(k).or_default() += v;
                }
            }
            _ => by_robot.push((robot, t.clone(), s)),
        }
        all_robots.extend(t);
    }
    for (robot, t, s) in by_robot {
        table += &row(
            &format!("{robot}, four hostile runs"),
            t.len(),
            t,
            &statuses(&s),
        );
    }
    for scheme in ["aloa", "cbf"] {
        let t = by_scheme.remove(scheme).unwrap_or_default();
        table += &row(&format!("**real robots, {scheme}**"), t.len(), t, &note);
    }
    table += &row("**real robots, all**", all_robots.len(), all_robots, &note);
    // The hard collection: cold, warm along the recorded runs, and Clarabel.
    let all = qp_collection::load_collection();
    let (mut cold, mut warm, mut clarabel) = (
        vec![u64::MAX; all.len()],
        vec![u64::MAX; all.len()],
        vec![u64::MAX; all.len()],
    );
    for _ in 0..passes {
        let mut solvers: HashMap<(String, usize, usize, usize), PcSolver> = HashMap::new();
        for h in &all {
            let p = &h.problem;
            let key = (
                h.sequence.as_ref().map_or(h.name.clone(), |s| s.0.clone()),
                p.n(),
                p.m_eq(),
                p.max_ineq(),
            );
            solvers
                .entry(key)
                .or_insert_with(|| PcSolver::for_problem(p, PcSettings::default()).unwrap());
        }
        for (i, h) in all.iter().enumerate() {
            let p = &h.problem;
            let key = (
                h.sequence.as_ref().map_or(h.name.clone(), |s| s.0.clone()),
                p.n(),
                p.m_eq(),
                p.max_ineq(),
            );
            let pc = solvers.get_mut(&key).unwrap();
            let t0 = Instant::now();
            black_box(pc.solve(black_box(p)));
            warm[i] = warm[i].min(t0.elapsed().as_nanos() as u64);
            pc.reset();
            let t0 = Instant::now();
            black_box(pc.solve(black_box(p)));
            cold[i] = cold[i].min(t0.elapsed().as_nanos() as u64);
            let mut oracle = ClarabelOracle::for_problem(p);
            let t0 = Instant::now();
            black_box(oracle.solve(black_box(p)));
            clarabel[i] = clarabel[i].min(t0.elapsed().as_nanos() as u64);
        }
    }
    table += &row(
        "hard collection, PcSolver warm (QP solve)",
        all.len(),
        warm,
        "along the recorded runs",
    );
    table += &row(
        "hard collection, PcSolver cold (QP solve)",
        all.len(),
        cold,
        "each QP from scratch",
    );
    table += &row(
        "hard collection, ClarabelOracle (QP solve)",
        all.len(),
        clarabel,
        "tol 1e-12, per solve set-up included",
    );
    println!("{table}");
    println!(
        "load average at end: {}",
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
}
