//! The model as JSON for the web page and the CLI: links with their collision primitives (type,
//! size, pose in the link frame), joints with limits, checked pairs; and a configuration's link poses.

use super::collision::PairKind;
use super::urdf::Primitive;
use super::{KinState, Robot};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::Serialize;

/// The whole model.
#[derive(Debug, Clone, Serialize)]
pub struct RobotView {
    pub id: String,
    pub name: String,
    /// Frame of every pose.
    pub base_link: String,
    /// Actuated variables: total, per arm, per hand.
    pub dof: usize,
    pub arm_dof: usize,
    pub hand_dof: usize,
    /// Actuated joints in variable order, with limits.
    pub actuated: Vec<ActuatedView>,
    /// Every URDF joint.
    pub joints: Vec<JointView>,
    /// Every link, in [`Robot::link_names`] order (the order of [`Robot::link_poses_view`]).
    pub links: Vec<LinkView>,
    /// Checked collision pairs.
    pub pairs: Vec<PairView>,
    pub home: Vec<f64>,
    pub hand_length: f64,
    /// `[x, y, z, qw, qx, qy, qz]` of the default demonstrator torso frame.
    pub default_torso_placement: [f64; 7],
    /// R_c (`[w, x, y, z]`): R_wristlink = R_canonical_hand * R_c.
    pub hand_frame_offset: [f64; 4],
}

#[derive(Debug, Clone, Serialize)]
pub struct ActuatedView {
    pub name: String,
    /// "left_arm", "right_arm", "left_hand", "right_hand".
    pub group: &'static str,
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct JointView {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub parent: String,
    pub child: String,
    /// Parent frame to joint frame: `[x, y, z, qw, qx, qy, qz]`.
    pub origin: [f64; 7],
    pub axis: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity: Option<f64>,
    /// Index of the actuated variable driving it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub variable: Option<usize>,
    /// `value = multiplier * q[variable] + offset`; present for coupled joints.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub multiplier: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct LinkView {
    pub name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    pub shapes: Vec<ShapeView>,
    /// For a link with collision meshes: `shapes` are proxies fitted to them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshView>,
}

/// A link's collision mesh, as far as the view tells it.
#[derive(Debug, Clone, Serialize)]
pub struct MeshView {
    pub triangles: usize,
    /// Volume of the mesh's convex hull (m^3).
    pub hull_volume: f64,
    /// Sum of the fitted proxies' volumes (m^3).
    pub proxy_volume: f64,
}

/// A primitive in its link's frame. Capsules and cylinders run along the local z axis of `pose`,
/// centred on it; `length` is the cylindrical part.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ShapeView {
    Capsule {
        radius: f64,
        length: f64,
        pose: [f64; 7],
    },
    Sphere {
        radius: f64,
        pose: [f64; 7],
    },
    Box {
        size: [f64; 3],
        pose: [f64; 7],
    },
    Cylinder {
        radius: f64,
        length: f64,
        pose: [f64; 7],
    },
}

#[derive(Debug, Clone, Serialize)]
pub struct PairView {
    pub a: String,
    pub b: String,
    pub kind: PairKind,
}

/// `[x, y, z, qw, qx, qy, qz]`.
pub fn pose7(p: &Isometry3<f64>) -> [f64; 7] {
    let t = p.translation.vector;
    let q = p.rotation;
    [t.x, t.y, t.z, q.w, q.i, q.j, q.k]
}

fn shape_view(p: &Primitive) -> ShapeView {
    match p {
        Primitive::Capsule { a, b, radius } => {
            let d = b - a;
            let len = d.norm();
            let mid = nalgebra::center(a, b);
            if len < 1e-12 {
                return ShapeView::Sphere {
                    radius: *radius,
                    pose: pose7(&Isometry3::translation(mid.x, mid.y, mid.z)),
                };
            }
            let rot = UnitQuaternion::rotation_between(&Vector3::z(), &d).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
            ShapeView::Capsule {
                radius: *radius,
                length: len,
                pose: pose7(&Isometry3::from_parts(mid.into(), rot)),
            }
        }
        Primitive::Cuboid { pose, half } => ShapeView::Box {
            size: (half * 2.0).into(),
            pose: pose7(pose),
        },
        Primitive::Cylinder {
            pose,
            half_height,
            radius,
        } => ShapeView::Cylinder {
            radius: *radius,
            length: half_height * 2.0,
            pose: pose7(pose),
        },
    }
}

