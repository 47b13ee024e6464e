//! The scenes and state sequences on which a `cbf` step is timed against an `aloa` step
//! (the criterion group `cbf` and the `cbf_step_ratio` example): fig3 (window) and fig7
//! (point) at 1 kHz, and a campaign scene (three spheres near the PA10's circle, one cutting
//! into it) at 100 Hz. Each scheme replays its own run's states in order, so the warm start
//! sees what it sees in a run.

use aloa_core::campaign::{CampaignPath, CampaignSpec, SceneSpec};
use aloa_core::{
    scenario, simulate, Campaign, Controller, ControllerSettings, LinkGeometry, Path, PathPoint,
    PlanarCurve, Robot, Scene, Scheme, SimOptions,
};
use std::sync::Arc;

/// A run's states `(q, dq)` with the reference at each.
pub type States = Vec<(Vec<f64>, Vec<f64>, PathPoint)>;

/// One timed scene: its name, obstacles, path and control period (s).
pub struct Case {
    pub name: &'static str,
    pub scene: Scene,
    pub path: Box<dyn Path>,
    pub dt: f64,
}

/// The three scenes (module documentation).
pub fn cases() -> Vec<Case> {
    let fig3 = scenario("fig3").unwrap();
    let fig7 = scenario("fig7").unwrap();
    vec![
        Case {
            name: "fig3",
            scene: fig3.obstacle.scene(),
            path: Box::new(fig3.path.curve()),
            dt: 1e-3,
        },
        Case {
            name: "fig7",
            scene: fig7.obstacle.scene(),
            path: Box::new(fig7.path.curve()),
            dt: 1e-3,
        },
        Case {
            name: "campaign_3_spheres",
            scene: campaign_scene(),
            path: Box::new(PlanarCurve::circle()),
            dt: 1e-2,
        },
    ]
}

/// The controller settings a case's `scheme` runs with.
pub fn settings(scheme: Scheme, dt: f64) -> ControllerSettings {
    ControllerSettings {
        scheme,
        dt,
        ..ControllerSettings::default()
    }
}

/// The states of `scheme`'s run along `path` through `scene`, with their references.
pub fn run_states(scheme: Scheme, scene: &Scene, path: &dyn Path, dt: f64) -> States {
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

/// Scene 0 of a campaign of three-sphere scenes around the PA10's circle.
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
