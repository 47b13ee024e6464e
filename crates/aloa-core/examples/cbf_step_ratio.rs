//! A `cbf` step against an `aloa` step on the scenes of the criterion group `cbf`, measured
//! so that a machine shared with other work biases neither: the two schemes take turns, a
//! chunk of 1000 steps each per round, and the ratio of each round is taken; printed are the
//! median chunk times and the median of the rounds' ratios.
//!
//! `cargo run --release --example cbf_step_ratio -- [rounds] [scene]` (default 300 rounds,
//! every scene; `scene` one of `fig3`, `fig7`, `campaign_3_spheres`).

#[path = "../tests/common/cbf_cases.rs"]
mod cbf_cases;

use aloa_core::{Controller, Robot, Scheme};
use cbf_cases::{cases, run_states, settings};
use std::hint::black_box;
use std::time::Instant;

const CHUNK: usize = 1000;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let rounds: usize = args
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300)
        .max(1);
    let only = args.next();
    let robot = Robot::pa10();
    println!(
        "| scene | aloa step (median) | cbf step (median) | ratio (median of {rounds} rounds) |"
    );
    println!("|---|---:|---:|---:|");
    for case in cases() {
        if only.as_deref().is_some_and(|o| o != case.name) {
            continue;
        }
        let schemes = [Scheme::Aloa, Scheme::Cbf];
        let states = schemes.map(|s| run_states(s, &case.scene, case.path.as_ref(), case.dt));
        let mut ctrls =
            schemes.map(|s| Controller::new(&robot, &case.scene, settings(s, case.dt)).unwrap());
        let mut next = [0usize; 2];
        let (mut aloa, mut cbf, mut ratio) = (vec![], vec![], vec![]);
        for _ in 0..rounds {
            let mut t = [0.0; 2];
            for s in 0..2 {
                let start = Instant::now();
                for _ in 0..CHUNK {
                    let (q, dq, p) = &states[s][next[s]];
                    next[s] = (next[s] + 1) % states[s].len();
                    black_box(ctrls[s].step(q, dq, &p.r, &p.dr, &p.ddr).unwrap());
                }
                t[s] = start.elapsed().as_secs_f64() * 1e6 / CHUNK as f64;
            }
            aloa.push(t[0]);
            cbf.push(t[1]);
            ratio.push(t[1] / t[0]);
        }
        println!(
            "| {} | {:.2} µs | {:.2} µs | {:.2}x |",
            case.name,
            median(&mut aloa),
            median(&mut cbf),
            median(&mut ratio)
        );
    }
}
