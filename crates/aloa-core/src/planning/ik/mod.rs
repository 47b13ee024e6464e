//! Inverse kinematics for goals: a pose goal (position and orientation, with tolerances)
//! or a position goal becomes joint goals — several, each within the joint bounds and
//! valid by the [`StateChecker`] (obstacles and self-collision), ranked by nearness to the
//! current configuration and by clearance.
//!
//! Each seed (the current `q`, the home, then seeded random configurations within the
//! bounds) runs damped least squares with Levenberg–Marquardt damping on the tip's
//! position and orientation errors: `δ = (JᵀJ + μI)⁻¹ Jᵀ e` with `e = [p* − p; ρ·log(R* Rᵀ)]`
//! and `J = [J_p; ρ·J_ω]` from [`KinematicsData`] (`ρ`:
//! [`IkSettings::orientation_scale`], metres per radian), each step clamped into the
//! bounds; `μ` halves after a step that lowers `|e|` and quadruples after one that does
//! not. A seed converges when both errors are within their tolerances.
//!
//! The outcome is the list of distinct valid solutions, cheapest first (cost
//! `|q − q_current| + w · max(0, c* − d)`, `d` the solution's obstacle distance,
//! `c*` = [`IkSettings::prefer_clearance`], `w` = [`IkSettings::clearance_weight`]), or an
//! [`IkError`] that carries the closest pose found.
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the workspace [`IkSolver`] and the search over seeds, ranked |
//! | `goal.rs` | [`IkGoal`] and its errors |
//! | `settings.rs` | [`IkSettings`] |
//! | `seeds.rs` | the seeds, in order |
//! | `descend.rs` | one seed's damped least squares |
//! | `residual.rs` | the goal's residual `e` and Jacobian `J` |
//! | `outcome.rs` | [`IkSolution`], [`IkAttempt`], [`IkError`] |

mod descend;
mod goal;
mod outcome;
mod residual;
mod seeds;
mod settings;

pub use goal::IkGoal;
pub use outcome::{IkAttempt, IkError, IkSolution};
pub use settings::{IkSettings, MAX_IK_WORK};

use super::checker::{StateChecker, StateVerdict};
use crate::campaign::rng::SplitMix64;
use crate::error::AloaError;
use crate::kinematics::KinematicsData;
use descend::Descent;
use nalgebra::{DMatrix, DVector, Matrix3xX};

/// The IK workspace: a checker, kinematics and the least-squares buffers, sized once.
#[derive(Clone, Debug)]
pub struct IkSolver {
    checker: StateChecker,
    settings: IkSettings,
    kin: KinematicsData,
    jp: Matrix3xX<f64>,
    jw: Matrix3xX<f64>,
    jac: DMatrix<f64>,
    err: DVector<f64>,
    zero: DVector<f64>,
}

impl IkSolver {
    /// A solver whose solutions `checker` validates (its bounds are the IK's bounds).
    ///
    /// # Errors
    /// Invalid settings.
    pub fn new(checker: StateChecker, settings: IkSettings) -> Result<Self, AloaError> {
        settings.validate()?;
        let robot = checker.robot();
        let n = robot.dof();
        Ok(Self {
            kin: KinematicsData::new(robot),
            jp: Matrix3xX::zeros(n),
            jw: Matrix3xX::zeros(n),
            jac: DMatrix::zeros(6, n),
            err: DVector::zeros(6),
            zero: DVector::zeros(n),
            checker,
            settings,
        })
    }

    /// The checker.
    pub fn checker(&self) -> &StateChecker {
        &self.checker
    }
    /// The checker, to move obstacles between searches.
    pub fn checker_mut(&mut self) -> &mut StateChecker {
        &mut self.checker
    }
    /// The settings.
    pub fn settings(&self) -> &IkSettings {
        &self.settings
    }

