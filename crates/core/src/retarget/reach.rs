//! Where the robot can reach the human's wrists at all: per path point, the closest wrist pose to
//! the human's (the pre-processed demonstration, Eq. 4-translated) that the robot finds within its
//! position limits and clear of self-collision, each point solved alone. It separates what a
//! method loses by itself from what the robot's body cannot do, so that a method's wrist error is
//! read "where reachable" (#15), and says for the rest by how much the robot falls short.
//!
//! Each point is step 1's problem for one path point ([`solve_joint_trajectory`] on one point)
//! with the wrist pose as the only tracked target (the elbow at a ten-thousandth of the wrist's
//! weight, so that it only picks among equally good wrists), no smoothness, and the collision
//! potential at the given margin; from the previous point's solution and from the home pose, the
//! better kept. A point counts as reachable when both wrists are within [`REACH_POSITION`] and
//! [`REACH_ANGLE`] of the human's and the configuration is clear on the meshes (the verdict).

use nalgebra::Vector3;

use super::ArmTrajectories;
use crate::demo::Side;
use crate::math::{log_so3, quat_from_wxyz};
use crate::optim::joint::{solve_joint_trajectory, JointSettings, JointTargets, Unstoppable};
use crate::optim::track::ArmTarget;
use crate::optim::{LmOptions, LmWorkspace};
use crate::robot::{verdict, Robot};

/// A wrist within this distance of the human's counts as reached (m).
pub const REACH_POSITION: f64 = 0.005;
/// A wrist within this angle of the human's orientation counts as reached (rad).
pub const REACH_ANGLE: f64 = 0.05;

/// Per path point and arm (`[left, right]`), the best wrist pose the robot was found to reach.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// Distance of that wrist from the human's (m).
    pub position: Vec<[f64; 2]>,
    /// Its orientation's geodesic angle from the human's (rad).
    pub angle: Vec<[f64; 2]>,
    /// Whether that configuration is clear on the meshes.
    pub clear: Vec<bool>,
}

impl Reach {
    /// Whether the robot reaches the human's wrists at point `k`.
    pub fn reachable(&self, k: usize) -> bool {
        self.clear[k]
            && self.position[k].iter().all(|&d| d <= REACH_POSITION)
            && self.angle[k].iter().all(|&a| a <= REACH_ANGLE)
    }

    /// How many points are reachable.
    pub fn reachable_points(&self) -> usize {
        (0..self.position.len())
            .filter(|&k| self.reachable(k))
            .count()
    }
}

/// The robot's best per-point reach of `human`'s wrist poses (positions and orientations; the
/// elbows only break ties), with the collision potential at `margin` (m).
pub fn wrist_reach(robot: &Robot, human: &ArmTrajectories, margin: f64) -> Reach {
    let dof = robot.dof();
    let n = human.lw.len().min(human.rw.len());
    let mut settings = JointSettings::default();
    settings.weights.elbow = 1e-4 * settings.weights.wrist_position;
    settings.weights.smoothness = 0.0;
    // Each wrist on its own: the hands' relative placement would hold a reachable wrist back
    // with an unreachable one.
    settings.weights.relative_wrists = 0.0;
    settings.margin = margin;
    settings.dense_passes = 1;
    settings.trust_region = false;
    settings.lm = LmOptions {
        max_iterations: 100,
        cost_tolerance: 1e-8,
        ..LmOptions::default()
    };
    let v = |p: &[f64; 3]| Vector3::new(p[0], p[1], p[2]);
    let rot = |q: &[f64; 4]| quat_from_wxyz(*q).to_rotation_matrix().into_inner();
    let mut hands = [0.0; 12];
    hands[..6].copy_from_slice(&robot.hand_neutral(Side::Left));
    hands[6..].copy_from_slice(&robot.hand_neutral(Side::Right));
    let mut ws = LmWorkspace::new(1, dof);
    let mut st = robot.new_state();
    let mut out = Reach {
        position: Vec::with_capacity(n),
        angle: Vec::with_capacity(n),
        clear: Vec::with_capacity(n),
    };
    let mut prev = robot.home();
    for k in 0..n {
        let one = JointTargets {
            arms: vec![[
                ArmTarget {
                    wrist: v(&human.lw[k]),
                    rotation: rot(&human.lwo[k]),
                    elbow: v(&human.le[k]),
                },
                ArmTarget {
                    wrist: v(&human.rw[k]),
                    rotation: rot(&human.rwo[k]),
                    elbow: v(&human.re[k]),
                },
            ]],
            hands: vec![hands],
        };
        let mut best: Option<(f64, Vec<f64>)> = None;
        for seed in [prev.clone(), robot.home()] {
            let sol =
                solve_joint_trajectory(robot, &one, &seed, &settings, &mut ws, &mut Unstoppable);
            let c = sol.terms.total();
            if c.is_finite() && best.as_ref().is_none_or(|b| c < b.0) {
                best = Some((c, sol.x));
            }
        }
        let q = best.map_or_else(|| prev.clone(), |b| b.1);
        robot.fk(&q, &mut st);
        let mut pos = [0.0; 2];
        let mut ang = [0.0; 2];
        for (a, side) in Side::BOTH.into_iter().enumerate() {
            let w = robot.wrist_pose(&st, side);
            let t = &one.arms[0][a];
            pos[a] = (w.translation.vector - t.wrist).norm();
            let r = w.rotation.to_rotation_matrix().into_inner();
            ang[a] = log_so3(&(t.rotation.transpose() * r)).norm();
        }
        let check = robot.check_path(&q, verdict::DEFAULT_MAX_STEP);
        out.position.push(pos);
        out.angle.push(ang);
        out.clear
            .push(check.colliding_segments == 0 && check.first_collision.is_none());
        prev = q;
    }
    out
}
