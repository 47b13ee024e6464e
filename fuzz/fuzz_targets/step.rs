//! `Controller::step` under arbitrary robots (PA10, Panda, a prismatic mix, the PA10
//! without acceleration limits), scenes (the paper's, or fuzzed obstacles, moved between
//! ticks), link radii, settings (any floats: the controller validates them), and sequences of
//! states and references — set outright (finite or not) or reached by integrating the
//! controller's own commands, so warm starts, relaxed solves and braking follow each other.
//! Every call meets the contract of `aloa_fuzz::check_step`; valid settings always build.
#![no_main]

use aloa_core::{
    Controller, ControllerSettings, Fallback, LinkGeometry, Obstacle, PcSettings, QpSettings,
    QpSolverKind, Robot, Scene, Scheme, SchemeSettings,
};
use aloa_core::scheme::CbfSettings;
use aloa_fuzz::{check_step, or, seed_urdfs, F};
use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use std::sync::OnceLock;

#[derive(Arbitrary, Debug)]
struct ObstacleSpec {
    kind: u8,
    a: [F; 3],
    b: [F; 3],
    size: F,
}

#[derive(Arbitrary, Debug)]
enum SceneSpec {
    Empty,
    Window,
    Point,
    Both,
    Custom(Vec<ObstacleSpec>),
}

#[derive(Arbitrary, Debug)]
struct SettingsSpec {
    /// 0: ALOA, 1: MAN, 2: cbf.
    scheme: u8,
    solver: u8,
    alpha: Option<F>,
    beta: Option<F>,
    kp: Option<F>,
    kv: Option<F>,
    margin: Option<F>,
    d_inner: Option<F>,
    d_outer: Option<F>,
    tol: Option<F>,
    max_iter: Option<u16>,
    polish: bool,
    polish_every: Option<u8>,
    polish_max_steps: Option<u8>,
    check_every: Option<u8>,
    infeasibility_tol: Option<F>,
    brake: bool,
    relax_weight: Option<F>,
    radii: Option<Vec<F>>,
    /// The cbf scheme's coefficients and the control period it plans with.
    barrier_rate: Option<F>,
    brake_fraction: Option<F>,
    barrier_margin: Option<F>,
    damping: Option<F>,
    posture: Option<F>,
    dt: Option<F>,
}

// Decoded once per input and kept in a short Vec: boxing the large variant buys nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Arbitrary, Debug)]
enum Tick {
    /// A state and reference set outright: offsets from home and from the tip.
    Set {
        q: [Option<F>; 8],
        dq: [Option<F>; 8],
        r: [Option<F>; 3],
        dr: [Option<F>; 3],
        ddr: [Option<F>; 3],
    },
    /// `steps` ticks closed-loop: integrate the commands with `dt`, chasing a reference
    /// that moves with constant acceleration `ddr` from the current one.
    Run {
        steps: u8,
        dt: F,
        ddr: [F; 3],
    },
    /// Move an obstacle (the pose may be non-finite: the scene refuses it).
    Move {
        obstacle: u8,
        t: [F; 3],
        rot: [F; 4],
    },
    /// A call with the wrong array lengths: an error, nothing else.
    WrongSize {
        q_len: u8,
        dq_len: u8,
    },
    Reset,
}

#[derive(Arbitrary, Debug)]
struct Input {
    robot: u8,
    scene: SceneSpec,
    settings: SettingsSpec,
    ticks: Vec<Tick>,
}

fn robots() -> &'static [Robot; 4] {
    static ROBOTS: OnceLock<[Robot; 4]> = OnceLock::new();
    ROBOTS.get_or_init(|| {
        seed_urdfs().map(|text| Robot::from_urdf_str(&text, None, None).expect("seed URDFs load"))
    })
}

fn point(v: &[F; 3]) -> Point3<f64> {
    Point3::new(v[0].get(), v[1].get(), v[2].get())
}

