//! A 7-DOF human arm model and its inverse kinematics (for the `affine` baseline, paper Section IV-A).
//!
//! Frame: the demonstration's frame after placement (x forward, y to the demonstrator's left, z up;
//! the robot base frame of YuMi has the same axes). Zero pose: the arm hanging straight down, the palm
//! facing the thigh, fingers down. Joints, in chain order (axes given for the left arm in the frame of
//! the previous joint; the right arm is the mirror image through the sagittal plane, so a mirrored
//! demonstration gives identical angles on both arms):
//!
//! | # | joint | left axis | at |
//! |---|-------|-----------|----|
//! | 0 | shoulder flexion (arm forward) | -y | shoulder |
//! | 1 | shoulder abduction (arm outward) | +x | shoulder |
//! | 2 | humeral rotation | +z | shoulder |
//! | 3 | elbow flexion | -y | elbow |
//! | 4 | forearm pronation | +z | wrist |
//! | 5 | wrist flexion | +x | wrist |
//! | 6 | wrist deviation | -y | wrist |
//!
//! The mirror of a rotation about axis `a` through S = diag(1, -1, 1) is the rotation about `-S a`
//! by the same angle, which gives the right arm's axes. The hand's canonical frame (x along the
//! fingers, z out of the back of the hand, see [`crate::demo`]) at the zero pose is x = -z, z = +y
//! (left) or -y (right).
//!
//! The inverse kinematics is a least-squares fit (the authors' "7-DOF arm fit, elbow weighted above
//! wrist"): link lengths are fixed for the whole motion (the data's lengths wobble), so the elbow,
//! wrist and hand orientation cannot all be met exactly; the elbow weighs most, then the wrist, then
//! the orientation. Each frame is seeded by the previous one so the angles stay continuous; the first
//! frame starts from the best of a few analytic guesses.

use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Unit, Vector3};

use super::lm::{self, LmSettings};
use crate::demo::Side;
use crate::math::log_so3;

/// Number of joints of the model.
pub const DOF: usize = 7;

/// Weights of the fit's residuals (elbow above wrist above orientation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitWeights {
    /// Per metre of elbow error.
    pub elbow: f64,
    /// Per metre of wrist error.
    pub wrist: f64,
    /// Per radian of hand orientation error.
    pub orientation: f64,
}

impl Default for FitWeights {
    fn default() -> Self {
        // Orientation at 0.1 m/rad: a radian of hand rotation costs as much as 5 cm of wrist error.
        FitWeights {
            elbow: 2.0,
            wrist: 1.0,
            orientation: 0.5,
        }
    }
}

/// A human arm: where it is attached and how long its links are.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanArm {
    /// Which arm (sets the mirrored axes).
    pub side: Side,
    /// Shoulder (centre of the glenohumeral joint), fixed through the motion.
    pub shoulder: Vector3<f64>,
    /// Shoulder to elbow (m).
    pub upper_arm: f64,
    /// Elbow to wrist (m).
    pub forearm: f64,
}

/// What the model (or the demonstration) says about one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmPose {
    pub elbow: Vector3<f64>,
    pub wrist: Vector3<f64>,
    /// Canonical hand frame in the arm's frame.
    pub hand: Matrix3<f64>,
}

/// The result of fitting one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    pub q: [f64; DOF],
    /// Remaining elbow and wrist position errors (m) and hand orientation error (rad).
    pub elbow_error: f64,
    pub wrist_error: f64,
    pub orientation_error: f64,
}

fn left_axes() -> [Vector3<f64>; DOF] {
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    [-y, x, z, -y, z, x, -y]
}

impl HumanArm {
    /// The joint axes in the frame of the previous joint (see the module table).
    pub fn local_axes(&self) -> [Vector3<f64>; DOF] {
        let mut a = left_axes();
        if self.side == Side::Right {
            for v in a.iter_mut() {
                // -S a with S = diag(1, -1, 1).
                *v = Vector3::new(-v.x, v.y, -v.z);
            }
        }
        a
    }

    /// The hand's canonical frame at the zero pose.
    pub fn hand_offset(&self) -> Matrix3<f64> {
        let z = if self.side == Side::Left {
            Vector3::y()
        } else {
            -Vector3::y()
        };
        let x = -Vector3::z();
        Matrix3::from_columns(&[x, z.cross(&x), z])
    }

