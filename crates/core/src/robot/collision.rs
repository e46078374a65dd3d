//! Collision geometry: primitives per link, the pairs that must be checked, signed distances with
//! witness points, normals and joint gradients, and the dense segment check.
//!
//! Closed forms for the primitives the built-in robot has: capsule-capsule (and spheres, capsules of
//! zero length) by a branch-free segment-segment distance, capsule-box by the exact segment-box
//! distance or, when they intersect, the exact penetration depth. Only cylinders and box-box pairs go
//! through parry3d. The world-frame primitives are computed once per configuration; a bounding
//! sphere per link prunes pairs farther than a finite cutoff before any exact query.

use super::capsule_batch::CapsulePairs;
use super::urdf::{Primitive, UrdfTree};
use super::{LinkId, LinkKin, Motion, Robot, RobotError};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};
use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::{Capsule, Cuboid, Cylinder, Shape};
use serde::Serialize;
use std::collections::{HashMap, HashSet};

/// Most configurations one [`Robot::check_segment`] evaluates before giving up (reporting the
/// segment as not proven free). With the default margins a segment needs tens to hundreds.
pub const MAX_SEGMENT_CONFIGURATIONS: usize = 200_000;

/// What a checked pair is (for reports and the view).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PairKind {
    /// Left arm link vs right arm link.
    ArmArm,
    /// An arm link vs a body link.
    ArmBody,
    /// An arm link vs a hand link (the other arm's hand, or its own hand beyond the adjacent links).
    ArmHand,
    /// Left hand vs right hand, at least one of them the palm.
    HandHand,
    /// A finger link of the left hand vs one of the right hand.
    FingerFinger,
    /// A hand link vs a body link.
    HandBody,
    /// Two links of one arm (not adjacent), e.g. link 1 vs the forearm.
    ArmSelf,
    /// Two links of one hand (not adjacent), e.g. the thumb vs the index finger or the palm.
    HandSelf,
}

/// Which part of the robot a link belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Part {
    Body,
    Arm(usize),
    /// Hand of a side; `true` for links moved by a hand joint (fingers, thumb).
    Hand(usize, bool),
}

/// The robot's collision model (link frames).
#[derive(Debug, Clone)]
pub(crate) struct Geometry {
    /// All primitives, grouped by link.
    pub prims: Vec<Primitive>,
    /// Per link: range into `prims`.
    pub link_prims: Vec<(usize, usize)>,
    /// Per primitive: bounding-sphere centre (link frame) and radius.
    pub prim_sphere: Vec<Point3<f64>>,
    pub prim_radius: Vec<f64>,
    /// Per link: bounding sphere (centre in the link frame, radius); radius 0 without geometry.
    pub sphere: Vec<(Point3<f64>, f64)>,
    /// Per link: farthest point of its geometry from the link origin.
    pub link_reach: Vec<f64>,
    /// Checked pairs (a < b).
    pub pairs: Vec<(LinkId, LinkId)>,
    pub pair_kind: Vec<PairKind>,
    /// Per checked pair: how its distance is computed.
    pub pair_plan: Vec<PairPlan>,
    /// Per checked pair: sum of the two links' bounding-sphere radii.
    pub pair_rsum: Vec<f64>,
    /// Per checked pair: how many movable joints the roots-to-link chains of its two links share
    /// (a common prefix; filled by [`Robot::fill_pair_common`]). Those joints move both links
    /// rigidly together, so they do not change the pair's distance.
    pub pair_common: Vec<usize>,
    /// Per primitive: the capsule in the link frame (zeros for other primitives), whose `dd`,
    /// `inv_dd` and `r` the world copies share.
    pub caps_model: Vec<WCap>,
    /// Every capsule-capsule primitive pair behind the checked pairs (primitive of link a, of link
    /// b), grouped by checked pair, those of the [`PairPlan::CapCap`] pairs first: the batch of
    /// [`CapsulePairs`].
    pub cap_pairs: Vec<[u32; 2]>,
    /// The first `cap_slots.len()` capsule pairs are each the only primitive pair of a checked
    /// pair: per such capsule pair, that pair's index and links (the batch writes their results
    /// straight into the all-pairs results).
    pub cap_slots: Vec<[usize; 3]>,
    /// The [`PairPlan::General`] pairs.
    pub general_pairs: Vec<usize>,
    /// Per checked pair: its range in `cap_pairs`.
    pub pair_caps: Vec<(u32, u32)>,
    /// The other primitive pairs (one of them a box or cylinder), grouped by checked pair.
    pub other_pairs: Vec<[u32; 2]>,
    /// Per checked pair: its range in `other_pairs`.
    pub pair_others: Vec<(u32, u32)>,
    /// Per checked pair: how much the optimiser's proxy queries ([`Robot::check_segment`],
    /// [`Robot::pair_allowance`]) add to the proxies' distance (m): for a pair whose proxies
    /// are closer than [`ALLOWANCE_MARGIN`] at the home pose (or overlap) although its meshes are
    /// apart (the thumb in its notch of the palm, neighbouring fingers, the shoulder link against
    /// the body, the forearm against the flange), the proxies' shortfall against the meshes'
    /// distance there (measured up to [`ALLOWANCE_REACH`]), plus what that distance lacks of the
    /// margin: at home such a pair is seen at its meshes' distance, at least the margin. So the
    /// optimiser neither pushes apart proxies that the meshes do not need apart (it had swung the
    /// thumb into the palm to part their capsules) nor holds a wrist still because two capsules
    /// of one arm start out touching; 0 for every other pair. The verdict never
    /// uses it (it tests such pairs on the meshes).
    pub pair_allowance: Vec<f64>,
    /// Per checked pair: the optimisers' collision potential measures it on the links' convex
    /// pieces ([`Robot::potential_distance`]) rather than on the proxies with the allowance: a
    /// pair of fitted links on one side of the robot, not within one hand, whose pieces are
    /// apart at the home pose. Filled with the allowance.
    pub pair_on_pieces: Vec<bool>,
    /// Per checked pair: the most margin the potential holds it to (m): half its pieces'
    /// distance at the home pose for a pair closer there than [`ALLOWANCE_MARGIN`] (YuMi's link
    /// 5 and link 7 are 3-4 mm apart across joint 6: a 1 cm margin held the wrist joint in a
    /// band a third of what its meshes allow), infinite for every other pair.
    pub pair_margin_cap: Vec<f64>,
    /// Per link: the exact shape that decides the verdict (the collision meshes, or the
    /// primitives themselves for a link the URDF describes by primitives), link frame.
    pub exact: Vec<Vec<(Isometry3<f64>, parry3d_f64::shape::SharedShape)>>,
    /// Per link: its primitives are fitted proxies of meshes (`exact` differs from them).
    pub fitted: Vec<bool>,
    /// Per link with a mesh: its convex pieces ([`super::verdict::mesh_pieces`]: the mesh's
    /// convex parts, or at most about [`VERDICT_PIECES`] pieces enclosing its surface), link
    /// frame. The verdict's cheap first test: pieces apart prove the links at least that far
    /// apart; only where pieces touch that are not the links' shape are the triangles tested.
    pub pieces: Vec<super::verdict::LinkPieces>,
}

/// How many convex pieces [`Geometry::pieces`] cuts a link's mesh into, at most (about).
pub const VERDICT_PIECES: usize = 128;

/// A capsule in the base frame, in the form the segment-segment distance wants.
///
/// Laid out as three rows of four f64 (`repr(C)`, 32-byte aligned) so that the capsule batch
/// ([`capsule_batch`]) loads four capsules' fields with whole-row loads and a 4 x 4 transpose.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
pub(crate) struct WCap {
    /// First endpoint of the axis.
    pub a: Vector3<f64>,
    /// Axis vector (second endpoint minus `a`).
    pub d: Vector3<f64>,
    /// `d . d`, used by every segment-segment query.
    pub dd: f64,
    /// `1 / dd`, or 0 for a sphere (`dd` <= [`SEGMENT_EPS`]).
    pub inv_dd: f64,
    pub r: f64,
    /// Fills the third row (unused).
    pub pad: [f64; 3],
}

/// Squared axis length below which a capsule is treated as a sphere.
pub(crate) const SEGMENT_EPS: f64 = 1e-18;

impl WCap {
    pub(crate) fn new(a: Vector3<f64>, d: Vector3<f64>, r: f64) -> WCap {
        let dd = d.norm_squared();
        WCap {
            a,
            d,
            dd,
            inv_dd: if dd > SEGMENT_EPS { 1.0 / dd } else { 0.0 },
            r,
            pad: [0.0; 3],
        }
    }
}