fn obstacle(spec: &ObstacleSpec) -> Option<Obstacle> {
    let (a, b, s) = (point(&spec.a), point(&spec.b), spec.size.get());
    let made = match spec.kind % 7 {
        0 => Obstacle::point(a),
        1 => Obstacle::segment(a, b),
        2 => Obstacle::sphere(a, s),
        3 => Obstacle::capsule(a, b, s),
        4 => Obstacle::cuboid(Isometry3::translation(a.x, a.y, a.z), b.coords),
        5 => Obstacle::window(vec![
            a,
            b,
            Point3::new(b.x, a.y, s),
            Point3::new(a.x, b.y, s),
        ]),
        _ => Obstacle::convex_hull(vec![
            a,
            b,
            Point3::new(s, a.y, b.z),
            Point3::new(a.x, s, b.z),
        ]),
    };
    made.ok()
}

fn scene(spec: &SceneSpec) -> Scene {
    match spec {
        SceneSpec::Empty => Scene::default(),
        SceneSpec::Window => Scene::paper_window(),
        SceneSpec::Point => Scene::paper_point(),
        SceneSpec::Both => {
            let mut obstacles = Scene::paper_window().obstacles().to_vec();
            obstacles.extend_from_slice(Scene::paper_point().obstacles());
            Scene::new(obstacles)
        }
        SceneSpec::Custom(specs) => Scene::new(specs.iter().take(4).filter_map(obstacle).collect()),
    }
}

