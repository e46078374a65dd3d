//! `position-scaling` (paper Section IV-A): each arm's elbow is scaled about its shoulder by the ratio
//! of the robot's upper arm to the human's, and the wrist about the (scaled) elbow by the ratio of the
//! forearms, with the human shoulder moved onto the robot's; then the same nullspace IK as `pure-ik`.
//!
//! Lengths: the human's are the medians over the motion of |elbow - shoulder| and |wrist - elbow|
//! (the wrist before the hand-length correction); the robot's are those of its shoulder (link 1
//! origin), elbow and wrist points at the home configuration. The hand-length correction (Eq. (4),
//! wrist translation) is a per-frame offset of the wrist along the hand; it is applied to the scaled
//! wrist unchanged.

use nalgebra::Vector3;

use crate::demo::Side;
use crate::retarget::ArmTrajectories;
use crate::robot::Robot;

/// Link lengths of one arm (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmLengths {
    pub upper_arm: f64,
    pub forearm: f64,
}

/// The robot's link lengths at home.
pub fn robot_lengths(robot: &Robot, side: Side) -> ArmLengths {
    let mut st = robot.new_state();
    robot.fk(&robot.home(), &mut st);
    let e = robot.elbow_position(&st, side);
    let w = robot.wrist_pose(&st, side).translation.vector;
    ArmLengths {
        upper_arm: (e - robot.shoulder(side)).norm(),
        forearm: (w - e).norm(),
    }
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// The human's link lengths (medians over the motion).
pub fn human_lengths(
    shoulder: &Vector3<f64>,
    elbows: &[[f64; 3]],
    wrists: &[[f64; 3]],
) -> ArmLengths {
    ArmLengths {
        upper_arm: median(elbows.iter().map(|e| (v3(*e) - shoulder).norm()).collect()),
        forearm: median(
            elbows
                .iter()
                .zip(wrists)
                .map(|(e, w)| (v3(*w) - v3(*e)).norm())
                .collect(),
        ),
    }
}

/// Scales one arm's trajectories. `raw_wrists` are the wrists before the hand-length correction,
/// `reference_wrists` after it (the same frames); returns (scaled corrected wrists, scaled elbows).
pub fn scale_arm(
    human_shoulder: &Vector3<f64>,
    robot_shoulder: &Vector3<f64>,
    human: ArmLengths,
    robot: ArmLengths,
    raw_wrists: &[[f64; 3]],
    reference_wrists: &[[f64; 3]],
    elbows: &[[f64; 3]],
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let ku = robot.upper_arm / human.upper_arm;
    let kf = robot.forearm / human.forearm;
    let mut w_out = Vec::with_capacity(elbows.len());
    let mut e_out = Vec::with_capacity(elbows.len());
    for ((w_raw, w_ref), e) in raw_wrists.iter().zip(reference_wrists).zip(elbows) {
        let (w_raw, w_ref, e) = (v3(*w_raw), v3(*w_ref), v3(*e));
        let e2 = robot_shoulder + (e - human_shoulder) * ku;
        let w2 = e2 + (w_raw - e) * kf + (w_ref - w_raw);
        e_out.push([e2.x, e2.y, e2.z]);
        w_out.push([w2.x, w2.y, w2.z]);
    }
    (w_out, e_out)
}

/// The reference for the IK: `reference` (after the hand-length correction) with both arms scaled.
/// `raw` holds the wrists before that correction; `shoulders` the human's, `[left, right]`.
pub fn scale(
    robot: &Robot,
    reference: &ArmTrajectories,
    raw: &ArmTrajectories,
    shoulders: &[Vector3<f64>; 2],
) -> (ArmTrajectories, [ArmLengths; 2], [ArmLengths; 2]) {
    let mut out = reference.clone();
    let mut hl = [ArmLengths {
        upper_arm: 0.0,
        forearm: 0.0,
    }; 2];
    let mut rl = hl;
    for (k, side) in Side::BOTH.into_iter().enumerate() {
        let (raw_w, ref_w, el) = match side {
            Side::Left => (&raw.lw, &reference.lw, &reference.le),
            Side::Right => (&raw.rw, &reference.rw, &reference.re),
        };
        hl[k] = human_lengths(&shoulders[k], el, raw_w);
        rl[k] = robot_lengths(robot, side);
        let (w, e) = scale_arm(
            &shoulders[k],
            &robot.shoulder(side),
            hl[k],
            rl[k],
            raw_w,
            ref_w,
            el,
        );
        match side {
            Side::Left => {
                out.lw = w;
                out.le = e;
            }
            Side::Right => {
                out.rw = w;
                out.re = e;
            }
        }
    }
    (out, hl, rl)
}
