//! Group `cbf`: a `cbf` step against an `aloa` step, each replaying its own run's states in
//! order (so the warm start sees what it sees in a run), on the paper's fig3 (window) and
//! fig7 (point) at 1 kHz, and on a campaign scene (three spheres near the PA10's circle, one
//! cutting into it) at 100 Hz. The target: a `cbf` step costs at most 2× an `aloa`
//! step — compare the two functions of a scene in one run. On a machine shared with other
//! work, `cargo run --release --example cbf_step_ratio` interleaves the two instead.

#[path = "../tests/common/cbf_cases.rs"]
mod cbf_cases;

use aloa_core::{Controller, Robot, Scheme};
use cbf_cases::{cases, run_states, settings};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn cbf_vs_aloa(c: &mut Criterion) {
    let robot = Robot::pa10();
    let mut group = c.benchmark_group("cbf");
    for case in cases() {
        for scheme in [Scheme::Aloa, Scheme::Cbf] {
            let states = run_states(scheme, &case.scene, case.path.as_ref(), case.dt);
            let settings = settings(scheme, case.dt);
            group.bench_function(format!("{}_{}", case.name, scheme.as_str()), |b| {
                let mut ctrl = Controller::new(&robot, &case.scene, settings.clone()).unwrap();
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
