//! The robot model: a dual-arm robot with dexterous hands from a URDF and a configuration file.
//!
//! - [`urdf`]: a bounded pre-check of the XML (roxmltree), then urdf-rs from the string, then the
//!   kinematic tree with every inconsistency reported by name.
//! - [`config`]: `robot.toml`: arms, hands, tracked frames, hand length, hand-frame rotation, ...
//! - [`kinematics`]: forward kinematics of every link ([`KinState`]), arm and point Jacobians.
//! - [`collision`]: primitives per link, checked pairs, signed distances with gradients, the dense
//!   segment check (conservative advancement).
//! - [`view`]: the model and a configuration's link poses as JSON for the web page.
//!
//! Every pose is in the base frame (the configuration's `base_link`, `yumi_base_link` for the YuMi).
//! The actuated variables, in order: left arm (7, chain order), right arm (7), left hand (6), right
//! hand (6); a hand's order is little, ring, middle, index, thumb bend, thumb rotation. Coupled joints
//! (URDF `<mimic>` or the configuration's couplings) follow their driving variable.

mod capsule_batch;
pub mod collision;
pub mod config;
pub mod error;
pub mod kinematics;
pub mod urdf;
pub mod view;

pub use collision::{PairDistance, PairKind, SegmentCheck};
pub use config::RobotConfig;
pub use error::RobotError;
pub use kinematics::{ArmJacobians, KinState};
pub use view::RobotView;

use crate::demo::Side;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use urdf::{JointKind, UrdfTree};

/// Index into the robot's link list ([`Robot::link_names`]).
pub type LinkId = usize;

/// Number of joints of an arm (the API's Jacobians are 3 x 7).
pub const ARM_DOF: usize = 7;
/// Number of actuated joints of a hand.
pub const HAND_DOF: usize = 6;

struct Builtin {
    id: &'static str,
    urdf: &'static str,
    config: &'static str,
}

const BUILTINS: &[Builtin] = &[Builtin {
    id: "yumi-inspire",
    urdf: include_str!("../../../../assets/robots/yumi-inspire/yumi_inspire.urdf"),
    config: include_str!("../../../../assets/robots/yumi-inspire/robot.toml"),
}];
const BUILTIN_IDS: &[&str] = &["yumi-inspire"];

/// How a link moves relative to its parent.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Motion {
    Fixed,
    /// Rotation `multiplier * q[var] + offset` about the unit `axis` (joint frame).
    Revolute {
        axis: Vector3<f64>,
        var: usize,
        mult: f64,
        offset: f64,
    },
    /// Translation `(multiplier * q[var] + offset) * axis`.
    Prismatic {
        axis: Vector3<f64>,
        var: usize,
        mult: f64,
        offset: f64,
    },
}

/// FK data of one link.
#[derive(Debug, Clone)]
pub(crate) struct LinkKin {
    /// Parent link (`usize::MAX` for the root).
    pub parent: usize,
    /// Parent frame to joint frame at zero.
    pub origin: Isometry3<f64>,
    /// The joint's motion.
    pub motion: Motion,
    /// `origin`'s rotation `[w, x, y, z]` and translation, for the FK loop.
    pub qo: [f64; 4],
    pub to: [f64; 3],
    /// `qo * (0, axis)` of a revolute joint (zero otherwise): origin * joint rotation of half angle
    /// a is `cos(a) qo + sin(a) qa`.
    pub qa: [f64; 4],
}

impl LinkKin {
    fn new(parent: usize, origin: Isometry3<f64>, motion: Motion) -> LinkKin {
        let qo = kinematics::quat_of(&origin.rotation);
        let qa = match motion {
            Motion::Revolute { axis, .. } => kinematics::qmul(qo, [0.0, axis.x, axis.y, axis.z]),
            _ => [0.0; 4],
        };
        LinkKin {
            parent,
            origin,
            motion,
            qo,
            to: origin.translation.vector.into(),
            qa,
        }
    }
}

/// One movable joint on the path from the root to a link (for Jacobians and motion bounds).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChainJoint {
    /// The joint's child link: its pose is the joint frame.
    pub link: usize,
    /// Axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Driving variable and multiplier (1 for actuated joints).
    pub var: usize,
    pub mult: f64,
    pub prismatic: bool,
    /// Upper bound, over all configurations, of the distance from this joint's origin to any point of
    /// the link's collision geometry (for the dense check's motion bound).
    pub reach: f64,
}

