//! Parsing and validation of demonstrations.
//!
//! [`parse_json`] turns the native JSON document into a [`Demonstration`], with the JSON path and
//! line/column of any syntax or type error. [`validate`] checks a parsed (or imported) demonstration
//! and returns a normalised copy: quaternions normalised (small deviations only) and made
//! sign-continuous from frame to frame (q and -q are the same rotation; a continuous sign makes
//! interpolation take the short way), the format tag set. Every error names the field path
//! (`frames[12].left.wrist_quat`) and the frame index.
//!
//! Checks, in order: format tag; frame count (at least 2, at most [`ValidationLimits::max_frames`]);
//! body measurements, placement and glove calibration; per frame: finite numbers (positions and
//! lengths within [`MAX_COORDINATE`] m, glove values within [`MAX_GLOVE_VALUE`]), time strictly
//! increasing, quaternion norm within [`ValidationLimits::quat_norm_tolerance`] of 1, shoulder present
//! in all frames of an arm or in none, glove array length equal to the calibration's, hand closures in
//! [0, 1]; per arm through the motion: forearm (elbow to wrist) and upper-arm (shoulder to elbow)
//! length within a relative tolerance of their median. These checks refuse only what was measured:
//! the forearm, and the upper arm where shoulders are recorded.
//!
//! Estimates give warnings, not refusals (unless [`ValidationLimits::strict`]). Without recorded
//! shoulders the upper arm is compared against the sphere fitted to the elbows (see
//! [`super::shoulder`]); where the length it implies wanders beyond the tolerance (the shoulder
//! moved, which a fixed-centre fit cannot follow, or the fit is poor) the demonstration gets a
//! [`WarningCode::UpperArmWanders`] warning naming the frames; where the fit is degenerate (an elbow
//! that barely moves) and the fallback shoulder is used, a [`WarningCode::ShoulderFallback`] warning.
//! Warnings already in the document are kept, and none is added twice (validation stays idempotent).

use nalgebra::Vector3;

use super::shoulder::{estimate_shoulder, median, ShoulderSource, SphereFitOptions};
use super::{ArmSample, Demonstration, Side, Warning, WarningCode, FORMAT};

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

impl DemoError {
    /// An error at `path`, not tied to a frame.
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        DemoError {
            path: path.into(),
            message: message.into(),
            frame: None,
        }
    }

    /// An error in frame `frame`, at `frames[frame].<field>`.
    pub fn in_frame(frame: usize, field: &str, message: impl Into<String>) -> Self {
        let path = if field.is_empty() {
            format!("frames[{frame}]")
        } else {
            format!("frames[{frame}].{field}")
        };
        DemoError {
            path,
            message: message.into(),
            frame: Some(frame),
        }
    }
}

/// Limits and tolerances of [`validate`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationLimits {
    /// Largest number of frames accepted (a guard against huge requests). Default 20 000.
    pub max_frames: usize,
    /// Largest |norm - 1| of a quaternion that is normalised; beyond it the quaternion is rejected
    /// (it is then more likely a wrong field than rounding). Default 0.05.
    pub quat_norm_tolerance: f64,
    /// Largest relative deviation of a forearm or upper-arm length from its median over the motion.
    /// Links are rigid; marker-based mocap moves them by a few per cent (soft tissue), a 25 % change
    /// is a sign of corrupted data (a swapped marker, a wrong column). Default 0.25.
    pub length_tolerance: f64,
    /// Options of the shoulder estimate used for the upper-arm check when shoulders are missing.
    pub sphere_fit: SphereFitOptions,
    /// Refuse a demonstration whose estimated upper arm wanders beyond `length_tolerance`, as
    /// measured links are refused, instead of warning. Default false.
    pub strict: bool,
}

impl Default for ValidationLimits {
    fn default() -> Self {
        ValidationLimits {
            max_frames: 20_000,
            quat_norm_tolerance: 0.05,
            length_tolerance: 0.25,
            sphere_fit: SphereFitOptions::default(),
            strict: false,
        }
    }
}

