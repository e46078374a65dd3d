//! The one entry point shared by every retargeting method.
//!
//! ```text
//! retarget(&Robot, &Demonstration, &Options, &mut dyn Observer) -> Result<Outcome, RetargetError>
//! ```
//!
//! Errors are for bad input (and bugs); not converging or not becoming feasible is an [`Outcome`]
//! whose [`Feasibility`] says so, with diagnostics in its history. The observer receives progress
//! (round, stage, cost) and is asked between iterations whether to stop; a stopped run returns an
//! outcome with [`Status::Cancelled`].

pub mod assess;
pub mod dmp_method;
pub mod reach;

use serde::{Deserialize, Serialize};

use crate::demo::Demonstration;

/// Which method produces the trajectory.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The paper's leader-follower DMPs with the three-step optimisation (Section III).
    #[default]
    Dmp,
    /// Direct mapping: nullspace IK on the demonstration as given (Section IV-A).
    PureIk,
    /// Elbow and wrist scaled about each shoulder by the link-length ratio, then IK.
    PositionScaling,
    /// Affine deformation of the human joint trajectories.
    Affine,
}

impl Method {
    pub const ALL: [Method; 4] = [
        Method::Dmp,
        Method::PureIk,
        Method::PositionScaling,
        Method::Affine,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Method::Dmp => "dmp",
            Method::PureIk => "pure-ik",
            Method::PositionScaling => "position-scaling",
            Method::Affine => "affine",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::ALL
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| {
                format!(
                    "unknown method {s:?}; expected one of dmp, pure-ik, position-scaling, affine"
                )
            })
    }
}

/// The stage of a run, as reported to the observer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    Preprocess,
    LearnDmp,
    /// Step 1: joint-trajectory optimisation.
    JointTrajectory,
    /// Step 2: shift of the DMP starts and goals by the mean tracking error.
    ShiftStartsGoals,
    /// Step 3: optimisation of the starts and goals (Eq. 5-7).
    OptimiseStartsGoals,
    /// Dense feasibility check of a round's trajectory.
    Check,
    /// Time parameterisation under the velocity limits.
    Timing,
    Done,
}

/// A progress report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Round of the three-step loop, from 1 (0 before the loop).
    pub round: usize,
    pub stage: Stage,
    /// Iteration within the stage.
    pub iteration: usize,
    /// The stage's current cost.
    pub cost: f64,
}

/// Receives progress and may ask a run to stop.
pub trait Observer {
    fn progress(&mut self, _progress: &Progress) {}
    /// Asked between iterations; `true` makes the run stop with [`Status::Cancelled`].
    fn should_stop(&mut self) -> bool {
        false
    }
}

/// An observer that ignores everything.
pub struct NoObserver;
impl Observer for NoObserver {}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A feasible trajectory was found.
    Feasible,
    /// The rounds were spent; the best (least infeasible) round is returned.
    Infeasible,
    /// The observer asked the run to stop; the best round so far is returned when there is one.
    Cancelled,
}

/// The feasibility verdict of a trajectory, checked densely between path points on the robot's
/// exact shapes (its collision meshes; see [`crate::robot::verdict`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Feasibility {
    pub feasible: bool,
    pub collision_free: bool,
    pub within_position_limits: bool,
    pub within_velocity_limits: bool,
    /// Which geometry decided `collision_free`: `meshes` (the links' collision meshes) or
    /// `primitives` (a robot described by primitives only).
    pub geometry: crate::robot::VerdictGeometry,
    /// The first collision along the path, when there is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_collision: Option<CollisionReport>,
    /// Largest motion of any link point between two checked configurations (m, a bound; 0 when
    /// only the path points were checked).
    pub max_link_step: f64,
    /// Smallest clearance measured between checked link pairs over the dense check (m), a lower
    /// bound of the meshes' distance where measured (from the fitted proxies and the meshes'
    /// convex pieces, up to 2 cm; at most 2 mm where the pieces touch but the triangles do not),
    /// 0 at a collision.
    pub min_distance: f64,
    /// The pair of links where it occurs.
    pub min_distance_pair: [String; 2],
    /// Path-point index (fractional: between points) where it occurs.
    pub min_distance_at: f64,
    /// Number of segments between consecutive path points that collide.
    pub colliding_segments: usize,
    /// Configurations checked in all.
    pub checked_configurations: usize,
}

