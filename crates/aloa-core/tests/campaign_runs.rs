//! The campaign: scenes keep the generator's promises, a run is a pure function of the spec,
//! the scheme and the scene index (same record in any order, from any clone), the table
//! counts its runs' records, and `cbf` never penetrates nor breaks a limit on a few scenes
//! per path (the README's campaign has the full numbers).

mod common;

use aloa_core::campaign::{CampaignSpec, SceneSpec};
use aloa_core::distance::ObstacleShape;
use aloa_core::placement::placed;
use aloa_core::sim::LIMIT_TOLERANCE;
use aloa_core::{Campaign, KinematicsData, LinkGeometry, Robot, Scheme};
use nalgebra::DVector;

fn spec(scenes: usize, seed: u64) -> CampaignSpec {
    common::campaigns::pa10_paper_paths(vec![Scheme::Cbf, Scheme::Aloa], 0.01, seed, scenes)
}

#[test]
fn scenes_keep_the_generators_promises_and_depend_on_the_seed() {
    let c = Campaign::new(spec(30, 7)).unwrap();
    let s = SceneSpec::default();
    let robot = Robot::pa10();
    let mut kin = KinematicsData::new(&robot);
    let zero = DVector::zeros(robot.dof());
    aloa_core::forward_kinematics(&robot, &mut kin, robot.home().as_view(), zero.as_view());
    let start = placed(&LinkGeometry::segments(&robot), &kin).unwrap();
    for i in 0..30 {
        let scene = c.scene(i);
        assert!(
            (s.spheres.0..=s.spheres.1).contains(&scene.len()),
            "scene {i}"
        );
        for o in scene.obstacles() {
            match o.shape() {
                ObstacleShape::Sphere { radius } => {
                    assert!(*radius >= s.radius.0 && *radius <= s.radius.1)
                }
                other => panic!("scene {i}: {other:?}"),
            }
            let gap = start
                .iter()
                .map(|l| o.distance(l))
                .fold(f64::INFINITY, f64::min);
            assert!(gap > s.start_clearance, "scene {i}: {gap} from the start");
        }
        // The same index, the same scene; another seed, another one.
        let again = c.scene(i);
        assert_eq!(again.obstacles()[0].pose(), scene.obstacles()[0].pose());
    }
    let other = Campaign::new(spec(30, 8)).unwrap();
    let moved = (0..30)
        .filter(|&i| other.scene(i).obstacles()[0].pose() != c.scene(i).obstacles()[0].pose());
    assert_eq!(moved.count(), 30);
}

#[test]
fn a_run_is_a_pure_function_of_spec_scheme_and_scene() {
    let c = Campaign::new(spec(6, 1)).unwrap();
    let clone = c.clone();
    for &(scheme, scene) in &[(Scheme::Cbf, 4), (Scheme::Aloa, 2), (Scheme::Cbf, 0)] {
        let a = c.run(scheme, scene).unwrap();
        let b = clone.run(scheme, scene).unwrap();
        let strip = |mut o: aloa_core::RunOutcome| {
            o.wall_time = 0.0;
            o
        };
        assert_eq!(strip(a), strip(b));
        assert_eq!((a.scene, a.path, a.scheme), (scene, scene % 3, scheme));
    }
    assert!(
        c.run(Scheme::Man, 0).is_err(),
        "not one of the campaign's schemes"
    );
}

