//! The state validity checker: is a configuration within the joint limits and clear of the
//! obstacles and of the robot's own links — and by how much.
//!
//! [`StateChecker`] is a workspace like [`Controller`](crate::Controller): built once from
//! a robot, a scene and [`CheckerSettings`], it owns the kinematics, the placed link shapes
//! and the distance workspace, and [`check`](StateChecker::check) runs the controller's own
//! order of work — [`forward_kinematics`] → [`update_placements`] →
//! [`DistanceData::compute`] — then compares against the margins. The verdict
//! ([`StateVerdict`]) carries the numbers behind it: the smallest obstacle and self
//! distances and which pair, the joint nearest its limit, and the first violation found.

use crate::distance::{DistanceData, LinkShape, PairWithin, Scene};
use crate::error::AloaError;
use crate::kinematics::{forward_kinematics, KinematicsData};
use crate::placement::update_placements;
use crate::robot::{LinkGeometry, Robot};
use nalgebra::{DVector, DVectorView};

/// The margins a valid state keeps. Plain data with a documented default per field and a
/// [`validate`](Self::validate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckerSettings {
    /// Smallest distance (m) between any link shape and any obstacle. Default 0.01.
    pub clearance: f64,
    /// Smallest distance (m) between two of the robot's own link shapes (its
    /// self-collision pairs, [`Robot::self_collision`]). Default 0.005 (the controller's
    /// `d_self`: the hulls of a wrist are millimetres apart).
    pub self_clearance: f64,
    /// How far inside its position limits every joint stays (rad or m). Default 0: the
    /// limits themselves.
    pub joint_margin: f64,
    /// Up to this distance (m) the per-link distances that the motion certificate uses
    /// are exact; beyond it a link counts as this far away (a valid lower bound). Larger
    /// values certify longer steps at the price of more exact pair queries per state.
    /// Default 0.15.
    pub bound_cutoff: f64,
    /// Check the robot's self-collision pairs (if it has any). Default `true`.
    pub self_collision: bool,
}

impl Default for CheckerSettings {
    fn default() -> Self {
        Self {
            clearance: 0.01,
            self_clearance: 0.005,
            joint_margin: 0.0,
            bound_cutoff: 0.15,
            self_collision: true,
        }
    }
}

impl CheckerSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`AloaError::InvalidSetting`] for a negative or non-finite margin, or a
    /// `bound_cutoff` not greater than both clearances.
    pub fn validate(&self) -> Result<(), AloaError> {
        let bad = |name: &'static str, reason: &str| {
            Err(AloaError::InvalidSetting {
                name,
                reason: reason.into(),
            })
        };
        for (name, v) in [
            ("clearance", self.clearance),
            ("self_clearance", self.self_clearance),
            ("joint_margin", self.joint_margin),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, "must be finite and >= 0");
            }
        }
        if !(self.bound_cutoff.is_finite()
            && self.bound_cutoff > self.clearance
            && self.bound_cutoff > self.self_clearance)
        {
            return bad(
                "bound_cutoff",
                "must be finite and greater than clearance and self_clearance",
            );
        }
        Ok(())
    }
}

/// What makes a state invalid: the first violation found, in the order not finite → joint
/// limit → obstacle → self-collision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Violation {
    /// The state is valid.
    None,
    /// A joint value is NaN or infinite.
    NotFinite,
    /// Variable `variable` is at `value`, outside `[lower, upper]` (the limits less the
    /// joint margin).
    JointLimit {
        variable: usize,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// Link shape `link` is `distance` from obstacle `obstacle`, below the clearance.
    Obstacle {
        link: usize,
        obstacle: usize,
        distance: f64,
    },
    /// Link shapes `link < other_link` are `distance` apart, below the self clearance.
    SelfCollision {
        link: usize,
        other_link: usize,
        distance: f64,
    },
}

impl Violation {
    /// A short name: `"none"`, `"not_finite"`, `"joint_limit"`, `"obstacle"`,
    /// `"self_collision"`.
    pub const fn as_str(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::NotFinite => "not_finite",
            Self::JointLimit { .. } => "joint_limit",
            Self::Obstacle { .. } => "obstacle",
            Self::SelfCollision { .. } => "self_collision",
        }
    }
}