    /// Forward kinematics, also returning each joint's axis in the arm frame and the point it acts
    /// about (for the Jacobian).
    fn fk_full(&self, q: &[f64; DOF]) -> (ArmPose, [Vector3<f64>; DOF], [Vector3<f64>; DOF]) {
        let local = self.local_axes();
        let mut r = Matrix3::identity();
        let mut axes = [Vector3::zeros(); DOF];
        let mut points = [Vector3::zeros(); DOF];
        let down = -Vector3::z();
        let mut elbow = self.shoulder;
        let mut wrist = self.shoulder;
        for i in 0..DOF {
            if i == 3 {
                elbow = self.shoulder + r * down * self.upper_arm;
            }
            if i == 4 {
                wrist = elbow + r * down * self.forearm;
            }
            axes[i] = r * local[i];
            points[i] = match i {
                0..=2 => self.shoulder,
                3 => elbow,
                _ => wrist,
            };
            r *= Rotation3::from_axis_angle(&Unit::new_unchecked(local[i]), q[i]).into_inner();
        }
        (
            ArmPose {
                elbow,
                wrist,
                hand: r * self.hand_offset(),
            },
            axes,
            points,
        )
    }

    /// Each joint's axis in the arm frame at joint angles `q`.
    pub fn joint_axes(&self, q: &[f64; DOF]) -> [Vector3<f64>; DOF] {
        self.fk_full(q).1
    }

    /// Forward kinematics: elbow, wrist and hand frame for joint angles `q`.
    pub fn fk(&self, q: &[f64; DOF]) -> ArmPose {
        self.fk_full(q).0
    }

    /// Residuals of the fit and their Jacobian (analytic: a revolute joint moves a point p by
    /// axis x (p - joint point) and turns the hand by axis; the orientation residual is the world-frame
    /// rotation vector of R(q) R*^T, whose derivative is taken as the axis (exact at zero residual)).
    fn residual(
        &self,
        q: &[f64; DOF],
        target: &ArmPose,
        w: &FitWeights,
        jac: bool,
    ) -> (DVector<f64>, Option<DMatrix<f64>>) {
        let (pose, axes, points) = self.fk_full(q);
        let mut r = DVector::zeros(9);
        let de = (pose.elbow - target.elbow) * w.elbow;
        let dw = (pose.wrist - target.wrist) * w.wrist;
        let dr = log_so3(&(pose.hand * target.hand.transpose())) * w.orientation;
        r.fixed_rows_mut::<3>(0).copy_from(&de);
        r.fixed_rows_mut::<3>(3).copy_from(&dw);
        r.fixed_rows_mut::<3>(6).copy_from(&dr);
        let j = jac.then(|| {
            let mut j = DMatrix::zeros(9, DOF);
            for i in 0..DOF {
                if i < 3 {
                    let v = axes[i].cross(&(pose.elbow - points[i])) * w.elbow;
                    j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
                }
                if i < 4 {
                    let v = axes[i].cross(&(pose.wrist - points[i])) * w.wrist;
                    j.fixed_view_mut::<3, 1>(3, i).copy_from(&v);
                }
                j.fixed_view_mut::<3, 1>(6, i)
                    .copy_from(&(axes[i] * w.orientation));
            }
            j
        });
        (r, j)
    }

    /// Fits the joint angles to one frame, starting from `seed`.
    pub fn fit(&self, target: &ArmPose, seed: &[f64; DOF], weights: &FitWeights) -> FitResult {
        let mut x = DVector::from_column_slice(seed);
        let settings = LmSettings {
            max_iterations: 60,
            ..Default::default()
        };
        lm::minimise(&mut x, &settings, |x, jac| {
            let q: [f64; DOF] = std::array::from_fn(|i| x[i]);
            self.residual(&q, target, weights, jac)
        });
        let q: [f64; DOF] = std::array::from_fn(|i| x[i]);
        let pose = self.fk(&q);
        FitResult {
            q,
            elbow_error: (pose.elbow - target.elbow).norm(),
            wrist_error: (pose.wrist - target.wrist).norm(),
            orientation_error: log_so3(&(pose.hand * target.hand.transpose())).norm(),
        }
    }

