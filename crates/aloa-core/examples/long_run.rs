//! One simulated hour at 1 kHz: the paper's fig3 (ALOA, circle, window) with the circle
//! traced over and over, 3.6 million control ticks through one `Controller`.
//!
//! ```sh
//! cargo run --release --example long_run                     # 60 simulated minutes, fig3
//! cargo run --release --example long_run -- 5 fig7           # 5 minutes of another scenario
//! cargo run --release --example long_run -- 60 fig3 --restart-laps
//! cargo run --release --example long_run -- 60 fig3 --cbf   # the same hour under cbf
//! ```
//!
//! Prints per simulated minute the largest tip error, the smallest link–obstacle distance,
//! the step statuses, the largest solver iteration count and the commands outside
//! `[ddq_min, ddq_max]`; at the end the number of non-finite values seen (state, command,
//! tip error), the largest excess over a q or dq limit (negative: how close the joints came
//! to one), the smallest distance of the whole run, how far the joint configuration at the
//! start of a lap has moved from the first lap's, and the resident memory (VmRSS) at the
//! start and the end. Memory is flat by
//! construction: the loop keeps only the current state and per-minute counters, and `step`
//! allocates nothing; the RSS numbers show it.
//!
//! By default the arm runs on from wherever a lap leaves it, as a real arm would. ALOA does
//! not bring the joints back (its QP penalises `ddq` only, so self-motion is never damped),
//! and the laps drift the arm into a position limit within a few laps. With `--cbf` the
//! scenario's path and obstacle run under the `cbf` scheme, whose null-space damping and
//! posture keep every lap where the first was (a cargo test runs that hour at 10 ms). With
//! `--restart-laps` every lap starts again from the home state while the controller (and
//! its solver's warm start) carries on: each lap then asks the same of it, so any change of
//! the per-minute numbers would be the controller's own drift.
//!
//! The reference restarts every lap: `phi` is periodic with zero velocity at the lap ends,
//! but the reference's acceleration flips sign there (`phi''(0) = -phi''(T)`), a finite
//! jump every 10 s that the tracking law absorbs.

use aloa_core::{integrate, scenario, Controller, Path, Robot, Scheme, StepStatus};
use std::time::Instant;

const DT: f64 = 1e-3;
const STEPS_PER_MINUTE: usize = 60_000;

