//! Tracking residuals of one arm (wrist position, wrist orientation, elbow position) with their
//! analytic Jacobians, shared by the joint-trajectory problem and the TRK-N benchmark.

use nalgebra::{Matrix3, Vector3};

use crate::demo::Side;
use crate::math::{log_so3, skew};
use crate::robot::{ArmJacobians, KinState, Robot};

/// One arm's target at one path point, in the robot's base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmTarget {
    /// Wrist (link 7 origin) position.
    pub wrist: Vector3<f64>,
    /// Wrist link orientation.
    pub rotation: Matrix3<f64>,
    /// Elbow (link 4 origin) position.
    pub elbow: Vector3<f64>,
}

/// What the elbow rows of [`arm_residuals`] measure.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ElbowTerm {
    /// The elbow's position against the target's: `w_e (p_E - e*)` (m). TRK-N's definition.
    #[default]
    Position,
    /// The direction from the wrist to the elbow against the target's (its wrist to its elbow):
    /// `w_e (u - u*)`, `u = (p_E - p_W) / |p_E - p_W|`, unit vectors, so the rows are the chord
    /// of the angle between the directions (rad for small angles). What makes an arm's posture
    /// read the same, and reachable by an arm of any length: YuMi's forearm is 1.4-1.6x the
    /// human's, so the human's elbow *position* lies 14-27 cm from anywhere the robot's elbow can
    /// be while its wrist is on target (#15).
    Direction,
}

/// Weights of the three tracking terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackWeights {
    pub wrist_position: f64,
    pub wrist_orientation: f64,
    pub elbow: f64,
    /// What the elbow rows measure.
    pub elbow_term: ElbowTerm,
}

/// Inverse of the right Jacobian of SO(3) at the rotation vector `phi`:
/// `Log(Exp(phi) Exp(d)) = phi + Jr^{-1}(phi) d + O(|d|^2)`.
///
/// `Jr^{-1} = I + 1/2 [phi]x + (1/theta^2 - cot(theta/2) / (2 theta)) [phi]x^2`; the coefficient is
/// finite up to and including theta = pi (cot(pi/2) = 0), and has the series 1/12 + theta^2/720
/// near 0.
pub fn right_jacobian_inv(phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = phi.norm();
    let k = skew(phi);
    let c = if theta < 1e-4 {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        1.0 / (theta * theta) - (0.5 * theta).cos() / (0.5 * theta).sin() / (2.0 * theta)
    };
    Matrix3::identity() + k * 0.5 + k * k * c
}

/// The 9 residuals of an arm (rows: wrist position 3, orientation 3, elbow 3):
/// `w_p (p_W - p*)`, `w_o Log(R*^T R_W)`, and the elbow's term ([`ElbowTerm`]). With `jac = Some((scratch, out))`, also
/// their Jacobian with respect to the arm's 7 joints (chain order), row-major 9 x 7 in `out`.
/// `robot.fk` must have been run on `st`.
pub fn arm_residuals(
    robot: &Robot,
    st: &KinState,
    side: Side,
    target: &ArmTarget,
    w: &TrackWeights,
    r: &mut [f64; 9],
    jac: Option<(&mut ArmJacobians, &mut [f64; 63])>,
) {
    let wrist = robot.wrist_pose(st, side);
    let p = wrist.translation.vector;
    let rot = wrist.rotation.to_rotation_matrix().into_inner();
    let e = robot.elbow_position(st, side);
    let dp = (p - target.wrist) * w.wrist_position;
    let phi = log_so3(&(target.rotation.transpose() * rot));
    let dr = phi * w.wrist_orientation;
    // The elbow rows; for the direction, `v` is the robot's wrist-to-elbow vector and `u` its unit
    // (`None` when the target asks for no direction: its elbow on its wrist).
    let v = e - p;
    let want = target.elbow - target.wrist;
    let u = (w.elbow_term == ElbowTerm::Direction && want.norm() > 1e-9).then(|| v / v.norm());
    let de = match (w.elbow_term, u) {
        (ElbowTerm::Position, _) => (e - target.elbow) * w.elbow,
        (ElbowTerm::Direction, Some(u)) => (u - want / want.norm()) * w.elbow,
        (ElbowTerm::Direction, None) => Vector3::zeros(),
    };
    for i in 0..3 {
        r[i] = dp[i];
        r[3 + i] = dr[i];
        r[6 + i] = de[i];
    }
    if let Some((aj, out)) = jac {
        robot.arm_jacobians(st, side, aj);
        // d Log(R*^T Exp(J_w dq) R) = Jr^{-1}(phi) R^T J_w dq.
        let jo = right_jacobian_inv(&phi) * rot.transpose() * aj.wrist_ang * w.wrist_orientation;
        // d u = (I - u u^T) / |v| (J_E - J_W) dq.
        let je = match (w.elbow_term, u) {
            (ElbowTerm::Position, _) => aj.elbow_lin * w.elbow,
            (ElbowTerm::Direction, Some(u)) => {
                (Matrix3::identity() - u * u.transpose())
                    * (w.elbow / v.norm())
                    * (aj.elbow_lin - aj.wrist_lin)
            }
            (ElbowTerm::Direction, None) => nalgebra::SMatrix::zeros(),
        };
        for c in 0..7 {
            for i in 0..3 {
                out[i * 7 + c] = aj.wrist_lin[(i, c)] * w.wrist_position;
                out[(3 + i) * 7 + c] = jo[(i, c)];
                out[(6 + i) * 7 + c] = je[(i, c)];
            }
        }
    }
}