#[test]
fn the_table_counts_its_runs_and_cbf_is_safe_on_a_few_scenes() {
    let c = Campaign::new(spec(9, 0)).unwrap();
    let result = c.run_all(None).unwrap();
    assert_eq!(result.outcomes.len(), 18);
    let table = c.table(&result.outcomes);
    let d_inner = c.spec().settings.coefficients.d_inner;
    for row in &table.rows {
        let runs: Vec<_> = result
            .outcomes
            .iter()
            .filter(|o| o.scheme == row.scheme)
            .collect();
        let share = |f: &dyn Fn(&aloa_core::RunOutcome) -> bool| {
            runs.iter().filter(|o| f(o)).count() as f64 / runs.len() as f64
        };
        assert_eq!(row.runs, 9);
        assert_eq!(row.penetrated, share(&|o| o.min_distance < 0.0));
        assert_eq!(row.under_inner, share(&|o| o.min_distance < d_inner));
        assert_eq!(
            row.under_half_inner,
            share(&|o| o.min_distance < 0.5 * d_inner)
        );
        assert_eq!(row.lost_track, share(&|o| o.max_error > 1e-3));
        let clear = runs.iter().filter(|o| o.free_clearance >= d_inner).count();
        assert_eq!(row.clear_runs, clear);
        let steps: f64 = runs.iter().map(|o| o.steps as f64).sum();
        let solved: f64 = runs.iter().map(|o| o.status_counts[0] as f64).sum();
        assert!((row.status_shares[0].1 - solved / steps).abs() < 1e-12);
    }
    let cbf = &table.rows[0];
    assert_eq!(cbf.scheme, Scheme::Cbf);
    assert_eq!(cbf.penetrated, 0.0);
    assert_eq!(cbf.under_inner, 0.0);
    assert_eq!(cbf.broke_limit, 0.0);
    assert!(result
        .outcomes
        .iter()
        .filter(|o| o.scheme == Scheme::Cbf)
        .all(|o| o.q_excess <= LIMIT_TOLERANCE));
    assert!(table.to_markdown().contains("| cbf | 9 |"));
}

#[test]
fn run_all_stops_when_asked_and_keeps_what_finished() {
    let c = Campaign::new(spec(4, 2)).unwrap();
    let mut stop_at_three = |done: usize, _total: usize| {
        if done == 3 {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    };
    let r = c.run_all(Some(&mut stop_at_three)).unwrap();
    assert!(r.interrupted);
    assert_eq!(r.outcomes.len(), 3);
}

fn without_wall_time(outcomes: &[aloa_core::RunOutcome]) -> Vec<aloa_core::RunOutcome> {
    outcomes
        .iter()
        .map(|o| aloa_core::RunOutcome {
            wall_time: 0.0,
            ..*o
        })
        .collect()
}

#[test]
fn run_parallel_gives_the_serial_records_in_the_serial_order() {
    let c = Campaign::new(spec(6, 5)).unwrap();
    let serial = c.run_all(None).unwrap();
    let mut calls = 0;
    let mut count = |done: usize, total: usize| {
        assert!(done <= total && total == 12);
        calls += 1;
        std::ops::ControlFlow::Continue(())
    };
    for workers in [1, 2, 3] {
        let parallel = c.run_parallel(workers, Some(&mut count)).unwrap();
        assert!(!parallel.interrupted);
        assert_eq!(
            without_wall_time(&parallel.outcomes),
            without_wall_time(&serial.outcomes),
            "{workers} workers"
        );
    }
    assert!(calls >= 3 * 12, "progress after every run");
}

#[test]
fn run_parallel_stops_when_asked_and_keeps_what_finished() {
    // 80 runs: a stop after three keeps far fewer, however the threads are scheduled.
    let c = Campaign::new(spec(40, 2)).unwrap();
    let mut seen = 0;
    let mut stop_at_three = |done: usize, _total: usize| {
        seen = done;
        if done >= 3 {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    };
    let r = c.run_parallel(2, Some(&mut stop_at_three)).unwrap();
    assert!(r.interrupted);
    // What finished is kept: what the stop saw, the runs already sent but not yet counted,
    // and the ones under way; nothing new starts.
    let kept = r.outcomes.len();
    assert!(seen >= 3 && kept >= seen, "{kept} kept, {seen} seen");
    assert!(kept < 80, "a stop keeps the rest from starting");
    // Each kept run is the serial record of the same (scene, scheme), in order.
    let schemes = &c.spec().schemes;
    let order = |o: &aloa_core::RunOutcome| {
        o.scene * schemes.len() + schemes.iter().position(|&s| s == o.scheme).unwrap()
    };
    for pair in r.outcomes.windows(2) {
        assert!(order(&pair[0]) < order(&pair[1]));
    }
    for o in &r.outcomes {
        let again = c.run(o.scheme, o.scene).unwrap();
        assert_eq!(without_wall_time(&[*o]), without_wall_time(&[again]));
    }
}