/// Largest distance (m) of a position coordinate, or length, accepted: far beyond any arm, yet small
/// enough that squares and sums of squares stay finite (with 1e200 m an arm's length overflows to
/// infinity, its deviation from the median is NaN and passes every check, and the shoulder fit's
/// eigen-decomposition of an infinite covariance never converges).
pub const MAX_COORDINATE: f64 = 1000.0;

/// Largest magnitude of a glove angle or calibration bound accepted (any unit: degrees, radians,
/// raw sensor counts), so that Eq. 8's differences stay finite.
pub const MAX_GLOVE_VALUE: f64 = 1e100;

/// Parses the native JSON document. Errors carry the JSON path of the offending value (e.g.
/// `frames[3].left.wrist_quat`), the frame index when inside `frames`, and the line and column in
/// the message.
pub fn parse_json(text: &str) -> Result<Demonstration, DemoError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let demo: Demonstration = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let message = format!(
            "{} (line {}, column {})",
            strip_position(&inner.to_string()),
            inner.line(),
            inner.column()
        );
        let frame = frame_of_path(&path);
        DemoError {
            // The document itself: "." from serde_path_to_error, or "" when the failing value is
            // under an empty key at the top (`{"": ...`).
            path: if path == "." || path.is_empty() {
                "$".into()
            } else {
                path
            },
            message,
            frame,
        }
    })?;
    de.end().map_err(|e| {
        DemoError::new(
            "$",
            format!(
                "trailing characters after the document (line {}, column {})",
                e.line(),
                e.column()
            ),
        )
    })?;
    Ok(demo)
}

/// serde_json appends " at line L column C"; we print our own position.
fn strip_position(msg: &str) -> &str {
    match msg.rfind(" at line ") {
        Some(i) => &msg[..i],
        None => msg,
    }
}

/// The frame index of a path `frames[12]...`.
fn frame_of_path(path: &str) -> Option<usize> {
    let rest = path.strip_prefix("frames[")?;
    rest[..rest.find(']')?].parse().ok()
}

