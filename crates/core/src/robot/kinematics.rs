//! Forward kinematics of every link and analytic Jacobians. Allocation-free after
//! [`Robot::new_state`].

use super::{collision::WorldCache, si, LinkId, Motion, Robot, ARM_DOF};
use crate::demo::Side;
use nalgebra::{Isometry3, SMatrix, Translation3, UnitQuaternion, Vector3};
use std::cell::{Cell, RefCell};

/// Preallocated scratch for one configuration: the pose of every link in the base frame (after
/// [`Robot::fk`]), plus caches for the collision queries. One per thread.
#[derive(Debug, Clone)]
pub struct KinState {
    /// Pose of every link in the base frame.
    pub(crate) poses: Vec<Isometry3<f64>>,
    /// World-frame collision primitives, filled lazily by the first collision query after `fk`.
    pub(crate) world: RefCell<WorldCache>,
    /// Whether `world` matches `poses`.
    pub(crate) world_valid: Cell<bool>,
    /// Scratch configuration for the segment check.
    pub(crate) q: Vec<f64>,
    /// Scratch per-link motion bounds for the segment check.
    pub(crate) bound: Vec<f64>,
}

/// Jacobians of one arm with respect to its 7 joints (chain order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ArmJacobians {
    /// d wrist position / dq.
    pub wrist_lin: SMatrix<f64, 3, 7>,
    /// World-frame angular velocity of the wrist: d omega = J_w dq, consistent with R <- Exp(J_w dq) R.
    pub wrist_ang: SMatrix<f64, 3, 7>,
    /// d elbow position / dq.
    pub elbow_lin: SMatrix<f64, 3, 7>,
}

impl Robot {
    /// A state sized for this robot (the only allocation).
    pub fn new_state(&self) -> KinState {
        let n = self.kin.len();
        KinState {
            poses: vec![Isometry3::identity(); n],
            world: RefCell::new(WorldCache::new(&self.geom)),
            world_valid: Cell::new(false),
            q: vec![0.0; self.dof()],
            bound: vec![0.0; n],
        }
    }

