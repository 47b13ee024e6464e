//! The paper's eight scenarios under the `cbf` scheme beside the paper's own schemes: one
//! Markdown table, the one in the README.
//!
//! ```sh
//! cargo run --release --example scenarios_cbf             # dt = 10 ms
//! cargo run --release --example scenarios_cbf -- 0.001    # dt = 1 ms
//! ```
//!
//! Each scenario runs twice on the PA10 with its path and obstacle: with the scheme the
//! paper gives it (`scenario("figN").settings()`, unchanged) and with `scheme = cbf` and
//! otherwise the same settings. Per run: the largest tip error, the smallest and the final
//! link–obstacle distance, the first time closer than `d_inner`, the largest excess over a
//! q, dq or ddq limit, and the steps by status (those with none left out). The figures'
//! paths and obstacles pair up (fig2 and fig3: circle and window; fig4 and fig5: tricuspid
//! and window; fig6 and fig7: circle and point), so a MAN figure's `cbf` row is the same run
//! as its ALOA twin's.

use aloa_core::{simulate, Controller, ControllerSettings, Robot, Scheme, SimOptions, SCENARIOS};

fn main() {
    let dt: f64 = std::env::args()
        .nth(1)
        .map_or(0.01, |s| s.parse().expect("dt: a number of seconds"));
    let robot = Robot::pa10();
    println!("PA10 with tool, dt = {dt} s, 10 s per run");
    println!();
    println!(
        "| fig | path | obstacle | scheme | max err (m) | min d (m) | final d (m) | \
         first d < d_inner (s) | worst limit excess | steps by status |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for sc in SCENARIOS {
        for scheme in [sc.scheme, Scheme::Cbf] {
            let settings = ControllerSettings {
                scheme,
                ..sc.settings()
            };
            let mut ctrl = Controller::new(&robot, &sc.obstacle.scene(), settings)
                .expect("the paper's settings are valid");
            let options = SimOptions {
                dt,
                ..SimOptions::default()
            };
            let s = simulate(&mut ctrl, &sc.path.curve(), &options, None)
                .expect("the paper's runs are valid")
                .summary();
            let first_close = s
                .collision_intervals
                .first()
                .map_or("never".to_string(), |(t0, _)| format!("{t0:.2}"));
            let excess = s
                .q_violations
                .worst_excess
                .max(s.dq_violations.worst_excess)
                .max(s.ddq_violations.worst_excess);
            let statuses: Vec<String> = s
                .status_counts
                .iter()
                .filter(|(_, count)| *count > 0)
                .map(|(status, count)| format!("{} {count}", status.as_str()))
                .collect();
            println!(
                "| {} | {} | {} | {} | {:.3e} | {:.4} | {:.3} | {} | {} | {} |",
                &sc.name[3..],
                sc.path.as_str(),
                sc.obstacle.as_str(),
                scheme.as_str(),
                s.max_error,
                s.min_distance,
                s.final_distance,
                first_close,
                if excess > 0.0 {
                    format!("{excess:.3}")
                } else {
                    "0".to_string()
                },
                statuses.join(", ")
            );
        }
    }
}
