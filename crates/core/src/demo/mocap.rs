//! Motion-capture CSV importer (layouts like `../shared/data/mocap/*.csv`).
//!
//! Columns (header line first; comma-separated; order free):
//! - `{l,r}_wrist_{x,y,z}`: wrist position (m);
//! - `{l,r}_wrist_R00 .. R22`: the hand rigid body's rotation matrix, row-major (R01 = row 0, column
//!   1), projected onto SO(3) (SVD); or `{l,r}_wrist_q{w,x,y,z}`: its unit quaternion;
//! - `{l,r}_elbow_{x,y,z}`: elbow position (m);
//! - optional `t` (s); without it the frames are uniform at [`MocapOptions::rate_hz`] (default
//!   30 Hz: the authors' files are path points without time; 30 Hz makes their 63-300 frames 2-10 s
//!   long, an ordinary pace for one sign or a short phrase);
//! - optional `{l,r}_shoulder_{x,y,z}`; optional fingers: `{l,r}_glove_0 .. _13` (data-glove angles,
//!   needs [`MocapOptions::glove_calibration`]) or `{l,r}_hand_0 .. _5` (closures in [0, 1], in the
//!   order of [`super::ArmSample::hand`]);
//! - any other column not starting with `l_` or `r_` (such as `frame`) is ignored; an unknown `l_`/`r_`
//!   column is an error (a typo would otherwise drop data silently).
//!
//! Errors carry the line number and the column name: `line 14, column l_wrist_x`.
//!
//! **Hand-frame offset.** The rigid body's axes are not the canonical hand frame (x along the
//! fingers, z out of the back of the hand; see [`super`]). The canonical orientation is
//! `R_canonical = R_body * R_offset` (the offset's columns are the canonical axes in the body frame).
//! The offset is given ([`HandOffset::Given`]) or estimated ([`HandOffset::Estimate`]): the canonical
//! x axis is taken as the forearm direction (elbow to wrist) expressed in the body frame, averaged over
//! the frames (`x_b = normalise(sum_k R_body,k^T (w_k - e_k) / |w_k - e_k|)`), and the offset is the
//! smallest rotation taking the body's x axis onto `x_b`. Limits: this assumes the wrist is on average
//! neither flexed nor deviated (the fingers continue the forearm); the roll about the forearm
//! (which way the back of the hand faces) is not observable from a wrist pose and an elbow, so it is
//! left as the body frame's (the smallest rotation changes it least). When the forearm direction in the
//! body frame varies too much (mean resultant length below 0.5: the body slipped on the hand, or
//! the wrist bends so much that "on average straight" says nothing), the estimate is ill
//! conditioned and the **default** is used instead, with a [`WarningCode::HandOffsetDefault`]
//! warning: the identity offset, i.e. the rigid body's axes taken as the canonical hand frame, so
//! that the robot configuration's fixed rotation between the canonical hand and the wrist link
//! (`hand_frame_offset`) relates the body to the robot's link 7 directly, as the paper's authors
//! related their mocap hand frame to YuMi's link 7 by a fixed rotation. With
//! [`MocapOptions::strict`] the import fails instead.
//!
//! **Mirroring.** A one-armed file is made two-armed through the sagittal plane y = 0 of the data
//! frame: `p -> S p`, `R -> S R S` with `S = diag(1, -1, 1)`. With the canonical frame of the recorded
//! hand as columns (x, y, z) of R, `S R S = (S x, -S y, S z)`: the fingers (x) and the back of the hand
//! (z) are mirrored as the hand is, and y is the mirror image negated, so the result is a proper
//! rotation. That is the canonical frame of the other side's hand: for the left hand y points to the
//! little finger; its mirror image S y points to the little finger of the mirrored (right) hand, and
//! -S y to its thumb, which is the canonical y of a right hand. So the mirrored quaternion is directly
//! a valid canonical right-hand orientation. The offset is applied before mirroring. Finger data is
//! copied.
//!
//! The data frame: [`MocapOptions::frame`], default `robot_base` (the authors' files are already in
//! the robot's workspace, per their README).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::collections::HashMap;

use super::validate::DemoError;
use super::{
    ArmSample, DemoFrame, Demonstration, Frame, GloveCalibration, Side, Warning, WarningCode,
    FORMAT,
};
use crate::math::{project_so3, quat_from_wxyz, quat_to_wxyz};

