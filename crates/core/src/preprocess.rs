//! Pre-processing of a (validated) demonstration: placement of the demonstrator in the robot's base
//! frame, resampling to N path points, the wrist translation to the virtual hand tip (paper Eq. 4,
//! wrist translation) and the finger mapping (paper Eq. 8, linear mapping).
//!
//! This module does not depend on the robot model: the robot side (hand length, pointing axis, the
//! fixed rotation from the canonical hand frame to the robot's wrist link, joint limits of the hand)
//! comes in as plain arguments.

use nalgebra::{Matrix3, Vector3};

use crate::demo::validate::DemoError;
use crate::demo::{ArmSample, DemoFrame, Demonstration, GloveCalibration, Placement, Side};
use crate::math::{quat_from_wxyz, slerp_so3};

/// The human hand length used when the demonstration gives none (m): the authors' value.
pub const DEFAULT_HUMAN_HAND_LENGTH: f64 = 0.145;

/// Errors of pre-processing (bad arguments; the demonstration itself is validated before).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PreprocessError {
    #[error("points: at least 2 path points are needed, got {0}")]
    TooFewPoints(usize),
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
}

/// One arm's trajectories, one entry per sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ArmPath {
    /// Wrist positions (m).
    pub wrist: Vec<Vector3<f64>>,
    /// Wrist orientations (the canonical hand frame; after [`translate_wrists`], the robot's wrist link).
    pub wrist_rot: Vec<Matrix3<f64>>,
    /// Elbow positions (m).
    pub elbow: Vec<Vector3<f64>>,
    /// Shoulder positions, when known.
    pub shoulder: Option<Vec<Vector3<f64>>>,
    /// Glove angles, when recorded.
    pub glove: Option<Vec<Vec<f64>>>,
    /// Hand closures, when given.
    pub hand: Option<Vec<[f64; 6]>>,
}

/// Both arms' trajectories at common times.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HumanPaths {
    /// Sample times (s).
    pub times: Vec<f64>,
    pub left: ArmPath,
    pub right: ArmPath,
}

