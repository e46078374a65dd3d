//! The seam between the service and `signmotion-core`: the only module that calls the engine.
//!
//! Robots are built once, on first use, and shared (`Arc<Robot>` is immutable and `Send + Sync`);
//! so are their meshes simplified for display (serialised once).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use axum::body::Bytes;
use serde::Serialize;
use serde_json::{json, Value};
use signmotion_core::demo::mocap::{self, MocapOptions};
use signmotion_core::demo::validate::{self, DemoError};
use signmotion_core::demo::Demonstration;
use signmotion_core::pose::{self, PoseError, PoseImportOptions};
use signmotion_core::retarget::{self, Observer, Options, Outcome, RetargetError};
use signmotion_core::robot::simplify::cluster_vertices;
use signmotion_core::robot::Robot;

/// The robot used when a request names none.
pub const DEFAULT_ROBOT: &str = "yumi-inspire";

/// Cell size (m) of the vertex clustering that simplifies the link meshes for display: 4 mm keeps
/// the built-in robot's 379k triangles to about 65k, 1.3 MB of JSON (before gzip).
pub const DISPLAY_CELL: f64 = 0.004;

/// Vertex coordinates of the display meshes are rounded to 1 / this (m): 0.1 mm.
const DISPLAY_STEPS_PER_M: f64 = 1e4;

/// Access to the numerical core.
#[derive(Default)]
pub struct Engine {
    robots: Mutex<HashMap<String, Arc<Robot>>>,
    /// Per robot id, its display meshes' JSON document (see [`Engine::robot_meshes`]).
    display_meshes: Mutex<HashMap<String, Bytes>>,
}

/// `GET /v1/robots/{id}/meshes`.
#[derive(Serialize)]
struct DisplayMeshes<'a> {
    robot: &'a str,
    cell: f64,
    links: Vec<DisplayMesh<'a>>,
}

/// One link's simplified mesh in its frame: flat `[x, y, z, ...]` and `[i, j, k, ...]`.
#[derive(Serialize)]
struct DisplayMesh<'a> {
    link: &'a str,
    /// Triangles of the collision mesh it was simplified from.
    source_triangles: usize,
    vertices: Vec<f64>,
    triangles: Vec<u32>,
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

    /// The JSON document of `GET /v1/robots/{id}/meshes`: per link with a collision mesh (in link
    /// order), the mesh simplified for display by vertex clustering on a [`DISPLAY_CELL`] grid,
    /// vertices rounded to 0.1 mm. Computed on first use per robot, then served from memory.
    pub fn robot_meshes(&self, id: &str) -> Option<Bytes> {
        if !self.has_robot(id) {
            return None;
        }
        if let Some(b) = self
            .display_meshes
            .lock()
            .ok()
            .and_then(|m| m.get(id).cloned())
        {
            return Some(b);
        }
        let robot = match self.robot(id) {
            Ok(r) => r,
            Err(e) => {
                tracing::error!(robot = id, error = %e, "built-in robot does not build");
                return None;
            }
        };
        // Dividing the rounded integer gives the double nearest to it, which prints short
        // ("0.1234"); `+ 0.0` turns a rounded -0 into 0.
        let round = |x: f64| (x * DISPLAY_STEPS_PER_M).round() / DISPLAY_STEPS_PER_M + 0.0;
        let links = robot
            .link_names()
            .iter()
            .enumerate()
            .filter_map(|(l, name)| {
                let mesh = robot.link_mesh(l)?;
                let s = cluster_vertices(mesh, DISPLAY_CELL);
                Some(DisplayMesh {
                    link: name,
                    source_triangles: mesh.triangles.len(),
                    vertices: s
                        .vertices
                        .iter()
                        .flat_map(|v| [round(v.x), round(v.y), round(v.z)])
                        .collect(),
                    triangles: s.triangles.iter().flatten().copied().collect(),
                })
            })
            .collect();
        let doc = DisplayMeshes {
            robot: robot.id(),
            cell: DISPLAY_CELL,
            links,
        };
        let bytes = Bytes::from(serde_json::to_vec(&doc).ok()?);
        if let Ok(mut m) = self.display_meshes.lock() {
            m.insert(id.to_string(), bytes.clone());
        }
        Some(bytes)
    }

    /// Checks a parsed demonstration beyond its JSON shape; returns the normalised copy to store
    /// (quaternions normalised and sign-continuous, format tag set).
    pub fn validate(
        &self,
        demo: &Demonstration,
        limits: &validate::ValidationLimits,
    ) -> Result<Demonstration, DemoError> {
        validate::validate(demo, limits)
    }

    /// Imports and validates a mocap CSV (see `demo::mocap`); errors name the line and column, a
    /// refused frame also its line.
    pub fn import_csv(
        &self,
        text: &str,
        opts: &MocapOptions,
        limits: &validate::ValidationLimits,
    ) -> Result<Demonstration, DemoError> {
        mocap::import_csv(text, opts)?.validate(limits)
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
        demo: &Demonstration,
        options: &Options,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, RetargetError> {
        let robot = self.robot(robot)?;
        retarget::retarget(&robot, demo, options, observer)
    }
}