/// The hand-frame offset of the importer.
#[derive(Debug, Clone, PartialEq)]
pub enum HandOffset {
    /// The rigid body's axes are the canonical ones.
    Identity,
    /// A fixed offset `[w, x, y, z]`: `R_canonical = R_body * R_offset`.
    Given([f64; 4]),
    /// Estimated from the data (see the module documentation).
    Estimate,
}

impl std::str::FromStr for HandOffset {
    type Err = String;

    /// `estimate`, `identity`, or a quaternion `w,x,y,z` (the command line's and the HTTP
    /// query's spelling).
    fn from_str(s: &str) -> Result<HandOffset, String> {
        match s {
            "estimate" => Ok(HandOffset::Estimate),
            "identity" => Ok(HandOffset::Identity),
            _ => {
                let v: Vec<f64> = s
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("expected estimate, identity or w,x,y,z; got {s:?}"))?;
                let q: [f64; 4] = v
                    .try_into()
                    .map_err(|_| format!("a quaternion has 4 numbers w,x,y,z; got {s:?}"))?;
                Ok(HandOffset::Given(q))
            }
        }
    }
}

/// Options of the importer.
#[derive(Debug, Clone, PartialEq)]
pub struct MocapOptions {
    /// Sampling rate (Hz) when the file has no `t` column, in [0.1, 10000]. Default 30.
    pub rate_hz: f64,
    /// Build the missing arm by mirroring the recorded one through the sagittal plane.
    pub mirror: bool,
    /// How the canonical hand frame is obtained from the rigid body's. Default: estimate.
    pub hand_offset: HandOffset,
    /// The frame the positions are in. Default `robot_base`.
    pub frame: DemoFrame,
    /// Read `R00..R22` column-major instead (the authors did not document their convention).
    pub rotation_column_major: bool,
    /// Ranges of the glove angles, required when the file has glove columns.
    pub glove_calibration: Option<GloveCalibration>,
    /// Largest |RᵀR - I| (Frobenius) of a rotation matrix that is projected onto SO(3); beyond it the
    /// row is rejected. Default 0.1.
    pub orthonormality_tolerance: f64,
    /// Name of the demonstration (e.g. the file stem).
    pub name: Option<String>,
    /// Refuse the file where an estimate is ill conditioned, instead of using the documented
    /// default with a warning. Default false.
    pub strict: bool,
}

impl Default for MocapOptions {
    fn default() -> Self {
        MocapOptions {
            rate_hz: 30.0,
            mirror: false,
            hand_offset: HandOffset::Estimate,
            frame: DemoFrame::RobotBase,
            rotation_column_major: false,
            glove_calibration: None,
            orthonormality_tolerance: 0.1,
            name: None,
            strict: false,
        }
    }
}

/// The import result.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The demonstration (not yet validated; run [`super::validate::validate`]).
    pub demo: Demonstration,
    /// The hand-frame offset used for each recorded arm, `[left, right]`, `[w, x, y, z]`.
    pub hand_offsets: [Option<[f64; 4]>; 2],
    /// For an estimated offset: the RMS angle (rad) between each frame's forearm direction and the
    /// estimated canonical x axis (how well "fingers continue the forearm" holds), `[left, right]`.
    pub offset_spread: [Option<f64>; 2],
    /// The arm built by mirroring, if any.
    pub mirrored: Option<Side>,
    /// The file's line number of each frame (1-based, header included).
    pub frame_lines: Vec<usize>,
}

impl Imported {
    /// Validates the demonstration ([`super::validate::validate`]); an error in a frame also
    /// names the frame's line in the file and the columns of the field (`line 242, columns
    /// r_elbow_x..z`), so that a refused capture can be found in its file.
    pub fn validate(
        &self,
        limits: &super::validate::ValidationLimits,
    ) -> Result<Demonstration, DemoError> {
        super::validate::validate(&self.demo, limits).map_err(|mut e| {
            if let Some(line) = e.frame.and_then(|k| self.frame_lines.get(k)) {
                let columns = columns_of(&e.path, self.mirrored);
                e.message = format!("{} (line {line}{columns})", e.message);
            }
            e
        })
    }
}