/// Validates a demonstration and returns its normalised copy (see the module documentation).
pub fn validate(
    demo: &Demonstration,
    limits: &ValidationLimits,
) -> Result<Demonstration, DemoError> {
    if let Some(f) = &demo.format {
        if f != FORMAT {
            return Err(DemoError::new(
                "format",
                format!("unknown format {f:?}; expected {FORMAT:?}"),
            ));
        }
    }
    let n = demo.frames.len();
    if n < 2 {
        return Err(DemoError::new(
            "frames",
            format!("{n} frame(s); a demonstration needs at least 2"),
        ));
    }
    if n > limits.max_frames {
        return Err(DemoError::new(
            "frames",
            format!("{n} frames; at most {} are accepted", limits.max_frames),
        ));
    }
    let mut out = demo.clone();
    out.format = Some(FORMAT.to_string());

    if let Some(body) = &demo.body {
        for (name, v) in [
            ("hand_length", body.hand_length),
            ("upper_arm_length", body.upper_arm_length),
            ("forearm_length", body.forearm_length),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0 && v <= MAX_COORDINATE) {
                    return Err(DemoError::new(
                        format!("body.{name}"),
                        format!(
                            "must be a positive length in metres (at most {MAX_COORDINATE}), got {v}"
                        ),
                    ));
                }
            }
        }
    }
    if let Some(pl) = &demo.placement {
        check_position(&pl.translation, "placement.translation", None)?;
        if let Some(q) = pl.rotation {
            let qn = normalise_quat(q, limits.quat_norm_tolerance, "placement.rotation", None)?;
            out.placement.as_mut().unwrap().rotation = Some(qn);
        }
    }
    let glove_len = match &demo.glove_calibration {
        Some(cal) => {
            if cal.min.len() != cal.max.len() {
                return Err(DemoError::new(
                    "glove_calibration",
                    format!(
                        "min has {} angles but max has {}",
                        cal.min.len(),
                        cal.max.len()
                    ),
                ));
            }
            if cal.min.is_empty() {
                return Err(DemoError::new("glove_calibration.min", "no angles"));
            }
            for (i, (lo, hi)) in cal.min.iter().zip(&cal.max).enumerate() {
                for (bound, v) in [("min", lo), ("max", hi)] {
                    if !(v.is_finite() && v.abs() <= MAX_GLOVE_VALUE) {
                        return Err(DemoError::new(
                            format!("glove_calibration.{bound}[{i}]"),
                            format!(
                                "not a finite number of magnitude at most {MAX_GLOVE_VALUE} ({v})"
                            ),
                        ));
                    }
                }
                if !(hi > lo) {
                    return Err(DemoError::new(
                        format!("glove_calibration.max[{i}]"),
                        format!("max {hi} must exceed min {lo} (paper Eq. 8 divides by max - min)"),
                    ));
                }
            }
            Some(cal.min.len())
        }
        None => None,
    };

    for (k, frame) in demo.frames.iter().enumerate() {
        if !frame.t.is_finite() {
            return Err(DemoError::in_frame(
                k,
                "t",
                format!("time is not a finite number ({})", frame.t),
            ));
        }
        if k > 0 && !(frame.t > demo.frames[k - 1].t) {
            return Err(DemoError::in_frame(
                k,
                "t",
                format!(
                    "time {} does not increase (previous frame: {})",
                    frame.t,
                    demo.frames[k - 1].t
                ),
            ));
        }
        for side in Side::BOTH {
            let arm = frame.arm(side);
            let name = side_name(side);
            check_arm(arm, k, name, glove_len, limits)?;
            let q = normalise_quat(
                arm.wrist_quat,
                limits.quat_norm_tolerance,
                &format!("frames[{k}].{name}.wrist_quat"),
                Some(k),
            )?;
            // Sign continuity with the previous (already normalised) frame.
            let q = if k > 0 {
                let prev = arm_of(&out.frames[k - 1], side).wrist_quat;
                if dot4(&prev, &q) < 0.0 {
                    q.map(|v| -v)
                } else {
                    q
                }
            } else {
                q
            };
            arm_of_mut(&mut out.frames[k], side).wrist_quat = q;
            if k > 0 && demo.frames[0].arm(side).shoulder.is_some() != arm.shoulder.is_some() {
                return Err(DemoError::in_frame(
                    k,
                    &format!("{name}.shoulder"),
                    format!(
                        "shoulder is {} here but {} in frame 0; give it in every frame of an arm or in none",
                        if arm.shoulder.is_some() { "present" } else { "missing" },
                        if demo.frames[0].arm(side).shoulder.is_some() { "present" } else { "missing" }
                    ),
                ));
            }
        }
    }

    for side in Side::BOTH {
        if let Some(w) = check_lengths(&out, side, limits)? {
            out.warn(w);
        }
    }
    Ok(out)
}

fn side_name(side: Side) -> &'static str {
    match side {
        Side::Left => "left",
        Side::Right => "right",
    }
}

fn arm_of(f: &super::Frame, side: Side) -> &ArmSample {
    f.arm(side)
}

fn arm_of_mut(f: &mut super::Frame, side: Side) -> &mut ArmSample {
    match side {
        Side::Left => &mut f.left,
        Side::Right => &mut f.right,
    }
}

fn dot4(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn check_finite(v: &[f64], path: &str, frame: Option<usize>) -> Result<(), DemoError> {
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(DemoError {
                path: format!("{path}[{i}]"),
                message: format!("not a finite number ({x})"),
                frame,
            });
        }
    }
    Ok(())
}

/// A position (m): finite, each coordinate within [`MAX_COORDINATE`] of the origin.
fn check_position(v: &[f64], path: &str, frame: Option<usize>) -> Result<(), DemoError> {
    check_finite(v, path, frame)?;
    for (i, x) in v.iter().enumerate() {
        if x.abs() > MAX_COORDINATE {
            return Err(DemoError {
                path: format!("{path}[{i}]"),
                message: format!(
                    "{x} m from the origin, more than {MAX_COORDINATE} m (positions are in metres)"
                ),
                frame,
            });
        }
    }
    Ok(())
}

