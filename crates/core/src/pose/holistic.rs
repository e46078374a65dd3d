//! MediaPipe Holistic `.pose` files to demonstrations.
//!
//! **Coordinates.** MediaPipe's axes (image and world landmarks alike): x toward the image's right,
//! y down, z away from the camera (more negative = closer). `POSE_WORLD_LANDMARKS` are metric with
//! the origin at the hip centre; pose-format's holistic writer stores them as `x * width`,
//! `y * height`, `z` (z is not multiplied), so x and y are divided back and z is used as metres.
//! (Checked on the shared clips: with z in metres the upper arms and forearms come out 0.2-0.3 m
//! even in frames where the arm points at the camera, i.e. where the bone is mostly along z.)
//!
//! **Torso frame.** One frame for the whole clip: for each frame, y = unit vector from the right to
//! the left shoulder (`LEFT` is the signer's left), z = the hip-centre-to-mid-shoulder direction
//! made orthogonal to y (up), x = y × z (forward, out of the chest). The clip's rotation is the
//! chordal mean of the per-frame rotations (their sum projected onto SO(3)) and its origin the mean
//! mid-shoulder point. A clip-average frame rather than a per-frame one because the shoulder
//! estimates jitter by a few centimetres: a per-frame frame would turn that jitter into rotations
//! of every wrist and elbow point (0.5 m lever arm), while a signer's torso hardly turns during a
//! sign. The per-frame shoulders are kept (`shoulder` of each arm), so torso sway is not lost; the
//! report says how far the per-frame frames deviate from the clip's (`torso_frame_spread_deg`).
//! The up direction uses the hip centre, which MediaPipe estimates even when the hips are out of
//! the image; it also makes the frame right for videos recorded rotated (signer sideways in the
//! image), where "image up" is not the signer's up.
//!
//! **Wrist orientation** (canonical hand frame: x from the wrist to the middle-finger base, z out of
//! the back of the hand, y = z × x, i.e. toward the thumb for the right hand and the little finger
//! for the left). From the hand landmarks where the hand was seen: the hand landmarks are image
//! pixels plus a relative depth z in units of the image width (MediaPipe: "roughly the same scale as
//! x"), so `(x, y, z * width)` is a weak-perspective 3-D hand in the same axes as the world
//! landmarks; its directions (wrist -> middle base, pinky base -> index base) give the rotation,
//! which is then rotated into the torso frame. Lengths in pixels never enter. A detected hand whose
//! wrist lies farther from the body's wrist in the image than the hand's own size is a swapped or
//! spurious detection and is not used. Gaps in the hand-based orientation up to `max_gap_s` are
//! filled by geodesic interpolation; elsewhere the orientation comes from the body's metric
//! wrist/index/pinky points (15/17/19, 16/18/20; the thumb point 21/22 replaces the index-pinky
//! direction when those two nearly coincide), corrected by the constant rotation that best maps the
//! body-point estimate onto the hand-landmark estimate over the frames having both (needs at least
//! [`MIN_FRAMES_FOR_CORRECTION`]), so that switching between the sources does not jump.
//! The body model's hand points are coarse: on the shared clips the two estimates differ by
//! 83-101° on average before the correction and 14-18° after it (`hand_body_angle_deg` in the
//! report). An arm whose hand is seen too rarely for its own correction borrows the other arm's,
//! mirrored through the sagittal plane (the body model's hand points are biased alike on both sides);
//! only when neither hand is seen enough is the body-point orientation used uncorrected, with errors
//! of that size. The report's notes say which applied.
//!
//! **Fingers** (`hand`: closures in [0, 1] of little, ring, middle, index, thumb bend, thumb
//! rotation), from the hand landmarks: a finger's closure is the sum of its three joint flexion
//! angles (MCP from the wrist-MCP line, PIP, DIP) over 260° (90° + 100° + 70°, the anatomical
//! ranges); thumb bend is the MCP + IP flexion over 140° (60° + 80°); thumb rotation is the angle of
//! the thumb's metacarpal (CMC -> MCP) out of the palm plane toward the palm side, over 60°. Angles
//! are scale-free, so pixel units do not matter; they are unsigned, so a hyperextended joint counts
//! as slightly bent. Short gaps are interpolated, longer ones bridged
//! (interior linearly, the ends held); an arm whose hand is never seen has no `hand` data.
//!
//! **Filling and smoothing**: see [`super::filter`] and [`super::PoseImportOptions`]. Positions,
//! rotations and closures are smoothed with the same Savitzky–Golay filter after filling.
//!
//! **Rigid bones** ([`super::PoseImportOptions::rigid_bones`], on by default): video depth errors
//! make the estimated upper arm and forearm stretch and shrink by up to ~30 % over a clip (the
//! report's `bones` are measured before this step), which the retargeting would otherwise read as
//! wrist motion. Each frame's elbow is moved along the shoulder-to-elbow direction, and the wrist
//! along the elbow-to-wrist direction, to the clip's median lengths (over both arms, which are
//! equally long in a person; these are the `body` measurements). Bone directions, which the
//! estimator gets better than depths, are kept.