/// A state's verdict and the numbers behind it. `Copy`: no allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateVerdict {
    /// The first violation found ([`Violation::None`] when valid).
    pub violation: Violation,
    /// Smallest signed distance between a link shape and an obstacle (exact, all pairs);
    /// `f64::INFINITY` without obstacles, NaN if not computed (a non-finite state).
    pub min_distance: f64,
    /// `(link, obstacle)` of that distance.
    pub nearest: Option<(usize, usize)>,
    /// Smallest signed distance between two self-collision pairs' shapes (exact);
    /// `f64::INFINITY` without self pairs.
    pub min_self_distance: f64,
    /// `(link, other_link)` of that distance.
    pub nearest_self: Option<(usize, usize)>,
    /// Smallest distance of a variable from its bounds (the limits less the joint
    /// margin), negative outside; `f64::INFINITY` without finite limits.
    pub limit_slack: f64,
    /// The variable of that slack.
    pub limit_variable: Option<usize>,
}

impl StateVerdict {
    /// `true` if no margin is violated.
    pub fn is_valid(&self) -> bool {
        self.violation == Violation::None
    }

    pub(crate) fn not_finite() -> Self {
        Self {
            violation: Violation::NotFinite,
            min_distance: f64::NAN,
            nearest: None,
            min_self_distance: f64::NAN,
            nearest_self: None,
            limit_slack: f64::NAN,
            limit_variable: None,
        }
    }
}

/// The state validity checker. See the module documentation.
#[derive(Clone, Debug)]
pub struct StateChecker {
    robot: Robot,
    scene: Scene,
    links: LinkGeometry,
    settings: CheckerSettings,
    kin: KinematicsData,
    distances: DistanceData,
    placed: Vec<LinkShape>,
    /// The position limits less the joint margin.
    lower: Vec<f64>,
    upper: Vec<f64>,
    zero: DVector<f64>,
}

impl StateChecker {
    /// A checker of `robot`'s link shapes ([`Robot::link_geometry`]) against `scene` and,
    /// if the robot checks self-collision and `settings.self_collision` is on, against
    /// each other.
    ///
    /// # Errors
    /// Invalid settings ([`CheckerSettings::validate`]), a joint margin that leaves a
    /// joint no range, or buffers that cannot be allocated.
    pub fn new(robot: &Robot, scene: &Scene, settings: CheckerSettings) -> Result<Self, AloaError> {
        settings.validate()?;
        let links = robot.link_geometry().clone();
        links.check(robot.n_bodies())?;
        let self_pairs = if settings.self_collision {
            robot.self_collision().pairs()
        } else {
            &[]
        };
        let distances = DistanceData::with_selection(
            links.len(),
            scene,
            crate::distance::PairSelection::uncapped(),
        )?
        .with_self_pairs(self_pairs)?;
        let lim = robot.limits();
        let m = settings.joint_margin;
        let lower: Vec<f64> = lim.q_min.iter().map(|q| q + m).collect();
        let upper: Vec<f64> = lim.q_max.iter().map(|q| q - m).collect();
        if let Some(i) = (0..lower.len()).find(|&i| lower[i] > upper[i]) {
            return Err(AloaError::InvalidSetting {
                name: "joint_margin",
                reason: format!(
                    "{m} leaves joint `{}` no range ([{}, {}])",
                    robot.joint_names().nth(i).unwrap_or("?"),
                    lim.q_min[i],
                    lim.q_max[i]
                ),
            });
        }
        Ok(Self {
            robot: robot.clone(),
            scene: scene.clone(),
            placed: links.shapes().to_vec(),
            links,
            settings,
            kin: KinematicsData::new(robot),
            distances,
            lower,
            upper,
            zero: DVector::zeros(robot.dof()),
        })
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }
    /// The obstacles.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    /// The obstacles, to move them between checks ([`Scene::set_pose`]).
    pub fn scene_mut(&mut self) -> &mut Scene {
        &mut self.scene
    }
    /// The link shapes checked.
    pub fn link_geometry(&self) -> &LinkGeometry {
        &self.links
    }
    /// The margins.
    pub fn settings(&self) -> &CheckerSettings {
        &self.settings
    }
    /// The lower bound of each variable: its limit plus the joint margin.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }
    /// The upper bound of each variable: its limit less the joint margin.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
    /// The distances of the last check (pairs below the cutoff used, exact minima).
    pub fn distances(&self) -> &DistanceData {
        &self.distances
    }
    /// The kinematics of the last check.
    pub fn kinematics(&self) -> &KinematicsData {
        &self.kin
    }
    /// The link shapes at the last check's configuration (world frame).
    pub fn placed_links(&self) -> &[LinkShape] {
        &self.placed
    }