fn normalise_quat(
    q: [f64; 4],
    tol: f64,
    path: &str,
    frame: Option<usize>,
) -> Result<[f64; 4], DemoError> {
    check_finite(&q, path, frame)?;
    let norm = dot4(&q, &q).sqrt();
    if !((norm - 1.0).abs() <= tol) {
        return Err(DemoError {
            path: path.to_string(),
            message: format!(
                "quaternion [w, x, y, z] has norm {norm:.6}, more than {tol} from 1 (only small deviations are normalised)"
            ),
            frame,
        });
    }
    // Already unit to machine precision: keep the bits (validation is idempotent: a normalised
    // document validates to itself, bit for bit).
    if (norm - 1.0).abs() <= 4.0 * f64::EPSILON {
        return Ok(q);
    }
    Ok(q.map(|v| v / norm))
}

fn check_arm(
    arm: &ArmSample,
    k: usize,
    name: &str,
    glove_len: Option<usize>,
    limits: &ValidationLimits,
) -> Result<(), DemoError> {
    let _ = limits;
    let p = |field: &str| format!("frames[{k}].{name}.{field}");
    check_position(&arm.wrist, &p("wrist"), Some(k))?;
    check_position(&arm.elbow, &p("elbow"), Some(k))?;
    if let Some(s) = &arm.shoulder {
        check_position(s, &p("shoulder"), Some(k))?;
    }
    if let Some(g) = &arm.glove {
        check_finite(g, &p("glove"), Some(k))?;
        if let Some(i) = g.iter().position(|v| v.abs() > MAX_GLOVE_VALUE) {
            return Err(DemoError {
                path: format!("{}[{i}]", p("glove")),
                message: format!(
                    "glove angle {} has a magnitude above {MAX_GLOVE_VALUE}",
                    g[i]
                ),
                frame: Some(k),
            });
        }
        match glove_len {
            None => {
                return Err(DemoError::in_frame(
                    k,
                    &format!("{name}.glove"),
                    "glove data needs `glove_calibration` (paper Eq. 8)",
                ));
            }
            Some(len) if len != g.len() => {
                return Err(DemoError::in_frame(
                    k,
                    &format!("{name}.glove"),
                    format!("{} glove angles, but glove_calibration has {len}", g.len()),
                ));
            }
            _ => {}
        }
    }
    if let Some(h) = &arm.hand {
        check_finite(h, &p("hand"), Some(k))?;
        for (i, v) in h.iter().enumerate() {
            if !(-1e-9..=1.0 + 1e-9).contains(v) {
                return Err(DemoError {
                    path: format!("{}[{i}]", p("hand")),
                    message: format!("hand closure {v} outside [0, 1]"),
                    frame: Some(k),
                });
            }
        }
    }
    Ok(())
}

