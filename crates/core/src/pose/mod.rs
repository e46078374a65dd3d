//! Sign-language poses estimated from video: the `.pose` binary format of the pose-format project
//! ([`format`]) and an importer of MediaPipe Holistic estimates into a [`Demonstration`]
//! ([`holistic`]), with gap filling and smoothing ([`filter`]).
//!
//! Entry point: [`import_pose`] (or [`import_pose_with_report`], which also returns what was filled,
//! where the orientations came from, and the measured bone lengths).
//!
//! What the importer does, in short (details in [`holistic`]):
//! 1. Reads `POSE_WORLD_LANDMARKS` (metric 3-D, origin between the hips). The pose-format holistic
//!    writer stores x multiplied by the video's width and y by its height, and z as estimated
//!    (metres): the importer divides x and y back and keeps z. A file without this component, or
//!    with only 2-D coordinates in it, is refused with [`PoseError::MissingWorldLandmarks`] /
//!    [`PoseError::NoDepth`].
//! 2. Fills points with confidence 0 (not estimated): runs up to
//!    [`PoseImportOptions::max_gap_s`] (default 0.4 s) are interpolated; longer runs are an error by
//!    default ([`LongGaps::Error`]) or bridged ([`LongGaps::Bridge`]).
//! 3. Expresses everything in the demonstrator's torso frame, built once for the clip from the
//!    shoulders (y = right to left shoulder) and the hip-to-shoulder direction (z = up).
//! 4. Builds each wrist's orientation from the hand landmarks where the hand was seen, else from
//!    the body's wrist/index/pinky/thumb points; finger closures from the hand landmarks.
//! 5. Smooths with a Savitzky–Golay filter (default: degree 2, half window 0.15 s).
//! 6. Gives the upper arms and forearms their clip-median lengths, keeping their directions
//!    ([`PoseImportOptions::rigid_bones`]).

pub mod filter;
pub mod format;
pub mod holistic;

use serde::Serialize;
use thiserror::Error;

use crate::demo::Demonstration;
pub use format::{read_pose, FormatError, PoseFile};

/// Name of the component the importer needs.
pub const WORLD_COMPONENT: &str = "POSE_WORLD_LANDMARKS";

/// What to do with a body point missing for longer than [`PoseImportOptions::max_gap_s`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LongGaps {
    /// Refuse the clip, saying which point is missing where ([`PoseError::GapTooLong`]).
    #[default]
    Error,
    /// Interpolate linearly across interior gaps of any length and hold the nearest sample across
    /// gaps at the clip's start or end.
    Bridge,
}

/// Smoothing of the imported tracks (Savitzky–Golay, see [`filter`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Smoothing {
    /// Half the window in seconds; the window is `2 * round(half_window_s * fps) + 1` frames.
    /// 0.15 s keeps motion below ~4 Hz at degree 2 (signing is mostly below 3 Hz) and removes the
    /// frame-to-frame jitter of video estimates.
    pub half_window_s: f64,
    /// Degree of the local polynomial (2: keeps peaks of velocity better than degree 1).
    pub degree: usize,
}

impl Default for Smoothing {
    fn default() -> Self {
        Smoothing {
            half_window_s: 0.15,
            degree: 2,
        }
    }
}

/// Options of [`import_pose`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseImportOptions {
    /// Name of the demonstration (e.g. the file stem); none by default.
    pub name: Option<String>,
    /// Which person of the file (files from MediaPipe Holistic have one).
    pub person: usize,
    /// Longest run of missing frames that is interpolated, in seconds (0.4 s: shorter than the
    /// holds and movements of one sign, so interpolation cannot invent a movement).
    pub max_gap_s: f64,
    /// What to do with longer runs of a missing body point.
    pub long_gaps: LongGaps,
    /// A point whose confidence is at most this is treated as missing. 0 by default: MediaPipe
    /// writes confidence 0 exactly for what it did not estimate, while its body "visibility" is low
    /// but non-zero for points it estimated outside the image (still useful world coordinates).
    pub min_confidence: f32,
    /// Divide the world landmarks' x by the video width and y by its height (true for files written
    /// by pose-format's holistic tools, which multiply them; false for files storing metres).
    pub world_scaled_by_video_size: bool,
    /// Smoothing, or none.
    pub smoothing: Option<Smoothing>,
    /// Give the upper arms and forearms constant lengths (the clip's medians), keeping their
    /// directions: video depth errors stretch them by up to ~30 % otherwise (see [`holistic`]).
    pub rigid_bones: bool,
}

impl Default for PoseImportOptions {
    fn default() -> Self {
        PoseImportOptions {
            name: None,
            person: 0,
            max_gap_s: 0.4,
            long_gaps: LongGaps::Error,
            min_confidence: 0.0,
            world_scaled_by_video_size: true,
            smoothing: Some(Smoothing::default()),
            rigid_bones: true,
        }
    }
}