    /// The joint goals for `goal`, from `current` (module documentation). `stop` is asked
    /// between seeds; `true` ends the search with [`IkError::Interrupted`].
    ///
    /// # Errors
    /// [`IkError::Invalid`] for a bad goal or `current`; [`IkError::Unreachable`] /
    /// [`IkError::InCollision`] with the closest attempt; [`IkError::Interrupted`].
    pub fn solve(
        &mut self,
        goal: &IkGoal,
        current: &[f64],
        stop: &mut dyn FnMut() -> bool,
    ) -> Result<Vec<IkSolution>, IkError> {
        goal.validate()?;
        self.checker.check_size(current)?;
        if !current.iter().all(|x| x.is_finite()) {
            return Err(AloaError::NotFinite { what: "q" }.into());
        }
        let (lower, upper) = (self.checker.lower().to_vec(), self.checker.upper().to_vec());
        let home = self.checker.robot().home().as_slice().to_vec();
        let mut rng = SplitMix64::new(self.settings.seed);
        let total = 2 + self.settings.random_seeds;
        let mut solutions: Vec<IkSolution> = Vec::new();
        // Attempts are measured only when what they report is needed: the closest one
        // and those that reached the goal in collision only if no solution is found
        // (a colliding state's verdict needs penetration depths, the dearest queries).
        let mut closest: Option<Descent> = None;
        let mut reached_invalid: Vec<Descent> = Vec::new();
        let mut reached = 0;
        let mut tried = 0;
        for index in 0..total {
            if stop() {
                sort(&mut solutions);
                let closest = closest.map(|d| Box::new(self.attempt(d)));
                return Err(IkError::Interrupted {
                    solutions,
                    closest,
                    seeds: tried,
                });
            }
            let seed = seeds::seed(index, current, &home, &lower, &upper, &mut rng);
            tried += 1;
            let d = self.descend(goal, seed, &lower, &upper);
            let scale = self.settings.orientation_scale;
            let weighted = |d: &Descent| d.errors.0 + scale * d.errors.1;
            if closest.as_ref().is_none_or(|c| weighted(&d) < weighted(c)) {
                closest = Some(d.clone());
            }
            if !d.met {
                continue;
            }
            reached += 1;
            // Decided first, at the first margin passed; measured only if valid.
            let verdict = self.checker.measure_if_valid(&d.q, self.checker_cutoff());
            let Some(verdict) = verdict.filter(StateVerdict::is_valid) else {
                if solutions.is_empty() {
                    reached_invalid.push(d);
                }
                continue;
            };
            let joint_distance = distance(&d.q, current);
            let shortfall = (self.settings.prefer_clearance - verdict.min_distance).max(0.0);
            let solution = IkSolution {
                cost: joint_distance + self.settings.clearance_weight * shortfall,
                q: d.q,
                position_error: d.errors.0,
                angle_error: d.errors.1,
                joint_distance,
                verdict,
                seed_index: index,
            };
            match solutions
                .iter_mut()
                .find(|s| distance(&s.q, &solution.q) < self.settings.distinct)
            {
                Some(same) if solution.cost < same.cost => *same = solution,
                Some(_) => {}
                None => solutions.push(solution),
            }
            if solutions.len() >= self.settings.max_solutions {
                break;
            }
        }
        if !solutions.is_empty() {
            sort(&mut solutions);
            return Ok(solutions);
        }
        // The clearest of the attempts that reached the goal in collision.
        let mut clearest: Option<(f64, IkAttempt)> = None;
        for d in reached_invalid {
            let attempt = self.attempt(d);
            let (v, s) = (&attempt.verdict, self.checker.settings());
            let slack = (v.min_distance - s.clearance)
                .min(v.min_self_distance - s.self_clearance)
                .min(v.limit_slack);
            if clearest.as_ref().is_none_or(|(best, _)| slack > *best) {
                clearest = Some((slack, attempt));
            }
        }
        if let Some((_, closest)) = clearest {
            return Err(IkError::InCollision {
                closest: Box::new(closest),
                reached,
            });
        }
        match closest {
            Some(closest) => Err(IkError::Unreachable {
                closest: Box::new(self.attempt(closest)),
                seeds: tried,
            }),
            None => Err(AloaError::InvalidSetting {
                name: "random_seeds",
                reason: "no seed was tried".into(),
            }
            .into()),
        }
    }

    /// The attempt `d`, with the checker's verdict at its `q` measured.
    fn attempt(&mut self, d: Descent) -> IkAttempt {
        let verdict = self.checker.evaluate(&d.q, self.checker_cutoff());
        IkAttempt {
            q: d.q,
            pose: d.pose,
            position_error: d.errors.0,
            angle_error: d.errors.1,
            verdict,
        }
    }

    fn checker_cutoff(&self) -> f64 {
        let s = self.checker.settings();
        s.clearance.max(s.self_clearance)
    }
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

fn sort(solutions: &mut [IkSolution]) {
    solutions.sort_by(|a, b| a.cost.total_cmp(&b.cost));
}