/// Where a path first collides.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionReport {
    /// The two links.
    pub pair: [String; 2],
    /// Segment index: between path points `segment` and `segment + 1`.
    pub segment: usize,
    /// Time (s) of the colliding configuration.
    pub time: f64,
}

/// Position trajectories of the arm model's points, one `[x, y, z]` per path point.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ArmTrajectories {
    pub lw: Vec<[f64; 3]>,
    pub rw: Vec<[f64; 3]>,
    pub le: Vec<[f64; 3]>,
    pub re: Vec<[f64; 3]>,
    /// Wrist orientations `[w, x, y, z]` of the robot's wrist link (or the human hand mapped into it).
    pub lwo: Vec<[f64; 4]>,
    pub rwo: Vec<[f64; 4]>,
}

/// One learned DMP, enough to re-goal the sign without solving from scratch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DmpRecord {
    /// `rw`, `lrw`, `lew` or `rew` (paper Eq. 3).
    pub name: String,
    pub start: [f64; 3],
    pub goal: [f64; 3],
    /// Start and goal of the original demonstration (the S~, G~ of Eq. 5-7).
    pub demo_start: [f64; 3],
    pub demo_goal: [f64; 3],
    /// Weights per axis, `weights[axis][basis]`.
    pub weights: Vec<Vec<f64>>,
    /// Basis centres and widths in the phase.
    pub centres: Vec<f64>,
    pub widths: Vec<f64>,
    pub k: f64,
    pub d: f64,
    pub alpha: f64,
    pub tau: f64,
}

/// One round of the three-step loop (or one pass of a baseline).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoundReport {
    pub round: usize,
    /// Joint-trajectory cost terms at the end of step 1.
    pub tracking_cost: f64,
    pub collision_cost: f64,
    pub smoothness_cost: f64,
    pub limit_cost: f64,
    pub iterations: usize,
    /// Cost of step 3 (Eq. 5-7), when it ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub starts_goals_cost: Option<f64>,
    pub min_distance: f64,
    pub colliding_segments: usize,
    pub within_position_limits: bool,
    pub feasible: bool,
    /// Why the joint-trajectory solver stopped.
    pub termination: String,
}

/// The result document (the CLI's output and the HTTP API's trajectory).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Result document format tag.
    pub format: String,
    pub robot: String,
    pub method: Method,
    pub status: Status,
    /// Names of the actuated joints, in the order of each row of `positions`.
    pub joint_names: Vec<String>,
    /// Time of each path point (s).
    pub times: Vec<f64>,
    /// Joint positions (rad), one row per path point.
    pub positions: Vec<Vec<f64>>,
    /// What the robot's wrists and elbows do.
    pub achieved: ArmTrajectories,
    /// The references the robot tracked (the DMP outputs for `dmp`).
    pub reference: ArmTrajectories,
    /// The pre-processed human demonstration, resampled, in the robot's base frame.
    pub human: ArmTrajectories,
    pub feasibility: Feasibility,
    /// Similarity metrics (Fréchet distances etc.), when computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub similarity: Option<serde_json::Value>,
    pub history: Vec<RoundReport>,
    pub rounds_used: usize,
    /// Wall-clock time per stage (ms). Excluded from bit-for-bit comparisons.
    pub timings_ms: std::collections::BTreeMap<String, f64>,
    /// Work counters of the run (deterministic, unlike the timings): for `dmp`, the step-1 LM
    /// iterations, trial evaluations, factorisations, collision distance queries and densely
    /// checked segments, summed over the rounds. Empty for methods that do not count.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub counters: std::collections::BTreeMap<String, u64>,
    /// The learned DMPs (empty for methods without them).
    pub dmps: Vec<DmpRecord>,
    /// What was assumed in reading the demonstration (its validated warnings), so that a result
    /// says what it rests on.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<crate::demo::Warning>,
}

/// Result document format tag.
pub const OUTCOME_FORMAT: &str = "signmotion.result/v1";