impl HumanPaths {
    /// The arm of a side.
    pub fn arm(&self, side: Side) -> &ArmPath {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The wrist and elbow positions of both arms (the input of the leader-follower DMPs).
    pub fn points(&self) -> crate::dmp::ArmPoints {
        crate::dmp::ArmPoints {
            lw: self.left.wrist.clone(),
            rw: self.right.wrist.clone(),
            le: self.left.elbow.clone(),
            re: self.right.elbow.clone(),
        }
    }
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// The demonstration's frames as trajectories (no resampling). Expects a validated demonstration.
pub fn paths(demo: &Demonstration) -> HumanPaths {
    let arm = |side: Side| {
        let s = |f: &crate::demo::Frame| f.arm(side).clone();
        let samples: Vec<ArmSample> = demo.frames.iter().map(s).collect();
        ArmPath {
            wrist: samples.iter().map(|a| v3(a.wrist)).collect(),
            wrist_rot: samples
                .iter()
                .map(|a| {
                    quat_from_wxyz(a.wrist_quat)
                        .to_rotation_matrix()
                        .into_inner()
                })
                .collect(),
            elbow: samples.iter().map(|a| v3(a.elbow)).collect(),
            shoulder: samples.iter().map(|a| a.shoulder.map(v3)).collect(),
            glove: samples.iter().map(|a| a.glove.clone()).collect(),
            hand: samples.iter().map(|a| a.hand).collect(),
        }
    };
    HumanPaths {
        times: demo.frames.iter().map(|f| f.t).collect(),
        left: arm(Side::Left),
        right: arm(Side::Right),
    }
}

/// Brings a demonstration into the robot's base frame. For `frame: torso` the placement is, by
/// priority, `override_placement` (a request's), the demonstration's own `placement`, then
/// `robot_default` (the robot configuration's); positions map as `p -> R p + t` and orientations as
/// `Q -> R Q`. A `robot_base` demonstration is returned unchanged.
pub fn place(
    demo: &Demonstration,
    override_placement: Option<&Placement>,
    robot_default: &Placement,
) -> Result<Demonstration, DemoError> {
    if demo.frame == DemoFrame::RobotBase {
        return Ok(demo.clone());
    }
    let pl = override_placement
        .or(demo.placement.as_ref())
        .unwrap_or(robot_default);
    if !pl.translation.iter().all(|v| v.is_finite()) {
        return Err(DemoError::new(
            "placement.translation",
            "not a finite number",
        ));
    }
    let q = pl.rotation.unwrap_or([1.0, 0.0, 0.0, 0.0]);
    let nq = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(nq.is_finite() && (nq - 1.0).abs() <= 0.05) {
        return Err(DemoError::new(
            "placement.rotation",
            format!("quaternion norm {nq:.4} is not 1"),
        ));
    }
    let rq = quat_from_wxyz(q);
    let t = v3(pl.translation);
    let mut out = demo.clone();
    let p = |a: [f64; 3]| -> [f64; 3] { (rq * v3(a) + t).into() };
    for f in &mut out.frames {
        for arm in [&mut f.left, &mut f.right] {
            arm.wrist = p(arm.wrist);
            arm.elbow = p(arm.elbow);
            arm.shoulder = arm.shoulder.map(p);
            let o = rq * quat_from_wxyz(arm.wrist_quat);
            arm.wrist_quat = [o.w, o.i, o.j, o.k];
        }
    }
    out.frame = DemoFrame::RobotBase;
    out.placement = None;
    Ok(out)
}

/// Resamples to `n` path points spaced uniformly in time between the first and the last sample
/// (keeping the demonstration's rhythm): positions, glove angles and closures linearly, orientations
/// by slerp (geodesic), times uniform.
pub fn resample(p: &HumanPaths, n: usize) -> Result<HumanPaths, PreprocessError> {
    if n < 2 {
        return Err(PreprocessError::TooFewPoints(n));
    }
    if p.times.len() < 2 {
        return Err(PreprocessError::Invalid {
            field: "frames".into(),
            message: "at least 2 samples are needed".into(),
        });
    }
    let (t0, t1) = (p.times[0], p.times[p.times.len() - 1]);
    let times: Vec<f64> = (0..n)
        .map(|i| {
            if i + 1 == n {
                t1
            } else {
                t0 + (t1 - t0) * i as f64 / (n - 1) as f64
            }
        })
        .collect();
    // For each output time: segment index and fraction.
    let mut seg = Vec::with_capacity(n);
    let mut k = 0;
    for &t in &times {
        while k + 2 < p.times.len() && p.times[k + 1] < t {
            k += 1;
        }
        let u = ((t - p.times[k]) / (p.times[k + 1] - p.times[k])).clamp(0.0, 1.0);
        seg.push((k, u));
    }
    let lerp3 = |v: &[Vector3<f64>]| {
        seg.iter()
            .map(|&(k, u)| v[k] * (1.0 - u) + v[k + 1] * u)
            .collect::<Vec<_>>()
    };
    let arm = |a: &ArmPath| ArmPath {
        wrist: lerp3(&a.wrist),
        wrist_rot: seg
            .iter()
            .map(|&(k, u)| slerp_so3(&a.wrist_rot[k], &a.wrist_rot[k + 1], u))
            .collect(),
        elbow: lerp3(&a.elbow),
        shoulder: a.shoulder.as_ref().map(|s| lerp3(s)),
        glove: a.glove.as_ref().map(|g| {
            seg.iter()
                .map(|&(k, u)| {
                    g[k].iter()
                        .zip(&g[k + 1])
                        .map(|(x, y)| x * (1.0 - u) + y * u)
                        .collect()
                })
                .collect()
        }),
        hand: a.hand.as_ref().map(|h| {
            seg.iter()
                .map(|&(k, u)| std::array::from_fn(|i| h[k][i] * (1.0 - u) + h[k + 1][i] * u))
                .collect()
        }),
    };
    Ok(HumanPaths {
        times,
        left: arm(&p.left),
        right: arm(&p.right),
    })
}

/// The robot side of the wrist translation (Eq. 4), as plain numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotHand {
    /// Robot wrist (link 7 origin) to its hand tip along the pointing axis, L_R (m). The authors used
    /// 0.2 m for YuMi with the Inspire hand.
    pub hand_length: f64,
    /// The robot hand's pointing axis in the wrist link's frame, a_R (unit; e.g. z for YuMi's link 7).
    pub pointing_axis: Vector3<f64>,
    /// Fixed rotation from the canonical hand frame to the robot's wrist link: `R_R,W = R_H,W * this`
    /// (its columns are the link's axes in the canonical hand frame).
    pub fixed_rotation: Matrix3<f64>,
}

/// The human hand's pointing axis in the canonical hand frame (x, along the fingers).
pub const HUMAN_POINTING_AXIS: Vector3<f64> = Vector3::new(1.0, 0.0, 0.0);

/// Eq. 4 (wrist translation): from the human wrist pose to the robot wrist pose that puts the robot's
/// hand tip at the human's virtual hand tip:
/// `p_VHT = p_H,W + R_H,W L_H a_H`, `R_R,W = R_H,W R_fixed`, `p_R,W = p_VHT - R_R,W L_R a_R`.
pub fn robot_wrist(
    p_hw: &Vector3<f64>,
    r_hw: &Matrix3<f64>,
    human_hand_length: f64,
    robot: &RobotHand,
) -> (Vector3<f64>, Matrix3<f64>) {
    let tip = p_hw + r_hw * HUMAN_POINTING_AXIS * human_hand_length;
    let r_rw = r_hw * robot.fixed_rotation;
    (tip - r_rw * robot.pointing_axis * robot.hand_length, r_rw)
}

/// Applies Eq. 4 to every sample of both arms, in place: the wrists become the robot's wrist targets,
/// the orientations the robot wrist link's. `robot` is `[left, right]`.
pub fn translate_wrists(
    p: &mut HumanPaths,
    human_hand_length: f64,
    robot: &[RobotHand; 2],
) -> Result<(), PreprocessError> {
    if !(human_hand_length.is_finite() && human_hand_length >= 0.0) {
        return Err(PreprocessError::Invalid {
            field: "hand_length".into(),
            message: format!("must be a length, got {human_hand_length}"),
        });
    }
    for (arm, rh) in [(&mut p.left, &robot[0]), (&mut p.right, &robot[1])] {
        if !(rh.hand_length.is_finite()
            && rh.hand_length >= 0.0
            && (rh.pointing_axis.norm() - 1.0).abs() < 1e-6)
        {
            return Err(PreprocessError::Invalid {
                field: "robot hand".into(),
                message: "hand length must be a length and the pointing axis a unit vector".into(),
            });
        }
        for (w, r) in arm.wrist.iter_mut().zip(arm.wrist_rot.iter_mut()) {
            let (pw, rw) = robot_wrist(w, r, human_hand_length, rh);
            *w = pw;
            *r = rw;
        }
    }
    Ok(())
}

/// Which glove angles feed each of the hand's six actuated joints (averaged after Eq. 8), in the order
/// little, ring, middle, index, thumb bend, thumb rotation (the order of `hand` closures).
#[derive(Debug, Clone, PartialEq)]
pub struct GloveMap {
    /// Glove angle indices per robot joint.
    pub groups: [Vec<usize>; 6],
}

impl GloveMap {
    /// The map for a 14-angle glove (the paper's; sensor order of the common 14-sensor data gloves):
    /// 0 thumb MCP, 1 thumb IP, 2 thumb-index abduction, 3 index MCP, 4 index PIP, 5 index-middle
    /// abduction, 6 middle MCP, 7 middle PIP, 8 middle-ring abduction, 9 ring MCP, 10 ring PIP,
    /// 11 ring-little abduction, 12 little MCP, 13 little PIP. Each finger's flexion (MCP and PIP,
    /// averaged) drives its single actuated joint (the Inspire fingers couple their two joints);
    /// thumb bend <- thumb MCP and IP; thumb rotation <- thumb-index abduction. The three abductions
    /// between fingers have no counterpart on the hand and are unused.
    pub fn glove14() -> Self {
        GloveMap {
            groups: [
                vec![12, 13],
                vec![9, 10],
                vec![6, 7],
                vec![3, 4],
                vec![0, 1],
                vec![2],
            ],
        }
    }
}

/// Eq. 8 (linear mapping) from glove angles to the six actuated joints: each angle is normalised by
/// its calibration range, `(q_h - q_h,min) / (q_h,max - q_h,min)`, clamped to [0, 1] (a glove reads
/// slightly beyond its calibration; clamping keeps the robot within its limits), averaged over the
/// joint's group, and mapped to `q_r,min + u (q_r,max - q_r,min)`, where `q_r,min` is the joint
/// where the human's is at its minimum (`open`: the open hand, a glove's angles growing as the hand
/// closes) and `q_r,max` where it is at its maximum (`closed`: the fist). Not the joints' lower and
/// upper limits: a finger that curls towards its lower limit (the Inspire's) would close as the
/// human's opens. In the order of [`GloveMap`].
pub fn map_glove(
    glove: &[f64],
    calib: &GloveCalibration,
    map: &GloveMap,
    open: &[f64; 6],
    closed: &[f64; 6],
) -> Result<[f64; 6], PreprocessError> {
    let mut out = [0.0; 6];
    for (j, group) in map.groups.iter().enumerate() {
        if group.is_empty() {
            out[j] = open[j];
            continue;
        }
        let mut u = 0.0;
        for &i in group {
            let (Some(&q), Some(&lo), Some(&hi)) =
                (glove.get(i), calib.min.get(i), calib.max.get(i))
            else {
                return Err(PreprocessError::Invalid {
                    field: format!("glove[{i}]"),
                    message: format!(
                        "the glove map uses angle {i}, but the glove has {} angles",
                        glove.len()
                    ),
                });
            };
            u += if hi > lo {
                ((q - lo) / (hi - lo)).clamp(0.0, 1.0)
            } else {
                0.0
            };
        }
        u /= group.len() as f64;
        // Exact at both ends.
        out[j] = (1.0 - u) * open[j] + u * closed[j];
    }
    Ok(out)
}

/// Eq. 8 for closures already in [0, 1] (0 open, 1 closed): `q = open + u (closed - open)`, per
/// joint ([`map_glove`]).
pub fn map_hand_closure(hand: &[f64; 6], open: &[f64; 6], closed: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|j| {
        let u = hand[j].clamp(0.0, 1.0);
        (1.0 - u) * open[j] + u * closed[j]
    })
}

/// The whole pre-processing of a validated demonstration: placement, resampling to `points`, wrist
/// translation (Eq. 4) with the demonstration's hand length (or [`DEFAULT_HUMAN_HAND_LENGTH`]).
pub fn preprocess(
    demo: &Demonstration,
    override_placement: Option<&Placement>,
    robot_default: &Placement,
    points: usize,
    robot: &[RobotHand; 2],
) -> Result<HumanPaths, PreprocessError> {
    let placed =
        place(demo, override_placement, robot_default).map_err(|e| PreprocessError::Invalid {
            field: e.path,
            message: e.message,
        })?;
    let mut p = resample(&paths(&placed), points)?;
    let lh = demo
        .body
        .as_ref()
        .and_then(|b| b.hand_length)
        .unwrap_or(DEFAULT_HUMAN_HAND_LENGTH);
    translate_wrists(&mut p, lh, robot)?;
    Ok(p)
}