/// Why a `.pose` file could not be imported.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PoseError {
    #[error(transparent)]
    Format(#[from] FormatError),
    #[error("invalid import option: {0}")]
    BadOption(String),
    #[error("the file has no people in its body")]
    NoPeople,
    #[error("person {person} requested, but the file has {people} people")]
    PersonOutOfRange { person: usize, people: usize },
    #[error("the clip has {frames} frames; at least 2 are needed")]
    TooFewFrames { frames: usize },
    #[error("implausible frame rate {fps} fps (must be finite, > 0 and <= 1000)")]
    BadFps { fps: f32 },
    #[error(
        "no {WORLD_COMPONENT} component (the file has: {}); the importer needs MediaPipe Holistic's \
         metric 3-D world landmarks, which 2-D estimators (OpenPose) and reduced holistic files lack",
        found.join(", ")
    )]
    MissingWorldLandmarks { found: Vec<String> },
    #[error("component {component} has point format {format:?} without {letter}: the importer needs 3-D (X, Y, Z) world landmarks")]
    NoDepth {
        component: String,
        format: String,
        letter: char,
    },
    #[error("component {component} has point format {format:?}, but the body stores {dims} values per point: the format's coordinate letters must come first, then C")]
    BadFormat {
        component: String,
        format: String,
        dims: usize,
    },
    #[error("component {component} has no point named {point}")]
    MissingPoint { component: String, point: String },
    #[error(
        "header video size is {width}x{height}: the world landmarks' x and y are stored multiplied by the \
         video's width and height, so both must be non-zero (or set world_scaled_by_video_size = false)"
    )]
    NoVideoSize { width: u16, height: u16 },
    #[error("{WORLD_COMPONENT} point {point} has confidence 0 (or non-finite coordinates) in every frame")]
    NeverSeen { point: String },
    #[error(
        "{WORLD_COMPONENT} point {point} is missing for {frames} frames from frame {start} ({seconds:.2} s); \
         at most {max} frames are interpolated (max_gap_s), or set long_gaps = bridge"
    )]
    GapTooLong {
        point: String,
        start: usize,
        frames: usize,
        seconds: f64,
        max: usize,
    },
    #[error("the shoulders coincide, or lie on the hip centre, in every frame: the torso frame is undefined")]
    DegenerateTorso,
    #[error("frame {frame}: {what} is not finite after import")]
    NonFinite { frame: usize, what: String },
}

/// Mean, spread and range of a measured length over the clip (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LengthStats {
    pub mean: f64,
    /// Standard deviation over the frames.
    pub std: f64,
    pub min: f64,
    pub max: f64,
}

impl LengthStats {
    pub fn of(v: &[f64]) -> LengthStats {
        let n = v.len().max(1) as f64;
        let mean = v.iter().sum::<f64>() / n;
        let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
        let min = v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        LengthStats {
            mean,
            std,
            min,
            max,
        }
    }
}

/// Bone lengths of the filled and smoothed clip, before [`PoseImportOptions::rigid_bones`];
/// `[left, right]` per arm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoneStats {
    pub shoulder_width: LengthStats,
    pub upper_arm: [LengthStats; 2],
    pub forearm: [LengthStats; 2],
}

/// What the importer did: fills, sources of the orientations, measurements. `[left, right]` arrays.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImportReport {
    /// Format version of the file ("0.0", "0.1", "0.2").
    pub version: &'static str,
    pub fps: f64,
    pub frames: usize,
    /// Video size from the header (pixels).
    pub video_size: [u16; 2],
    /// Frames of each body point that were filled (point name, count); only points with fills.
    pub filled_body_frames: Vec<(String, usize)>,
    /// Frames where the hand's landmarks were seen and used for the wrist orientation.
    pub hand_seen_frames: [usize; 2],
    /// Frames where a hand was detected but its wrist was far from the body's wrist in the image
    /// (a swapped or spurious hand), so it was not used.
    pub hand_rejected_frames: [usize; 2],
    /// Frames whose wrist orientation came from the body's wrist/index/pinky/thumb points.
    pub orientation_from_body_frames: [usize; 2],
    /// Mean angle (deg) between the hand-landmark and the body-point orientation on frames with
    /// both, before and after the constant correction applied to body-point orientations.
    pub hand_body_angle_deg: [Option<[f64; 2]>; 2],
    /// Largest angle (deg) between a frame's own shoulder-based torso frame and the clip's frame.
    pub torso_frame_spread_deg: f64,
    /// Bone lengths after filling and smoothing (before making the bones rigid).
    pub bones: BoneStats,
    /// Remarks (e.g. a hand never seen, so no finger data for that arm).
    pub notes: Vec<String>,
}

/// Import a `.pose` file (MediaPipe Holistic with world landmarks) as a demonstration in the torso
/// frame. See the module documentation for what is done, and [`PoseError`] for what is refused.
pub fn import_pose(bytes: &[u8], opts: &PoseImportOptions) -> Result<Demonstration, PoseError> {
    import_pose_with_report(bytes, opts).map(|(d, _)| d)
}

/// [`import_pose`], also returning an [`ImportReport`].
pub fn import_pose_with_report(
    bytes: &[u8],
    opts: &PoseImportOptions,
) -> Result<(Demonstration, ImportReport), PoseError> {
    let file = read_pose(bytes)?;
    holistic::import(&file, opts)
}