/// Resident set size of this process (kB), from /proc/self/status.
fn vm_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let restart_laps = args.iter().any(|a| a == "--restart-laps");
    let cbf = args.iter().any(|a| a == "--cbf");
    let mut positional = args.iter().filter(|a| !a.starts_with("--"));
    let minutes: usize = positional
        .next()
        .map_or(60, |m| m.parse().expect("minutes: a whole number"));
    let name = positional.next().cloned().unwrap_or_else(|| "fig3".into());
    let sc = scenario(&name).expect("a scenario name, fig2 … fig9");
    assert_eq!(
        sc.scheme,
        Scheme::Aloa,
        "a long run of MAN only repeats its collisions"
    );

    let robot = Robot::pa10();
    let scene = sc.obstacle.scene();
    let mut settings = sc.settings();
    if cbf {
        settings.scheme = Scheme::Cbf;
        settings.dt = DT;
    }
    let scheme = settings.scheme;
    let mut ctrl =
        Controller::new(&robot, &scene, settings).expect("the scenario's settings are valid");
    let path = sc.path.curve();
    let lap = path.duration();
    let n = robot.dof();
    let mut q: Vec<f64> = robot.home().iter().copied().collect();
    let mut dq = vec![0.0; n];
    let start = ctrl.kinematics_at(&q).tip_position();
    let lim = robot.limits().clone();

    let rss_start = vm_rss_kb();
    let clock = Instant::now();
    println!(
        "{name}: {} / {} / {}, {minutes} simulated minutes at dt = {DT} s ({} steps), lap {lap} s, {}",
        scheme.as_str(),
        sc.path.as_str(),
        sc.obstacle.as_str(),
        minutes * STEPS_PER_MINUTE,
        if restart_laps { "every lap from home" } else { "laps run on" }
    );
    println!(
        "VmRSS at start: {} kB",
        rss_start.map_or("unknown".into(), |v| v.to_string())
    );
    println!("minute | max error (m) | min distance (m) | statuses (solved/relaxed/other) | max iterations | ddq outside limits | VmRSS (kB)");

    let mut non_finite = 0usize;
    let mut totals = [0usize; StepStatus::ALL.len()];
    let mut first_lap_q: Option<Vec<f64>> = None;
    let mut lap_drift: f64 = 0.0;
    let mut minute_errors = Vec::with_capacity(minutes);
    let mut ddq_outside_total = 0usize;
    // Largest excess over a q or dq limit (≤ 0: the closest any joint came to one), and the
    // smallest link–obstacle distance of the whole run.
    let (mut q_excess, mut dq_excess, mut min_d_total) =
        (f64::NEG_INFINITY, f64::NEG_INFINITY, f64::INFINITY);
    let steps_per_lap = (lap / DT).round() as u64;
    let mut k: u64 = 0;
    for minute in 1..=minutes {
        let (mut max_err, mut min_d, mut max_iter) = (0.0f64, f64::INFINITY, 0u32);
        let mut counts = [0usize; StepStatus::ALL.len()];
        let mut ddq_outside = 0usize;
        for _ in 0..STEPS_PER_MINUTE {
            // Exact lap time from the integer step count: no drift of the clock itself.
            let in_lap = k % steps_per_lap;
            if in_lap == 0 && restart_laps {
                q.copy_from_slice(robot.home().as_slice());
                dq.fill(0.0);
            }
            if in_lap == 0 {
                match &first_lap_q {
                    None => first_lap_q = Some(q.clone()),
                    Some(q1) => {
                        let d = q
                            .iter()
                            .zip(q1)
                            .map(|(a, b)| (a - b).abs())
                            .fold(0.0, f64::max);
                        lap_drift = lap_drift.max(d);
                    }
                }
            }
            let t = in_lap as f64 * DT;
            let reference = path.evaluate(t, &start);
            let out = ctrl
                .step(&q, &dq, &reference.r, &reference.dr, &reference.ddr)
                .expect("the state has the robot's size");
            let ddq = ctrl.ddq();
            non_finite += ddq
                .iter()
                .chain(&q)
                .chain(&dq)
                .filter(|v| !v.is_finite())
                .count();
            non_finite += usize::from(!out.tracking_error.is_finite());
            max_err = max_err.max(out.tracking_error);
            min_d = min_d.min(out.min_distance);
            max_iter = max_iter.max(out.iterations);
            let slot = StepStatus::ALL
                .iter()
                .position(|&s| s == out.status)
                .expect("a known status");
            counts[slot] += 1;
            for (i, &x) in ddq.iter().enumerate() {
                if x > lim.ddq_max[i] + 1e-9 || x < lim.ddq_min[i] - 1e-9 {
                    ddq_outside += 1;
                }
            }
            integrate(&mut q, &mut dq, ddq, DT);
            for i in 0..n {
                q_excess = q_excess.max(q[i] - lim.q_max[i]).max(lim.q_min[i] - q[i]);
                dq_excess = dq_excess
                    .max(dq[i] - lim.dq_max[i])
                    .max(lim.dq_min[i] - dq[i]);
            }
            k += 1;
        }
        for (t, c) in totals.iter_mut().zip(counts) {
            *t += c;
        }
        ddq_outside_total += ddq_outside;
        minute_errors.push(max_err);
        min_d_total = min_d_total.min(min_d);
        let other: usize = counts[2..].iter().sum();
        println!(
            "{minute:>6} | {max_err:.6e} | {min_d:.6} | {}/{}/{other} | {max_iter} | {ddq_outside} | {}",
            counts[0],
            counts[1],
            vm_rss_kb().map_or("?".into(), |v| v.to_string())
        );
    }
    let wall = clock.elapsed().as_secs_f64();
    let rss_end = vm_rss_kb();

    println!("--");
    println!(
        "steps: {k}, wall time {wall:.1} s ({:.2} µs per step)",
        wall * 1e6 / k as f64
    );
    println!("non-finite values (q, dq, ddq, tip error): {non_finite}");
    println!("commands outside [ddq_min, ddq_max]: {ddq_outside_total}");
    println!(
        "largest excess over a limit (negative: the closest to one): q {q_excess:.3e}, \
         dq {dq_excess:.3e} (rad, rad/s)"
    );
    println!("smallest link–obstacle distance: {min_d_total:.6} m");
    let statuses: Vec<String> = StepStatus::ALL
        .iter()
        .zip(totals)
        .filter(|(_, c)| *c > 0)
        .map(|(s, c)| format!("{} {c}", s.as_str()))
        .collect();
    println!("statuses: {}", statuses.join(", "));
    if let (Some(first), Some(last)) = (minute_errors.first(), minute_errors.last()) {
        let worst = minute_errors.iter().copied().fold(0.0, f64::max);
        println!("max error: first minute {first:.6e} m, last minute {last:.6e} m, worst minute {worst:.6e} m");
    }
    if !restart_laps {
        println!("largest change of q at a lap start against the first lap: {lap_drift:.3e} rad");
    }
    println!(
        "VmRSS at start: {} kB",
        rss_start.map_or("unknown".into(), |v| v.to_string())
    );
    println!(
        "VmRSS at end:   {} kB",
        rss_end.map_or("unknown".into(), |v| v.to_string())
    );
}