/// Errors: bad input, and bugs. Never "did not converge".
#[derive(Debug, thiserror::Error)]
pub enum RetargetError {
    #[error("invalid demonstration: {0}")]
    InvalidDemonstration(#[from] crate::demo::validate::DemoError),
    #[error("invalid options: {field}: {message}")]
    InvalidOptions { field: String, message: String },
    #[error("method {0} is not available")]
    MethodUnavailable(&'static str),
    #[error("internal error: {0}")]
    Internal(String),
}

/// Options of a run. Every field has a documented default; unknown fields are rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Options {
    /// The method.
    pub method: Method,
    /// Number of path points the demonstration is resampled to (the authors used 50).
    pub points: usize,
    /// Rounds of the three-step loop before giving up (the best round is kept).
    pub max_rounds: usize,
    /// Largest number of frames a demonstration may have.
    pub max_frames: usize,
    /// Refuse a demonstration whose estimates are poorly conditioned instead of warning (see
    /// [`crate::demo::validate::ValidationLimits::strict`]). Default false.
    pub strict: bool,
    /// Safety margin of the collision potential (m).
    pub safety_margin: f64,
    /// Overrides where the demonstrator's torso frame sits in the robot's base frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub placement: Option<crate::demo::Placement>,
    /// Weights and solver settings of step 1 (the joint trajectory) of `dmp`.
    pub joint: JointOptions,
}

/// Weights and Levenberg-Marquardt settings of step 1 of `dmp` (the joint-trajectory solve). Every
/// field has a documented default; weights are per unit of their residual (m or rad), and only
/// their ratios matter to the optimum (the LM damping is scale-invariant).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointOptions {
    /// Wrist position, per metre. Default 1.
    pub wrist_position: f64,
    /// Wrist orientation, per radian. Default 0.3 (30 degrees weigh as much as 0.16 m).
    pub wrist_orientation: f64,
    /// The elbow term's weight ([`JointOptions::elbow_term`]). Default 0.03 (per unit of chord of
    /// the direction: a 0.3 rad error weighs as 9 mm of wrist), so the wrist takes priority and
    /// the elbow takes what the arm's redundancy leaves.
    pub elbow: f64,
    /// What the elbow term measures: `direction` (default), the wrist-to-elbow direction against
    /// the reference's (the human's LEW/REW direction, not its length; per unit of the chord
    /// between the unit directions, about per radian), or `position`, the distance from the
    /// reference elbow (per metre). YuMi's forearm is 1.4-1.6x the human's, so the human's
    /// elbow position is 14-27 cm from anywhere the robot's elbow can be with its wrist on
    /// target; its direction is not. `evaluate --ablation` compares them.
    pub elbow_term: crate::optim::track::ElbowTerm,
    /// The left wrist relative to the right (the reference's LRW), per metre, tracked besides
    /// each wrist's position: where a wrist cannot reach its target, the hands keep their
    /// relative placement (what the paper's Table I measures by the LRW Frechet distance) rather
    /// than each its own absolute target. Default 0.3; 0 turns it off (`evaluate --ablation`).
    pub relative_wrists: f64,
    /// Hand joints to their targets, per radian. Default 0.3.
    pub hand: f64,
    /// Change between consecutive path points, per radian, at 50 path points (the authors'
    /// number). Default 0.03 (a 0.1 rad step weighs as 3 mm of wrist error). Scaled with the number of points n by
    /// `sqrt(n (n - 1) / (50 * 49))`, so that the same demonstration gives the same motion at any
    /// number of points: the smoothness cost of a path sampled at n points falls as 1 / (n - 1)
    /// while the tracking cost grows as n, and without the scaling a finer sampling would weaken
    /// the smoothing by n^2 (and slow the solve, whose weakest directions are the ones only
    /// smoothness holds).
    pub smoothness: f64,
    /// Position-limit violation, per radian. Default 10.
    pub limits: f64,
    /// Collision potential, per metre inside the safety margin. Default 10 (raised 4x for a
    /// further pass while a dense check still finds a penetration).
    pub collision: f64,
    /// Iteration cap of each LM pass. Default 60.
    pub max_iterations: usize,
    /// A pass stops when an accepted step lowers the cost by less than this fraction. Default 1e-3.
    pub cost_tolerance: f64,
    /// Solve / dense-check passes per round (segment collision residuals added between them).
    /// Default 6.
    pub dense_passes: usize,
}