/// A box in the base frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WBox {
    /// Box frame to base frame rotation (columns: the box axes).
    pub rot: Matrix3<f64>,
    /// Centre.
    pub c: Vector3<f64>,
    /// Half extents.
    pub h: Vector3<f64>,
}

/// A primitive in the base frame.
#[derive(Debug, Clone)]
pub(crate) enum WorldPrim {
    Capsule(WCap),
    Cuboid(WBox),
    /// Cylinders go through parry (the built-in robot has none).
    Cylinder {
        iso: Isometry3<f64>,
        shape: Cylinder,
    },
}

/// How a checked pair's exact distance is computed (chosen at load).
#[derive(Debug, Clone, Copy)]
pub(crate) enum PairPlan {
    /// One capsule on each link: the primitives' indices (the common case, a closed form).
    CapCap(usize, usize),
    /// Anything else: the minimum over all primitive pairs.
    General,
}

/// World-frame copies of the primitives and bounding spheres for one configuration.
#[derive(Debug, Clone)]
pub struct WorldCache {
    /// Per link: bounding-sphere centre.
    pub(crate) centers: Vec<Vector3<f64>>,
    pub(crate) prims: Vec<WorldPrim>,
    /// Per primitive: the capsule of a capsule primitive (unused for others), a dense copy of
    /// `prims` for the capsule-capsule loop.
    pub(crate) caps: Vec<WCap>,
    /// Per primitive: bounding-sphere centre.
    pub(crate) prim_center: Vec<Vector3<f64>>,
    /// Distances and witnesses of every capsule pair ([`Geometry::cap_pairs`]); built by the
    /// first all-pairs query (most states, such as the optimisers' per-point ones, never make
    /// one).
    pub(crate) cap_out: CapsulePairs,
}

impl WorldCache {
    pub(crate) fn new(g: &Geometry) -> WorldCache {
        WorldCache {
            centers: vec![Vector3::zeros(); g.sphere.len()],
            prims: vec![
                WorldPrim::Capsule(WCap::new(Vector3::zeros(), Vector3::zeros(), 0.0));
                g.prims.len()
            ],
            caps: vec![WCap::new(Vector3::zeros(), Vector3::zeros(), 0.0); g.prims.len()],
            prim_center: vec![Vector3::zeros(); g.prims.len()],
            cap_out: CapsulePairs::default(),
        }
    }
}

/// Signed distance of one checked pair.
///
/// `repr(C)`: the capsule batch writes `distance`, `point_a`, `point_b` and `normal` as ten
/// consecutive f64.
#[derive(Debug, Clone, PartialEq)]
#[repr(C)]
pub struct PairDistance {
    /// Index into [`Robot::pairs`] (`usize::MAX` when there is no pair at all).
    pub pair: usize,
    pub a: LinkId,
    pub b: LinkId,
    /// Signed distance (m); negative = penetration depth.
    pub distance: f64,
    /// Witness point on link a's surface (base frame).
    pub point_a: Vector3<f64>,
    /// Witness point on link b's surface.
    pub point_b: Vector3<f64>,
    /// Unit normal from a to b (the direction that increases the distance when b moves along it).
    pub normal: Vector3<f64>,
}

/// No pair (`pair == usize::MAX`) at an infinite distance.
const NO_PAIR: PairDistance = PairDistance {
    pair: usize::MAX,
    a: 0,
    b: 0,
    distance: f64::INFINITY,
    point_a: Vector3::new(0.0, 0.0, 0.0),
    point_b: Vector3::new(0.0, 0.0, 0.0),
    normal: Vector3::new(0.0, 0.0, 1.0),
};

/// Result of the dense check between two configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentCheck {
    /// Some pair penetrates (distance < 0) somewhere on the segment (deeper than the margin, for sure).
    pub collides: bool,
    /// Smallest distance found over the evaluated configurations (the first penetration when
    /// `collides`).
    pub min_distance: f64,
    /// The pair of `min_distance`.
    pub pair: Option<(LinkId, LinkId)>,
    /// Where, as the interpolation parameter in [0, 1].
    pub at: f64,
    /// Number of configurations evaluated.
    pub configurations: usize,
}

pub(crate) fn prim_points(p: &Primitive) -> (Vec<Point3<f64>>, f64) {
    match p {
        Primitive::Capsule { a, b, radius } => (vec![*a, *b], *radius),
        Primitive::Cuboid { pose, half } => (corners(pose, half), 0.0),
        Primitive::Cylinder {
            pose,
            half_height,
            radius,
        } => (
            corners(pose, &Vector3::new(*radius, *radius, *half_height)),
            0.0,
        ),
    }
}

fn corners(pose: &Isometry3<f64>, h: &Vector3<f64>) -> Vec<Point3<f64>> {
    let mut v = Vec::with_capacity(8);
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                v.push(pose * Point3::new(sx * h.x, sy * h.y, sz * h.z));
            }
        }
    }
    v
}