// `!(x > t)` is deliberate throughout: unlike `x <= t` it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Several tracks of the same clip are indexed by frame together.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::filter::{self, SavitzkyGolay};
use super::format::{Component, PoseFile, Version};
use super::{
    BoneStats, ImportReport, LengthStats, LongGaps, PoseError, PoseImportOptions, WORLD_COMPONENT,
};
use crate::demo::{
    ArmSample, BodyMeasurements, DemoFrame, Demonstration, Frame, Side, Warning, WarningCode,
    FORMAT,
};
use crate::math::{project_so3, rotation_angle};

/// Highest frame rate accepted (video is at most a few hundred fps; the bound also keeps the
/// smoothing window, which is a fixed time span, small).
pub const MAX_FPS: f64 = 1000.0;

/// Frames with both a hand-landmark and a body-point orientation needed before the body-point
/// orientations are corrected by their mean offset.
pub const MIN_FRAMES_FOR_CORRECTION: usize = 5;

/// Sum of the finger's three flexion ranges at which its closure is 1 (rad): 90° + 100° + 70°.
const FINGER_FULL_FLEXION: f64 = 260.0 * std::f64::consts::PI / 180.0;
/// Thumb MCP + IP flexion at which thumb bend is 1 (rad): 60° + 80°.
const THUMB_FULL_BEND: f64 = 140.0 * std::f64::consts::PI / 180.0;
/// Palmar angle of the thumb metacarpal at which thumb rotation is 1 (rad).
const THUMB_FULL_ROTATION: f64 = 60.0 * std::f64::consts::PI / 180.0;

/// MediaPipe's 21 hand landmark names, in its order.
const HAND_POINTS: [&str; 21] = [
    "WRIST",
    "THUMB_CMC",
    "THUMB_MCP",
    "THUMB_IP",
    "THUMB_TIP",
    "INDEX_FINGER_MCP",
    "INDEX_FINGER_PIP",
    "INDEX_FINGER_DIP",
    "INDEX_FINGER_TIP",
    "MIDDLE_FINGER_MCP",
    "MIDDLE_FINGER_PIP",
    "MIDDLE_FINGER_DIP",
    "MIDDLE_FINGER_TIP",
    "RING_FINGER_MCP",
    "RING_FINGER_PIP",
    "RING_FINGER_DIP",
    "RING_FINGER_TIP",
    "PINKY_MCP",
    "PINKY_PIP",
    "PINKY_DIP",
    "PINKY_TIP",
];

/// The body points used per arm, `LEFT_`/`RIGHT_` prefixed.
const ARM_POINTS: [&str; 6] = ["SHOULDER", "ELBOW", "WRIST", "INDEX", "PINKY", "THUMB"];
const SHOULDER: usize = 0;
const ELBOW: usize = 1;
const WRIST: usize = 2;
const INDEX: usize = 3;
const PINKY: usize = 4;
const THUMB: usize = 5;

fn prefix(side: Side) -> &'static str {
    match side {
        Side::Left => "LEFT",
        Side::Right => "RIGHT",
    }
}

fn side_index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

/// Where a component's points and coordinates are in the body.
struct Layout<'a> {
    component: &'a Component,
    /// Index of the component's first point on the body's point axis.
    offset: usize,
    /// Dimension indices of X, Y, Z.
    xyz: [usize; 3],
}