/// `, columns r_elbow_x..z` for a path `frames[k].right.elbow...` of a recorded arm.
fn columns_of(path: &str, mirrored: Option<Side>) -> String {
    let rest = path.split_once("].").map(|(_, r)| r).unwrap_or("");
    let mut parts = rest.split('.');
    let (Some(arm), Some(field)) = (parts.next(), parts.next()) else {
        return String::new();
    };
    let side = match arm {
        "left" => Side::Left,
        "right" => Side::Right,
        _ => return String::new(),
    };
    let field = field.split('[').next().unwrap_or(field);
    let recorded = if mirrored == Some(side) {
        match side {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    } else {
        side
    };
    let p = recorded.suffix();
    let mirror_note = if mirrored == Some(side) {
        " (mirrored)"
    } else {
        ""
    };
    match field {
        "wrist" | "elbow" | "shoulder" => format!(", columns {p}_{field}_x..z{mirror_note}"),
        "wrist_quat" => format!(", the {p}_wrist orientation columns{mirror_note}"),
        _ => String::new(),
    }
}

/// One recorded arm, per frame.
#[derive(Debug, Clone)]
struct RawArm {
    wrist: Vec<Vector3<f64>>,
    rot: Vec<Matrix3<f64>>,
    elbow: Vec<Vector3<f64>>,
    shoulder: Option<Vec<[f64; 3]>>,
    glove: Option<Vec<Vec<f64>>>,
    hand: Option<Vec<[f64; 6]>>,
}

fn col_err(line: usize, col: &str, message: impl Into<String>) -> DemoError {
    DemoError::new(format!("line {line}, column {col}"), message)
}

/// Imports a mocap CSV text.
pub fn import_csv(text: &str, opts: &MocapOptions) -> Result<Imported, DemoError> {
    // Motion capture records at a few Hz to a few kHz; beyond these bounds a rate is a typo (and
    // 1e308 Hz makes every velocity infinite).
    if !(opts.rate_hz.is_finite() && (0.1..=10_000.0).contains(&opts.rate_hz)) {
        return Err(DemoError::new(
            "rate_hz",
            format!(
                "must be a sampling rate in [0.1, 10000] Hz, got {}",
                opts.rate_hz
            ),
        ));
    }
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty());
    let (hline, header) = lines
        .next()
        .ok_or_else(|| DemoError::new("line 1", "empty file: no header line"))?;
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    // Looked up by name (a header of many columns must not take quadratic time).
    let mut index: HashMap<&str, usize> = HashMap::with_capacity(names.len());
    for (i, n) in names.iter().enumerate() {
        if index.insert(n, i).is_some() {
            return Err(col_err(hline, n, "column appears twice in the header"));
        }
        if (n.starts_with("l_") || n.starts_with("r_")) && !known_column(n) {
            return Err(col_err(
                hline,
                n,
                "unknown column (see the importer's documentation for the layout)",
            ));
        }
    }
    let find = |n: &str| index.get(n).copied();
    let rows: Vec<(usize, Vec<&str>)> = lines
        .map(|(i, l)| (i, l.split(',').map(str::trim).collect()))
        .collect();
    for (line, r) in &rows {
        if r.len() != names.len() {
            return Err(DemoError::new(
                format!("line {line}"),
                format!("{} fields, but the header has {}", r.len(), names.len()),
            ));
        }
    }
    let num = |line: usize, row: &[&str], col: usize| -> Result<f64, DemoError> {
        let s = row[col];
        let v: f64 = s
            .parse()
            .map_err(|_| col_err(line, &names[col], format!("{s:?} is not a number")))?;
        if !v.is_finite() {
            return Err(col_err(
                line,
                &names[col],
                format!("{s:?} is not a finite number"),
            ));
        }
        Ok(v)
    };

    // Which arms are present.
    let mut arms: [Option<RawArm>; 2] = [None, None];
    for (si, side) in Side::BOTH.iter().enumerate() {
        let p = side.suffix();
        let any = names.iter().any(|n| n.starts_with(&format!("{p}_")));
        if !any {
            continue;
        }
        let need = |n: String| {
            find(&n).ok_or_else(|| {
                col_err(
                    hline,
                    &n,
                    "missing column (the arm's other columns are present)",
                )
            })
        };
        let xyz = |base: &str| -> Result<[usize; 3], DemoError> {
            Ok([
                need(format!("{p}_{base}_x"))?,
                need(format!("{p}_{base}_y"))?,
                need(format!("{p}_{base}_z"))?,
            ])
        };
        let wc = xyz("wrist")?;
        let ec = xyz("elbow")?;
        let has_r = find(&format!("{p}_wrist_R00")).is_some();
        let has_q = find(&format!("{p}_wrist_qw")).is_some();
        let rot_cols: Vec<usize> = match (has_r, has_q) {
            (true, false) => (0..3)
                .flat_map(|i| (0..3).map(move |j| (i, j)))
                .map(|(i, j)| need(format!("{p}_wrist_R{i}{j}")))
                .collect::<Result<_, _>>()?,
            (false, true) => ["w", "x", "y", "z"]
                .iter()
                .map(|c| need(format!("{p}_wrist_q{c}")))
                .collect::<Result<_, _>>()?,
            (true, true) => {
                return Err(col_err(
                    hline,
                    &format!("{p}_wrist_qw"),
                    "both a rotation matrix and a quaternion; give one",
                ))
            }
            (false, false) => {
                return Err(col_err(
                    hline,
                    &format!("{p}_wrist_R00"),
                    "missing the wrist orientation (R00..R22 or qw..qz)",
                ))
            }
        };
        let sc = if find(&format!("{p}_shoulder_x")).is_some() {
            Some(xyz("shoulder")?)
        } else {
            None
        };
        let glove_cols: Vec<usize> = (0..)
            .map_while(|i| find(&format!("{p}_glove_{i}")))
            .collect();
        let hand_cols: Vec<usize> = (0..6)
            .filter_map(|i| find(&format!("{p}_hand_{i}")))
            .collect();
        if !hand_cols.is_empty() && hand_cols.len() != 6 {
            return Err(col_err(
                hline,
                &format!("{p}_hand_0"),
                "hand closures need all six columns _hand_0 .. _hand_5",
            ));
        }
        if let Some(n) = names.iter().find(|n| n.starts_with(&format!("{p}_glove_"))) {
            if !glove_cols.iter().any(|&c| &names[c] == n) {
                return Err(col_err(
                    hline,
                    n,
                    "glove columns must be numbered from 0 without gaps",
                ));
            }
        }
        let mut arm = RawArm {
            wrist: vec![],
            rot: vec![],
            elbow: vec![],
            shoulder: sc.map(|_| vec![]),
            glove: (!glove_cols.is_empty()).then(Vec::new),
            hand: (!hand_cols.is_empty()).then(Vec::new),
        };
        for (line, r) in &rows {
            let v3 = |c: [usize; 3]| -> Result<Vector3<f64>, DemoError> {
                Ok(Vector3::new(
                    num(*line, r, c[0])?,
                    num(*line, r, c[1])?,
                    num(*line, r, c[2])?,
                ))
            };
            arm.wrist.push(v3(wc)?);
            arm.elbow.push(v3(ec)?);
            let vals: Vec<f64> = rot_cols
                .iter()
                .map(|&c| num(*line, r, c))
                .collect::<Result<_, _>>()?;
            let rot = if has_r {
                let m = Matrix3::from_row_slice(&vals);
                let m = if opts.rotation_column_major {
                    m.transpose()
                } else {
                    m
                };
                let dev = (m.transpose() * m - Matrix3::identity()).norm();
                if !(dev <= opts.orthonormality_tolerance) || m.determinant() <= 0.0 {
                    return Err(col_err(
                        *line,
                        &format!("{p}_wrist_R00"),
                        format!(
                            "R00..R22 is not a rotation (|R^T R - I| = {dev:.3}, det = {:.3})",
                            m.determinant()
                        ),
                    ));
                }
                project_so3(&m)
            } else {
                let n = vals.iter().map(|v| v * v).sum::<f64>().sqrt();
                if !((n - 1.0).abs() <= 0.05) {
                    return Err(col_err(
                        *line,
                        &format!("{p}_wrist_qw"),
                        format!("quaternion norm {n:.4} is not 1"),
                    ));
                }
                quat_from_wxyz([vals[0], vals[1], vals[2], vals[3]])
                    .to_rotation_matrix()
                    .into_inner()
            };
            arm.rot.push(rot);
            if let (Some(c), Some(s)) = (sc, arm.shoulder.as_mut()) {
                let v = v3(c)?;
                s.push([v.x, v.y, v.z]);
            }
            if let Some(g) = arm.glove.as_mut() {
                g.push(
                    glove_cols
                        .iter()
                        .map(|&c| num(*line, r, c))
                        .collect::<Result<_, _>>()?,
                );
            }
            if let Some(h) = arm.hand.as_mut() {
                let mut a = [0.0; 6];
                for (k, &c) in hand_cols.iter().enumerate() {
                    a[k] = num(*line, r, c)?;
                }
                h.push(a);
            }
        }
        arms[si] = Some(arm);
    }

    let n = rows.len();
    if n < 2 {
        return Err(DemoError::new(
            "frames",
            format!("{n} data row(s); a demonstration needs at least 2"),
        ));
    }
    let times: Vec<f64> = match find("t") {
        Some(c) => rows
            .iter()
            .map(|(line, r)| num(*line, r, c))
            .collect::<Result<_, _>>()?,
        None => (0..n).map(|k| k as f64 / opts.rate_hz).collect(),
    };

    // Hand-frame offsets.
    let mut hand_offsets = [None, None];
    let mut offset_spread = [None, None];
    let mut warnings = Vec::new();
    for si in 0..2 {
        if let Some(arm) = arms[si].as_mut() {
            let (off, spread) = match &opts.hand_offset {
                HandOffset::Identity => (Matrix3::identity(), None),
                HandOffset::Given(q) => {
                    let nq = q.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if !(nq.is_finite() && (nq - 1.0).abs() <= 0.05) {
                        return Err(DemoError::new(
                            "hand_offset",
                            format!("quaternion norm {nq:.4} is not 1"),
                        ));
                    }
                    (quat_from_wxyz(*q).to_rotation_matrix().into_inner(), None)
                }
                HandOffset::Estimate => match estimate_offset(arm) {
                    Ok((m, s)) => (m, Some(s)),
                    Err(resultant) => {
                        let side = ["left", "right"][si];
                        let why = format!(
                            "the forearm direction in the {side} hand body's frame varies too much \
                             (mean resultant length {resultant:.2}, below 0.5: the body slipped, or the \
                             wrist bends a lot)"
                        );
                        if opts.strict {
                            return Err(DemoError::new(
                                "hand_offset",
                                format!(
                                    "cannot estimate the {side} hand-frame offset: {why}; give the offset \
                                     explicitly"
                                ),
                            ));
                        }
                        warnings.push(
                            Warning::new(
                                WarningCode::HandOffsetDefault,
                                format!(
                                    "{why}, so the {side} hand-frame offset is the default (identity: the \
                                     rigid body's axes taken as the hand's, related to the robot's wrist \
                                     link by the robot configuration's fixed rotation); give the offset \
                                     explicitly if it is known"
                                ),
                            )
                            .at(format!("hand_offset.{side}")),
                        );
                        (Matrix3::identity(), None)
                    }
                },
            };
            for r in &mut arm.rot {
                *r *= off;
            }
            hand_offsets[si] = Some(quat_to_wxyz(&UnitQuaternion::from_matrix(&off)));
            offset_spread[si] = spread;
        }
    }

    // Mirroring.
    let mut mirrored = None;
    match (&arms[0], &arms[1], opts.mirror) {
        (None, None, _) => {
            return Err(DemoError::new(
                format!("line {hline}"),
                "no arm columns (l_wrist_x ... or r_wrist_x ...)",
            ))
        }
        (Some(_), Some(_), true) => {
            return Err(DemoError::new(
                "mirror",
                "the file has both arms; mirroring needs a one-armed file",
            ))
        }
        (Some(_), None, false) | (None, Some(_), false) => {
            let have = if arms[0].is_some() { "left" } else { "right" };
            return Err(DemoError::new(
                format!("line {hline}"),
                format!("only the {have} arm is recorded; use mirroring (--mirror) to build the other arm"),
            ));
        }
        (Some(a), None, true) => {
            arms[1] = Some(mirror_arm(a));
            mirrored = Some(Side::Right);
        }
        (None, Some(a), true) => {
            arms[0] = Some(mirror_arm(a));
            mirrored = Some(Side::Left);
        }
        (Some(_), Some(_), false) => {}
    }
    let [Some(left), Some(right)] = arms else {
        unreachable!("both arms are set above")
    };
    let sample = |a: &RawArm, k: usize| ArmSample {
        wrist: a.wrist[k].into(),
        wrist_quat: quat_to_wxyz(&UnitQuaternion::from_matrix(&a.rot[k])),
        elbow: a.elbow[k].into(),
        shoulder: a.shoulder.as_ref().map(|s| s[k]),
        glove: a.glove.as_ref().map(|g| g[k].clone()),
        hand: a.hand.as_ref().map(|h| h[k]),
    };
    let frames = (0..n)
        .map(|k| Frame {
            t: times[k],
            left: sample(&left, k),
            right: sample(&right, k),
        })
        .collect();
    let has_glove = left.glove.is_some() || right.glove.is_some();
    Ok(Imported {
        demo: Demonstration {
            format: Some(FORMAT.into()),
            name: opts.name.clone(),
            frame: opts.frame,
            placement: None,
            body: None,
            glove_calibration: if has_glove {
                opts.glove_calibration.clone()
            } else {
                None
            },
            source: Some(if mirrored.is_some() {
                "mocap (mirrored)".into()
            } else {
                "mocap".into()
            }),
            frames,
            warnings,
        },
        hand_offsets,
        offset_spread,
        mirrored,
        frame_lines: rows.iter().map(|(line, _)| *line).collect(),
    })
}