impl Geometry {
    /// Build the collision model and the pair list.
    ///
    /// `arm_root[s]`: the child link of the arm's first joint; `wrist[s]`: the wrist link.
    pub(crate) fn build(
        tree: &UrdfTree,
        kin: &[LinkKin],
        arm_root: [LinkId; 2],
        wrist: [LinkId; 2],
        never_collide: &[[String; 2]],
        never_collide_subtree: &[[String; 2]],
        disabled: &HashSet<(usize, usize)>,
        exact: Vec<Vec<(Isometry3<f64>, parry3d_f64::shape::SharedShape)>>,
        fitted: Vec<bool>,
    ) -> Result<Geometry, RobotError> {
        let n = tree.links.len();
        let mut prims = Vec::new();
        let mut link_prims = Vec::with_capacity(n);
        let mut sphere = Vec::with_capacity(n);
        let mut link_reach = Vec::with_capacity(n);
        let mut prim_sphere = Vec::new();
        let mut prim_radius = Vec::new();
        for l in &tree.links {
            let start = prims.len();
            let mut pts = Vec::new();
            for p in &l.shapes {
                let (ps, r) = prim_points(p);
                let c = Point3::from(
                    ps.iter().fold(Vector3::zeros(), |acc, x| acc + x.coords) / ps.len() as f64,
                );
                prim_sphere.push(c);
                prim_radius.push(ps.iter().map(|x| (x - c).norm()).fold(0.0, f64::max) + r);
                pts.extend(ps.into_iter().map(|x| (x, r)));
                prims.push(p.clone());
            }
            link_prims.push((start, prims.len()));
            if pts.is_empty() {
                sphere.push((Point3::origin(), 0.0));
                link_reach.push(0.0);
                continue;
            }
            let mut lo = Vector3::repeat(f64::INFINITY);
            let mut hi = Vector3::repeat(f64::NEG_INFINITY);
            for (p, r) in &pts {
                lo = lo.inf(&(p.coords - Vector3::repeat(*r)));
                hi = hi.sup(&(p.coords + Vector3::repeat(*r)));
            }
            let c = Point3::from((lo + hi) * 0.5);
            let rad = pts
                .iter()
                .map(|(p, r)| (p - c).norm() + r)
                .fold(0.0, f64::max);
            sphere.push((c, rad));
            link_reach.push(
                pts.iter()
                    .map(|(p, r)| p.coords.norm() + r)
                    .fold(0.0, f64::max),
            );
        }

        let ancestor = |anc: usize, mut l: usize| -> bool {
            loop {
                if l == anc {
                    return true;
                }
                if kin[l].parent == usize::MAX {
                    return false;
                }
                l = kin[l].parent;
            }
        };
        // Parts.
        let mut part = vec![Part::Body; n];
        for (l, p) in part.iter_mut().enumerate() {
            for s in 0..2 {
                if l != wrist[s] && ancestor(wrist[s], l) {
                    // A finger if a movable joint lies between the wrist and the link.
                    let mut moved = false;
                    let mut k = l;
                    while k != wrist[s] {
                        moved |= !matches!(kin[k].motion, Motion::Fixed);
                        k = kin[k].parent;
                    }
                    *p = Part::Hand(s, moved);
                } else if ancestor(arm_root[s], l) {
                    *p = Part::Arm(s);
                }
            }
        }
        // Adjacency: a link and its nearest ancestor with geometry.
        let has_geom = |l: usize| link_prims[l].1 > link_prims[l].0;
        let geom_parent = |l: usize| -> Option<usize> {
            let mut k = l;
            while kin[k].parent != usize::MAX {
                k = kin[k].parent;
                if has_geom(k) {
                    return Some(k);
                }
            }
            None
        };
        let names: HashMap<&str, usize> = tree
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let mut skip: HashSet<(usize, usize)> = HashSet::new();
        for (i, [x, y]) in never_collide.iter().enumerate() {
            let field = format!("never_collide[{i}]");
            let a = *names.get(x.as_str()).ok_or_else(|| {
                RobotError::field(&field, format!("link '{x}' is not in the URDF"))
            })?;
            let b = *names.get(y.as_str()).ok_or_else(|| {
                RobotError::field(&field, format!("link '{y}' is not in the URDF"))
            })?;
            skip.insert((a.min(b), a.max(b)));
        }
        for (i, [x, y]) in never_collide_subtree.iter().enumerate() {
            let field = format!("never_collide_subtree[{i}]");
            let a = *names.get(x.as_str()).ok_or_else(|| {
                RobotError::field(&field, format!("link '{x}' is not in the URDF"))
            })?;
            let root = *names.get(y.as_str()).ok_or_else(|| {
                RobotError::field(&field, format!("link '{y}' is not in the URDF"))
            })?;
            for b in (0..n).filter(|&b| ancestor(root, b)) {
                skip.insert((a.min(b), a.max(b)));
            }
        }
        let mut pairs = Vec::new();
        let mut pair_kind = Vec::new();
        for a in 0..n {
            if !has_geom(a) {
                continue;
            }
            for b in a + 1..n {
                if !has_geom(b)
                    || skip.contains(&(a, b))
                    || disabled.contains(&(a, b))
                    || geom_parent(a) == Some(b)
                    || geom_parent(b) == Some(a)
                {
                    continue;
                }
                let kind = match (part[a], part[b]) {
                    (Part::Body, Part::Body) => None,
                    (Part::Body, Part::Arm(_)) | (Part::Arm(_), Part::Body) => {
                        Some(PairKind::ArmBody)
                    }
                    (Part::Body, Part::Hand(..)) | (Part::Hand(..), Part::Body) => {
                        Some(PairKind::HandBody)
                    }
                    (Part::Arm(s), Part::Arm(t)) => Some(if s != t {
                        PairKind::ArmArm
                    } else {
                        PairKind::ArmSelf
                    }),
                    (Part::Hand(s, fa), Part::Hand(t, fb)) => Some(if s == t {
                        PairKind::HandSelf
                    } else if fa && fb {
                        PairKind::FingerFinger
                    } else {
                        PairKind::HandHand
                    }),
                    (Part::Arm(_), Part::Hand(..)) | (Part::Hand(..), Part::Arm(_)) => {
                        Some(PairKind::ArmHand)
                    }
                };
                if let Some(k) = kind {
                    pairs.push((a, b));
                    pair_kind.push(k);
                }
            }
        }
        let pair_plan: Vec<PairPlan> = pairs
            .iter()
            .map(|&(a, b)| {
                let (ra, rb) = (link_prims[a], link_prims[b]);
                let cap = |i: usize| matches!(prims[i], Primitive::Capsule { .. });
                if ra.1 - ra.0 == 1 && rb.1 - rb.0 == 1 && cap(ra.0) && cap(rb.0) {
                    PairPlan::CapCap(ra.0, rb.0)
                } else {
                    PairPlan::General
                }
            })
            .collect();
        let pair_rsum = pairs
            .iter()
            .map(|&(a, b)| sphere[a].1 + sphere[b].1)
            .collect();
        let caps_model = prims
            .iter()
            .map(|p| match p {
                Primitive::Capsule { a, b, radius } => WCap::new(a.coords, b - a, *radius),
                _ => WCap::new(Vector3::zeros(), Vector3::zeros(), 0.0),
            })
            .collect();
        let is_cap = |i: usize| matches!(prims[i], Primitive::Capsule { .. });
        let mut cap_pairs = Vec::new();
        let mut pair_caps = vec![(0, 0); pairs.len()];
        let (mut other_pairs, mut pair_others) = (Vec::new(), Vec::with_capacity(pairs.len()));
        let mut cap_slots = Vec::new();
        let mut general_pairs = Vec::new();
        for (p, (&(a, b), plan)) in pairs.iter().zip(&pair_plan).enumerate() {
            if let PairPlan::CapCap(i, j) = *plan {
                pair_caps[p] = (cap_pairs.len() as u32, cap_pairs.len() as u32 + 1);
                cap_pairs.push([i as u32, j as u32]);
                cap_slots.push([p, a, b]);
            } else {
                general_pairs.push(p);
            }
        }
        for (p, &(a, b)) in pairs.iter().enumerate() {
            let o0 = other_pairs.len() as u32;
            if let PairPlan::General = pair_plan[p] {
                let c0 = cap_pairs.len() as u32;
                for i in link_prims[a].0..link_prims[a].1 {
                    for j in link_prims[b].0..link_prims[b].1 {
                        let ij = [i as u32, j as u32];
                        if is_cap(i) && is_cap(j) {
                            cap_pairs.push(ij);
                        } else {
                            other_pairs.push(ij);
                        }
                    }
                }
                pair_caps[p] = (c0, cap_pairs.len() as u32);
            }
            pair_others.push((o0, other_pairs.len() as u32));
        }
        Ok(Geometry {
            cap_pairs,
            cap_slots,
            general_pairs,
            pair_caps,
            other_pairs,
            pair_others,
            prims,
            link_prims,
            prim_sphere,
            prim_radius,
            sphere,
            link_reach,
            pairs,
            pair_kind,
            pair_common: vec![0; pair_plan.len()],
            pair_allowance: vec![0.0; pair_plan.len()],
            pair_on_pieces: vec![false; pair_plan.len()],
            pair_margin_cap: vec![f64::INFINITY; pair_plan.len()],
            pair_plan,
            pair_rsum,
            caps_model,
            exact,
            fitted,
            pieces: Vec::new(),
        })
    }
}

/// Closest points of the axes of two capsules (Ericson, Real-Time Collision Detection, 5.1.9).
///
/// Branch-free form of Ericson's clamping (so that several pairs pipeline): s from the unconstrained
/// optimum (clamped), then t for that s (clamped), then s again for that t (clamped). This is
/// Ericson's result: when t needs no clamping the last step gives s back (a joint minimiser of the
/// convex problem minimises each coordinate given the other), and when it does, it is his re-clamped
/// s. Spheres (`inv_dd == 0`) and parallel axes (no unconstrained optimum, s = 0 first) fall out of
/// the same formulas.
#[inline(always)]
pub(crate) fn closest_segments(c1: &WCap, c2: &WCap) -> (Vector3<f64>, Vector3<f64>) {
    let (d1, d2) = (&c1.d, &c2.d);
    let r = c1.a - c2.a;
    let (a, e) = (c1.dd, c2.dd);
    let f = d2.dot(&r);
    let c = d1.dot(&r);
    let b = d1.dot(d2);
    let denom = a * e - b * b;
    let s0 = if denom > SEGMENT_EPS * a * e {
        unit_clamp((b * f - c * e) / denom)
    } else {
        0.0
    };
    let t = unit_clamp((b * s0 + f) * c2.inv_dd);
    let s = unit_clamp((b * t - c) * c1.inv_dd);
    (c1.a + d1 * s, c2.a + d2 * t)
}

/// Clamp to [0, 1] (NaN gives 0), as two selects.
#[inline(always)]
fn unit_clamp(x: f64) -> f64 {
    let x = if x > 0.0 { x } else { 0.0 };
    if x < 1.0 {
        x
    } else {
        1.0
    }
}

/// Signed distance and witness of two capsules (closed form).
#[inline(always)]
fn capsule_capsule(c1: &WCap, c2: &WCap) -> Witness {
    let (p1, p2) = closest_segments(c1, c2);
    capsule_witness(p1, p2, c1.d, c2.d, c1.r, c2.r)
}

/// (signed distance, point on a, point on b, unit normal from a to b).
pub(crate) type Witness = (f64, Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// A unit vector perpendicular to `v` (any).
fn perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let t = if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let c = v.cross(&t);
    let n = c.norm();
    if n > 1e-300 {
        c / n
    } else {
        Vector3::z()
    }
}

/// Squared distance from a point to the box [-h, h] (box frame).
#[inline]
fn point_box_sq(x: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let mut g = 0.0;
    for i in 0..3 {
        let e = x[i].abs() - h[i];
        if e > 0.0 {
            g += e * e;
        }
    }
    g
}

