//! What self-collision costs at load time and per control step, on a real arm: the Panda of
//! example-robot-data with its collision meshes as convex hulls.
//!
//! ```sh
//! pip install example-robot-data
//! cargo run --release --example self_collision_cost -- <site-packages>/cmeel.prefix/share
//! ```
//!
//! Prints the time to generate the self-collision pairs (the sampled rule of
//! `robot::self_collision`, once, at load), then for `cbf` and `aloa` the median time of a
//! step with the self-collision rows on and off: blocks of 200 steps at the arm's ready
//! pose, on and off interleaved 21 times in one process so that the machine's load falls on
//! both alike. Numbers from a shared machine are noisy: read the ratio.

use aloa_core::distance::Scene;
use aloa_core::robot::MeshShape;
use aloa_core::{
    forward_kinematics, Controller, ControllerSettings, KinematicsData, LimitsUpdate, LinkGeometry,
    Robot, Scheme, UrdfOptions,
};
use nalgebra::{DVector, Vector3};
use std::time::Instant;

fn main() {
    let Some(share) = std::env::args().nth(1) else {
        eprintln!("usage: self_collision_cost <example-robot-data's share/ folder>");
        std::process::exit(2);
    };
    let urdf = format!("{share}/example-robot-data/robots/panda_description/urdf/panda.urdf");
    let options = UrdfOptions {
        meshes: MeshShape::Hull,
        package_dirs: vec![share.clone().into()],
        ..UrdfOptions::default()
    };
    let robot = Robot::from_urdf_file_with(&urdf, &options).expect("the Panda's URDF");
    let links = LinkGeometry::from_collision(&robot).expect("its collision geometry");
    let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let limits = LimitsUpdate {
        ddq_max: Some(vec![10.0; 7]),
        ..LimitsUpdate::default()
    };
    let t = Instant::now();
    let robot = robot
        .with_link_geometry(links)
        .expect("the Panda with its hulls");
    let generation = t.elapsed().as_secs_f64() * 1e3;
    // The ready pose as home gives the pairs again (a pair's distance at home decides).
    let robot = robot
        .with_limits(&limits)
        .and_then(|r| r.with_home(&ready))
        .expect("limits and home");
    println!(
        "pairs generated in {generation:.0} ms; at the ready pose {} pairs ({} left out)",
        robot.self_collision().pairs().len(),
        robot.self_collision().excluded().len(),
    );
    let scene = Scene::new(vec![]);
    let n = robot.dof();
    let q = robot.home().clone();
    let mut kin = KinematicsData::new(&robot);
    forward_kinematics(&robot, &mut kin, q.as_view(), DVector::zeros(n).as_view());
    let tip = kin.tip_position().coords;
    let z = Vector3::zeros();
    let dq = vec![0.05; n];
    for scheme in [Scheme::Cbf, Scheme::Aloa] {
        let mut controllers: Vec<Controller> = [true, false]
            .iter()
            .map(|&self_collision| {
                let settings = ControllerSettings {
                    scheme,
                    self_collision,
                    dt: 1e-2,
                    ..ControllerSettings::default()
                };
                Controller::new(&robot, &scene, settings).expect("a controller")
            })
            .collect();
        let mut times = [Vec::new(), Vec::new()];
        for _ in 0..21 {
            for (k, ctrl) in controllers.iter_mut().enumerate() {
                let t = Instant::now();
                for _ in 0..200 {
                    ctrl.step(q.as_slice(), &dq, &tip, &z, &z).expect("a step");
                }
                times[k].push(t.elapsed().as_secs_f64() / 200.0 * 1e6);
            }
        }
        for t in &mut times {
            t.sort_by(f64::total_cmp);
        }
        let (on, off) = (times[0][10], times[1][10]);
        println!(
            "{}: step {on:.1} us with the self rows, {off:.1} us without ({:.2}x)",
            scheme.as_str(),
            on / off
        );
    }
}
