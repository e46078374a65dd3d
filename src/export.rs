//! The outputs a robot can run, by name: what `GET /v1/jobs/{id}/trajectory?format=` and
//! `signmotion retarget --format` share. The writers are in `signmotion_core::export`.

use signmotion_core::export::ros::{self, Selection};
use signmotion_core::export::{self, inspire, rapid, ExportError, Limits, Trajectory};
use signmotion_core::robot::Robot;

/// The formats of `GET /v1/jobs/{id}/trajectory` (`?format=` or `Accept`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// The result document; with `rate`, the samples (`signmotion.sampled/v1`).
    Json,
    /// The path points; with `rate`, the samples with velocities and accelerations.
    Csv,
    /// ROS 2 `trajectory_msgs/JointTrajectory` as JSON.
    JointTrajectory,
    /// The same as YAML.
    JointTrajectoryYaml,
    /// ABB RAPID, a zip of the two arm tasks' modules.
    Rapid,
    /// Inspire hand actuator targets as JSON.
    Inspire,
    /// The same as CSV.
    InspireCsv,
}

/// Media types of the formats that have their own.
pub const JOINT_TRAJECTORY_JSON: &str = "application/vnd.ros.joint-trajectory+json";
pub const INSPIRE_JSON: &str = "application/vnd.signmotion.inspire+json";

/// Sampling rate when none is asked (Hz): 100 for a controller, 25 for RAPID (40 ms moves, which a
/// YuMi controller blends with `z1` zones; shorter moves are allowed with `rate`).
pub const DEFAULT_RATE: f64 = 100.0;
pub const DEFAULT_RAPID_RATE: f64 = 25.0;

impl ExportFormat {
    pub const NAMES: [&'static str; 7] = [
        "json",
        "csv",
        "joint-trajectory",
        "joint-trajectory-yaml",
        "rapid",
        "inspire",
        "inspire-csv",
    ];

    pub fn from_name(s: &str) -> Option<ExportFormat> {
        use ExportFormat::*;
        Some(match s {
            "json" => Json,
            "csv" => Csv,
            "joint-trajectory" => JointTrajectory,
            "joint-trajectory-yaml" => JointTrajectoryYaml,
            "rapid" => Rapid,
            "inspire" => Inspire,
            "inspire-csv" => InspireCsv,
            _ => return None,
        })
    }
}

/// A written output.
pub struct Rendered {
    pub media: &'static str,
    pub body: Vec<u8>,
    /// The sampling rate used (Hz).
    pub rate: f64,
    /// The uniform slow-down applied to respect the limits (1: none).
    pub time_scale: f64,
}

/// Samples `traj` of `robot` at `rate` (default [`DEFAULT_RATE`], [`DEFAULT_RAPID_RATE`] for RAPID)
/// and writes it as `format` (`Json` and `Csv` are the samples here; their plain forms without a
/// rate, the result document and the path points, are the caller's). `label` names the trajectory
/// in the outputs' comments.
pub fn render(
    robot: &Robot,
    traj: &Trajectory,
    format: ExportFormat,
    rate: Option<f64>,
    selection: Selection,
    label: &str,
) -> Result<Rendered, ExportError> {
    traj.check_robot(robot)?;
    let rate = rate.unwrap_or(if format == ExportFormat::Rapid {
        DEFAULT_RAPID_RATE
    } else {
        DEFAULT_RATE
    });
    let s = export::sample(traj, &Limits::of_robot(robot), rate)?;
    let (media, body): (&'static str, Vec<u8>) = match format {
        ExportFormat::Json => (
            "application/json",
            json(&export::sampled_document(&s, robot.id())),
        ),
        ExportFormat::Csv => (
            "text/csv; charset=utf-8",
            export::csv::samples(&s).into_bytes(),
        ),
        ExportFormat::JointTrajectory => (
            JOINT_TRAJECTORY_JSON,
            json(&ros::messages(&s, robot, selection)),
        ),
        ExportFormat::JointTrajectoryYaml => {
            let comment = format!(
                "trajectory_msgs/msg/JointTrajectory: signmotion, {label}, robot {}\n\
                 {} samples at {rate} Hz; time scale {} (1: the trajectory's own timing)",
                robot.id(),
                s.times.len(),
                s.time_scale
            );
            (
                "application/yaml",
                ros::to_yaml(&ros::messages(&s, robot, selection), &comment).into_bytes(),
            )
        }
        ExportFormat::Rapid => (
            "application/zip",
            rapid::zip(&rapid::modules(&s, robot, label)?),
        ),
        ExportFormat::Inspire => (INSPIRE_JSON, json(&inspire::targets(&s, robot))),
        ExportFormat::InspireCsv => (
            "text/csv; charset=utf-8",
            inspire::to_csv(&inspire::targets(&s, robot)).into_bytes(),
        ),
    };
    Ok(Rendered {
        media,
        body,
        rate,
        time_scale: s.time_scale,
    })
}

/// A download's file name: `stem` (made of `[A-Za-z0-9_-]`), then what the format is.
pub fn file_name(stem: &str, format: ExportFormat, rate: f64) -> String {
    let stem: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    match format {
        ExportFormat::Json => format!("{stem}-{rate}hz.json"),
        ExportFormat::Csv => format!("{stem}-{rate}hz.csv"),
        ExportFormat::JointTrajectory => format!("{stem}-joint-trajectory.json"),
        ExportFormat::JointTrajectoryYaml => format!("{stem}-joint-trajectory.yaml"),
        ExportFormat::Rapid => format!("{stem}-rapid.zip"),
        ExportFormat::Inspire => format!("{stem}-inspire.json"),
        ExportFormat::InspireCsv => format!("{stem}-inspire.csv"),
    }
}

/// The documents here always serialise (no maps with non-string keys, no NaN: the samples are checked).
fn json<T: serde::Serialize>(v: &T) -> Vec<u8> {
    serde_json::to_vec(v).unwrap_or_default()
}