impl<'a> Layout<'a> {
    fn find(file: &'a PoseFile, name: &str) -> Option<Result<Layout<'a>, PoseError>> {
        let (offset, component) = file.header.component(name)?;
        let mut xyz = [0; 3];
        for (k, letter) in ['X', 'Y', 'Z'].into_iter().enumerate() {
            match component.dim_index(letter) {
                // A format without the confidence letter has one letter more than stored values.
                Some(i) if i < file.body.dims => xyz[k] = i,
                Some(_) => {
                    return Some(Err(PoseError::BadFormat {
                        component: name.into(),
                        format: component.format.clone(),
                        dims: file.body.dims,
                    }))
                }
                None => {
                    return Some(Err(PoseError::NoDepth {
                        component: name.into(),
                        format: component.format.clone(),
                        letter,
                    }))
                }
            }
        }
        Some(Ok(Layout {
            component,
            offset,
            xyz,
        }))
    }

    fn point(&self, name: &str) -> Result<usize, PoseError> {
        self.component
            .point_index(name)
            .map(|i| self.offset + i)
            .ok_or_else(|| PoseError::MissingPoint {
                component: self.component.name.clone(),
                point: name.into(),
            })
    }

    /// One point over the clip, scaled per axis; `None` where not estimated.
    fn track(
        &self,
        file: &PoseFile,
        person: usize,
        point: usize,
        scale: [f64; 3],
        min_conf: f32,
    ) -> Vec<Option<Vector3<f64>>> {
        let b = &file.body;
        (0..b.frames)
            .map(|f| {
                let c = b.confidence(f, person, point);
                if !(c > min_conf) {
                    return None;
                }
                let p = b.point(f, person, point);
                let v = Vector3::new(
                    f64::from(p[self.xyz[0]]) * scale[0],
                    f64::from(p[self.xyz[1]]) * scale[1],
                    f64::from(p[self.xyz[2]]) * scale[2],
                );
                v.iter().all(|x| x.is_finite()).then_some(v)
            })
            .collect()
    }
}

/// The canonical hand frame from a wrist, the middle-finger base (or a stand-in), and a direction
/// toward the thumb side of the hand; `None` when degenerate.
fn hand_frame(
    side: Side,
    wrist: &Vector3<f64>,
    middle: &Vector3<f64>,
    thumb_side: &Vector3<f64>,
) -> Option<Matrix3<f64>> {
    let along = middle - wrist;
    let len = along.norm();
    if !(len > 1e-9) {
        return None;
    }
    let x = along / len;
    let s = thumb_side - x * thumb_side.dot(&x);
    // The thumb-side direction must not (nearly) vanish or run along the fingers.
    if !(s.norm() > 0.1 * len) {
        return None;
    }
    let s = s.normalize();
    let y = match side {
        Side::Right => s,
        Side::Left => -s,
    };
    let z = x.cross(&y);
    Some(Matrix3::from_columns(&[x, y, z]))
}

/// Angle between two vectors (rad); 0 for a zero vector.
fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let n = a.norm() * b.norm();
    if !(n > 0.0) {
        return 0.0;
    }
    a.cross(b).norm().atan2(a.dot(b))
}

/// Finger closures from the 21 hand points (any consistent 3-D units) and the hand's frame.
fn closures(p: &[Vector3<f64>; 21], frame: &Matrix3<f64>) -> [f64; 6] {
    let finger = |m: usize| {
        let flex = angle(&(p[m] - p[0]), &(p[m + 1] - p[m]))
            + angle(&(p[m + 1] - p[m]), &(p[m + 2] - p[m + 1]))
            + angle(&(p[m + 2] - p[m + 1]), &(p[m + 3] - p[m + 2]));
        (flex / FINGER_FULL_FLEXION).clamp(0.0, 1.0)
    };
    let bend = angle(&(p[2] - p[1]), &(p[3] - p[2])) + angle(&(p[3] - p[2]), &(p[4] - p[3]));
    let metacarpal = p[2] - p[1];
    let palmar = if metacarpal.norm() > 0.0 {
        (-metacarpal.normalize().dot(&frame.column(2)))
            .clamp(-1.0, 1.0)
            .asin()
    } else {
        0.0
    };
    [
        finger(17),
        finger(13),
        finger(9),
        finger(5),
        (bend / THUMB_FULL_BEND).clamp(0.0, 1.0),
        (palmar / THUMB_FULL_ROTATION).clamp(0.0, 1.0),
    ]
}

/// Chordal mean of rotations (their sum projected onto SO(3)).
fn mean_rotation(rs: impl Iterator<Item = Matrix3<f64>>) -> Option<Matrix3<f64>> {
    let mut sum = Matrix3::zeros();
    let mut n = 0;
    for r in rs {
        sum += r;
        n += 1;
    }
    (n > 0 && sum.iter().all(|v| v.is_finite())).then(|| project_so3(&sum))
}

/// Per-side data of the hand landmarks.
struct HandTrack {
    /// Hand-landmark orientation in MediaPipe axes per frame, where usable.
    rotation: Vec<Option<Matrix3<f64>>>,
    /// Closures per frame, where the hand was usable.
    closures: Vec<Option<[f64; 6]>>,
    rejected: usize,
}