/// Forearm and upper-arm lengths: each within `length_tolerance` (relative) of its median; an
/// estimated upper arm outside it, or a fallback shoulder, is a warning (see the module
/// documentation).
fn check_lengths(
    demo: &Demonstration,
    side: Side,
    limits: &ValidationLimits,
) -> Result<Option<Warning>, DemoError> {
    let name = side_name(side);
    let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
    let wrists: Vec<_> = demo.frames.iter().map(|f| v(f.arm(side).wrist)).collect();
    let elbows: Vec<_> = demo.frames.iter().map(|f| v(f.arm(side).elbow)).collect();
    let fore: Vec<f64> = wrists
        .iter()
        .zip(&elbows)
        .map(|(w, e)| (w - e).norm())
        .collect();
    let field = format!("{name}.wrist");
    let what = "forearm (elbow to wrist)";
    if let Some(dev) = check_link(&fore, what, &field, limits)? {
        return Err(dev.error(what, &field, limits));
    }

    let field = format!("{name}.elbow");
    if demo.frames[0].arm(side).shoulder.is_some() {
        let upper: Vec<f64> = demo
            .frames
            .iter()
            .zip(&elbows)
            .map(|(f, e)| (e - v(f.arm(side).shoulder.unwrap())).norm())
            .collect();
        let what = "upper arm (shoulder to elbow)";
        return match check_link(&upper, what, &field, limits)? {
            Some(dev) => Err(dev.error(what, &field, limits)),
            None => Ok(None),
        };
    }
    let ua = demo.body.as_ref().and_then(|b| b.upper_arm_length);
    let est = estimate_shoulder(&elbows, &wrists, ua, &limits.sphere_fit);
    if est.source == ShoulderSource::Fallback {
        return Ok(Some(
            Warning::new(
                WarningCode::ShoulderFallback,
                format!(
                    "the {name} shoulder was not recorded and cannot be fitted to the elbow positions \
                     (the elbow barely moves, or moves in a line or a plane), so it is placed {:.3} m \
                     above the mean elbow ({}); the upper arm is not checked",
                    est.radius,
                    if ua.is_some() {
                        "the body's upper-arm length"
                    } else {
                        "the median forearm length: the upper arm is about as long"
                    }
                ),
            )
            .at(format!("frames[*].{name}.shoulder")),
        ));
    }
    let upper: Vec<f64> = elbows.iter().map(|e| (e - est.centre).norm()).collect();
    let what = "upper arm (estimated shoulder to elbow)";
    let Some(dev) = check_link(&upper, what, &field, limits)? else {
        return Ok(None);
    };
    if limits.strict {
        return Err(dev.error(what, &field, limits));
    }
    Ok(Some(
        Warning::new(
            WarningCode::UpperArmWanders,
            format!(
                "the {name} shoulder was not recorded; the sphere fitted to the elbow positions puts it \
                 where the {what} length reaches {:.4} m, {:.0}% from its median {:.4} m (tolerance \
                 {:.0}%) in {} frame(s): the shoulder moved, or the elbow moves too little to fit it well; \
                 the fitted shoulder is used",
                dev.length,
                dev.relative * 100.0,
                dev.median,
                limits.length_tolerance * 100.0,
                dev.count
            ),
        )
        .at(format!("frames[*].{field}"))
        .in_frames(dev.first, dev.last),
    ))
}

/// How far a link's length strays from its median, where it strays beyond the tolerance.
struct Deviation {
    /// The frame of the largest deviation, its length and relative deviation.
    frame: usize,
    length: f64,
    relative: f64,
    /// The median length.
    median: f64,
    /// First and last frame beyond the tolerance, and how many are.
    first: usize,
    last: usize,
    count: usize,
}

impl Deviation {
    fn error(&self, what: &str, field: &str, limits: &ValidationLimits) -> DemoError {
        DemoError::in_frame(
            self.frame,
            field,
            format!(
                "{what} length {:.4} m deviates {:.0}% from its median {:.4} m over the motion (tolerance {:.0}%); \
                 links are rigid, so the data is likely corrupted",
                self.length,
                self.relative * 100.0,
                self.median,
                limits.length_tolerance * 100.0
            ),
        )
    }
}

/// The deviation of `lengths` from their median, when some frame is beyond the tolerance; an
/// error for a zero median.
fn check_link(
    lengths: &[f64],
    what: &str,
    field: &str,
    limits: &ValidationLimits,
) -> Result<Option<Deviation>, DemoError> {
    let mut sorted = lengths.to_vec();
    let med = median(&mut sorted).unwrap_or(0.0);
    if !(med > 1e-6) {
        return Err(DemoError::new(
            format!("frames[*].{field}"),
            format!("{what} has zero length (median {med} m)"),
        ));
    }
    let rel: Vec<f64> = lengths.iter().map(|l| (l - med).abs() / med).collect();
    let beyond: Vec<usize> = (0..rel.len())
        .filter(|&k| rel[k] > limits.length_tolerance)
        .collect();
    let (Some(&first), Some(&last)) = (beyond.first(), beyond.last()) else {
        return Ok(None);
    };
    let frame = beyond
        .iter()
        .copied()
        .fold(first, |a, k| if rel[k] > rel[a] { k } else { a });
    Ok(Some(Deviation {
        frame,
        length: lengths[frame],
        relative: rel[frame],
        median: med,
        first,
        last,
        count: beyond.len(),
    }))
}