/// Signed distance between a capsule (segment p0 + t d, t in [0, 1], in the box frame, radius r)
/// and the box [-h, h]: (distance, point on the capsule, point on the box, normal from the box to
/// the capsule), all in the box frame.
///
/// Separated: exact. The squared distance of p(t) to the box is convex and piecewise quadratic in t
/// with breakpoints where a coordinate crosses a face plane, so its derivative is continuous,
/// non-decreasing and piecewise linear: its root is found between two neighbouring breakpoints.
/// Segment touching or inside the box: minus the penetration depth (the shortest translation that
/// separates them) minus r, see [`segment_box_penetration`].
pub(crate) fn capsule_box(
    p0: &Vector3<f64>,
    d: &Vector3<f64>,
    r: f64,
    h: &Vector3<f64>,
) -> Witness {
    // Half the derivative of the squared distance of p0 + t d: continuous, non-decreasing, linear
    // between the breakpoints (where a coordinate crosses a face plane).
    let slope = |t: f64| {
        let mut g = 0.0;
        for i in 0..3 {
            let x = p0[i] + t * d[i];
            g += d[i] * (x - x.clamp(-h[i], h[i]));
        }
        g
    };
    let (g0, g1) = (slope(0.0), slope(1.0));
    let t = if g0 >= 0.0 {
        0.0
    } else if g1 <= 0.0 {
        1.0
    } else {
        // Narrow [lo, hi] (slope <= 0 at lo, > 0 at hi) to two neighbouring breakpoints; the root of
        // the linear slope between them is the minimiser.
        let (mut lo, mut glo, mut hi, mut ghi) = (0.0, g0, 1.0, g1);
        // 1 / d_i, from one division when no component is zero.
        let prod = d.x * d.y * d.z;
        let inv = if prod != 0.0 && prod.is_finite() {
            let ip = 1.0 / prod;
            Vector3::new(d.y * d.z * ip, d.x * d.z * ip, d.x * d.y * ip)
        } else {
            d.map(|x| if x != 0.0 { 1.0 / x } else { 0.0 })
        };
        for i in 0..3 {
            if d[i] != 0.0 {
                let inv = inv[i];
                for face in [-h[i], h[i]] {
                    let t = (face - p0[i]) * inv;
                    if t > lo && t < hi {
                        let g = slope(t);
                        if g <= 0.0 {
                            (lo, glo) = (t, g);
                        } else {
                            (hi, ghi) = (t, g);
                        }
                    }
                }
            }
        }
        (lo - glo * (hi - lo) / (ghi - glo)).clamp(lo, hi)
    };
    let x = p0 + d * t;
    let g = point_box_sq(&x, h);
    if g > 1e-24 {
        let c = x.zip_map(h, |xi, hi| xi.clamp(-hi, hi));
        let dist = g.sqrt();
        let n = (x - c) * (1.0 / dist);
        return (dist - r, x - n * r, c, n);
    }
    let (depth, pcap, pbox, n) = segment_box_penetration(p0, d, h);
    // `n` points from the segment to the box; the witness convention here is box to capsule.
    (-depth - r, pcap + n * r, pbox, -n)
}

/// Penetration depth of the segment p0 + t d (t in [0, 1]) and the box [-h, h] (box frame) when they intersect:
/// (depth >= 0, point on the segment side, point on the box, unit normal from the segment to the
/// box), with `point_segment - point_box = depth * normal` (each point is its shape's support point
/// along the normal: the segment's towards the box, the box's away from it).
///
/// The segment and the box intersect iff the origin lies in their Minkowski difference
/// K = S - B, and the depth is the origin's distance to K's boundary: the smallest support value
/// h_K(n) = max(n.p0, n.p1) + sum_i h_i |n_i| over K's facet normals, which are the box's face
/// normals and the box edge directions crossed with the segment. The minimising candidate gives the
/// contact features (segment endpoint vs box face, or segment vs box edge), whose points make the
/// gradient of the signed distance exact: n . (relative velocity of the witness points).
fn segment_box_penetration(
    p0: &Vector3<f64>,
    d: &Vector3<f64>,
    h: &Vector3<f64>,
) -> (f64, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let p1 = p0 + d;
    // Box faces: n = s e_k, the segment's support point is an endpoint.
    let (mut best, mut best_k, mut best_s, mut best_edge) = (f64::INFINITY, 0, 1.0, false);
    for k in 0..3 {
        for s in [-1.0, 1.0] {
            let v = (s * p0[k]).max(s * p1[k]) + h[k];
            if v < best {
                (best, best_k, best_s) = (v, k, s);
            }
        }
    }
    // Box edges along e_i: n = +-(e_i x d) / |e_i x d| (perpendicular to the segment, so both
    // endpoints support it); skipped when the segment is (nearly) parallel to the edge.
    let dd = d.norm_squared();
    let mut best_n = Vector3::zeros();
    for i in 0..3 {
        let mut m = Vector3::zeros();
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        m[j] = -d[k];
        m[k] = d[j];
        let mm = m.norm_squared();
        if mm <= 1e-16 * dd || mm == 0.0 {
            continue;
        }
        let m = m / mm.sqrt();
        let c = m.dot(p0);
        let spread = h[j] * m[j].abs() + h[k] * m[k].abs();
        for (s, v) in [(1.0, c + spread), (-1.0, -c + spread)] {
            if v < best {
                (best, best_n, best_edge) = (v, m * s, true);
                best_k = i;
            }
        }
    }
    if !best_edge {
        let k = best_k;
        let mut n = Vector3::zeros();
        n[k] = best_s;
        let x = if best_s * p0[k] >= best_s * p1[k] {
            *p0
        } else {
            p1
        };
        let mut b = x;
        b[k] = -best_s * h[k];
        return (best, x, b, n);
    }
    // Closest points of the segment's line and the box edge along e_i supporting -n.
    let (i, n) = (best_k, best_n);
    let mut e0 = Vector3::zeros();
    for j in 0..3 {
        if j != i {
            e0[j] = if n[j] > 0.0 { -h[j] } else { h[j] };
        }
    }
    let w = p0 - e0;
    let denom = dd - d[i] * d[i];
    let dw = d.dot(&w);
    let t = (d[i] * w[i] - dw) / denom;
    let u = (dd * w[i] - d[i] * dw) / denom;
    let mut b = e0;
    b[i] = u;
    (best, p0 + d * t, b, n)
}

/// Capsule (world) vs box (world): same as [`capsule_box`], in the world frame.
#[inline]
fn capsule_box_world(c: &WCap, bx: &WBox) -> Witness {
    let p0 = bx.rot.tr_mul(&(c.a - bx.c));
    let d = bx.rot.tr_mul(&c.d);
    let (dist, pc, pb, n) = capsule_box(&p0, &d, c.r, &bx.h);
    (dist, bx.rot * pc + bx.c, bx.rot * pb + bx.c, bx.rot * n)
}

/// Witness of two capsules from the closest points `c1`, `c2` of their axes.
#[inline]
pub(crate) fn capsule_witness(
    c1: Vector3<f64>,
    c2: Vector3<f64>,
    d1: Vector3<f64>,
    d2: Vector3<f64>,
    r1: f64,
    r2: f64,
) -> Witness {
    let d = c2 - c1;
    let dn = d.norm();
    let n = if dn > AXES_APART {
        d * (1.0 / dn)
    } else {
        axes_normal(&d1, &d2)
    };
    (dn - r1 - r2, c1 + n * r1, c2 - n * r2, n)
}

/// Distance of two capsules' closest axis points above which the normal is their direction.
pub(crate) const AXES_APART: f64 = 1e-12;

/// The normal of two capsules whose axes intersect: any direction perpendicular to both.
#[cold]
pub(crate) fn axes_normal(d1: &Vector3<f64>, d2: &Vector3<f64>) -> Vector3<f64> {
    let c = d1.cross(d2);
    if c.norm() > 1e-12 {
        c.normalize()
    } else {
        perpendicular(d1)
    }
}

/// Distance of two world primitives: (signed distance, point on a, point on b, normal a to b), or
/// None when certainly farther than `max_dist`.
fn prim_distance(pa: &WorldPrim, pb: &WorldPrim, max_dist: f64) -> Option<Witness> {
    match (pa, pb) {
        (WorldPrim::Capsule(c1), WorldPrim::Capsule(c2)) => return Some(capsule_capsule(c1, c2)),
        (WorldPrim::Capsule(c), WorldPrim::Cuboid(bx)) => {
            let (d, pcap, pbox, n) = capsule_box_world(c, bx);
            return Some((d, pcap, pbox, -n));
        }
        (WorldPrim::Cuboid(bx), WorldPrim::Capsule(c)) => {
            let (d, pcap, pbox, n) = capsule_box_world(c, bx);
            // Normal from a (the box) to b (the capsule) is the box-to-capsule normal itself.
            return Some((d, pbox, pcap, n));
        }
        _ => {}
    }
    // Through parry: anything with a cylinder, box-box.
    let (ia, sa) = parry_shape(pa);
    let (ib, sb) = parry_shape(pb);
    let (ia, ib) = (&ia, &ib);
    let (sa, sb) = (sa.as_shape(), sb.as_shape());
    match query::closest_points(ia, sa, ib, sb, max_dist.min(1e6)).ok()? {
        ClosestPoints::WithinMargin(p1, p2) => {
            let d = p2 - p1;
            let dn = d.norm();
            if dn > 1e-12 {
                return Some((dn, p1.coords, p2.coords, d / dn));
            }
            contact(ia, sa, ib, sb)
        }
        ClosestPoints::Intersecting => contact(ia, sa, ib, sb),
        ClosestPoints::Disjoint => None,
    }
}

