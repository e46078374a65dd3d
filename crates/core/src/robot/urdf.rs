//! Reading a URDF safely: a bounded first pass with roxmltree, then urdf-rs from the string only, then
//! a kinematic tree (links in topological order, joints, collision primitives) with every
//! inconsistency reported by name.
//!
//! Never reads mesh files (they are named, see [`super::mesh`]) and never runs xacro: only
//! `urdf_rs::read_from_string`.

use super::error::RobotError;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// Largest URDF accepted (bytes). The built-in one is about 30 kB.
pub const MAX_BYTES: usize = 4 << 20;
/// Deepest element nesting accepted. URDF needs about 6 (robot/link/collision/geometry/box); urdf-rs'
/// recursive reader overflows a 2 MiB stack at a few thousand levels.
pub const MAX_DEPTH: usize = 32;
/// Most XML nodes accepted.
pub const MAX_NODES: u32 = 200_000;

/// The bounded first pass: size, well-formedness (no DTD), depth and node count, and the presence of
/// a `<limit>` with the required attributes on every movable joint (urdf-rs silently defaults a
/// missing limit to zero). Runs without recursion, so hostile input cannot overflow the stack.
pub fn precheck(xml: &str) -> Result<(), RobotError> {
    if xml.len() > MAX_BYTES {
        return Err(RobotError::TooLarge(format!(
            "{} bytes, more than the {} allowed",
            xml.len(),
            MAX_BYTES
        )));
    }
    let opts = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: MAX_NODES,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(xml, opts).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => {
            RobotError::TooLarge(format!("more than {MAX_NODES} XML nodes"))
        }
        e => RobotError::Xml(e.to_string()),
    })?;
    // Depth of every node from its parent's (document order visits parents first); no recursion.
    let mut depth: Vec<u32> = Vec::new();
    for n in doc.descendants() {
        let i = n.id().get_usize();
        if depth.len() <= i {
            depth.resize(i + 1, 0);
        }
        let d = n.parent().map_or(0, |p| {
            depth.get(p.id().get_usize()).copied().unwrap_or(0) + 1
        });
        depth[i] = d;
        if n.is_element() && d as usize > MAX_DEPTH {
            let pos = doc.text_pos_at(n.range().start);
            return Err(RobotError::TooLarge(format!(
                "elements nested deeper than {MAX_DEPTH} levels (at <{}>, line {})",
                n.tag_name().name(),
                pos.row
            )));
        }
    }
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(RobotError::Xml(format!(
            "the root element is <{}>, not <robot>",
            root.tag_name().name()
        )));
    }
    for j in root.children().filter(|n| n.has_tag_name("joint")) {
        let line = doc.text_pos_at(j.range().start).row;
        let name = j
            .attribute("name")
            .ok_or_else(|| RobotError::model(format!("<joint> at line {line}"), "has no name"))?;
        let ty = j.attribute("type").unwrap_or("");
        let element = format!("joint '{name}' (line {line})");
        match ty {
            "fixed" | "floating" | "planar" => {}
            "revolute" | "prismatic" | "continuous" => {
                let limit = j.children().find(|n| n.has_tag_name("limit"));
                let Some(limit) = limit else {
                    return Err(RobotError::model(
                        element,
                        format!("a {ty} joint needs a <limit> element"),
                    ));
                };
                let needed: &[&str] = if ty == "continuous" {
                    &["velocity"]
                } else {
                    &["lower", "upper", "velocity"]
                };
                for a in needed {
                    match limit.attribute(*a) {
                        None => {
                            return Err(RobotError::model(
                                element,
                                format!("<limit> lacks the '{a}' attribute"),
                            ));
                        }
                        Some(v)
                            if v.trim()
                                .parse::<f64>()
                                .map(|x| !x.is_finite())
                                .unwrap_or(true) =>
                        {
                            return Err(RobotError::model(
                                element,
                                format!("<limit {a}=\"{v}\"> is not a finite number"),
                            ));
                        }
                        _ => {}
                    }
                }
            }
            "" => return Err(RobotError::model(element, "has no type")),
            other => {
                return Err(RobotError::model(
                    element,
                    format!("unknown joint type '{other}'"),
                ))
            }
        }
    }
    Ok(())
}

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Fixed,
    Revolute,
    Continuous,
    Prismatic,
}

impl JointKind {
    pub fn is_movable(self) -> bool {
        self != JointKind::Fixed
    }
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// A collision primitive in its link's frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Primitive {
    /// A capsule (sphere-swept segment `a`-`b`; a sphere when `a == b`).
    Capsule {
        a: Point3<f64>,
        b: Point3<f64>,
        radius: f64,
    },
    /// A box with its pose in the link frame and its half extents.
    Cuboid {
        pose: Isometry3<f64>,
        half: Vector3<f64>,
    },
    /// A cylinder along the local z axis of `pose`.
    Cylinder {
        pose: Isometry3<f64>,
        half_height: f64,
        radius: f64,
    },
}