    /// The verdict on configuration `q`.
    ///
    /// # Errors
    /// Only [`AloaError::SizeMismatch`] when `q` does not have [`Robot::dof`] entries; a
    /// non-finite `q` is a verdict ([`Violation::NotFinite`]).
    ///
    /// # Performance
    /// One controller distance pass (kinematics, placements, distances with the
    /// clearance as cutoff); no allocation.
    pub fn check(&mut self, q: &[f64]) -> Result<StateVerdict, AloaError> {
        self.check_size(q)?;
        let cutoff = self.settings.clearance.max(self.settings.self_clearance);
        Ok(self.evaluate(q, cutoff))
    }

    /// `true` if `q` is valid (a wrong size is not): the verdict of [`check`](Self::check)
    /// without its numbers, decided at the first margin passed.
    ///
    /// # Performance
    /// No kinematics for a state outside the joint limits; otherwise the kinematics, the
    /// placements and [`DistanceData::first_pair_within`] (no exact distance, no
    /// penetration depth); no allocation.
    pub fn is_valid(&mut self, q: &[f64]) -> bool {
        self.check_size(q).is_ok() && self.decide(q)
    }

    pub(crate) fn check_size(&self, q: &[f64]) -> Result<(), AloaError> {
        if q.len() != self.robot.dof() {
            return Err(AloaError::SizeMismatch {
                what: "q",
                expected: self.robot.dof(),
                got: q.len(),
            });
        }
        Ok(())
    }

    /// The verdict on `q` (of the right size), with the pairs below `cutoff` listed in
    /// [`distances`](Self::distances).
    pub(crate) fn evaluate(&mut self, q: &[f64], cutoff: f64) -> StateVerdict {
        match self.place(q) {
            Some(limits) => self.measure(limits, cutoff),
            None => StateVerdict::not_finite(),
        }
    }

    /// `true` if `q` (of the right size) keeps every margin: the joint limits first (no
    /// kinematics for a state outside them), then [`DistanceData::first_pair_within`],
    /// which stops at the first pair closer than its margin and measures no distance
    /// exactly. The same answer as [`evaluate`](Self::evaluate)`(q, …).is_valid()` up to
    /// GJK's tolerance at the margin, where this one says invalid.
    pub(crate) fn decide(&mut self, q: &[f64]) -> bool {
        self.place_if_valid(q).is_some()
    }

    /// The verdict on `q` (of the right size) if [`decide`](Self::decide) finds it valid,
    /// measured with `cutoff` at the one placement; `None` without measuring if not.
    pub(crate) fn measure_if_valid(&mut self, q: &[f64], cutoff: f64) -> Option<StateVerdict> {
        self.place_if_valid(q)
            .map(|limits| self.measure(limits, cutoff))
    }

    /// [`decide`](Self::decide), leaving `q` placed and its limit scan to measure.
    fn place_if_valid(&mut self, q: &[f64]) -> Option<LimitScan> {
        // The limits before the kinematics (NaN is outside them; `place` refuses the
        // rest of what is not finite), so that a state outside them is never placed.
        let inside = q
            .iter()
            .enumerate()
            .all(|(i, &x)| x >= self.lower[i] && x <= self.upper[i]);
        if !inside {
            return None;
        }
        self.place(q).filter(|_| self.placed_violation().is_none())
    }