/// One URDF joint as shown to users.
#[derive(Debug, Clone)]
pub(crate) struct JointInfo {
    pub name: String,
    pub kind: JointKind,
    pub parent: LinkId,
    pub child: LinkId,
    pub origin: Isometry3<f64>,
    pub axis: Vector3<f64>,
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    /// Driving variable, multiplier, offset (movable joints).
    pub drive: Option<(usize, f64, f64)>,
}

/// An immutable robot model (Send + Sync; share it as `Arc<Robot>`).
#[derive(Debug, Clone)]
pub struct Robot {
    id: String,
    name: String,
    base_link: LinkId,
    link_names: Vec<String>,
    pub(crate) kin: Vec<LinkKin>,
    /// 0..n, and the links from the root to either wrist (both topologically ordered), for FK.
    pub(crate) all_links: Vec<usize>,
    pub(crate) arm_links: Vec<usize>,
    /// Pose of the root link in the base frame.
    pub(crate) root_pose: Isometry3<f64>,
    pub(crate) joints: Vec<JointInfo>,
    /// Per link: range into `chain`.
    pub(crate) chain_range: Vec<(usize, usize)>,
    pub(crate) chain: Vec<ChainJoint>,
    joint_names: Vec<String>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity: Vec<f64>,
    home: Vec<f64>,
    hand_neutral: [[f64; HAND_DOF]; 2],
    hand_closed: [[f64; HAND_DOF]; 2],
    hand_length: f64,
    hand_axis: Vector3<f64>,
    hand_offset: UnitQuaternion<f64>,
    placement: Isometry3<f64>,
    shoulders: [Vector3<f64>; 2],
    wrist: [LinkId; 2],
    elbow: [LinkId; 2],
    pub(crate) geom: collision::Geometry,
}