fn hand_track(
    file: &PoseFile,
    opts: &PoseImportOptions,
    side: Side,
    pose_image: Option<&Layout>,
    notes: &mut Vec<Warning>,
) -> Option<HandTrack> {
    let name = format!("{}_HAND_LANDMARKS", prefix(side));
    let layout = match Layout::find(file, &name) {
        None => {
            notes.push(Warning::new(
                WarningCode::HandNotTracked,
                format!(
                    "no {name} component: {} wrist orientation from body points, no finger data",
                    prefix(side)
                ),
            ));
            return None;
        }
        Some(Err(e)) => {
            notes.push(Warning::new(
                WarningCode::HandNotTracked,
                format!(
                    "{e}: {} wrist orientation from body points, no finger data",
                    prefix(side)
                ),
            ));
            return None;
        }
        Some(Ok(l)) => l,
    };
    let mut idx = [0usize; 21];
    for (k, n) in HAND_POINTS.iter().enumerate() {
        match layout.point(n) {
            Ok(i) => idx[k] = i,
            Err(e) => {
                notes.push(Warning::new(
                    WarningCode::HandNotTracked,
                    format!(
                        "{e}: {} wrist orientation from body points, no finger data",
                        prefix(side)
                    ),
                ));
                return None;
            }
        }
    }
    let width = f64::from(file.header.dimensions.width.max(1));
    // Hand landmarks: pixels, plus depth in units of the image width.
    let scale = [1.0, 1.0, width];
    let tracks: Vec<_> = idx
        .iter()
        .map(|&i| layout.track(file, opts.person, i, scale, opts.min_confidence))
        .collect();
    // The body's wrist in the image, for the check of the hand's identity (skipped without it).
    let body_wrist = pose_image.and_then(|l| {
        let i = l.point(&format!("{}_WRIST", prefix(side))).ok()?;
        Some(l.track(file, opts.person, i, [1.0, 1.0, 0.0], opts.min_confidence))
    });
    let n = file.body.frames;
    let mut rotation = vec![None; n];
    let mut closure = vec![None; n];
    let mut rejected = 0;
    for f in 0..n {
        let Some(p) = (0..21).map(|k| tracks[k][f]).collect::<Option<Vec<_>>>() else {
            continue;
        };
        let p: [Vector3<f64>; 21] = std::array::from_fn(|k| p[k]);
        if let Some(Some(bw)) = body_wrist.as_ref().map(|t| t[f]) {
            let size = Vector3::new(p[9].x - p[0].x, p[9].y - p[0].y, 0.0).norm();
            let off = Vector3::new(p[0].x - bw.x, p[0].y - bw.y, 0.0).norm();
            if off > size.max(1e-9) {
                rejected += 1;
                continue;
            }
        }
        if let Some(r) = hand_frame(side, &p[0], &p[9], &(p[5] - p[17])) {
            closure[f] = Some(closures(&p, &r));
            rotation[f] = Some(r);
        }
    }
    Some(HandTrack {
        rotation,
        closures: closure,
        rejected,
    })
}

