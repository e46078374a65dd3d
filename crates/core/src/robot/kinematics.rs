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
    /// Scratch motion bounds for the segment check: per link, per number of leading chain joints
    /// left out (see [`Robot::check_segment`]).
    pub(crate) bound: Vec<f64>,
    /// Scratch: sin and cos of each revolute joint's half angle.
    pub(crate) half: Vec<(f64, f64)>,
    /// Whether every link is posed (false after [`Robot::fk_arms`] and before the first `fk`).
    pub(crate) complete: bool,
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
            bound: vec![0.0; self.chain.len() + n],
            half: vec![(0.0, 1.0); n],
            complete: false,
        }
    }

    /// Forward kinematics of every link for the configuration `q` (length [`Robot::dof`]).
    pub fn fk(&self, q: &[f64], st: &mut KinState) {
        assert_eq!(q.len(), self.dof(), "fk: configuration length");
        self.fk_links(q, st, &self.all_links);
        st.complete = true;
    }

    /// Forward kinematics of the base and the two arms only (every link from the root to the
    /// wrists, about a third of the links and half of the joints): what the arm-tracking steps need
    /// with [`Robot::wrist_pose`], [`Robot::elbow_position`] and [`Robot::arm_jacobians`]. The other
    /// links (hands) keep stale poses; collision queries and the views panic until the next
    /// [`Robot::fk`].
    pub fn fk_arms(&self, q: &[f64], st: &mut KinState) {
        assert_eq!(q.len(), self.dof(), "fk_arms: configuration length");
        self.fk_links(q, st, &self.arm_links);
        st.complete = false;
    }

    /// FK of `links` (topologically ordered, each with its parent in the list or already posed).
    fn fk_links(&self, q: &[f64], st: &mut KinState, links: &[usize]) {
        st.world_valid.set(false);
        // Pass 1 (independent per joint, so it pipelines): sin and cos of every half angle.
        for &i in links {
            if let Motion::Revolute {
                var, mult, offset, ..
            } = self.kin[i].motion
            {
                st.half[i] = (0.5 * (mult * q[var] + offset)).sin_cos();
            }
        }
        let root: ([f64; 4], [f64; 3]) = (
            quat_of(&self.root_pose.rotation),
            self.root_pose.translation.vector.into(),
        );
        for &i in links {
            let k = &self.kin[i];
            let (qp, tp): ([f64; 4], [f64; 3]) = if k.parent == usize::MAX {
                root
            } else {
                let p = &st.poses[k.parent];
                (quat_of(&p.rotation), p.translation.vector.into())
            };
            let o = qrot(qp, k.to);
            let mut t = [tp[0] + o[0], tp[1] + o[1], tp[2] + o[2]];
            let qc = match k.motion {
                Motion::Fixed => qmul(qp, k.qo),
                Motion::Revolute { .. } => {
                    // Joint rotation (cos, sin * axis) of the half angle; origin * joint =
                    // cos * qo + sin * (qo * axis), with qo * axis precomputed.
                    let (sn, cs) = st.half[i];
                    let ql = [
                        cs * k.qo[0] + sn * k.qa[0],
                        cs * k.qo[1] + sn * k.qa[1],
                        cs * k.qo[2] + sn * k.qa[2],
                        cs * k.qo[3] + sn * k.qa[3],
                    ];
                    qmul(qp, ql)
                }
                Motion::Prismatic {
                    axis,
                    var,
                    mult,
                    offset,
                } => {
                    let qc = qmul(qp, k.qo);
                    let d = (axis * (mult * q[var] + offset)).into();
                    let m = qrot(qc, d);
                    t = [t[0] + m[0], t[1] + m[1], t[2] + m[2]];
                    qc
                }
            };
            st.poses[i] = Isometry3::from_parts(
                Translation3::new(t[0], t[1], t[2]),
                UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
                    qc[0], qc[1], qc[2], qc[3],
                )),
            );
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
        let wrist = self.wrist_link(side);
        let elbow = self.elbow_link(side);
        let pw = st.poses[wrist].translation.vector;
        let pe = st.poses[elbow].translation.vector;
        let (a, b) = self.chain_range[wrist];
        let (ea, eb) = self.chain_range[elbow];
        // The elbow's chain is a prefix of the wrist's (checked at load): one pass over the wrist
        // chain serves both, each joint axis rotated once.
        let elbow_joints = eb - ea;
        for (n, c) in self.chain[a..b].iter().enumerate() {
            if c.var < base || c.var >= base + ARM_DOF {
                continue;
            }
            let col = c.var - base;
            let jp = &st.poses[c.link];
            let ax = jp.rotation * c.axis * c.mult;
            let in_elbow = n < elbow_joints;
            if c.prismatic {
                add_col(&mut out.wrist_lin, col, &ax);
                if in_elbow {
                    add_col(&mut out.elbow_lin, col, &ax);
                }
            } else {
                let o = jp.translation.vector;
                add_col(&mut out.wrist_lin, col, &ax.cross(&(pw - o)));
                add_col(&mut out.wrist_ang, col, &ax);
                if in_elbow {
                    add_col(&mut out.elbow_lin, col, &ax.cross(&(pe - o)));
                }
            }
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

/// `[w, x, y, z]` of a unit quaternion.
#[inline(always)]
pub(crate) fn quat_of(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// Hamilton product of `[w, x, y, z]` quaternions.
#[inline(always)]
pub(crate) fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// Rotate `v` by the unit quaternion `q`: v + w t + u x t with t = 2 u x v.
#[inline(always)]
pub(crate) fn qrot(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let (w, u) = (q[0], [q[1], q[2], q[3]]);
    let t = [
        2.0 * (u[1] * v[2] - u[2] * v[1]),
        2.0 * (u[2] * v[0] - u[0] * v[2]),
        2.0 * (u[0] * v[1] - u[1] * v[0]),
    ];
    [
        v[0] + w * t[0] + (u[1] * t[2] - u[2] * t[1]),
        v[1] + w * t[1] + (u[2] * t[0] - u[0] * t[2]),
        v[2] + w * t[2] + (u[0] * t[1] - u[1] * t[0]),
    ]
}