/// A world primitive as a parry shape (the general path, for cylinders and box-box).
enum ParryShape {
    Capsule(Capsule),
    Cuboid(Cuboid),
    Cylinder(Cylinder),
}

impl ParryShape {
    fn as_shape(&self) -> &dyn Shape {
        match self {
            ParryShape::Capsule(s) => s,
            ParryShape::Cuboid(s) => s,
            ParryShape::Cylinder(s) => s,
        }
    }
}

/// A link-frame primitive as a parry shape with its pose in the link frame (the exact shape of a
/// link the URDF describes by primitives).
pub(crate) fn exact_shape(p: &Primitive) -> (Isometry3<f64>, parry3d_f64::shape::SharedShape) {
    use parry3d_f64::shape::SharedShape;
    match p {
        Primitive::Capsule { a, b, radius } => (
            Isometry3::identity(),
            SharedShape::new(Capsule::new(*a, *b, *radius)),
        ),
        Primitive::Cuboid { pose, half } => (*pose, SharedShape::new(Cuboid::new(*half))),
        Primitive::Cylinder {
            pose,
            half_height,
            radius,
        } => (
            *pose,
            SharedShape::new(Cylinder::new(*half_height, *radius)),
        ),
    }
}

/// A world primitive as a parry shape with its pose.
fn parry_shape(p: &WorldPrim) -> (Isometry3<f64>, ParryShape) {
    match p {
        WorldPrim::Capsule(c) => (
            Isometry3::identity(),
            ParryShape::Capsule(Capsule::new(
                Point3::from(c.a),
                Point3::from(c.a + c.d),
                c.r,
            )),
        ),
        WorldPrim::Cuboid(b) => (
            Isometry3::from_parts(
                b.c.into(),
                UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(b.rot)),
            ),
            ParryShape::Cuboid(Cuboid::new(b.h)),
        ),
        WorldPrim::Cylinder { iso, shape } => (*iso, ParryShape::Cylinder(*shape)),
    }
}

fn contact(
    ia: &Isometry3<f64>,
    sa: &dyn Shape,
    ib: &Isometry3<f64>,
    sb: &dyn Shape,
) -> Option<Witness> {
    let c = query::contact(ia, sa, ib, sb, 0.0).ok()??;
    Some((
        c.dist,
        c.point1.coords,
        c.point2.coords,
        c.normal1.into_inner(),
    ))
}

/// How much farther than its margin [`Robot::potential_distance`] measures a pair (m), so that
/// a pair found apart can be skipped while the configuration moves less than that.
pub const POTENTIAL_REACH: f64 = 0.002;

/// What [`Robot::potential_distance`] remembers of one pair at one place (a path point, an
/// interpolated configuration): the piece pairs that were closer than the margin plus
/// [`POTENTIAL_REACH`] at configuration `at` (none measured yet while `at` is empty). While the
/// links have moved relative to each other by at most that reach since, no other piece pair
/// can be within the margin, and only these are measured.
#[derive(Debug, Clone, Default)]
pub struct PairMemo {
    pub at: Vec<f64>,
    /// The piece pairs with their distances at `at`, nearest first.
    pub pieces: Vec<(u32, u32, f64)>,
}

/// The least distance [`Geometry::pair_allowance`] gives a near pair at the home pose (m): the
/// optimisers' default collision margin, so that the home pose itself is not pushed.
pub const ALLOWANCE_MARGIN: f64 = 0.01;
/// How far the meshes' distance at home is measured for [`Geometry::pair_allowance`] (m).
pub const ALLOWANCE_REACH: f64 = 0.04;

impl Robot {
    /// Fill [`Geometry::pair_allowance`] at the home pose (after the rest of the model is built).
    pub(crate) fn fill_pair_allowance(&mut self) {
        let mut st = self.new_state();
        self.fk(&self.home(), &mut st);
        let mut pds = Vec::new();
        self.distances(&st, ALLOWANCE_MARGIN, &mut pds);
        let mut allowance = vec![0.0; self.geom.pairs.len()];
        for pd in &pds {
            if !self.pair_fitted(pd.a, pd.b) || pd.distance >= ALLOWANCE_MARGIN {
                continue;
            }
            // The meshes' distance at home (at most ALLOWANCE_REACH; a lower bound where their
            // convex pieces are apart): the proxies' shortfall there is given back, and what the
            // meshes lack of the margin on top.
            let exact = self.links_distance_lower_bound(&st, pd.a, pd.b, ALLOWANCE_REACH);
            if exact > 0.0 {
                allowance[pd.pair] = exact - pd.distance + (ALLOWANCE_MARGIN - exact).max(0.0);
            }
        }
        self.geom.pair_allowance = allowance;
        // Which pairs the potential measures on their pieces, and the margins of the near ones:
        // of the eligible pairs, those whose pieces are apart at home (measured up to
        // ALLOWANCE_REACH; a pair whose proxies are farther than that has its pieces farther too).
        let mut on_pieces = vec![false; self.geom.pairs.len()];
        let mut cap = vec![f64::INFINITY; self.geom.pairs.len()];
        self.distances(&st, ALLOWANCE_REACH, &mut pds);
        let mut pieces = Vec::new();
        for (p, &(a, b)) in self.geom.pairs.iter().enumerate() {
            let eligible = self.geom.fitted[a]
                && self.geom.fitted[b]
                && !self.geom.pieces[a].is_empty()
                && !self.geom.pieces[b].is_empty()
                && self.pair_on_one_side(p)
                && !self.pair_within_hand(p);
            if !eligible {
                continue;
            }
            let d = match pds.iter().find(|pd| pd.pair == p) {
                None => ALLOWANCE_REACH,
                Some(pd) => {
                    self.piece_pairs_within(&st, a, b, ALLOWANCE_REACH, &mut pieces);
                    self.piece_pairs_distance(&st, pd, &pieces, 0.0, ALLOWANCE_REACH)
                        .map_or(ALLOWANCE_REACH, |r| r.distance)
                }
            };
            if d <= 0.0 {
                // Pieces that touch at home: the proxies and the allowance stay.
                continue;
            }
            on_pieces[p] = true;
            if d < ALLOWANCE_MARGIN {
                cap[p] = 0.5 * d;
            }
        }
        self.geom.pair_on_pieces = on_pieces;
        self.geom.pair_margin_cap = cap;
    }

    /// Whether checked pair `p` lies on one side of the robot: its links share a joint (an arm
    /// and its own hand) or one of them is fixed to the base (the torso). The two arms against
    /// each other stay on their proxies in the potential: measured on the pieces, the hands
    /// that cross (the mirrored sweep moved x1.3 towards the midline) took 9 rounds and 110 s
    /// where the proxies' clearance parts them in 1 round; the verdict is the meshes' anyway.
    fn pair_on_one_side(&self, p: usize) -> bool {
        let (a, b) = self.geom.pairs[p];
        let fixed = |l: LinkId| self.chain_range[l].0 == self.chain_range[l].1;
        self.geom.pair_common[p] > 0 || fixed(a) || fixed(b)
    }

    /// Whether only hand joints move checked pair `p`'s links relative to each other (two links
    /// of one hand): such a pair stays on its proxies and allowance in the potential. Its
    /// gradient moves fingers only, whose targets already stop at contact
    /// ([`Robot::hand_within_contact`]), and a hand's palm and fingers are hundreds of convex
    /// pieces: measured on them at every path point and iteration, they made step 1 about twice
    /// as slow again without changing the wrists.
    fn pair_within_hand(&self, p: usize) -> bool {
        let (a, b) = self.geom.pairs[p];
        let k = self.geom.pair_common[p];
        let hands = [
            self.hand_joints(crate::demo::Side::Left),
            self.hand_joints(crate::demo::Side::Right),
        ];
        [a, b].iter().all(|&l| {
            let (s, e) = self.chain_range[l];
            self.chain[(s + k).min(e)..e]
                .iter()
                .all(|c| hands.iter().any(|h| h.contains(&c.var)))
        })
    }