impl Default for JointOptions {
    fn default() -> Self {
        let s = crate::optim::joint::JointSettings::default();
        let w = s.weights;
        JointOptions {
            wrist_position: w.wrist_position,
            wrist_orientation: w.wrist_orientation,
            elbow: w.elbow,
            elbow_term: w.elbow_term,
            relative_wrists: w.relative_wrists,
            hand: w.hand,
            smoothness: w.smoothness,
            limits: w.limits,
            collision: w.collision,
            max_iterations: s.lm.max_iterations,
            cost_tolerance: s.lm.cost_tolerance,
            dense_passes: s.dense_passes,
        }
    }
}

/// The number of path points at which [`JointOptions::smoothness`] applies unscaled.
pub const SMOOTHNESS_REFERENCE_POINTS: f64 = 50.0;

impl JointOptions {
    /// Checks every field; the error names it (`joint.<field>`).
    pub fn validate(&self) -> Result<(), RetargetError> {
        let bad = |field: &str, message: String| {
            Err(RetargetError::InvalidOptions {
                field: format!("joint.{field}"),
                message,
            })
        };
        for (field, v, positive) in [
            ("wrist_position", self.wrist_position, true),
            ("wrist_orientation", self.wrist_orientation, false),
            ("elbow", self.elbow, false),
            ("relative_wrists", self.relative_wrists, false),
            ("hand", self.hand, true),
            ("smoothness", self.smoothness, true),
            ("limits", self.limits, true),
            ("collision", self.collision, true),
        ] {
            let ok = v.is_finite() && v <= 1e6 && if positive { v > 0.0 } else { v >= 0.0 };
            if !ok {
                let range = if positive { "(0, 1e6]" } else { "[0, 1e6]" };
                return bad(field, format!("must be a weight in {range}, got {v}"));
            }
        }
        if !(1..=10_000).contains(&self.max_iterations) {
            return bad(
                "max_iterations",
                format!("must be in 1..=10000, got {}", self.max_iterations),
            );
        }
        if !(self.cost_tolerance.is_finite()
            && self.cost_tolerance > 0.0
            && self.cost_tolerance < 1.0)
        {
            return bad(
                "cost_tolerance",
                format!("must be in (0, 1), got {}", self.cost_tolerance),
            );
        }
        if !(1..=20).contains(&self.dense_passes) {
            return bad(
                "dense_passes",
                format!("must be in 1..=20, got {}", self.dense_passes),
            );
        }
        Ok(())
    }

    /// The step-1 settings these options give with safety margin `margin`, for a trajectory of
    /// `points` path points (the smoothness weight scaled as its field says).
    pub fn settings(&self, margin: f64, points: usize) -> crate::optim::joint::JointSettings {
        let d = crate::optim::joint::JointSettings::default();
        let n = points.max(2) as f64;
        let scale = (n * (n - 1.0)
            / (SMOOTHNESS_REFERENCE_POINTS * (SMOOTHNESS_REFERENCE_POINTS - 1.0)))
            .sqrt();
        crate::optim::joint::JointSettings {
            weights: crate::optim::joint::JointWeights {
                wrist_position: self.wrist_position,
                wrist_orientation: self.wrist_orientation,
                elbow: self.elbow,
                elbow_term: self.elbow_term,
                relative_wrists: self.relative_wrists,
                hand: self.hand,
                smoothness: self.smoothness * scale,
                limits: self.limits,
                collision: self.collision,
            },
            margin,
            dense_passes: self.dense_passes,
            lm: crate::optim::LmOptions {
                max_iterations: self.max_iterations,
                cost_tolerance: self.cost_tolerance,
                ..d.lm.clone()
            },
            ..d
        }
    }
}

/// Largest number of path points a run may ask for (every method).
pub const MAX_POINTS: usize = 5000;
/// Largest number of rounds of the three-step loop a run may ask for.
pub const MAX_ROUNDS: usize = 100;
/// Largest frame limit a run may set.
pub const MAX_FRAMES: usize = 1_000_000;