impl Robot {
    /// The model for the web page / CLI.
    pub fn view(&self) -> RobotView {
        let names = self.link_names();
        let group = |v: usize| {
            [
                "left_arm",
                "left_arm",
                "right_arm",
                "right_arm",
                "left_hand",
                "right_hand",
            ][group_index(v)]
        };
        let actuated = (0..self.dof())
            .map(|v| ActuatedView {
                name: self.joint_names()[v].clone(),
                group: group(v),
                lower: self.lower()[v],
                upper: self.upper()[v],
                velocity: self.velocity_limits()[v],
            })
            .collect();
        let joints = self
            .joints
            .iter()
            .map(|j| {
                let movable = j.kind.is_movable();
                let finite = |x: f64| (movable && x.is_finite()).then_some(x);
                let coupled = j.drive.filter(|&(_, m, o)| m != 1.0 || o != 0.0);
                JointView {
                    name: j.name.clone(),
                    kind: j.kind.name(),
                    parent: names[j.parent].clone(),
                    child: names[j.child].clone(),
                    origin: pose7(&j.origin),
                    axis: j.axis.into(),
                    lower: finite(j.lower),
                    upper: finite(j.upper),
                    velocity: movable.then_some(j.velocity),
                    variable: j.drive.map(|d| d.0),
                    multiplier: coupled.map(|d| d.1),
                    offset: coupled.map(|d| d.2),
                }
            })
            .collect();
        let links = (0..names.len())
            .map(|l| {
                let (a, b) = self.geom.link_prims[l];
                let p = self.kin[l].parent;
                LinkView {
                    name: names[l].clone(),
                    parent: (p != usize::MAX).then(|| names[p].clone()),
                    shapes: self.geom.prims[a..b].iter().map(shape_view).collect(),
                    mesh: self.proxy_fit(l).map(|f| MeshView {
                        triangles: self.link_mesh(l).map_or(0, |m| m.triangles.len()),
                        hull_volume: f.hull_volume,
                        proxy_volume: f.proxy_volume,
                    }),
                }
            })
            .collect();
        let pairs = self
            .pairs()
            .iter()
            .zip(self.pair_kinds())
            .map(|(&(a, b), &kind)| PairView {
                a: names[a].clone(),
                b: names[b].clone(),
                kind,
            })
            .collect();
        let hq = self.hand_frame_offset(crate::demo::Side::Left);
        RobotView {
            id: self.id().to_string(),
            name: self.name().to_string(),
            base_link: names[self.base_link()].clone(),
            dof: self.dof(),
            arm_dof: super::ARM_DOF,
            hand_dof: super::HAND_DOF,
            actuated,
            joints,
            links,
            pairs,
            home: self.home(),
            hand_length: self.hand_length(),
            default_torso_placement: pose7(&self.default_torso_placement()),
            hand_frame_offset: [hq.w, hq.i, hq.j, hq.k],
        }
    }

    /// Per link (in [`Robot::link_names`] order): `[x, y, z, qw, qx, qy, qz]` in the base frame.
    pub fn link_poses_view(&self, st: &KinState) -> Vec<[f64; 7]> {
        assert!(st.complete, "link_poses_view without a full Robot::fk");
        st.poses.iter().map(pose7).collect()
    }
}

/// 0,1: left arm; 2,3: right arm; 4: left hand; 5: right hand (for `view`'s group names).
fn group_index(v: usize) -> usize {
    use super::{ARM_DOF, HAND_DOF};
    if v < ARM_DOF {
        0
    } else if v < 2 * ARM_DOF {
        2
    } else if v < 2 * ARM_DOF + HAND_DOF {
        4
    } else {
        5
    }
}