    /// Analytic shoulder angles that point the upper arm at the target elbow (the other joints 0).
    fn pointing_guess(&self, target: &ArmPose) -> [f64; DOF] {
        let u = (target.elbow - self.shoulder)
            .try_normalize(1e-9)
            .unwrap_or(-Vector3::z());
        // u = (sin q0 cos q1, +-sin q1, -cos q0 cos q1) for the axes above.
        let sy = if self.side == Side::Left { u.y } else { -u.y };
        let q1 = sy.clamp(-1.0, 1.0).asin();
        let q0 = u.x.atan2(-u.z);
        [q0, q1, 0.0, 0.0, 0.0, 0.0, 0.0]
    }

    /// Fits a whole motion, each frame seeded by the previous one (the first by the best of a grid of
    /// guesses over humeral rotation, elbow and pronation).
    pub fn fit_motion(&self, targets: &[ArmPose], weights: &FitWeights) -> Vec<FitResult> {
        self.fit_motion_until(targets, weights, &mut || false)
            .expect("never stopped")
    }

    /// [`Self::fit_motion`], asking `stop` before every frame: `None` when it said stop (at 3000
    /// frames the whole fit took 0.1-0.3 s).
    pub fn fit_motion_until(
        &self,
        targets: &[ArmPose],
        weights: &FitWeights,
        stop: &mut dyn FnMut() -> bool,
    ) -> Option<Vec<FitResult>> {
        let mut out: Vec<FitResult> = Vec::with_capacity(targets.len());
        for (n, target) in targets.iter().enumerate() {
            if stop() {
                return None;
            }
            let fit = match out.last() {
                Some(prev) => self.fit(target, &prev.q, weights),
                None => {
                    let base = self.pointing_guess(target);
                    let mut best: Option<FitResult> = None;
                    let h = std::f64::consts::FRAC_PI_2;
                    for q2 in [-h, 0.0, h] {
                        for q3 in [0.3, 1.2] {
                            for q4 in [-h, 0.0, h] {
                                let mut seed = base;
                                seed[2] = q2;
                                seed[3] = q3;
                                seed[4] = q4;
                                let f = self.fit(target, &seed, weights);
                                let score = fit_score(&f, weights);
                                if best.as_ref().is_none_or(|b| score < fit_score(b, weights)) {
                                    best = Some(f);
                                }
                            }
                        }
                    }
                    best.expect("grid is not empty")
                }
            };
            debug_assert!(fit.q.iter().all(|v| v.is_finite()), "frame {n}");
            out.push(fit);
        }
        Some(out)
    }
}

fn fit_score(f: &FitResult, w: &FitWeights) -> f64 {
    (w.elbow * f.elbow_error).powi(2)
        + (w.wrist * f.wrist_error).powi(2)
        + (w.orientation * f.orientation_error).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm(side: Side) -> HumanArm {
        let y = if side == Side::Left { 0.18 } else { -0.18 };
        HumanArm {
            side,
            shoulder: Vector3::new(0.0, y, 0.4),
            upper_arm: 0.3,
            forearm: 0.25,
        }
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let a = arm(Side::Right);
        let q = [0.4, -0.3, 0.7, 1.1, -0.5, 0.2, 0.3];
        let target = a.fk(&[0.1, 0.2, 0.3, 0.9, 0.1, 0.0, -0.2]);
        let w = FitWeights::default();
        // At zero orientation residual the analytic orientation rows are exact; compare there.
        let target = ArmPose {
            hand: a.fk(&q).hand,
            ..target
        };
        let (_, j) = a.residual(&q, &target, &w, true);
        let j = j.unwrap();
        let h = 1e-6;
        for i in 0..DOF {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let fd = (a.residual(&qp, &target, &w, false).0
                - a.residual(&qm, &target, &w, false).0)
                / (2.0 * h);
            assert!(
                (&fd - j.column(i)).amax() < 1e-6,
                "joint {i}: {fd} vs {}",
                j.column(i)
            );
        }
    }

    #[test]
    fn zero_pose_hangs_with_the_palm_to_the_thigh() {
        for side in Side::BOTH {
            let a = arm(side);
            let p = a.fk(&[0.0; DOF]);
            assert!((p.wrist - (a.shoulder - Vector3::z() * 0.55)).norm() < 1e-12);
            let r = p.hand;
            assert!((r.determinant() - 1.0).abs() < 1e-12);
            // Back of the hand (z) points away from the body.
            let outward = if side == Side::Left { 1.0 } else { -1.0 };
            assert!((r.column(2).y - outward).abs() < 1e-12);
        }
    }
}