impl Options {
    /// Checks every field against its documented bounds; the error names the field (`points`,
    /// `joint.elbow`). Called by [`retarget`] before any work, and by the service when a job is
    /// submitted, so that bad options are refused at the door rather than failing a job later.
    pub fn validate(&self) -> Result<(), RetargetError> {
        let bad = |field: &str, message: String| {
            Err(RetargetError::InvalidOptions {
                field: field.into(),
                message,
            })
        };
        if !(3..=MAX_POINTS).contains(&self.points) {
            return bad(
                "points",
                format!("must be in 3..={MAX_POINTS}, got {}", self.points),
            );
        }
        if !(1..=MAX_ROUNDS).contains(&self.max_rounds) {
            return bad(
                "max_rounds",
                format!("must be in 1..={MAX_ROUNDS}, got {}", self.max_rounds),
            );
        }
        if !(2..=MAX_FRAMES).contains(&self.max_frames) {
            return bad(
                "max_frames",
                format!("must be in 2..={MAX_FRAMES}, got {}", self.max_frames),
            );
        }
        if !(self.safety_margin.is_finite()
            && self.safety_margin >= 0.0
            && self.safety_margin < 0.2)
        {
            return bad(
                "safety_margin",
                format!(
                    "must be a distance in [0, 0.2) m, got {}",
                    self.safety_margin
                ),
            );
        }
        self.joint.validate()
    }

    /// The most work these options allow a run, in path-point iterations: `points × max_rounds ×
    /// joint.dense_passes × joint.max_iterations`, the bound of step 1's LM iterations over all
    /// rounds and passes times the path points each one evaluates (the baselines' solves are
    /// bounded by the same fields). A service compares it with its ceiling before accepting a
    /// job; the defaults ask for 180,000, the defaults at 5000 points for 18 million.
    pub fn work(&self) -> u64 {
        [
            self.points,
            self.max_rounds,
            self.joint.dense_passes,
            self.joint.max_iterations,
        ]
        .iter()
        .fold(1u64, |w, &f| w.saturating_mul(f as u64))
    }

    /// The validation limits these options imply (frame limit, strictness).
    pub fn validation_limits(&self) -> crate::demo::validate::ValidationLimits {
        crate::demo::validate::ValidationLimits {
            max_frames: self.max_frames,
            strict: self.strict,
            ..Default::default()
        }
    }
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Dmp,
            points: 50,
            max_rounds: 10,
            max_frames: 20_000,
            strict: false,
            safety_margin: 0.01,
            placement: None,
            joint: JointOptions::default(),
        }
    }
}

/// Retarget `demo` to `robot` with `options.method`.
///
/// Errors are bad input only; an infeasible or cancelled run is an [`Outcome`] with its status.
pub fn retarget(
    robot: &crate::robot::Robot,
    demo: &Demonstration,
    options: &Options,
    observer: &mut dyn Observer,
) -> Result<Outcome, RetargetError> {
    options.validate()?;
    let demo = crate::demo::validate::validate(demo, &options.validation_limits())?;
    let mut outcome = match options.method {
        Method::Dmp => dmp_method::run(robot, &demo, options, observer)?,
        Method::PureIk | Method::PositionScaling | Method::Affine => {
            crate::baselines::run::run(robot, &demo, options, observer)?
        }
    };
    outcome.warnings = demo.warnings;
    // A cancelled run ends now: its similarity (Fréchet distances are O(n^2) in the path points)
    // would delay the answer to the stop for a result nobody asked to compare.
    if outcome.status == Status::Cancelled {
        return Ok(outcome);
    }
    // The similarity block (Fréchet distances, tracking errors, smoothness), the same for every
    // method. It asks too (at 3000 path points it took about 1 s): a stop during it cancels the
    // run as one during the solve would, without the block.
    let similarity = match crate::metrics::Similarity::of_outcome_until(&outcome, &mut || {
        observer.should_stop()
    }) {
        Ok(s) => s,
        Err(crate::metrics::MetricsError::Stopped) => {
            outcome.status = Status::Cancelled;
            return Ok(outcome);
        }
        Err(e) => return Err(RetargetError::Internal(format!("similarity: {e}"))),
    };
    outcome.similarity =
        Some(serde_json::to_value(similarity).map_err(|e| RetargetError::Internal(e.to_string()))?);
    Ok(outcome)
}
