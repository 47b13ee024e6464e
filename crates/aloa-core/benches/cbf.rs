//! Group `cbf`: a `cbf` step against an `aloa` step, each replaying its own run's states in
//! order (so the warm start sees what it sees in a run), on the paper's fig3 (window) and
//! fig7 (point) at 1 kHz, and on a campaign scene (three spheres near the PA10's circle, one
//! cutting into it) at 100 Hz. The target: a `cbf` step costs at most 2× an `aloa`
//! step — compare the two functions of a scene in one run.

use aloa_core::campaign::{CampaignPath, CampaignSpec, SceneSpec};
use aloa_core::{
    scenario, simulate, Campaign, Controller, ControllerSettings, LinkGeometry, Path, PathPoint,
    PlanarCurve, Robot, Scene, Scheme, SimOptions,
};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::sync::Arc;

type States = Vec<(Vec<f64>, Vec<f64>, PathPoint)>;

/// The states of `scheme`'s run along `path` through `scene`, with their references.
fn run_states(scheme: Scheme, scene: &Scene, path: &dyn Path, dt: f64) -> States {
    let robot = Robot::pa10();
    let settings = ControllerSettings {
        scheme,
        ..ControllerSettings::default()
    };
    let mut ctrl = Controller::new(&robot, scene, settings).unwrap();
    let options = SimOptions {
        dt,
        ..SimOptions::default()
    };
    let traj = simulate(&mut ctrl, path, &options, None).unwrap();
    let start = ctrl.kinematics_at(robot.home().as_slice()).tip_position();
    let n = robot.dof();
    (0..traj.len())
        .map(|k| {
            (
                traj.q_at(k).to_vec(),
                traj.dq[k * n..(k + 1) * n].to_vec(),
                path.evaluate(traj.t[k], &start),
            )
        })
        .collect()
}

fn campaign_scene() -> Scene {
    let robot = Robot::pa10();
    let spec = CampaignSpec {
        links: LinkGeometry::segments(&robot),
        robot,
        paths: vec![CampaignPath {
            name: "circle".into(),
            path: Arc::new(PlanarCurve::circle()),
        }],
        schemes: vec![Scheme::Man],
        settings: ControllerSettings::default(),
        dt: 0.01,
        duration: None,
        scenes: 1,
        seed: 0,
        scene_spec: SceneSpec {
            spheres: (3, 3),
            ..SceneSpec::default()
        },
    };
    Campaign::new(spec).unwrap().scene(0)
}

fn cbf_vs_aloa(c: &mut Criterion) {
    let robot = Robot::pa10();
    let fig3 = scenario("fig3").unwrap();
    let fig7 = scenario("fig7").unwrap();
    let cases: [(&str, Scene, Box<dyn Path>, f64); 3] = [
        (
            "fig3",
            fig3.obstacle.scene(),
            Box::new(fig3.path.curve()),
            1e-3,
        ),
        (
            "fig7",
            fig7.obstacle.scene(),
            Box::new(fig7.path.curve()),
            1e-3,
        ),
        (
            "campaign_3_spheres",
            campaign_scene(),
            Box::new(PlanarCurve::circle()),
            1e-2,
        ),
    ];
    let mut group = c.benchmark_group("cbf");
    for (name, scene, path, dt) in &cases {
        for scheme in [Scheme::Aloa, Scheme::Cbf] {
            let states = run_states(scheme, scene, path.as_ref(), *dt);
            let settings = ControllerSettings {
                scheme,
                dt: *dt,
                ..ControllerSettings::default()
            };
            group.bench_function(format!("{name}_{}", scheme.as_str()), |b| {
                let mut ctrl = Controller::new(&robot, scene, settings.clone()).unwrap();
                let mut k = 0;
                b.iter(|| {
                    let (q, dq, p) = &states[k];
                    k = (k + 1) % states.len();
                    black_box(ctrl.step(q, dq, &p.r, &p.dr, &p.ddr).unwrap())
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, cbf_vs_aloa);
criterion_main!(benches);