/// One URDF joint, as read.
#[derive(Debug, Clone)]
pub struct UrdfJoint {
    /// URDF name (what drivers expect).
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Index of the parent link (in [`UrdfTree::links`]).
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Parent link frame to joint (= child link) frame at zero.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Position limits (continuous: infinite).
    pub lower: f64,
    pub upper: f64,
    /// Velocity limit (rad/s or m/s).
    pub velocity: f64,
    /// `<mimic joint multiplier offset>`, if any.
    pub mimic: Option<(String, f64, f64)>,
}

/// One URDF link, as read.
#[derive(Debug, Clone)]
pub struct UrdfLink {
    pub name: String,
    /// Index of the joint whose child this link is (None for the root).
    pub parent_joint: Option<usize>,
    /// Collision primitives (visual elements are ignored).
    pub shapes: Vec<Primitive>,
    /// Collision meshes, not yet read (see [`super::mesh`]).
    pub meshes: Vec<super::mesh::MeshRef>,
}

/// The kinematic tree: links in topological order (root first, parents before children).
#[derive(Debug, Clone)]
pub struct UrdfTree {
    pub name: String,
    pub links: Vec<UrdfLink>,
    pub joints: Vec<UrdfJoint>,
}

fn iso(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

fn finite(element: &str, what: &str, xs: &[f64]) -> Result<(), RobotError> {
    if xs.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(RobotError::model(element, format!("{what} is not finite")))
    }
}