    /// Forward kinematics of every link for the configuration `q` (length [`Robot::dof`]).
    pub fn fk(&self, q: &[f64], st: &mut KinState) {
        assert_eq!(q.len(), self.dof(), "fk: configuration length");
        st.world_valid.set(false);
        for (i, k) in self.kin.iter().enumerate() {
            let parent = if k.parent == usize::MAX {
                self.root_pose
            } else {
                st.poses[k.parent]
            };
            let mut p = parent * k.origin;
            match k.motion {
                Motion::Fixed => {}
                Motion::Revolute {
                    axis,
                    var,
                    mult,
                    offset,
                } => {
                    let th = mult * q[var] + offset;
                    let (s, c) = (0.5 * th).sin_cos();
                    let jq = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
                        c,
                        axis.x * s,
                        axis.y * s,
                        axis.z * s,
                    ));
                    p.rotation *= jq;
                }
                Motion::Prismatic {
                    axis,
                    var,
                    mult,
                    offset,
                } => {
                    let d = mult * q[var] + offset;
                    p.translation =
                        Translation3::from(p.translation.vector + p.rotation * (axis * d));
                }
            }
            st.poses[i] = p;
        }
    }

    /// Pose of a link in the base frame (after [`Robot::fk`]).
    pub fn link_pose<'a>(&self, st: &'a KinState, link: LinkId) -> &'a Isometry3<f64> {
        &st.poses[link]
    }

    /// Wrist-link pose (origin and orientation) in the base frame.
    pub fn wrist_pose(&self, st: &KinState, side: Side) -> Isometry3<f64> {
        st.poses[self.wrist_link(side)]
    }

    /// Elbow point (elbow-link origin) in the base frame.
    pub fn elbow_position(&self, st: &KinState, side: Side) -> Vector3<f64> {
        st.poses[self.elbow_link(side)].translation.vector
    }

    /// Wrist and elbow Jacobians of one arm (see [`ArmJacobians`]). Couplings inside the arm, if a robot
    /// has any, are included; joints outside the arm (none, for a serial arm) are not.
    pub fn arm_jacobians(&self, st: &KinState, side: Side, out: &mut ArmJacobians) {
        let base = si(side) * ARM_DOF;
        out.wrist_lin.fill(0.0);
        out.wrist_ang.fill(0.0);
        out.elbow_lin.fill(0.0);
        let pw = st.poses[self.wrist_link(side)].translation.vector;
        let pe = st.poses[self.elbow_link(side)].translation.vector;
        let elbow = self.elbow_link(side);
        let (a, b) = self.chain_range[self.wrist_link(side)];
        let (ea, eb) = self.chain_range[elbow];
        for c in &self.chain[a..b] {
            if c.var < base || c.var >= base + ARM_DOF {
                continue;
            }
            let col = c.var - base;
            let jp = &st.poses[c.link];
            let ax = jp.rotation * c.axis * c.mult;
            if c.prismatic {
                add_col(&mut out.wrist_lin, col, &ax);
            } else {
                let o = jp.translation.vector;
                add_col(&mut out.wrist_lin, col, &ax.cross(&(pw - o)));
                add_col(&mut out.wrist_ang, col, &ax);
            }
        }
        for c in &self.chain[ea..eb] {
            if c.var < base || c.var >= base + ARM_DOF {
                continue;
            }
            let jp = &st.poses[c.link];
            let ax = jp.rotation * c.axis * c.mult;
            let v = if c.prismatic {
                ax
            } else {
                ax.cross(&(pe - jp.translation.vector))
            };
            add_col(&mut out.elbow_lin, c.var - base, &v);
        }
    }

    /// d point / d q_j for a point fixed to `link` (given in the base frame), for every actuated
    /// variable j (`out.len() == dof()`); zero for variables not on the link's chain; couplings included.
    pub fn point_jacobian(
        &self,
        st: &KinState,
        link: LinkId,
        point_world: &Vector3<f64>,
        out: &mut [Vector3<f64>],
    ) {
        assert_eq!(out.len(), self.dof(), "point_jacobian: output length");
        out.iter_mut().for_each(|v| *v = Vector3::zeros());
        let (a, b) = self.chain_range[link];
        for c in &self.chain[a..b] {
            let jp = &st.poses[c.link];
            let ax = jp.rotation * c.axis * c.mult;
            out[c.var] += if c.prismatic {
                ax
            } else {
                ax.cross(&(point_world - jp.translation.vector))
            };
        }
    }

    /// Angular Jacobian of a link (world-frame angular velocity per variable), `out.len() == dof()`.
    pub fn angular_jacobian(&self, st: &KinState, link: LinkId, out: &mut [Vector3<f64>]) {
        assert_eq!(out.len(), self.dof(), "angular_jacobian: output length");
        out.iter_mut().for_each(|v| *v = Vector3::zeros());
        let (a, b) = self.chain_range[link];
        for c in &self.chain[a..b] {
            if !c.prismatic {
                out[c.var] += st.poses[c.link].rotation * c.axis * c.mult;
            }
        }
    }

    /// The value of every URDF joint (couplings applied), by URDF joint index; fixed joints give 0.
    pub fn urdf_joint_values(&self, q: &[f64]) -> Vec<(String, f64)> {
        self.joints
            .iter()
            .filter_map(|j| j.drive.map(|(v, m, o)| (j.name.clone(), m * q[v] + o)))
            .collect()
    }
}

#[inline]
fn add_col(m: &mut SMatrix<f64, 3, 7>, col: usize, v: &Vector3<f64>) {
    m[(0, col)] += v.x;
    m[(1, col)] += v.y;
    m[(2, col)] += v.z;
}
