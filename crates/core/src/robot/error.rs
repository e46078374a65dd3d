//! Errors of loading a robot model. Every variant names the element at fault.

use thiserror::Error;

/// Why a robot model (URDF + configuration) could not be loaded.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RobotError {
    /// No built-in robot of that id.
    #[error("unknown robot '{0}' (built-in robots: {1})")]
    UnknownRobot(String, String),
    /// The URDF is larger, deeper or has more elements than the pre-check allows.
    #[error("URDF rejected before parsing: {0}")]
    TooLarge(String),
    /// The URDF is not well-formed XML (or uses DTDs/entities).
    #[error("URDF is not well-formed XML: {0}")]
    Xml(String),
    /// urdf-rs could not read the document.
    #[error("URDF could not be read: {0}")]
    Urdf(String),
    /// The configuration TOML is malformed or has wrong fields.
    #[error("robot configuration (TOML) is invalid: {0}")]
    Config(String),
    /// A joint, link or value in the URDF is inconsistent; the message names the element.
    #[error("URDF element {element}: {message}")]
    Model { element: String, message: String },
    /// A collision mesh could not be had or read.
    #[error("mesh {file}: {message}")]
    Mesh { file: String, message: String },
    /// The SRDF (allowed-collision matrix) is malformed or names unknown links.
    #[error("SRDF: {0}")]
    Srdf(String),
    /// The configuration refers to something wrong; the message names the field.
    #[error("robot configuration field {field}: {message}")]
    ConfigField { field: String, message: String },
}

impl RobotError {
    pub(crate) fn model(element: impl Into<String>, message: impl Into<String>) -> Self {
        RobotError::Model {
            element: element.into(),
            message: message.into(),
        }
    }
    pub(crate) fn field(field: impl Into<String>, message: impl Into<String>) -> Self {
        RobotError::ConfigField {
            field: field.into(),
            message: message.into(),
        }
    }
}
