//! Loads example-robot-data's arms with their collision meshes as convex pieces and prints,
//! per link, the pieces and their measured excess, the load time (the decomposition and
//! the self-collision pairs) and the step cost's main driver, the number of link shapes.
//!
//! `cargo run --release --example real_arms -- <share>` where `<share>` holds
//! `example-robot-data/robots` (pip's `cmeel.prefix/share`).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use aloa_core::robot::ShapeUse;
use aloa_core::{Robot, UrdfOptions};

fn main() {
    let share = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            eprintln!("usage: real_arms <share dir holding example-robot-data/robots>");
            std::process::exit(2)
        });
    let robots = share.join("example-robot-data/robots");
    let arms: [(&str, &str, Option<&str>, Option<&str>); 4] = [
        ("ur5", "ur_description/urdf/ur5_robot.urdf", None, None),
        (
            "panda",
            "panda_description/urdf/panda.urdf",
            None,
            Some("panda_hand_tcp"),
        ),
        ("xarm7", "xarm_description/urdf/xarm7.urdf", None, None),
        (
            "pr2",
            "pr2_description/urdf/pr2.urdf",
            Some("base_link"),
            Some("r_gripper_palm_link"),
        ),
    ];
    for (name, file, base, tip) in arms {
        let options = UrdfOptions {
            base_link: base.map(str::to_string),
            tip_link: tip.map(str::to_string),
            ..UrdfOptions::default()
        };
        let clock = Instant::now();
        let robot = match Robot::from_urdf_file_with(robots.join(file), &options) {
            Ok(r) => r,
            Err(e) => {
                println!("{name}: {e}");
                continue;
            }
        };
        let first = clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let _again = Robot::from_urdf_file_with(robots.join(file), &options).unwrap();
        let cached = clock.elapsed().as_secs_f64();
        let links = robot.link_geometry();
        // Per link: its pieces, their worst excess, and the excess of the hull that stands
        // for them in the self-collision pairs (a mesh cut into pieces keeps one).
        let mut per_link: BTreeMap<&str, (usize, f64, Option<f64>)> = BTreeMap::new();
        for (k, n) in links.names().iter().enumerate() {
            let e = per_link.entry(n.as_str()).or_insert((0, 0.0, None));
            let x = links.excess(k);
            if links.usage(k) == ShapeUse::SelfCollision {
                e.2 = Some(x);
                continue;
            }
            e.0 += 1;
            e.1 = if x.is_nan() { e.1 } else { e.1.max(x) };
        }
        println!(
            "{name}: dof {}, {} shapes, {} self pairs, load {first:.2} s (again, cached: {cached:.2} s)",
            robot.dof(),
            links.len(),
            robot.self_collision().pairs().len()
        );
        for (link, (pieces, excess, stand_in)) in per_link {
            let stand_in = stand_in.map_or(String::new(), |x| {
                format!(", its self-collision hull {:.1} mm", x * 1e3)
            });
            println!(
                "  {link:32} {pieces:2} pieces, excess {:.2} mm{stand_in}",
                excess * 1e3
            );
        }
        for w in robot.warnings() {
            println!("  warning: {w}");
        }
    }
}