    /// How the optimisers' collision potential sees checked pair `pd` (a result of
    /// [`Robot::distances`] with a cutoff of at least `margin`, after [`Robot::fk`]): the
    /// distance it measures with its witnesses, and the margin it holds the pair to; `None` when
    /// the pair is at least that margin away. A pair [`Robot::pair_on_pieces`] is measured on
    /// its links' convex pieces (the larger of that and the proxies' distance, both lower bounds
    /// of the meshes'; where pieces touch, the proxies' result, at most 0) and held to at most
    /// its [`Geometry::pair_margin_cap`]; any other pair on its proxies plus its
    /// [`Robot::pair_allowance`]. `q`: the configuration of `st`; `memo`: what the last query of
    /// this pair at this place found (updated).
    pub fn potential_distance(
        &self,
        st: &super::KinState,
        q: &[f64],
        pd: &PairDistance,
        margin: f64,
        memo: &mut PairMemo,
    ) -> Option<(PairDistance, f64)> {
        let p = pd.pair;
        if !self.geom.pair_on_pieces[p] {
            let d = pd.distance + self.geom.pair_allowance[p];
            return (d < margin).then(|| {
                (
                    PairDistance {
                        distance: d,
                        ..pd.clone()
                    },
                    margin,
                )
            });
        }
        let m = margin.min(self.geom.pair_margin_cap[p]);
        if pd.distance >= m {
            return None;
        }
        let mut moved = if memo.at.len() == q.len() {
            self.pair_motion_bound(p, pd.a, pd.b, &memo.at, q)
        } else {
            f64::INFINITY
        };
        if moved > POTENTIAL_REACH {
            self.piece_pairs_within(st, pd.a, pd.b, m + POTENTIAL_REACH, &mut memo.pieces);
            memo.at.clear();
            memo.at.extend_from_slice(q);
            moved = 0.0;
        }
        // Both are lower bounds of the meshes' distance: the larger is the tighter (the pieces
        // are thickened where flat, so a tight proxy can be a little farther).
        match self.piece_pairs_distance(st, pd, &memo.pieces, moved, m) {
            Some(r) if r.distance >= pd.distance => Some((r, m)),
            Some(_) => Some((pd.clone(), m)),
            None => None,
        }
    }

    /// Whether the optimisers' collision potential measures checked pair `p` on its links'
    /// convex pieces ([`Geometry::pair_on_pieces`]).
    pub fn pair_on_pieces(&self, p: usize) -> bool {
        self.geom.pair_on_pieces[p]
    }

    /// What the optimisers add to checked pair `p`'s proxy distance (m; see
    /// [`Geometry::pair_allowance`]).
    pub fn pair_allowance(&self, p: usize) -> f64 {
        self.geom.pair_allowance[p]
    }

    /// Fill `out` with the motion bounds of every link from `q0` to `q` without the first `k`
    /// joints of its chain, for every `k` (the proxies', or the exact shapes' where `exact`;
    /// [`ChainJoint::motion`]): link `l`'s chain `s..e` ([`Robot::chain_range`]) at
    /// `out[s + l..=e + l]`, suffix sums of its joints' motions. Then a pair's bound, which
    /// leaves out the joints both chains share, is two lookups ([`Robot::pair_bound_in`]).
    pub(crate) fn motion_bounds(&self, q0: &[f64], q: &[f64], exact: bool, out: &mut Vec<f64>) {
        out.resize(self.chain.len() + self.kin.len(), 0.0);
        for (l, &(s, e)) in self.chain_range.iter().enumerate() {
            let mut acc = 0.0;
            out[e + l] = 0.0;
            for c in (s..e).rev() {
                acc += self.chain[c].motion(q0, q, exact);
                out[c + l] = acc;
            }
        }
    }

    /// The motion bound of checked pair `p` (links `a`, `b`) from the table of
    /// [`Robot::motion_bounds`]: both links' bounds without the joints their chains share.
    pub(crate) fn pair_bound_in(&self, bounds: &[f64], p: usize, a: LinkId, b: LinkId) -> f64 {
        let k = self.geom.pair_common[p];
        let at = |l: LinkId| {
            let (s, e) = self.chain_range[l];
            bounds[(s + k).min(e) + l]
        };
        at(a) + at(b)
    }

    /// Fill [`Geometry::pair_common`] from the chains.
    pub(crate) fn fill_pair_common(&mut self) {
        for (p, &(a, b)) in self.geom.pairs.iter().enumerate() {
            let (ca, cb) = (self.chain_range[a], self.chain_range[b]);
            let (ca, cb) = (&self.chain[ca.0..ca.1], &self.chain[cb.0..cb.1]);
            self.geom.pair_common[p] = ca
                .iter()
                .zip(cb)
                .take_while(|(x, y)| x.link == y.link)
                .count();
        }
    }

    /// Every pair that must be checked (a < b).
    pub fn pairs(&self) -> &[(LinkId, LinkId)] {
        &self.geom.pairs
    }

    /// What each checked pair is (parallel to [`Robot::pairs`]).
    pub fn pair_kinds(&self) -> &[PairKind] {
        &self.geom.pair_kind
    }

    pub(crate) fn ensure_world(&self, st: &super::KinState) {
        assert!(st.complete, "collision query without a full Robot::fk");
        if st.world_valid.get() {
            return;
        }
        let mut w = st.world.borrow_mut();
        for (l, (c, r)) in self.geom.sphere.iter().enumerate() {
            if *r > 0.0 {
                let pose = &st.poses[l];
                let rot = *pose.rotation.to_rotation_matrix().matrix();
                let t = pose.translation.vector;
                w.centers[l] = rot * c.coords + t;
                let (a, b) = self.geom.link_prims[l];
                for i in a..b {
                    w.prim_center[i] = rot * self.geom.prim_sphere[i].coords + t;
                    w.prims[i] = match &self.geom.prims[i] {
                        Primitive::Capsule { a, b, .. } => {
                            // |d| does not change with the pose: dd and 1 / dd come from the model.
                            let m = &self.geom.caps_model[i];
                            let c = WCap {
                                a: rot * a.coords + t,
                                d: rot * (b - a),
                                ..*m
                            };
                            w.caps[i] = c;
                            WorldPrim::Capsule(c)
                        }
                        Primitive::Cuboid { pose: lp, half } => WorldPrim::Cuboid(WBox {
                            rot: rot * lp.rotation.to_rotation_matrix().matrix(),
                            c: rot * lp.translation.vector + t,
                            h: *half,
                        }),
                        Primitive::Cylinder {
                            pose: lp,
                            half_height,
                            radius,
                        } => WorldPrim::Cylinder {
                            // parry's cylinders run along y; URDF's along z.
                            iso: pose
                                * lp
                                * UnitQuaternion::from_axis_angle(
                                    &Vector3::x_axis(),
                                    std::f64::consts::FRAC_PI_2,
                                ),
                            shape: Cylinder::new(*half_height, *radius),
                        },
                    };
                }
            }
        }
        st.world_valid.set(true);
    }

    /// Lower bound of the distance of a pair from the bounding spheres.
    #[inline]
    fn pair_lower_bound(&self, w: &WorldCache, a: LinkId, b: LinkId) -> f64 {
        (w.centers[a] - w.centers[b]).norm() - self.geom.sphere[a].1 - self.geom.sphere[b].1
    }

    /// Whether the bounding spheres prove pair `p` (links a, b) at least `cutoff` apart (no sqrt).
    #[inline(always)]
    fn pair_beyond(&self, w: &WorldCache, p: usize, a: LinkId, b: LinkId, cutoff: f64) -> bool {
        let reach = cutoff + self.geom.pair_rsum[p];
        reach <= 0.0 || (w.centers[a] - w.centers[b]).norm_squared() >= reach * reach
    }

    /// Exact distance of a pair (minimum over its primitive pairs), None if farther than `max_dist`.
    #[inline]
    pub(crate) fn pair_exact(
        &self,
        w: &WorldCache,
        pair: usize,
        max_dist: f64,
    ) -> Option<PairDistance> {
        let (a, b) = self.geom.pairs[pair];
        let (distance, point_a, point_b, normal) = match self.geom.pair_plan[pair] {
            PairPlan::CapCap(i, j) => match (&w.prims[i], &w.prims[j]) {
                (WorldPrim::Capsule(c1), WorldPrim::Capsule(c2)) => capsule_capsule(c1, c2),
                _ => unreachable!("CapCap plans name capsules"),
            },
            PairPlan::General => self.pair_general(w, pair, max_dist)?,
        };
        if distance >= max_dist {
            return None;
        }
        Some(PairDistance {
            pair,
            a,
            b,
            distance,
            point_a,
            point_b,
            normal,
        })
    }