fn known_column(n: &str) -> bool {
    let rest = &n[2..];
    let xyz = |base: &str| {
        ["x", "y", "z"]
            .iter()
            .any(|c| rest == format!("{base}_{c}"))
    };
    if xyz("wrist") || xyz("elbow") || xyz("shoulder") {
        return true;
    }
    if let Some(r) = rest.strip_prefix("wrist_R") {
        let b = r.as_bytes();
        return b.len() == 2 && (b'0'..=b'2').contains(&b[0]) && (b'0'..=b'2').contains(&b[1]);
    }
    if let Some(q) = rest.strip_prefix("wrist_q") {
        return ["w", "x", "y", "z"].contains(&q);
    }
    if let Some(i) = rest.strip_prefix("glove_") {
        return i.parse::<usize>().is_ok();
    }
    if let Some(i) = rest.strip_prefix("hand_") {
        return i.parse::<usize>().is_ok_and(|i| i < 6);
    }
    false
}

/// The smallest rotation taking the body's x axis onto the mean forearm direction in the body frame.
/// Returns the offset and the RMS angle between the per-frame directions and the estimate, or the
/// mean resultant length of the directions when it is below 0.5 (ill conditioned).
fn estimate_offset(arm: &RawArm) -> Result<(Matrix3<f64>, f64), f64> {
    let mut sum = Vector3::zeros();
    let mut dirs = Vec::with_capacity(arm.rot.len());
    for ((r, w), e) in arm.rot.iter().zip(&arm.wrist).zip(&arm.elbow) {
        let f = w - e;
        let len = f.norm();
        if len > 1e-9 {
            let d = r.transpose() * (f / len);
            sum += d;
            dirs.push(d);
        }
    }
    let resultant = sum.norm() / dirs.len().max(1) as f64;
    if !(resultant >= 0.5) {
        return Err(resultant);
    }
    let xb = sum / sum.norm();
    let off = Rotation3::rotation_between(&Vector3::x(), &xb)
        .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI))
        .into_inner();
    let rms = (dirs
        .iter()
        .map(|d| d.dot(&xb).clamp(-1.0, 1.0).acos().powi(2))
        .sum::<f64>()
        / dirs.len() as f64)
        .sqrt();
    Ok((off, rms))
}

/// The mirror image of an arm through the plane y = 0 (see the module documentation).
fn mirror_arm(a: &RawArm) -> RawArm {
    let s = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    let mv = |v: &Vector3<f64>| Vector3::new(v.x, -v.y, v.z);
    RawArm {
        wrist: a.wrist.iter().map(mv).collect(),
        rot: a.rot.iter().map(|r| s * r * s).collect(),
        elbow: a.elbow.iter().map(mv).collect(),
        shoulder: a
            .shoulder
            .as_ref()
            .map(|v| v.iter().map(|p| [p[0], -p[1], p[2]]).collect()),
        glove: a.glove.clone(),
        hand: a.hand.clone(),
    }
}