pub(crate) fn import(
    file: &PoseFile,
    opts: &PoseImportOptions,
) -> Result<(Demonstration, ImportReport), PoseError> {
    if !(opts.max_gap_s.is_finite() && opts.max_gap_s >= 0.0) {
        return Err(PoseError::BadOption(format!(
            "max_gap_s = {} (must be finite and >= 0)",
            opts.max_gap_s
        )));
    }
    if let Some(s) = opts.smoothing {
        if !(s.half_window_s.is_finite() && s.half_window_s >= 0.0 && s.half_window_s <= 10.0) {
            return Err(PoseError::BadOption(format!(
                "smoothing.half_window_s = {} (must be in [0, 10])",
                s.half_window_s
            )));
        }
        if s.degree > 5 {
            return Err(PoseError::BadOption(format!(
                "smoothing.degree = {} (at most 5)",
                s.degree
            )));
        }
    }
    let version = Version::from_f32(file.header.version)?;
    let body = &file.body;
    if body.people == 0 {
        return Err(PoseError::NoPeople);
    }
    if opts.person >= body.people {
        return Err(PoseError::PersonOutOfRange {
            person: opts.person,
            people: body.people,
        });
    }
    let world = match Layout::find(file, WORLD_COMPONENT) {
        None => {
            return Err(PoseError::MissingWorldLandmarks {
                found: file
                    .header
                    .components
                    .iter()
                    .map(|c| c.name.clone())
                    .collect(),
            })
        }
        Some(l) => l?,
    };
    let mut arm_idx = [[0usize; 6]; 2];
    for side in Side::BOTH {
        for (k, p) in ARM_POINTS.iter().enumerate() {
            arm_idx[side_index(side)][k] = world.point(&format!("{}_{p}", prefix(side)))?;
        }
    }
    let n = body.frames;
    if n < 2 {
        return Err(PoseError::TooFewFrames { frames: n });
    }
    let fps = f64::from(body.fps);
    if !(fps.is_finite() && fps > 0.0 && fps <= MAX_FPS) {
        return Err(PoseError::BadFps { fps: body.fps });
    }
    let dims = file.header.dimensions;
    let scale = if opts.world_scaled_by_video_size {
        if dims.width == 0 || dims.height == 0 {
            return Err(PoseError::NoVideoSize {
                width: dims.width,
                height: dims.height,
            });
        }
        [
            1.0 / f64::from(dims.width),
            1.0 / f64::from(dims.height),
            1.0,
        ]
    } else {
        [1.0; 3]
    };
    let max_gap = (opts.max_gap_s * fps + 1e-9).floor() as usize;

    // Body points: read, fill short gaps, apply the long-gap policy.
    let mut filled_body_frames = Vec::new();
    let mut arm: Vec<Vec<Vec<Vector3<f64>>>> = Vec::with_capacity(2);
    for side in Side::BOTH {
        let mut points = Vec::with_capacity(ARM_POINTS.len());
        for (k, p) in ARM_POINTS.iter().enumerate() {
            let name = format!("{}_{p}", prefix(side));
            let mut track = world.track(
                file,
                opts.person,
                arm_idx[side_index(side)][k],
                scale,
                opts.min_confidence,
            );
            let missing = track.iter().filter(|v| v.is_none()).count();
            if missing == n {
                return Err(PoseError::NeverSeen { point: name });
            }
            let long = filter::fill_short_gaps(&mut track, max_gap, filter::lerp_point);
            if let Some(g) = long.first() {
                match opts.long_gaps {
                    LongGaps::Error => {
                        return Err(PoseError::GapTooLong {
                            point: name,
                            start: g.start,
                            frames: g.len,
                            seconds: g.len as f64 / fps,
                            max: max_gap,
                        })
                    }
                    LongGaps::Bridge => filter::bridge(&mut track, filter::lerp_point),
                }
            }
            if missing > 0 {
                filled_body_frames.push((name, missing));
            }
            points.push(
                track
                    .into_iter()
                    .map(|v| v.expect("filled"))
                    .collect::<Vec<_>>(),
            );
        }
        arm.push(points);
    }

    // The clip's torso frame (MediaPipe axes -> torso axes).
    let per_frame: Vec<Option<Matrix3<f64>>> = (0..n)
        .map(|f| {
            let (l, r) = (arm[0][SHOULDER][f], arm[1][SHOULDER][f]);
            let y = l - r;
            let up = (l + r) * 0.5; // the world origin is the hip centre
            if !(y.norm() > 1e-6) {
                return None;
            }
            let y = y.normalize();
            let z = up - y * up.dot(&y);
            if !(z.norm() > 1e-6) {
                return None;
            }
            let z = z.normalize();
            Some(Matrix3::from_columns(&[y.cross(&z), y, z]))
        })
        .collect();
    let torso =
        mean_rotation(per_frame.iter().flatten().copied()).ok_or(PoseError::DegenerateTorso)?;
    let origin = (0..n)
        .map(|f| (arm[0][SHOULDER][f] + arm[1][SHOULDER][f]) * 0.5)
        .sum::<Vector3<f64>>()
        / n as f64;
    let torso_frame_spread_deg = per_frame
        .iter()
        .flatten()
        .map(|r| rotation_angle(r, &torso).to_degrees())
        .fold(0.0, f64::max);
    let rt = torso.transpose();
    let to_torso = |p: &Vector3<f64>| rt * (p - origin);
    for side_pts in arm.iter_mut() {
        for track in side_pts.iter_mut() {
            for p in track.iter_mut() {
                *p = to_torso(p);
            }
        }
    }

    let smoother = opts.smoothing.map(|s| SavitzkyGolay {
        half_window: (s.half_window_s * fps).round() as usize,
        degree: s.degree,
    });

    // Orientations and fingers.
    let mut notes = Vec::new();
    let pose_image = match Layout::find(file, "POSE_LANDMARKS") {
        Some(Ok(l)) => Some(l),
        _ => None,
    };
    let mut rotations: Vec<Vec<Matrix3<f64>>> = Vec::with_capacity(2);
    let mut hands: Vec<Option<Vec<[f64; 6]>>> = Vec::with_capacity(2);
    let mut report_seen = [0; 2];
    let mut report_rejected = [0; 2];
    let mut report_from_body = [0; 2];
    let mut report_angle = [None; 2];
    // Pass 1, per arm: the body-point and hand-landmark orientations, and the constant correction of
    // the former toward the latter where the hand was seen often enough.
    let mut sources = Vec::with_capacity(2);
    let mut own_correction: [Option<Matrix3<f64>>; 2] = [None; 2];
    for side in Side::BOTH {
        let s = side_index(side);
        let pts = &arm[s];
        // Body-point orientation, already in the torso frame.
        let from_body: Vec<Option<Matrix3<f64>>> = (0..n)
            .map(|f| {
                let (w, i, p, t) = (pts[WRIST][f], pts[INDEX][f], pts[PINKY][f], pts[THUMB][f]);
                let mid = (i + p) * 0.5;
                hand_frame(side, &w, &mid, &(i - p))
                    .or_else(|| hand_frame(side, &w, &mid, &(t - w)))
            })
            .collect();
        let hand = hand_track(file, opts, side, pose_image.as_ref(), &mut notes);
        let (from_hand, closure) = match hand {
            Some(h) => {
                report_rejected[s] = h.rejected;
                let rot: Vec<Option<Matrix3<f64>>> =
                    h.rotation.iter().map(|r| r.map(|r| rt * r)).collect();
                (rot, h.closures)
            }
            None => (vec![None; n], vec![None; n]),
        };
        report_seen[s] = from_hand.iter().filter(|r| r.is_some()).count();
        let pairs: Vec<(Matrix3<f64>, Matrix3<f64>)> = from_body
            .iter()
            .zip(&from_hand)
            .filter_map(|(b, h)| Some(((*b)?, (*h)?)))
            .collect();
        if pairs.len() >= MIN_FRAMES_FOR_CORRECTION {
            own_correction[s] = mean_rotation(pairs.iter().map(|(b, h)| b.transpose() * h));
        }
        sources.push((from_body, from_hand, closure, pairs));
    }

    // Pass 2, per arm: the correction (the arm's own; else the other arm's, mirrored; else none),
    // filling, smoothing, fingers.
    for (side, (from_body, mut from_hand, mut closure, pairs)) in
        Side::BOTH.into_iter().zip(sources)
    {
        let s = side_index(side);
        // Mirroring through the sagittal plane (S = diag(1, -1, 1)) maps one arm's canonical hand
        // frame onto the other's as R_other = S R D with D = diag(1, -1, 1) (x and z mirror, y = z × x
        // flips; see the module comment), for the body-point and the hand-landmark estimates alike. So
        // the correction C = B^T H of one arm is D C D for the other: the body model's bias in its
        // hand points is the same on both sides of a person.
        let mirrored = own_correction[1 - s].map(|c| {
            let d = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
            d * c * d
        });
        let correction = own_correction[s]
            .or(mirrored)
            .unwrap_or_else(Matrix3::identity);
        if !pairs.is_empty() {
            let k = pairs.len() as f64;
            let before = pairs.iter().map(|(b, h)| rotation_angle(b, h)).sum::<f64>() / k;
            let after = pairs
                .iter()
                .map(|(b, h)| rotation_angle(&(b * correction), h))
                .sum::<f64>()
                / k;
            report_angle[s] = Some([before.to_degrees(), after.to_degrees()]);
        }
        if own_correction[s].is_none() && from_hand.iter().any(Option::is_none) {
            notes.push(Warning::new(WarningCode::OrientationFromBody, if mirrored.is_some() {
                format!(
                    "{}: hand seen in only {} frames, so the wrist orientation of the other frames comes \
                     from the body's coarse hand points, corrected by the other arm's correction mirrored",
                    prefix(side),
                    pairs.len()
                )
            } else {
                format!(
                    "{}: hand seen in only {} frames (and the other hand too rarely to lend its \
                     correction), so the wrist orientation of the other frames comes from the body's \
                     coarse hand points without correction (errors of tens of degrees)",
                    prefix(side),
                    pairs.len()
                )
            }));
        }
        filter::fill_short_gaps(&mut from_hand, max_gap, filter::lerp_rotation);
        let mut rot: Vec<Option<Matrix3<f64>>> = from_hand
            .iter()
            .zip(&from_body)
            .map(|(h, b)| {
                h.or_else(|| {
                    report_from_body[s] += 1;
                    b.map(|b| b * correction)
                })
            })
            .collect();
        // Frames where neither source works (degenerate body points) are interpolated.
        filter::bridge(&mut rot, filter::lerp_rotation);
        let mut rot: Vec<Matrix3<f64>> = match rot.into_iter().collect::<Option<Vec<_>>>() {
            Some(r) => r,
            None => {
                notes.push(Warning::new(
                    WarningCode::NoOrientation,
                    format!(
                        "{}: no usable wrist orientation in any frame; identity used",
                        prefix(side)
                    ),
                ));
                vec![Matrix3::identity(); n]
            }
        };
        if let Some(sg) = smoother {
            rot = sg.smooth_rotations(&rot);
        }
        rotations.push(rot);

        if closure.iter().all(Option::is_none) {
            notes.push(Warning::new(
                WarningCode::HandNotTracked,
                format!(
                    "{} hand never seen: no finger data for the {} arm",
                    prefix(side),
                    prefix(side).to_lowercase()
                ),
            ));
            hands.push(None);
        } else {
            filter::fill_short_gaps(&mut closure, max_gap, filter::lerp_array);
            filter::bridge(&mut closure, filter::lerp_array);
            let mut c: Vec<[f64; 6]> = closure.into_iter().map(|c| c.expect("bridged")).collect();
            if let Some(sg) = smoother {
                c = sg.smooth_arrays(&c);
            }
            for v in c.iter_mut() {
                for x in v.iter_mut() {
                    *x = x.clamp(0.0, 1.0);
                }
            }
            hands.push(Some(c));
        }
    }

    // Smooth positions.
    if let Some(sg) = smoother {
        for side_pts in arm.iter_mut() {
            for k in [SHOULDER, ELBOW, WRIST] {
                side_pts[k] = sg.smooth_points(&side_pts[k]);
            }
        }
    }

    // Measurements.
    let len = |s: usize, a: usize, b: usize| {
        (0..n)
            .map(|f| (arm[s][a][f] - arm[s][b][f]).norm())
            .collect::<Vec<_>>()
    };
    let shoulder_width: Vec<f64> = (0..n)
        .map(|f| (arm[0][SHOULDER][f] - arm[1][SHOULDER][f]).norm())
        .collect();
    let upper = [len(0, SHOULDER, ELBOW), len(1, SHOULDER, ELBOW)];
    let fore = [len(0, ELBOW, WRIST), len(1, ELBOW, WRIST)];
    let bones = BoneStats {
        shoulder_width: LengthStats::of(&shoulder_width),
        upper_arm: [LengthStats::of(&upper[0]), LengthStats::of(&upper[1])],
        forearm: [LengthStats::of(&fore[0]), LengthStats::of(&fore[1])],
    };
    let median = |a: &[f64], b: &[f64]| {
        let mut v: Vec<f64> = a.iter().chain(b).copied().collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (upper_len, fore_len) = (median(&upper[0], &upper[1]), median(&fore[0], &fore[1]));
    if opts.rigid_bones {
        // Keep each bone's direction, give it the clip's (both arms') median length.
        for side_pts in arm.iter_mut() {
            for f in 0..n {
                let (sh, el, wr) = (
                    side_pts[SHOULDER][f],
                    side_pts[ELBOW][f],
                    side_pts[WRIST][f],
                );
                let new_el = match (el - sh).try_normalize(1e-9) {
                    Some(d) => sh + d * upper_len,
                    None => el,
                };
                let new_wr = match (wr - el).try_normalize(1e-9) {
                    Some(d) => new_el + d * fore_len,
                    None => wr + (new_el - el),
                };
                side_pts[ELBOW][f] = new_el;
                side_pts[WRIST][f] = new_wr;
            }
        }
    }

    // Assemble.
    let mut frames = Vec::with_capacity(n);
    let mut prev_q: [Option<UnitQuaternion<f64>>; 2] = [None, None];
    for f in 0..n {
        let mut sample = |s: usize| -> Result<ArmSample, PoseError> {
            let mut q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                rotations[s][f],
            ));
            if let Some(p) = prev_q[s] {
                if p.coords.dot(&q.coords) < 0.0 {
                    q = UnitQuaternion::new_unchecked(-q.into_inner());
                }
            }
            prev_q[s] = Some(q);
            let a = ArmSample {
                wrist: arm[s][WRIST][f].into(),
                wrist_quat: [q.w, q.i, q.j, q.k],
                elbow: arm[s][ELBOW][f].into(),
                shoulder: Some(arm[s][SHOULDER][f].into()),
                glove: None,
                hand: hands[s].as_ref().map(|h| h[f]),
            };
            let finite = a
                .wrist
                .iter()
                .chain(&a.wrist_quat)
                .chain(&a.elbow)
                .chain(a.shoulder.iter().flatten())
                .chain(a.hand.iter().flatten())
                .all(|v| v.is_finite());
            if !finite {
                return Err(PoseError::NonFinite {
                    frame: f,
                    what: format!("the {} arm", prefix(Side::BOTH[s]).to_lowercase()),
                });
            }
            Ok(a)
        };
        let left = sample(0)?;
        let right = sample(1)?;
        frames.push(Frame {
            t: f as f64 / fps,
            left,
            right,
        });
    }
    let demo = Demonstration {
        format: Some(FORMAT.to_string()),
        name: opts.name.clone(),
        frame: DemoFrame::Torso,
        placement: None,
        body: Some(BodyMeasurements {
            hand_length: None,
            upper_arm_length: Some(upper_len),
            forearm_length: Some(fore_len),
        }),
        glove_calibration: None,
        source: Some(format!("mediapipe-holistic (.pose v{})", version.as_str())),
        frames,
        warnings: notes.clone(),
    };
    let report = ImportReport {
        version: version.as_str(),
        fps,
        frames: n,
        video_size: [dims.width, dims.height],
        filled_body_frames,
        hand_seen_frames: report_seen,
        hand_rejected_frames: report_rejected,
        orientation_from_body_frames: report_from_body,
        hand_body_angle_deg: report_angle,
        torso_frame_spread_deg,
        bones,
        notes: notes.into_iter().map(|w| w.message).collect(),
    };
    Ok((demo, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_frame_matches_the_documented_canonical_frame() {
        // Flat right hand, palm down, fingers forward (+x), thumb to the left (+y): identity.
        let w = Vector3::zeros();
        let mid = Vector3::new(0.1, 0.0, 0.0);
        let r = hand_frame(Side::Right, &w, &mid, &Vector3::new(0.0, 0.05, 0.0)).unwrap();
        assert!((r - Matrix3::identity()).norm() < 1e-12);
        // Flat left hand, palm down, fingers forward: thumb to the right (-y); the frame is identity too
        // (y toward the little finger, z up out of the back).
        let r = hand_frame(Side::Left, &w, &mid, &Vector3::new(0.0, -0.05, 0.0)).unwrap();
        assert!((r - Matrix3::identity()).norm() < 1e-12);
        // Degenerate: thumb side along the fingers.
        assert!(hand_frame(Side::Left, &w, &mid, &Vector3::new(0.2, 0.0, 0.0)).is_none());
    }

    /// A synthetic right hand: fingers along +x, thumb side +y, back of the hand +z; each finger's
    /// joints bent toward the palm (-z) by `flex` per joint.
    fn hand(flex: f64) -> [Vector3<f64>; 21] {
        let mut p = [Vector3::zeros(); 21];
        let down = Vector3::new(0.0, 0.0, -1.0);
        for (k, y) in [(5usize, 0.03), (9, 0.0), (13, -0.015), (17, -0.03)] {
            p[k] = Vector3::new(0.09, y, 0.0);
            let d0 = p[k].normalize();
            for j in 1..4 {
                let a = flex * j as f64;
                p[k + j] = p[k + j - 1] + (d0 * a.cos() + down * a.sin()) * 0.025;
            }
        }
        // A straight thumb in the palm plane.
        for k in 1..5 {
            p[k] = Vector3::new(0.02, 0.02, 0.0) * k as f64;
        }
        p
    }

    #[test]
    fn closures_of_flat_and_curled_hands() {
        let flat = hand(0.0);
        let r = hand_frame(Side::Right, &flat[0], &flat[9], &(flat[5] - flat[17])).unwrap();
        let c = closures(&flat, &r);
        for v in &c[..4] {
            assert!(v.abs() < 1e-9, "{c:?}");
        }
        assert!(c[4] < 1e-9 && c[5] < 1e-9, "{c:?}");
        // The thumb's metacarpal tilted 30° toward the palm: rotation 30/60, bend unchanged.
        let mut opposed = flat;
        let d = Vector3::new(1.0, 1.0, 0.0).normalize();
        let a = 30f64.to_radians();
        let m = (d * a.cos() + Vector3::new(0.0, 0.0, -a.sin())) * 0.03;
        opposed[2] = opposed[1] + m;
        opposed[3] = opposed[2] + m;
        opposed[4] = opposed[3] + m;
        let c = closures(&opposed, &r);
        assert!((c[5] - 0.5).abs() < 1e-9 && c[4] < 1e-9, "{c:?}");
        let bent = hand(60f64.to_radians());
        let c = closures(&bent, &r);
        // Three joints of 60° each = 180° of 260°.
        for v in &c[..4] {
            assert!((v - 180.0 / 260.0).abs() < 1e-9, "{c:?}");
        }
    }
}