    /// Minimum over the primitive pairs of checked pair `p`, None if none is closer than
    /// `max_dist`: its capsule pairs by the scalar closed form, then its other primitive pairs.
    fn pair_general(&self, w: &WorldCache, p: usize, max_dist: f64) -> Option<Witness> {
        let g = &self.geom;
        let (c0, c1) = g.pair_caps[p];
        // Nothing at `max_dist` or beyond is returned: it is the pruning threshold from the start.
        let mut best_d = max_dist;
        // Capsule-capsule candidates are kept as closest axis points; the witness is built once.
        let mut best_caps: Option<(Vector3<f64>, Vector3<f64>, usize, usize)> = None;
        for &[i, j] in &g.cap_pairs[c0 as usize..c1 as usize] {
            let (i, j) = (i as usize, j as usize);
            if self.spheres_beyond(w, i, j, best_d) {
                continue;
            }
            let (c1, c2) = (&w.caps[i], &w.caps[j]);
            let (p1, p2) = closest_segments(c1, c2);
            let d = (p2 - p1).norm() - c1.r - c2.r;
            if d < best_d {
                best_d = d;
                best_caps = Some((p1, p2, i, j));
            }
        }
        self.other_pairs_closer(w, p, best_d, max_dist).or_else(|| {
            best_caps.map(|(p1, p2, i, j)| {
                let (c1, c2) = (&w.caps[i], &w.caps[j]);
                capsule_witness(p1, p2, c1.d, c2.d, c1.r, c2.r)
            })
        })
    }

    /// Whether the bounding spheres of primitives `i` and `j` are at least `d` apart (no sqrt).
    #[inline(always)]
    fn spheres_beyond(&self, w: &WorldCache, i: usize, j: usize, d: f64) -> bool {
        let reach = d + self.geom.prim_radius[i] + self.geom.prim_radius[j];
        reach <= 0.0 || (w.prim_center[i] - w.prim_center[j]).norm_squared() >= reach * reach
    }

    /// The closest of checked pair `p`'s other primitive pairs (with a box or cylinder) if it is
    /// closer than `best`, computed in full only where the bounds cannot rule it out; parry is
    /// asked for nothing beyond `max_dist`.
    fn other_pairs_closer(
        &self,
        w: &WorldCache,
        p: usize,
        mut best: f64,
        max_dist: f64,
    ) -> Option<Witness> {
        let (o0, o1) = self.geom.pair_others[p];
        let mut found = None;
        for &[i, j] in &self.geom.other_pairs[o0 as usize..o1 as usize] {
            let (i, j) = (i as usize, j as usize);
            // A box's bounding sphere is loose: the distance from the capsule's sphere to the box
            // itself prunes far more (once there is something to prune against).
            if self.spheres_beyond(w, i, j, best)
                || (best < f64::INFINITY && self.prim_lower_bound(w, i, j) >= best)
            {
                continue;
            }
            if let Some(wit) = prim_distance(&w.prims[i], &w.prims[j], max_dist.min(best.max(0.0)))
            {
                if wit.0 < best {
                    best = wit.0;
                    found = Some(wit);
                }
            }
        }
        found
    }

