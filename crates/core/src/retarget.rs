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

/// The feasibility verdict of a trajectory, checked densely between path points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Feasibility {
    pub feasible: bool,
    pub collision_free: bool,
    pub within_position_limits: bool,
    pub within_velocity_limits: bool,
    /// Smallest signed distance between checked link pairs over the dense check (m).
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
    /// Safety margin of the collision potential (m).
    pub safety_margin: f64,
    /// Overrides where the demonstrator's torso frame sits in the robot's base frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub placement: Option<crate::demo::Placement>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Dmp,
            points: 50,
            max_rounds: 10,
            max_frames: 20_000,
            safety_margin: 0.01,
            placement: None,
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
    let mut outcome = match options.method {
        Method::Dmp => dmp_method::run(robot, demo, options, observer)?,
        Method::PureIk | Method::PositionScaling | Method::Affine => {
            crate::baselines::run::run(robot, demo, options, observer)?
        }
    };
    // The similarity block (Fréchet distances, tracking errors, smoothness), the same for every method.
    let similarity = crate::metrics::Similarity::of_outcome(&outcome)
        .map_err(|e| RetargetError::Internal(format!("similarity: {e}")))?;
    outcome.similarity =
        Some(serde_json::to_value(similarity).map_err(|e| RetargetError::Internal(e.to_string()))?);
    Ok(outcome)
}