fn settings(s: &SettingsSpec) -> ControllerSettings {
    let d = SchemeSettings::default();
    let defaults = ControllerSettings::default();
    let (p, c) = (defaults.qp.pc, defaults.cbf);
    ControllerSettings {
        scheme: match s.scheme % 3 {
            0 => Scheme::Aloa,
            1 => Scheme::Man,
            _ => Scheme::Cbf,
        },
        // Clarabel is the slow cross-check: one input in eight.
        solver: if s.solver.is_multiple_of(8) {
            QpSolverKind::Clarabel
        } else {
            QpSolverKind::Pc
        },
        coefficients: SchemeSettings {
            alpha: or(s.alpha, d.alpha),
            beta: or(s.beta, d.beta),
            kp: or(s.kp, d.kp),
            kv: or(s.kv, d.kv),
            margin: or(s.margin, d.margin),
            d_inner: or(s.d_inner, d.d_inner),
            d_outer: or(s.d_outer, d.d_outer),
        },
        qp: QpSettings {
            pc: PcSettings {
                tol: or(s.tol, p.tol),
                // The cap bounds a step's work (twice it with the relaxed QP): 1000 keeps an
                // unsolvable step of the plain eq.-19 iteration (polish off) to milliseconds.
                max_iter: s.max_iter.map_or(p.max_iter, u32::from).min(1000),
                polish: s.polish,
                polish_every: s.polish_every.map_or(p.polish_every, u32::from),
                polish_max_steps: s.polish_max_steps.map_or(p.polish_max_steps, u32::from),
                check_every: s.check_every.map_or(p.check_every, u32::from),
                infeasibility_tol: or(s.infeasibility_tol, p.infeasibility_tol),
                ..p
            },
            ..QpSettings::default()
        },
        on_failure: if s.brake {
            Fallback::Brake
        } else {
            Fallback::RelaxTracking
        },
        relax_weight: or(s.relax_weight, 1e6),
        cbf: CbfSettings {
            barrier_rate: or(s.barrier_rate, c.barrier_rate),
            brake_fraction: or(s.brake_fraction, c.brake_fraction),
            barrier_margin: or(s.barrier_margin, c.barrier_margin),
            damping: or(s.damping, c.damping),
            posture: or(s.posture, c.posture),
            d_self: c.d_self,
        },
        dt: or(s.dt, defaults.dt),
        self_collision: defaults.self_collision,
        // A time budget would make a run depend on the machine's speed: not fuzzed.
        deadline_us: None,
    }
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fuzz_target!(|input: Input| {
    let robot = &robots()[input.robot as usize % 4];
    let n = robot.dof();
    let scene = scene(&input.scene);
    let settings = settings(&input.settings);
    let mut links = LinkGeometry::segments(robot);
    if let Some(radii) = &input.settings.radii {
        let radii: Vec<f64> = radii.iter().map(|r| r.get()).collect();
        links = links.clone().with_radii(&radii).unwrap_or(links);
    }
    // Valid: in range, (but for MAN, which has no bounds) a margin that leaves room in
    // every joint, and for cbf finite acceleration limits.
    let valid = settings.validate().is_ok()
        && (settings.scheme == Scheme::Man || settings.coefficients.validate_for(robot).is_ok())
        && (settings.scheme != Scheme::Cbf
            || robot.require_finite_acceleration_limits("cbf").is_ok());
    let mut ctrl = match Controller::with_links(robot, &scene, links, settings) {
        Ok(c) => c,
        Err(e) => {
            assert!(!valid, "valid settings were refused: {e}");
            return;
        }
    };
    let mut q: Vec<f64> = robot.home().iter().copied().collect();
    let mut dq = vec![0.0; n];
    let tip0 = ctrl.kinematics_at(&q).tip_position().coords;
    let (mut r, mut dr, mut ddr) = (tip0, Vector3::zeros(), Vector3::zeros());
    let mut budget = 200usize; // steps per input, to keep one input well under a second
    for tick in input.ticks.iter().take(32) {
        match tick {
            Tick::Set {
                q: dqs,
                dq: v,
                r: rr,
                dr: vr,
                ddr: ar,
            } => {
                let home = robot.home();
                for i in 0..n {
                    q[i] = home[i] + or(dqs[i], 0.0);
                    dq[i] = or(v[i], 0.0);
                }
                r = tip0 + Vector3::from_fn(|i, _| or(rr[i], 0.0));
                dr = Vector3::from_fn(|i, _| or(vr[i], 0.0));
                ddr = Vector3::from_fn(|i, _| or(ar[i], 0.0));
                let out = ctrl.step(&q, &dq, &r, &dr, &ddr).expect("sizes are right");
                let ok = finite(&q)
                    && finite(&dq)
                    && finite(r.as_slice())
                    && finite(dr.as_slice())
                    && finite(ddr.as_slice());
                check_step(&ctrl, ok, &out);
                budget = budget.saturating_sub(1);
            }
            Tick::Run { steps, dt, ddr: a } => {
                let dt = dt.get();
                let a = Vector3::from_fn(|i, _| a[i].get());
                for _ in 0..(*steps as usize % 64).min(budget) {
                    let out = ctrl.step(&q, &dq, &r, &dr, &a).expect("sizes are right");
                    let ok = finite(&q)
                        && finite(&dq)
                        && finite(r.as_slice())
                        && finite(dr.as_slice())
                        && finite(a.as_slice());
                    check_step(&ctrl, ok, &out);
                    let ddq = ctrl.ddq();
                    for i in 0..n {
                        q[i] += dq[i] * dt + 0.5 * ddq[i] * dt * dt;
                        dq[i] += ddq[i] * dt;
                    }
                    r += dr * dt + 0.5 * a * dt * dt;
                    dr += a * dt;
                    ddr = a;
                    budget -= 1;
                }
            }
            Tick::Move { obstacle, t, rot } => {
                if ctrl.scene().is_empty() {
                    continue;
                }
                let i = *obstacle as usize % ctrl.scene().len();
                let quat = Quaternion::new(rot[0].get(), rot[1].get(), rot[2].get(), rot[3].get());
                let pose = Isometry3::from_parts(
                    Translation3::new(t[0].get(), t[1].get(), t[2].get()),
                    UnitQuaternion::new_normalize(quat),
                );
                let _ = ctrl.scene_mut().set_pose(i, pose);
            }
            Tick::WrongSize { q_len, dq_len } => {
                let (a, b) = (*q_len as usize % 12, *dq_len as usize % 12);
                let res = ctrl.step(&vec![0.0; a], &vec![0.0; b], &r, &dr, &ddr);
                assert_eq!(res.is_err(), a != n || b != n);
                if let Ok(out) = res {
                    check_step(
                        &ctrl,
                        finite(r.as_slice()) && finite(dr.as_slice()) && finite(ddr.as_slice()),
                        &out,
                    );
                }
            }
            Tick::Reset => ctrl.reset(),
        }
        if budget == 0 {
            break;
        }
    }
});