/// Parse (after [`precheck`]) and build the tree.
pub fn parse(xml: &str) -> Result<UrdfTree, RobotError> {
    precheck(xml)?;
    let robot = urdf_rs::read_from_string(xml).map_err(|e| RobotError::Urdf(e.to_string()))?;

    let mut index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if index.insert(l.name.as_str(), i).is_some() {
            return Err(RobotError::model(
                format!("link '{}'", l.name),
                "is defined twice",
            ));
        }
    }
    if robot.links.is_empty() {
        return Err(RobotError::model("robot", "has no links"));
    }
    // Joints in file order, referring to links in file order for now.
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut parent_of: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut joint_names: HashMap<&str, ()> = HashMap::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        let el = format!("joint '{}'", j.name);
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(RobotError::model(el, "is defined twice"));
        }
        let parent = *index.get(j.parent.link.as_str()).ok_or_else(|| {
            RobotError::model(
                &el,
                format!("parent link '{}' does not exist", j.parent.link),
            )
        })?;
        let child = *index.get(j.child.link.as_str()).ok_or_else(|| {
            RobotError::model(&el, format!("child link '{}' does not exist", j.child.link))
        })?;
        if parent == child {
            return Err(RobotError::model(el, "is its own parent (kinematic loop)"));
        }
        if let Some(other) = parent_of[child] {
            return Err(RobotError::model(
                el,
                format!(
                    "link '{}' already has parent joint '{}' (a kinematic loop or a second parent)",
                    j.child.link, robot.joints[other].name
                ),
            ));
        }
        parent_of[child] = Some(ji);
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            ref other => {
                return Err(RobotError::model(
                    el,
                    format!("joint type {other:?} is not supported"),
                ))
            }
        };
        finite(
            &el,
            "<origin>",
            &[j.origin.xyz.0.as_slice(), j.origin.rpy.0.as_slice()].concat(),
        )?;
        let axis = Vector3::from(j.axis.xyz.0);
        finite(&el, "<axis>", axis.as_slice())?;
        let n = axis.norm();
        if kind.is_movable() && n < 1e-9 {
            return Err(RobotError::model(el, "<axis> is zero"));
        }
        let axis = if n > 0.0 { axis / n } else { Vector3::z() };
        let (lower, upper) = match kind {
            JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            JointKind::Fixed => (0.0, 0.0),
            _ => (j.limit.lower, j.limit.upper),
        };
        if kind.is_movable() && lower > upper {
            return Err(RobotError::model(
                el,
                format!("<limit> lower {lower} is above upper {upper}"),
            ));
        }
        if kind.is_movable() && !(j.limit.velocity > 0.0 && j.limit.velocity.is_finite()) {
            return Err(RobotError::model(
                el,
                format!("<limit velocity> must be positive, is {}", j.limit.velocity),
            ));
        }
        let mimic = j.mimic.as_ref().map(|m| {
            (
                m.joint.clone(),
                m.multiplier.unwrap_or(1.0),
                m.offset.unwrap_or(0.0),
            )
        });
        if let Some((_, m, o)) = &mimic {
            finite(&el, "<mimic>", &[*m, *o])?;
        }
        joints.push(UrdfJoint {
            name: j.name.clone(),
            kind,
            parent,
            child,
            origin: iso(&j.origin),
            axis,
            lower,
            upper,
            velocity: if kind.is_movable() {
                j.limit.velocity
            } else {
                0.0
            },
            mimic,
        });
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_of[i].is_none())
        .collect();
    if roots.is_empty() {
        return Err(RobotError::model(
            "robot",
            "every link has a parent: the joints form a kinematic loop",
        ));
    }
    if roots.len() > 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&i| robot.links[i].name.as_str())
            .collect();
        return Err(RobotError::model(
            format!("link '{}'", names[1]),
            format!("is not connected to the tree (roots: {})", names.join(", ")),
        ));
    }
    // Topological order by breadth-first search from the root.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in joints.iter().enumerate() {
        children[j.parent].push(ji);
    }
    let mut order = vec![roots[0]];
    let mut k = 0;
    while k < order.len() {
        for &ji in &children[order[k]] {
            order.push(joints[ji].child);
        }
        k += 1;
    }
    if order.len() != robot.links.len() {
        let mut seen = vec![false; robot.links.len()];
        for &i in &order {
            seen[i] = true;
        }
        let lost = (0..robot.links.len()).find(|&i| !seen[i]).unwrap_or(0);
        let j = parent_of[lost]
            .map(|ji| joints[ji].name.clone())
            .unwrap_or_default();
        return Err(RobotError::model(
            format!("joint '{j}'"),
            format!(
                "link '{}' is in a kinematic loop (not reachable from the root)",
                robot.links[lost].name
            ),
        ));
    }
    let mut new_index = vec![0usize; robot.links.len()];
    for (new, &old) in order.iter().enumerate() {
        new_index[old] = new;
    }
    for j in &mut joints {
        j.parent = new_index[j.parent];
        j.child = new_index[j.child];
    }
    let mut links = Vec::with_capacity(order.len());
    for &old in &order {
        let l = &robot.links[old];
        let el = format!("link '{}'", l.name);
        let mut shapes = Vec::new();
        let mut meshes = Vec::new();
        for c in &l.collision {
            let pose = iso(&c.origin);
            finite(
                &el,
                "<collision><origin>",
                &[c.origin.xyz.0.as_slice(), c.origin.rpy.0.as_slice()].concat(),
            )?;
            let positive = |what: &str, xs: &[f64]| -> Result<(), RobotError> {
                if xs.iter().all(|x| x.is_finite() && *x > 0.0) {
                    Ok(())
                } else {
                    Err(RobotError::model(
                        &el,
                        format!("collision {what} sizes must be positive and finite"),
                    ))
                }
            };
            let shape = match &c.geometry {
                urdf_rs::Geometry::Box { size } => {
                    positive("<box>", &size.0)?;
                    Primitive::Cuboid {
                        pose,
                        half: Vector3::from(size.0) * 0.5,
                    }
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    positive("<capsule>", &[*radius])?;
                    if !(length.is_finite() && *length >= 0.0) {
                        return Err(RobotError::model(
                            &el,
                            "collision <capsule> length must be >= 0",
                        ));
                    }
                    let h = Vector3::new(0.0, 0.0, length * 0.5);
                    Primitive::Capsule {
                        a: pose * Point3::from(-h),
                        b: pose * Point3::from(h),
                        radius: *radius,
                    }
                }
                urdf_rs::Geometry::Sphere { radius } => {
                    positive("<sphere>", &[*radius])?;
                    let c = pose * Point3::origin();
                    Primitive::Capsule {
                        a: c,
                        b: c,
                        radius: *radius,
                    }
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    positive("<cylinder>", &[*radius, *length])?;
                    Primitive::Cylinder {
                        pose,
                        half_height: length * 0.5,
                        radius: *radius,
                    }
                }
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    let scale = scale.map_or(Vector3::repeat(1.0), |s| Vector3::from(s.0));
                    positive("<mesh scale>", scale.as_slice())?;
                    if filename.trim().is_empty() {
                        return Err(RobotError::model(&el, "collision <mesh> has no filename"));
                    }
                    meshes.push(super::mesh::MeshRef {
                        filename: filename.clone(),
                        scale,
                        pose,
                    });
                    continue;
                }
            };
            shapes.push(shape);
        }
        links.push(UrdfLink {
            name: l.name.clone(),
            parent_joint: parent_of[old],
            shapes,
            meshes,
        });
    }
    Ok(UrdfTree {
        name: robot.name.clone(),
        links,
        joints,
    })
}