    /// The world primitives and the capsule batch of the current configuration (after
    /// [`Robot::fk`]); the batch writes the [`PairPlan::CapCap`] pairs' results into `out` (one
    /// result per checked pair).
    fn ensure_batch<'s>(
        &self,
        st: &'s super::KinState,
        out: &mut [PairDistance],
    ) -> std::cell::Ref<'s, WorldCache> {
        self.ensure_world(st);
        {
            let mut w = st.world.borrow_mut();
            let w = &mut *w;
            if w.cap_out.is_empty() {
                let g = &self.geom;
                w.cap_out =
                    CapsulePairs::new(&g.cap_pairs, &g.cap_slots, g.prims.len(), g.pairs.len());
            }
            w.cap_out.compute(&w.caps, out);
        }
        st.world.borrow()
    }

    /// A lower bound of the signed distance of primitives `i` and `j`: for a capsule and a box,
    /// the distance from the capsule's bounding-sphere centre to the box minus the sphere's radius
    /// (minus infinity when the centre is inside the box, where that would not bound a
    /// penetration); otherwise the bounding spheres' distance.
    fn prim_lower_bound(&self, w: &WorldCache, i: usize, j: usize) -> f64 {
        let g = &self.geom;
        let sphere_box = |c: usize, bx: &WBox| {
            let sq = point_box_sq(&bx.rot.tr_mul(&(w.prim_center[c] - bx.c)), &bx.h);
            if sq > 0.0 {
                sq.sqrt() - g.prim_radius[c]
            } else {
                f64::NEG_INFINITY
            }
        };
        match (&w.prims[i], &w.prims[j]) {
            (WorldPrim::Capsule(_), WorldPrim::Cuboid(bx)) => sphere_box(i, bx),
            (WorldPrim::Cuboid(bx), WorldPrim::Capsule(_)) => sphere_box(j, bx),
            _ => (w.prim_center[i] - w.prim_center[j]).norm() - g.prim_radius[i] - g.prim_radius[j],
        }
    }

    /// Witness of checked pair `p` from a filled capsule batch (its capsule pairs) and the scalar
    /// closed forms (its other primitive pairs); None when no primitive pair gives a distance
    /// (parry found them disjoint).
    #[inline(always)]
    fn batch_pair(&self, w: &WorldCache, p: usize) -> Option<Witness> {
        let (c0, c1) = self.geom.pair_caps[p];
        let (mut best, mut cap) = (f64::INFINITY, None);
        for k in c0 as usize..c1 as usize {
            let d = w.cap_out.dist(k);
            if d < best {
                best = d;
                cap = Some(k);
            }
        }
        self.other_pairs_closer(w, p, best, f64::INFINITY)
            .or_else(|| cap.map(|k| w.cap_out.witness(k)))
    }

    /// Every checked pair closer than `cutoff` (after [`Robot::fk`]); `f64::INFINITY` gives all pairs.
    ///
    /// All pairs come from the capsule batch: every capsule pair at once, the checked pairs of
    /// one capsule pair each written straight into `out` (one result per pair, in pair order, so
    /// a reused `out` is overwritten in place), then the other pairs (several primitive pairs, or
    /// a box) as the minimum over theirs. A finite cutoff first prunes by bounding spheres, then
    /// computes the pairs left one at a time.
    pub fn distances(&self, st: &super::KinState, cutoff: f64, out: &mut Vec<PairDistance>) {
        if cutoff == f64::INFINITY {
            // One result per checked pair, overwritten in place (a caller that reuses `out`
            // allocates and fills it once): the batch writes the pairs of one capsule pair each,
            // then the others are filled in here.
            out.resize(self.geom.pairs.len(), NO_PAIR);
            let w = self.ensure_batch(st, out);
            let mut missing = false;
            for &p in &self.geom.general_pairs {
                let (a, b) = self.geom.pairs[p];
                out[p] = match self.batch_pair(&w, p) {
                    Some((distance, point_a, point_b, normal)) => PairDistance {
                        pair: p,
                        a,
                        b,
                        distance,
                        point_a,
                        point_b,
                        normal,
                    },
                    None => {
                        missing = true;
                        NO_PAIR
                    }
                };
            }
            if missing {
                out.retain(|pd| pd.pair != usize::MAX);
            }
            return;
        }
        self.distances_of(st, 0..self.geom.pairs.len(), cutoff, out);
    }

    /// Like [`Robot::distances`] with a finite `cutoff`, over the checked pairs `pairs` (indices)
    /// only.
    pub(crate) fn distances_of(
        &self,
        st: &super::KinState,
        pairs: impl IntoIterator<Item = usize>,
        cutoff: f64,
        out: &mut Vec<PairDistance>,
    ) {
        out.clear();
        self.ensure_world(st);
        let w = st.world.borrow();
        let caps = &w.caps[..];
        for p in pairs {
            let ((a, b), plan) = (self.geom.pairs[p], &self.geom.pair_plan[p]);
            if self.pair_beyond(&w, p, a, b, cutoff) {
                continue;
            }
            let (distance, point_a, point_b, normal) = match *plan {
                PairPlan::CapCap(i, j) => capsule_capsule(&caps[i], &caps[j]),
                PairPlan::General => match self.pair_general(&w, p, cutoff) {
                    Some(wit) => wit,
                    None => continue,
                },
            };
            if distance < cutoff {
                out.push(PairDistance {
                    pair: p,
                    a,
                    b,
                    distance,
                    point_a,
                    point_b,
                    normal,
                });
            }
        }
    }

    /// d distance / d q (length dof) of a pair distance computed at this state.
    pub fn distance_gradient(&self, st: &super::KinState, pd: &PairDistance, grad: &mut [f64]) {
        assert_eq!(grad.len(), self.dof(), "distance_gradient: output length");
        grad.iter_mut().for_each(|g| *g = 0.0);
        for (link, point, sign) in [(pd.a, &pd.point_a, -1.0), (pd.b, &pd.point_b, 1.0)] {
            let (s, e) = self.chain_range[link];
            for c in &self.chain[s..e] {
                let jp = &st.poses[c.link];
                let ax = jp.rotation * c.axis * c.mult;
                let v = if c.prismatic {
                    ax
                } else {
                    ax.cross(&(point - jp.translation.vector))
                };
                grad[c.var] += sign * pd.normal.dot(&v);
            }
        }
    }

    /// The closest checked pair (after [`Robot::fk`]) as the optimisers see it, like
    /// [`Robot::check_segment`]: the proxies' distance plus the pair's
    /// [`Robot::pair_allowance`] (so the home pose is at least [`ALLOWANCE_MARGIN`] clear).
    /// `pair == usize::MAX` and an infinite distance when the robot has no checked pairs.
    pub fn min_distance(&self, st: &super::KinState) -> PairDistance {
        self.ensure_world(st);
        let w = st.world.borrow();
        let mut best = NO_PAIR;
        for (p, &(a, b)) in self.geom.pairs.iter().enumerate() {
            let allow = self.geom.pair_allowance[p];
            if self.pair_lower_bound(&w, a, b) + allow >= best.distance {
                continue;
            }
            if let Some(mut pd) = self.pair_exact(&w, p, best.distance - allow) {
                pd.distance += allow;
                if pd.distance < best.distance {
                    best = pd;
                }
            }
        }
        best
    }

    /// Dense collision check of the straight joint-space segment from `qa` to `qb` by conservative
    /// advancement, on the proxies with each pair's [`Robot::pair_allowance`] added (the
    /// optimiser's view; the verdict is [`Robot::check_path`]).
    ///
    /// For q(s) = qa + s (qb - qa), any point of link L moves at most
    /// `B_L = sum_j |mult_j dq_j| * reach_{L,j}` per unit of s (reach: the largest distance of L's
    /// geometry from joint j's origin over all configurations), so a pair at distance d cannot touch
    /// before s advances by d / (B_a + B_b). The joints both links' chains share (an arm link and
    /// its own hand share the arm's first joints) move the two links rigidly together and leave the
    /// distance unchanged, so their terms are left out of B_a and B_b for that pair. Each step advances by the smallest such bound over all
    /// pairs, using max(d, margin) so that the check terminates: a penetration deeper than `margin`
    /// cannot be stepped over, and `min_distance` is exact at the evaluated configurations (the true
    /// minimum over the segment is at least `min_distance - margin`). `margin` is clamped to >= 1e-5 m.
    ///
    /// Conservative on bad input: non-finite configurations, or a segment that would need more than
    /// [`MAX_SEGMENT_CONFIGURATIONS`] evaluations, are reported as colliding (not proven free), with
    /// `min_distance` NaN and `pair` None.
    pub fn check_segment(
        &self,
        qa: &[f64],
        qb: &[f64],
        st: &mut super::KinState,
        margin: f64,
    ) -> SegmentCheck {
        assert_eq!(qa.len(), self.dof(), "check_segment: qa length");
        assert_eq!(qb.len(), self.dof(), "check_segment: qb length");
        let unproven = |at: f64, configurations: usize| SegmentCheck {
            collides: true,
            min_distance: f64::NAN,
            pair: None,
            at,
            configurations,
        };
        if !qa.iter().chain(qb).all(|x| x.is_finite()) {
            return unproven(0.0, 0);
        }
        let margin = if margin.is_finite() {
            margin.max(1e-5)
        } else {
            1e-5
        };
        // Motion bounds per link and unit s, without the chain's first k joints.
        self.motion_bounds(qa, qb, false, &mut st.bound);
        let mut res = SegmentCheck {
            collides: false,
            min_distance: f64::INFINITY,
            pair: None,
            at: 0.0,
            configurations: 0,
        };
        let mut s = 0.0f64;
        loop {
            for (i, x) in st.q.iter_mut().enumerate() {
                *x = qa[i] + s * (qb[i] - qa[i]);
            }
            let q = std::mem::take(&mut st.q);
            self.fk(&q, st);
            st.q = q;
            self.ensure_world(st);
            res.configurations += 1;
            let w = st.world.borrow();
            let mut step = f64::INFINITY;
            let mut here_min = f64::INFINITY;
            let mut here_pair = None;
            for (p, &(a, b)) in self.geom.pairs.iter().enumerate() {
                let m = self.pair_bound_in(&st.bound, p, a, b);
                let allow = self.geom.pair_allowance[p];
                let lb = self.pair_lower_bound(&w, a, b) + allow;
                let lb_step = if m > 0.0 {
                    lb.max(margin) / m
                } else {
                    f64::INFINITY
                };
                if lb >= here_min && lb_step >= step {
                    continue;
                }
                // Only a distance below here_min, or one that would shorten the step, matters.
                let matters = if m > 0.0 {
                    here_min.max(step * m)
                } else {
                    here_min
                };
                let Some(pd) = self.pair_exact(&w, p, matters - allow) else {
                    continue;
                };
                let d = pd.distance + allow;
                if d < here_min {
                    here_min = d;
                    here_pair = Some((a, b));
                }
                if m > 0.0 {
                    step = step.min(d.max(margin) / m);
                }
            }
            drop(w);
            if here_min < res.min_distance {
                res.min_distance = here_min;
                res.pair = here_pair;
                res.at = s;
            }
            if here_min < 0.0 {
                res.collides = true;
                return res;
            }
            if s >= 1.0 {
                return res;
            }
            if res.configurations >= MAX_SEGMENT_CONFIGURATIONS {
                return unproven(s, res.configurations);
            }
            s = (s + step).min(1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::XorShift;

    /// Guards the dense check of [`Robot::check_segment`]: it advances by a pair's distance over
    /// its motion bound, which leaves out the joints both links' chains share (they move the
    /// two links together). On random moves of every size, within one joint or all, no pair's
    /// proxies come closer than the bound says (pairs that share joints included: a finger and
    /// its palm, the forearm and its shoulder).
    #[test]
    fn no_pair_of_proxies_comes_closer_than_the_dense_checks_bound() {
        let robot = Robot::builtin("yumi-inspire").unwrap();
        let mut rng = XorShift(21);
        let (mut s0, mut s1) = (robot.new_state(), robot.new_state());
        let (mut d0, mut d1, mut bounds) = (Vec::new(), Vec::new(), Vec::new());
        let (mut shared, mut tightest) = (0, f64::INFINITY);
        for trial in 0..200 {
            let size = [0.01, 0.1, 0.5, 2.0][trial % 4];
            let only = trial % 3 == 0;
            let (q0, q1) = crate::robot::random_move(&robot, &mut rng, size, only);
            robot.fk(&q0, &mut s0);
            robot.fk(&q1, &mut s1);
            robot.distances(&s0, f64::INFINITY, &mut d0);
            robot.distances(&s1, f64::INFINITY, &mut d1);
            // The table the dense check advances by.
            robot.motion_bounds(&q0, &q1, false, &mut bounds);
            for (a, b) in d0.iter().zip(&d1) {
                assert_eq!(a.pair, b.pair);
                let (la, lb) = (a.a, a.b);
                let k = robot.geom.pair_common[a.pair];
                let bound = robot.pair_bound_in(&bounds, a.pair, la, lb);
                // Each side's distance, clipped at contact, is within the bound of the other's.
                let (x, y) = (a.distance.max(0.0), b.distance.max(0.0));
                assert!(
                    (x - y).abs() <= bound + 1e-9,
                    "{} - {}: {x} m -> {y} m, bound {bound} m",
                    robot.link_names()[la],
                    robot.link_names()[lb]
                );
                if k > 0 && (x - y).abs() > 1e-4 {
                    shared += 1;
                    tightest = tightest.min(bound / (x - y).abs());
                }
            }
        }
        assert!(shared > 1000, "{shared} changes of pairs sharing joints");
        eprintln!(
            "{shared} changes of pairs sharing joints; bound / change at least {tightest:.3}"
        );
    }
}