    /// The first margin passed at the placed configuration, if any, found by
    /// [`DistanceData::first_pair_within`]: its pair, with the distance not measured
    /// (NaN). A placement the distances refuse is [`Violation::NotFinite`].
    pub(crate) fn placed_violation(&self) -> Option<Violation> {
        let found = self.distances.first_pair_within(
            &self.scene,
            &self.placed,
            self.settings.clearance,
            self.settings.self_clearance,
        );
        match found {
            Ok(None) => None,
            Ok(Some(PairWithin::Obstacle { link, obstacle })) => Some(Violation::Obstacle {
                link,
                obstacle,
                distance: f64::NAN,
            }),
            Ok(Some(PairWithin::SelfPair { link, other_link })) => Some(Violation::SelfCollision {
                link,
                other_link,
                distance: f64::NAN,
            }),
            Err(_) => Some(Violation::NotFinite),
        }
    }

    /// Places the link shapes at `q` (of the right size) and scans the joint limits;
    /// `None` when `q` or the placement is not finite.
    pub(crate) fn place(&mut self, q: &[f64]) -> Option<LimitScan> {
        if !q.iter().all(|x| x.is_finite()) {
            return None;
        }
        let n = self.robot.dof();
        let mut scan = LimitScan {
            slack: f64::INFINITY,
            slack_at: None,
            violation: None,
        };
        for (i, &x) in q.iter().enumerate() {
            let s = (x - self.lower[i]).min(self.upper[i] - x);
            if s < scan.slack {
                scan.slack = s;
                scan.slack_at = Some(i);
            }
            if s < 0.0 && scan.violation.is_none() {
                scan.violation = Some(Violation::JointLimit {
                    variable: i,
                    value: x,
                    lower: self.lower[i],
                    upper: self.upper[i],
                });
            }
        }
        forward_kinematics(
            &self.robot,
            &mut self.kin,
            DVectorView::from_slice(q, n),
            self.zero.as_view(),
        );
        // Finite joints give finite shapes; only a model beyond the working range fails.
        update_placements(&self.links, &self.kin, &mut self.placed)
            .is_ok()
            .then_some(scan)
    }

    /// The verdict at the placed configuration, with the pairs below `cutoff` listed.
    pub(crate) fn measure(&mut self, limits: LimitScan, cutoff: f64) -> StateVerdict {
        if self
            .distances
            .compute(&self.scene, &self.placed, cutoff)
            .is_err()
        {
            return StateVerdict::not_finite();
        }
        let d = &self.distances;
        let nearest = d.min_pair().map(|p| (p.link, p.obstacle));
        let nearest_self = d
            .min_self_pair()
            .and_then(|p| p.other_link.map(|o| (p.link, o)));
        let (min_distance, min_self_distance) = (d.min_distance(), d.min_self_distance());
        let violation = if let Some(v) = limits.violation {
            v
        } else if min_distance < self.settings.clearance {
            let (link, obstacle) = nearest.unwrap_or((0, 0));
            Violation::Obstacle {
                link,
                obstacle,
                distance: min_distance,
            }
        } else if min_self_distance < self.settings.self_clearance {
            let (link, other_link) = nearest_self.unwrap_or((0, 0));
            Violation::SelfCollision {
                link,
                other_link,
                distance: min_self_distance,
            }
        } else {
            Violation::None
        };
        StateVerdict {
            violation,
            min_distance,
            nearest,
            min_self_distance,
            nearest_self,
            limit_slack: limits.slack,
            limit_variable: limits.slack_at,
        }
    }
}

/// The joint limits at one state: the smallest slack, its variable, and the first limit
/// passed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LimitScan {
    slack: f64,
    slack_at: Option<usize>,
    pub(crate) violation: Option<Violation>,
}

impl LimitScan {
    /// The verdict of a state found invalid by `violation` without measuring its
    /// distances (NaN): the joint-limit numbers are this scan's.
    pub(crate) fn unmeasured(&self, violation: Violation) -> StateVerdict {
        StateVerdict {
            violation,
            min_distance: f64::NAN,
            nearest: None,
            min_self_distance: f64::NAN,
            nearest_self: None,
            limit_slack: self.slack,
            limit_variable: self.slack_at,
        }
    }
}
