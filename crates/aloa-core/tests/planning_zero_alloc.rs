//! After construction the planning workspaces allocate nothing: a state check, a state
//! decision, a certificate (bisections included), the planner's motion check and a
//! trajectory sample.

mod common;

use aloa_core::planning::{
    CertifySettings, CheckerSettings, JointTrajectory, MotionValidator, StateChecker,
};
use aloa_core::LimitsUpdate;
use common::alloc_counter::{allocations_during, Counting};
use common::planning::{arms, random_scene};
use common::Rng;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn checks_certificates_and_samples_allocate_nothing() {
    let mut rng = Rng::new(5);
    for (name, robot) in arms() {
        let scene = random_scene(&mut rng, 5, 0.6);
        let checker = StateChecker::new(&robot, &scene, CheckerSettings::default()).unwrap();
        let mut validator = MotionValidator::new(checker, CertifySettings::default()).unwrap();
        let q0 = robot.home().as_slice().to_vec();
        let q1: Vec<f64> = q0.iter().map(|x| x + 0.3).collect();
        // Warm up once (the first compute fills the distance workspace's caches).
        let _ = validator.certify(&q0, &q1).unwrap();
        let far: Vec<f64> = q1.iter().map(|x| x + 0.7).collect();
        let mut evaluations = 0;
        let n = allocations_during(|| {
            for _ in 0..3 {
                let _ = validator.checker_mut().check(&q0).unwrap();
                let _ = validator.checker_mut().is_valid(&q1);
                evaluations += validator.certify(&q0, &q1).unwrap().evaluations;
                // The planner's two calls, uncached.
                let _ = validator.is_valid(&far);
                let _ = validator.check_motion(&q1, &far);
            }
        });
        assert_eq!(
            n, 0,
            "{name}: {n} allocations over {evaluations} evaluations"
        );
        let k = robot.dof();
        let limited = robot
            .clone()
            .with_limits(&LimitsUpdate {
                ddq_max: Some(vec![5.0; k]),
                ..LimitsUpdate::default()
            })
            .unwrap();
        let traj =
            JointTrajectory::through(&[q0.clone(), q1.clone()], limited.limits(), None).unwrap();
        let (mut q, mut dq, mut ddq) = (vec![0.0; k], vec![0.0; k], vec![0.0; k]);
        let n = allocations_during(|| {
            for i in 0..100 {
                traj.sample(i as f64 * 0.01, &mut q, &mut dq, &mut ddq)
                    .unwrap();
            }
        });
        assert_eq!(n, 0, "{name}: sampling allocated");
    }
}
