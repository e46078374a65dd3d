//! The seam between the service and `signmotion-core`: the only module that calls the engine.
//!
//! Robots are built once, on first use, and shared (`Arc<Robot>` is immutable and `Send + Sync`).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use serde_json::{json, Value};
use signmotion_core::demo::mocap::{self, MocapOptions};
use signmotion_core::demo::validate::{self, DemoError};
use signmotion_core::demo::Demonstration;
use signmotion_core::pose::{self, PoseError, PoseImportOptions};
use signmotion_core::retarget::{Observer, Options, Outcome, RetargetError};
use signmotion_core::robot::Robot;

/// The robot used when a request names none.
pub const DEFAULT_ROBOT: &str = "yumi-inspire";

/// Access to the numerical core.
#[derive(Default)]
pub struct Engine {
    robots: Mutex<HashMap<String, Arc<Robot>>>,
}

impl Engine {
    pub fn new() -> Engine {
        Engine::default()
    }

    /// Ids of the robots this build knows.
    pub fn robot_ids(&self) -> Vec<String> {
        Robot::builtin_ids().iter().map(|s| s.to_string()).collect()
    }

    pub fn has_robot(&self, id: &str) -> bool {
        Robot::builtin_ids().contains(&id)
    }

    /// The built robot (built on first use).
    pub fn robot(&self, id: &str) -> Result<Arc<Robot>, RetargetError> {
        if let Some(r) = self.robots.lock().ok().and_then(|m| m.get(id).cloned()) {
            return Ok(r);
        }
        let robot = Arc::new(
            Robot::builtin(id).map_err(|e| RetargetError::InvalidOptions {
                field: "robot".into(),
                message: e.to_string(),
            })?,
        );
        if let Ok(mut m) = self.robots.lock() {
            m.insert(id.to_string(), robot.clone());
        }
        Ok(robot)
    }

    /// The robot's document for `GET /v1/robots[/{id}]`: summary, joints with limits, and with
    /// `with_geometry` the model's view (links as primitives, every joint, checked pairs) for a 3D page.
    pub fn robot_document(&self, id: &str, with_geometry: bool) -> Option<Value> {
        if !self.has_robot(id) {
            return None;
        }
        let robot = match self.robot(id) {
            Ok(r) => r,
            Err(e) => {
                tracing::error!(robot = id, error = %e, "built-in robot does not build");
                return None;
            }
        };
        let view = robot.view();
        let joints: Vec<Value> = view
            .actuated
            .iter()
            .map(|j| json!({"name": j.name, "group": j.group, "lower": j.lower, "upper": j.upper, "velocity": j.velocity}))
            .collect();
        let mut doc = json!({
            "id": view.id,
            "name": view.name,
            "dof": view.dof,
            "joints": joints,
            "home": view.home,
            "links": { "self": format!("/v1/robots/{}", view.id) },
        });
        if with_geometry {
            doc["geometry"] = serde_json::to_value(&view).unwrap_or(Value::Null);
        }
        Some(doc)
    }

    /// Checks a parsed demonstration beyond its JSON shape; returns the normalised copy to store
    /// (quaternions normalised and sign-continuous, format tag set).
    pub fn validate(&self, demo: &Demonstration) -> Result<Demonstration, DemoError> {
        validate::validate(demo, &validate::ValidationLimits::default())
    }

    /// Imports a mocap CSV (see `demo::mocap`); errors name the line and column.
    pub fn import_csv(&self, text: &str, opts: &MocapOptions) -> Result<Demonstration, DemoError> {
        mocap::import_csv(text, opts).map(|i| i.demo)
    }

    /// Imports a `.pose` file (MediaPipe Holistic world landmarks).
    pub fn import_pose(
        &self,
        bytes: &[u8],
        opts: &PoseImportOptions,
    ) -> Result<Demonstration, PoseError> {
        pose::import_pose(bytes, opts)
    }

    /// Runs one retargeting (CPU-bound: call only from a worker thread).
    pub fn retarget(
        &self,
        robot: &str,
        _demo: &Demonstration,
        _options: &Options,
        _observer: &mut dyn Observer,
    ) -> Result<Outcome, RetargetError> {
        let _robot = self.robot(robot)?;
        // `retarget::retarget` lands with the optimiser (issue 3).
        Err(RetargetError::MethodUnavailable(
            "retargeting (the optimiser has not landed in this build)",
        ))
    }
}