pub(crate) fn si(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

fn quat(field: &str, q: [f64; 4]) -> Result<UnitQuaternion<f64>, RobotError> {
    let v = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
    if (v.norm() - 1.0).abs() > 1e-6 {
        return Err(RobotError::field(
            field,
            format!(
                "quaternion [w, x, y, z] must have unit norm, has {}",
                v.norm()
            ),
        ));
    }
    Ok(UnitQuaternion::from_quaternion(v))
}

impl Robot {
    /// A built-in robot (`"yumi-inspire"`).
    pub fn builtin(id: &str) -> Result<Robot, RobotError> {
        let b = BUILTINS
            .iter()
            .find(|b| b.id == id)
            .ok_or_else(|| RobotError::UnknownRobot(id.to_string(), BUILTIN_IDS.join(", ")))?;
        Robot::from_strs(b.id, b.urdf, b.config)
    }

    /// Ids of the built-in robots.
    pub fn builtin_ids() -> &'static [&'static str] {
        BUILTIN_IDS
    }

    /// Load a robot from URDF text and configuration TOML. Never touches the file system.
    pub fn from_strs(id: &str, urdf_xml: &str, config_toml: &str) -> Result<Robot, RobotError> {
        let tree = urdf::parse(urdf_xml)?;
        let cfg = RobotConfig::from_toml(config_toml)?;
        Robot::build(id, tree, cfg)
    }

    fn build(id: &str, tree: UrdfTree, cfg: RobotConfig) -> Result<Robot, RobotError> {
        let link_index: HashMap<&str, usize> = tree
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let joint_index: HashMap<&str, usize> = tree
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();
        let find_link = |field: &str, name: &str| -> Result<usize, RobotError> {
            link_index.get(name).copied().ok_or_else(|| {
                RobotError::field(field, format!("link '{name}' is not in the URDF"))
            })
        };

        // Actuated variables in API order.
        let mut names: Vec<(String, String)> = Vec::new(); // (joint, field)
        for (side, arm) in [("left", &cfg.arms.left), ("right", &cfg.arms.right)] {
            for (i, j) in arm.joints.iter().enumerate() {
                names.push((j.clone(), format!("arms.{side}.joints[{i}]")));
            }
        }
        for (side, hand) in [("left", &cfg.hands.left), ("right", &cfg.hands.right)] {
            for (i, j) in hand.joints.iter().enumerate() {
                names.push((j.clone(), format!("hands.{side}.joints[{i}]")));
            }
        }
        let mut var_of: HashMap<&str, usize> = HashMap::new();
        for (v, (name, field)) in names.iter().enumerate() {
            let Some(&ji) = joint_index.get(name.as_str()) else {
                return Err(RobotError::field(
                    field,
                    format!("joint '{name}' is not in the URDF"),
                ));
            };
            let j = &tree.joints[ji];
            if !j.kind.is_movable() {
                return Err(RobotError::field(field, format!("joint '{name}' is fixed")));
            }
            if j.mimic.is_some() {
                return Err(RobotError::field(
                    field,
                    format!("joint '{name}' is actuated but has a <mimic>"),
                ));
            }
            if var_of.insert(name.as_str(), v).is_some() {
                return Err(RobotError::field(
                    field,
                    format!("joint '{name}' is listed twice"),
                ));
            }
        }
        // Couplings: URDF mimic, or the configuration's.
        let mut coupling: HashMap<String, (String, f64, f64, String)> = HashMap::new();
        for j in &tree.joints {
            if let Some((src, m, o)) = &j.mimic {
                coupling.insert(
                    j.name.clone(),
                    (src.clone(), *m, *o, format!("joint '{}' <mimic>", j.name)),
                );
            }
        }
        for (side, hand) in [("left", &cfg.hands.left), ("right", &cfg.hands.right)] {
            for (i, c) in hand.couplings.iter().enumerate() {
                let field = format!("hands.{side}.couplings[{i}]");
                if !joint_index.contains_key(c.joint.as_str()) {
                    return Err(RobotError::field(
                        field,
                        format!("joint '{}' is not in the URDF", c.joint),
                    ));
                }
                if coupling.contains_key(&c.joint) {
                    return Err(RobotError::field(
                        field,
                        format!("joint '{}' is already coupled (URDF <mimic>)", c.joint),
                    ));
                }
                coupling.insert(
                    c.joint.clone(),
                    (c.follows.clone(), c.multiplier, c.offset, field),
                );
            }
        }
        let resolve = |name: &str| -> Result<Option<(usize, f64, f64)>, RobotError> {
            let (mut m, mut o) = (1.0, 0.0);
            let mut cur = name.to_string();
            for _ in 0..=tree.joints.len() {
                if let Some(&v) = var_of.get(cur.as_str()) {
                    return Ok(Some((v, m, o)));
                }
                let Some((src, mm, oo, el)) = coupling.get(&cur) else {
                    return Ok(None);
                };
                let Some(&sj) = joint_index.get(src.as_str()) else {
                    return Err(RobotError::model(
                        el,
                        format!("follows joint '{src}', which is not in the URDF"),
                    ));
                };
                if !tree.joints[sj].kind.is_movable() {
                    return Err(RobotError::model(
                        el,
                        format!("follows joint '{src}', which is fixed"),
                    ));
                }
                // cur = mm * src + oo, src = m' ...: compose.
                o += m * oo;
                m *= mm;
                cur = src.clone();
            }
            Err(RobotError::model(
                format!("joint '{name}'"),
                "its couplings form a loop",
            ))
        };

        let n = tree.links.len();
        let mut joints = Vec::with_capacity(tree.joints.len());
        let mut kin: Vec<LinkKin> = Vec::with_capacity(n);
        let mut link_joint: Vec<Option<usize>> = vec![None; n];
        for (ji, j) in tree.joints.iter().enumerate() {
            let drive = if j.kind.is_movable() {
                match resolve(&j.name)? {
                    Some(d) => Some(d),
                    None => {
                        return Err(RobotError::model(
                            format!("joint '{}'", j.name),
                            "is movable but is neither an arm or hand joint of the configuration nor coupled to one",
                        ))
                    }
                }
            } else {
                None
            };
            link_joint[j.child] = Some(ji);
            joints.push(JointInfo {
                name: j.name.clone(),
                kind: j.kind,
                parent: j.parent,
                child: j.child,
                origin: j.origin,
                axis: j.axis,
                lower: j.lower,
                upper: j.upper,
                velocity: j.velocity,
                drive,
            });
        }
        for (li, l) in tree.links.iter().enumerate() {
            let lk = match l.parent_joint {
                None => LinkKin::new(usize::MAX, Isometry3::identity(), Motion::Fixed),
                Some(ji) => {
                    let j = &joints[ji];
                    let motion = match (j.kind, j.drive) {
                        (
                            JointKind::Revolute | JointKind::Continuous,
                            Some((var, mult, offset)),
                        ) => Motion::Revolute {
                            axis: j.axis,
                            var,
                            mult,
                            offset,
                        },
                        (JointKind::Prismatic, Some((var, mult, offset))) => Motion::Prismatic {
                            axis: j.axis,
                            var,
                            mult,
                            offset,
                        },
                        _ => Motion::Fixed,
                    };
                    LinkKin::new(j.parent, j.origin, motion)
                }
            };
            debug_assert!(li == 0 || lk.parent < li);
            kin.push(lk);
        }

        // Base frame: attached to the root by fixed joints only.
        let base_link = find_link("base_link", &cfg.base_link)?;
        let mut root_to_base = Isometry3::identity();
        let mut l = base_link;
        while let Some(ji) = link_joint[l] {
            if joints[ji].kind.is_movable() {
                return Err(RobotError::field(
                    "base_link",
                    format!(
                        "'{}' is moved by joint '{}'; the base must be fixed to the root",
                        cfg.base_link, joints[ji].name
                    ),
                ));
            }
            root_to_base = joints[ji].origin * root_to_base;
            l = joints[ji].parent;
        }
        let root_pose = root_to_base.inverse();

        // Limits of the actuated variables.
        let dof = names.len();
        let mut lower = vec![0.0; dof];
        let mut upper = vec![0.0; dof];
        let mut velocity = vec![0.0; dof];
        for (v, (name, _)) in names.iter().enumerate() {
            let j = &joints[joint_index[name.as_str()]];
            lower[v] = j.lower;
            upper[v] = j.upper;
            velocity[v] = j.velocity;
        }

        // Chains of movable joints per link (root to link).
        let mut chain_range = Vec::with_capacity(n);
        let mut chain = Vec::new();
        for li in 0..n {
            let start = chain.len();
            let mut path = Vec::new();
            let mut l = li;
            while let Some(ji) = link_joint[l] {
                if let Some((var, mult, _)) = joints[ji].drive {
                    path.push(ChainJoint {
                        link: l,
                        axis: joints[ji].axis,
                        var,
                        mult,
                        prismatic: joints[ji].kind == JointKind::Prismatic,
                        reach: 0.0,
                    });
                }
                l = joints[ji].parent;
            }
            path.reverse();
            chain.extend(path);
            chain_range.push((start, chain.len()));
        }

        // Arms and hands: check the chains.
        let mut wrist = [0; 2];
        let mut elbow = [0; 2];
        let mut shoulder_links = [0; 2];
        for (s, (side, arm)) in [("left", &cfg.arms.left), ("right", &cfg.arms.right)]
            .into_iter()
            .enumerate()
        {
            wrist[s] = find_link(&format!("arms.{side}.wrist_link"), &arm.wrist_link)?;
            elbow[s] = find_link(&format!("arms.{side}.elbow_link"), &arm.elbow_link)?;
            shoulder_links[s] =
                find_link(&format!("arms.{side}.shoulder_link"), &arm.shoulder_link)?;
            let (a, b) = chain_range[wrist[s]];
            let arm_vars: Vec<usize> = chain[a..b].iter().map(|c| c.var).collect();
            let want: Vec<usize> = (s * ARM_DOF..(s + 1) * ARM_DOF).collect();
            if arm_vars != want {
                return Err(RobotError::field(
                    format!("arms.{side}.joints"),
                    format!(
                        "are not exactly the movable joints from the root to the wrist link '{}', in chain order",
                        arm.wrist_link
                    ),
                ));
            }
            for (field, link) in [
                ("elbow_link", elbow[s]),
                ("shoulder_link", shoulder_links[s]),
            ] {
                if !is_ancestor(&kin, link, wrist[s]) {
                    return Err(RobotError::field(
                        format!("arms.{side}.{field}"),
                        format!(
                            "'{}' is not on the chain to the wrist link",
                            tree.links[link].name
                        ),
                    ));
                }
            }
        }
        for (s, (side, hand)) in [("left", &cfg.hands.left), ("right", &cfg.hands.right)]
            .into_iter()
            .enumerate()
        {
            for (i, name) in hand.joints.iter().enumerate() {
                let child = joints[joint_index[name.as_str()]].child;
                if !is_ancestor(&kin, wrist[s], child) {
                    return Err(RobotError::field(
                        format!("hands.{side}.joints[{i}]"),
                        format!("joint '{name}' is not below the {side} wrist link"),
                    ));
                }
            }
        }
        let mut home = Vec::with_capacity(dof);
        home.extend_from_slice(&cfg.arms.left.home);
        home.extend_from_slice(&cfg.arms.right.home);
        let mut hand_neutral = [[0.0; HAND_DOF]; 2];
        let mut hand_closed = [[0.0; HAND_DOF]; 2];
        for (s, hand) in [&cfg.hands.left, &cfg.hands.right].into_iter().enumerate() {
            hand_neutral[s].copy_from_slice(&hand.neutral);
            hand_closed[s].copy_from_slice(&hand.closed);
        }
        home.extend_from_slice(&hand_neutral[0]);
        home.extend_from_slice(&hand_neutral[1]);
        for (v, x) in home.iter().enumerate() {
            if *x < lower[v] - 1e-12 || *x > upper[v] + 1e-12 {
                return Err(RobotError::field(
                    "arms.*.home / hands.*.neutral",
                    format!(
                        "{} = {x} is outside its limits [{}, {}]",
                        names[v].0, lower[v], upper[v]
                    ),
                ));
            }
        }
        for (s, side) in ["left", "right"].into_iter().enumerate() {
            for (k, &x) in hand_closed[s].iter().enumerate() {
                let v = 2 * ARM_DOF + s * HAND_DOF + k;
                if x < lower[v] - 1e-12 || x > upper[v] + 1e-12 {
                    return Err(RobotError::field(
                        format!("hands.{side}.closed[{k}]"),
                        format!(
                            "{x} is outside the limits [{}, {}] of {}",
                            lower[v], upper[v], names[v].0
                        ),
                    ));
                }
            }
        }

        let hand_axis = Vector3::from(cfg.hand_axis).normalize();
        let hand_offset = quat("hand_frame_offset", cfg.hand_frame_offset)?;
        let placement = Isometry3::from_parts(
            Translation3::from(Vector3::from(cfg.placement.translation)),
            quat("placement.rotation", cfg.placement.rotation)?,
        );
        let arm_root = [&cfg.arms.left, &cfg.arms.right]
            .map(|a| joints[joint_index[a.joints[0].as_str()]].child);
        let geom = collision::Geometry::build(
            &tree,
            &kin,
            arm_root,
            wrist,
            &cfg.never_collide,
            &cfg.never_collide_subtree,
        )?;

        let mut robot = Robot {
            id: id.to_string(),
            name: cfg.name.clone(),
            base_link,
            link_names: tree.links.iter().map(|l| l.name.clone()).collect(),
            all_links: (0..n).collect(),
            arm_links: (0..n)
                .filter(|&l| is_ancestor(&kin, l, wrist[0]) || is_ancestor(&kin, l, wrist[1]))
                .collect(),
            kin,
            root_pose,
            joints,
            chain_range,
            chain,
            joint_names: names.into_iter().map(|(n, _)| n).collect(),
            lower,
            upper,
            velocity,
            home,
            hand_neutral,
            hand_closed,
            hand_length: cfg.hand_length,
            hand_axis,
            hand_offset,
            placement,
            shoulders: [Vector3::zeros(); 2],
            wrist,
            elbow,
            geom,
        };
        robot.fill_reach();
        robot.fill_pair_common();
        // The shoulder reference points must not move with the joints.
        let mut st = robot.new_state();
        let zero = vec![0.0; dof];
        robot.fk(&zero, &mut st);
        let s0 = [shoulder_links[0], shoulder_links[1]]
            .map(|l| robot.link_pose(&st, l).translation.vector);
        let mut probe = robot.home.clone();
        for (v, x) in probe.iter_mut().enumerate() {
            *x += 0.3 * (1.0 + v as f64 % 3.0) * if v % 2 == 0 { 1.0 } else { -1.0 };
        }
        robot.fk(&probe, &mut st);
        for s in 0..2 {
            let p = robot.link_pose(&st, shoulder_links[s]).translation.vector;
            if (p - s0[s]).norm() > 1e-9 {
                return Err(RobotError::field(
                    format!("arms.{}.shoulder_link", ["left", "right"][s]),
                    "its origin moves with the joints; choose a link whose origin is fixed",
                ));
            }
        }
        robot.shoulders = s0;
        Ok(robot)
    }

    /// Fill `ChainJoint::reach`: distance from each joint's origin along the chain (sum of the link
    /// offsets, plus prismatic travel) plus the link geometry's reach from its own origin.
    fn fill_reach(&mut self) {
        for li in 0..self.kin.len() {
            let (a, b) = self.chain_range[li];
            let own = self.geom.link_reach[li];
            for c in a..b {
                let start = self.chain[c].link;
                let mut r = own;
                let mut l = li;
                while l != start {
                    let k = &self.kin[l];
                    r += k.origin.translation.vector.norm();
                    if let Motion::Prismatic {
                        var, mult, offset, ..
                    } = k.motion
                    {
                        r += (mult * self.lower[var] + offset)
                            .abs()
                            .max((mult * self.upper[var] + offset).abs());
                    }
                    l = k.parent;
                }
                self.chain[c].reach = r;
            }
        }
    }

    pub fn id(&self) -> &str {
        &self.id
    }
    /// Human-readable name (from the configuration).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of actuated variables (26 for YuMi + Inspire).
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }
    /// URDF names of the actuated joints, in variable order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }
    pub fn arm_joints(&self, side: Side) -> std::ops::Range<usize> {
        let s = si(side) * ARM_DOF;
        s..s + ARM_DOF
    }
    pub fn hand_joints(&self, side: Side) -> std::ops::Range<usize> {
        let s = 2 * ARM_DOF + si(side) * HAND_DOF;
        s..s + HAND_DOF
    }
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
    pub fn velocity_limits(&self) -> &[f64] {
        &self.velocity
    }
    /// Arms at the home pose of the configuration, hands neutral.
    pub fn home(&self) -> Vec<f64> {
        self.home.clone()
    }
    /// The open hand.
    pub fn hand_neutral(&self, side: Side) -> [f64; HAND_DOF] {
        self.hand_neutral[si(side)]
    }
    /// The closed hand (fist): closure 1 of every actuated hand joint (closure 0 is neutral).
    pub fn hand_closed(&self, side: Side) -> [f64; HAND_DOF] {
        self.hand_closed[si(side)]
    }
    /// L_R of paper Eq. (4), wrist translation.
    pub fn hand_length(&self) -> f64 {
        self.hand_length
    }
    /// R_c with R_wristlink = R_canonical_hand * R_c.
    pub fn hand_frame_offset(&self, _side: Side) -> UnitQuaternion<f64> {
        self.hand_offset
    }
    /// The hand's pointing axis in the wrist-link frame.
    pub fn hand_axis(&self) -> Vector3<f64> {
        self.hand_axis
    }
    /// Shoulder reference point (origin of the shoulder link, fixed) in the base frame.
    pub fn shoulder(&self, side: Side) -> Vector3<f64> {
        self.shoulders[si(side)]
    }
    /// Default demonstrator torso frame in the base frame.
    pub fn default_torso_placement(&self) -> Isometry3<f64> {
        self.placement
    }
    pub fn link_names(&self) -> &[String] {
        &self.link_names
    }
    /// The link of that name.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.link_names.iter().position(|n| n == name)
    }
    /// The base link (frame of all poses).
    pub fn base_link(&self) -> LinkId {
        self.base_link
    }
    pub fn wrist_link(&self, side: Side) -> LinkId {
        self.wrist[si(side)]
    }
    pub fn elbow_link(&self, side: Side) -> LinkId {
        self.elbow[si(side)]
    }
}

fn is_ancestor(kin: &[LinkKin], anc: usize, mut l: usize) -> bool {
    loop {
        if l == anc {
            return true;
        }
        if l == 0 || kin[l].parent == usize::MAX {
            return false;
        }
        l = kin[l].parent;
    }
}
