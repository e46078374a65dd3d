//! The seam between the service and `signmotion-core`: the only module that calls the engine.
//!
//! Robots are built once and shared (`Arc<Robot>` is immutable and `Send + Sync`).

use signmotion_core::demo::validate::{self, DemoError};
use signmotion_core::demo::Demonstration;
use signmotion_core::retarget::{Observer, Options, Outcome, RetargetError};

/// The robot used when a request names none.
pub const DEFAULT_ROBOT: &str = "yumi-inspire";

/// Access to the numerical core.
#[derive(Default)]
pub struct Engine {}

impl Engine {
    pub fn new() -> Engine {
        Engine {}
    }

    /// Ids of the robots this build knows.
    pub fn robot_ids(&self) -> Vec<String> {
        // The robot model lands with issue 2 (`Robot::builtin_ids()`).
        Vec::new()
    }

    pub fn has_robot(&self, id: &str) -> bool {
        self.robot_ids().iter().any(|r| r == id)
    }

    /// The robot's document for `GET /v1/robots/{id}`: summary, joints with limits, geometry.
    pub fn robot_document(&self, _id: &str, _with_geometry: bool) -> Option<serde_json::Value> {
        None
    }

    /// Checks a parsed demonstration beyond its JSON shape; returns the normalised copy to store
    /// (quaternions normalised and sign-continuous, format tag set).
    pub fn validate(&self, demo: &Demonstration) -> Result<Demonstration, DemoError> {
        validate::validate(demo, &validate::ValidationLimits::default())
    }

    /// Runs one retargeting (CPU-bound: call only from a worker thread).
    pub fn retarget(
        &self,
        _robot: &str,
        _demo: &Demonstration,
        _options: &Options,
        _observer: &mut dyn Observer,
    ) -> Result<Outcome, RetargetError> {
        Err(RetargetError::MethodUnavailable(
            "retargeting (the engine has not landed in this build)",
        ))
    }
}
