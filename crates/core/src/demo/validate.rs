//! Validation of demonstrations (being written).

/// What is wrong with a demonstration, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct DemoError {
    /// Where: a JSON path such as `frames[12].left.wrist_quat`, or `line 14, column l_wrist_x`.
    pub path: String,
    /// What was wrong.
    pub message: String,
    /// Frame index, when the error is in one frame.
    pub frame: Option<usize>,
}
