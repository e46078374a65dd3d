//! The robot's real shape: the built-in robot's collision geometry against the reference robot of
//! `shared/reference` (the authors' URDF and SRDF, YuMi's detailed meshes where present, the
//! Inspire hands' own meshes).
//!
//! The checks here are independent of the verdict code under test where they can be: the meshes
//! are read with `stl_io` and tested with parry's `TriMesh` directly, the pairs come from the
//! authors' SRDF, and the configurations between path points are interpolated here; only forward
//! kinematics is the project's own (checked against the reference URDF in `robot_kinematics`).

mod common;

use nalgebra::Point3;
use parry3d_f64::query;
use parry3d_f64::shape::TriMesh;
use signmotion_core::robot::fit::point_primitive_distance;
use signmotion_core::robot::urdf::Primitive;
use signmotion_core::robot::{acm, Robot};
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

fn reference() -> Option<PathBuf> {
    common::shared_with("reference").map(|s| s.join("reference"))
}

/// The reference URDF's collision mesh of a link: YuMi's coarse meshes (the detailed ones are not
/// inside them and carry a stray rod on link 6, see `fitted_proxies_enclose...`), the hands' own
/// meshes.
fn reference_mesh_file(reference: &Path, link: &str) -> Option<PathBuf> {
    let yumi = reference.join("meshes/yumi_description/meshes");
    if link == "yumi_body" {
        return Some(yumi.join("coarse/body.stl"));
    }
    if let Some(rest) = link.strip_prefix("yumi_link_") {
        let i = &rest[..1];
        return Some(yumi.join(format!("coarse/link_{i}.stl")));
    }
    let hands = reference.join("meshes/inspire_hand_description/meshes");
    if link.starts_with("link") {
        return Some(hands.join(format!("left/{link}.STL")));
    }
    if link.starts_with("Link") {
        return Some(hands.join(format!("right/{link}.STL")));
    }
    None
}

fn read_points(path: &Path) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    let mut f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let m = stl_io::read_stl(&mut f).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let v = m
        .vertices
        .iter()
        .map(|p| Point3::new(p[0] as f64, p[1] as f64, p[2] as f64))
        .collect();
    let t = m
        .faces
        .iter()
        .map(|f| f.vertices.map(|i| i as u32))
        .collect();
    (v, t)
}

/// Every link of the reference with its mesh as a parry TriMesh (link frame).
fn reference_meshes(reference: &Path, robot: &Robot) -> BTreeMap<usize, TriMesh> {
    let mut out = BTreeMap::new();
    for (l, name) in robot.link_names().iter().enumerate() {
        if let Some(p) = reference_mesh_file(reference, name) {
            let (v, t) = read_points(&p);
            out.insert(l, TriMesh::new(v, t).unwrap());
        }
    }
    out
}

/// The pairs the authors' SRDF leaves checked (every pair of links with a mesh not listed).
fn srdf_checked_pairs(
    reference: &Path,
    robot: &Robot,
    meshes: &BTreeMap<usize, TriMesh>,
) -> Vec<(usize, usize)> {
    let srdf = std::fs::read_to_string(reference.join("yumi_with_inspire_hands.srdf")).unwrap();
    let disabled: HashSet<(String, String)> = acm::parse_srdf(&srdf)
        .unwrap()
        .into_iter()
        .flat_map(|p| [(p.link1.clone(), p.link2.clone()), (p.link2, p.link1)])
        .collect();
    let names = robot.link_names();
    let links: Vec<usize> = meshes.keys().copied().collect();
    let mut out = Vec::new();
    for (i, &a) in links.iter().enumerate() {
        for &b in &links[i + 1..] {
            if !disabled.contains(&(names[a].clone(), names[b].clone())) {
                out.push((a, b));
            }
        }
    }
    out
}

/// The first intersecting checked pair of the reference meshes at configuration `q`.
fn intersecting(
    robot: &Robot,
    st: &mut signmotion_core::robot::KinState,
    q: &[f64],
    meshes: &BTreeMap<usize, TriMesh>,
    pairs: &[(usize, usize)],
) -> Option<(usize, usize)> {
    robot.fk(q, st);
    pairs.iter().copied().find(|&(a, b)| {
        let (pa, pb) = (robot.link_pose(st, a), robot.link_pose(st, b));
        query::intersection_test(pa, &meshes[&a], pb, &meshes[&b]).unwrap()
    })
}

#[test]
fn the_built_in_robot_checks_every_pair_the_authors_srdf_checks() {
    let Some(reference) = reference() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let meshes = reference_meshes(&reference, &robot);
    assert_eq!(meshes.len(), 41, "links with meshes");
    let ours: HashSet<(usize, usize)> = robot.pairs().iter().copied().collect();
    let theirs = srdf_checked_pairs(&reference, &robot, &meshes);
    assert_eq!(theirs.len(), 537);
    let names = robot.link_names();
    let missing: Vec<String> = theirs
        .iter()
        .filter(|p| !ours.contains(p))
        .map(|&(a, b)| format!("{} - {}", names[a], names[b]))
        .collect();
    assert!(
        missing.is_empty(),
        "pairs the authors check and we do not: {missing:?}"
    );
    // Same-arm and same-hand pairs are among them (the old model had none).
    for (a, b) in [
        ("yumi_link_1_l", "yumi_link_5_l"),
        ("yumi_link_2_r", "yumi_link_6_r"),
        ("link11", "link53"),
    ] {
        let p = (robot.link_id(a).unwrap(), robot.link_id(b).unwrap());
        assert!(ours.contains(&(p.0.min(p.1), p.0.max(p.1))), "{a} - {b}");
    }
}

#[test]
fn fitted_proxies_enclose_every_vertex_of_the_reference_meshes() {
    let Some(reference) = reference() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut worst: Vec<(String, f64)> = Vec::new();
    for (l, name) in robot.link_names().iter().enumerate() {
        let Some(fit) = robot.proxy_fit(l) else {
            continue;
        };
        // The proxies are fitted to the built-in meshes; they must enclose the reference URDF's
        // collision mesh of the link (YuMi's coarse meshes, the real hand links). YuMi's detailed
        // meshes are not inside the coarse ones (links 1, 3, 5, 7 reach 31-48 mm below their
        // frame's origin, link 6 carries a stray 0.58 m rod), so they are not asserted on.
        let files = if name.starts_with("yumi_") {
            let coarse = if name == "yumi_body" {
                "body".to_string()
            } else {
                format!("link_{}", &name[10..11])
            };
            vec![reference.join(format!(
                "meshes/yumi_description/meshes/coarse/{coarse}.stl"
            ))]
        } else {
            vec![reference_mesh_file(&reference, name).unwrap()]
        };
        let mut max_out = f64::NEG_INFINITY;
        for f in files {
            for v in read_points(&f).0 {
                let d = fit
                    .primitives
                    .iter()
                    .map(|p| point_primitive_distance(&v, p))
                    .fold(f64::INFINITY, f64::min);
                max_out = max_out.max(d);
            }
        }
        worst.push((name.clone(), max_out));
        eprintln!(
            "{name:16} {} primitive(s), proxies {:.1} cm^3 for a hull of {:.1} cm^3 (x{:.2}), farthest vertex {:.2} mm inside",
            fit.primitives.len(),
            fit.proxy_volume * 1e6,
            fit.hull_volume * 1e6,
            fit.proxy_volume / fit.hull_volume,
            -max_out * 1e3
        );
        assert!(fit
            .primitives
            .iter()
            .all(|p| matches!(p, Primitive::Capsule { .. } | Primitive::Cuboid { .. })));
    }
    assert_eq!(worst.len(), 41);
    let outside: Vec<_> = worst.iter().filter(|(_, d)| *d > 0.0).collect();
    assert!(
        outside.is_empty(),
        "vertices outside their link's proxies (m): {outside:?}"
    );
}

/// A left-arm configuration whose forearm (link 5) is folded into link 1, found by a search over
/// the shoulder and elbow joints on the reference meshes.
fn forearm_into_link_1(robot: &Robot, meshes: &BTreeMap<usize, TriMesh>) -> Option<Vec<f64>> {
    let (l1, l5) = (
        robot.link_id("yumi_link_1_l").unwrap(),
        robot.link_id("yumi_link_5_l").unwrap(),
    );
    let mut st = robot.new_state();
    let arm = robot.arm_joints(signmotion_core::demo::Side::Left);
    let mut q = robot.home();
    let (lo, hi) = (robot.lower(), robot.upper());
    let steps = 12;
    for i in 0..=steps {
        for k in 0..=steps {
            for m in 0..=steps {
                // joint 2 (second), joint 7 (third), joint 3 (fourth, the elbow) in chain order.
                q[arm.start + 1] = lo[arm.start + 1]
                    + (hi[arm.start + 1] - lo[arm.start + 1]) * i as f64 / steps as f64;
                q[arm.start + 2] = lo[arm.start + 2]
                    + (hi[arm.start + 2] - lo[arm.start + 2]) * k as f64 / steps as f64;
                q[arm.start + 3] = lo[arm.start + 3]
                    + (hi[arm.start + 3] - lo[arm.start + 3]) * m as f64 / steps as f64;
                if intersecting(robot, &mut st, &q, meshes, &[(l1.min(l5), l1.max(l5))]).is_some() {
                    return Some(q);
                }
            }
        }
    }
    None
}

#[test]
fn a_forearm_folded_into_link_1_is_reported_colliding_on_the_meshes() {
    let Some(reference) = reference() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let meshes = reference_meshes(&reference, &robot);
    let q = forearm_into_link_1(&robot, &meshes).expect("a folded forearm within the limits");
    let c = robot.check_path(&q, 0.005);
    assert_eq!(c.colliding_segments, 1, "{c:?}");
    // The check names the first pair it meets; link 1 - link 5 is among the intersecting ones.
    let (l1, l5) = (
        robot.link_id("yumi_link_1_l").unwrap(),
        robot.link_id("yumi_link_5_l").unwrap(),
    );
    let mut st = robot.new_state();
    robot.fk(&q, &mut st);
    let (mut pds, mut hits) = (Vec::new(), Vec::new());
    robot.intersecting_pairs(&st, 0.0, &mut pds, &mut hits);
    assert!(hits.contains(&(l1.min(l5), l1.max(l5))), "{hits:?}");
    // The home pose is free on the same meshes.
    let home = robot.home();
    assert_eq!(robot.check_path(&home, 0.005).colliding_segments, 0);
}

/// The independent dense check of a joint path: every path point and `sub` configurations per
/// segment on the reference meshes with the authors' pairs; the number of colliding segments and
/// the first collision.
pub fn reference_collisions(
    robot: &Robot,
    meshes: &BTreeMap<usize, TriMesh>,
    pairs: &[(usize, usize)],
    positions: &[Vec<f64>],
    sub: usize,
) -> (usize, Option<String>) {
    let mut st = robot.new_state();
    let mut colliding = 0;
    let mut first = None;
    let names = robot.link_names();
    let dof = robot.dof();
    let mut q = vec![0.0; dof];
    for k in 0..positions.len().saturating_sub(1) {
        let (qa, qb) = (&positions[k], &positions[k + 1]);
        let mut hit = false;
        for i in 0..=sub {
            let s = i as f64 / sub as f64;
            for j in 0..dof {
                q[j] = qa[j] + s * (qb[j] - qa[j]);
            }
            if let Some((a, b)) = intersecting(robot, &mut st, &q, meshes, pairs) {
                hit = true;
                first.get_or_insert_with(|| {
                    format!("{} - {} at segment {k}, s = {s:.2}", names[a], names[b])
                });
                break;
            }
        }
        colliding += usize::from(hit);
    }
    (colliding, first)
}

#[test]
fn every_shared_input_retargets_collision_free_on_the_reference_meshes() {
    use signmotion_core::pose::{import_pose, PoseImportOptions};
    use signmotion_core::retarget::{retarget, NoObserver, Options};
    let Some(reference) = reference() else { return };
    let Some(shared) = common::shared_with("data") else {
        return;
    };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let meshes = reference_meshes(&reference, &robot);
    let pairs = srdf_checked_pairs(&reference, &robot, &meshes);
    let mut inputs = Vec::new();
    for m in ["circle", "pull", "push", "sweep"] {
        inputs.push((
            m.to_string(),
            common::mirrored_mocap(&shared.join(format!("data/mocap/left_arm_{m}_motion.csv"))),
        ));
    }
    // The hands-that-cross cases, whose rounds the loop's re-seeding and ratchet decide.
    for m in ["push", "sweep"] {
        let base =
            common::mirrored_mocap(&shared.join(format!("data/mocap/left_arm_{m}_motion.csv")));
        inputs.push((format!("{m} crossed x1.3"), common::crossing(&base, 1.3)));
    }
    for p in ["sign_example_97f.pose", "sign_7bd6dd_91f.pose"] {
        let bytes = std::fs::read(shared.join("data/pose").join(p)).unwrap();
        inputs.push((
            p.to_string(),
            import_pose(&bytes, &PoseImportOptions::default()).unwrap(),
        ));
    }
    let mut failures = Vec::new();
    for (name, demo) in inputs {
        let o = retarget(&robot, &demo, &Options::default(), &mut NoObserver).unwrap();
        let (colliding, first) = reference_collisions(&robot, &meshes, &pairs, &o.positions, 20);
        eprintln!(
            "{name}: {:?}, rounds {}, own verdict {} colliding segments, clearance {:.1} mm; reference meshes: {colliding} colliding segments {first:?}",
            o.status, o.rounds_used, o.feasibility.colliding_segments, o.feasibility.min_distance * 1e3
        );
        if !o.feasibility.feasible || colliding > 0 {
            failures.push(format!(
                "{name}: feasible {} / reference collisions {colliding} ({first:?})",
                o.feasibility.feasible
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn the_generated_matrix_disables_adjacent_and_home_colliding_pairs_and_is_the_shipped_one() {
    let robot = Robot::builtin_without_acm("yumi-inspire").unwrap();
    let opts = acm::AcmOptions {
        never: acm::NeverScope::None,
        samples: 200,
        ..Default::default()
    };
    let report = acm::generate(&robot, &opts, 2);
    assert_eq!(
        report.by_reason.get("Adjacent"),
        Some(&40),
        "{:?}",
        report.by_reason
    );
    assert!(!report.by_reason.contains_key("Never"));
    // Every disabled pair is adjacent, or intersects at the home pose on the meshes.
    let mut st = robot.new_state();
    robot.fk(&robot.home(), &mut st);
    for p in report.pairs.iter().filter(|p| p.reason == "Default") {
        let (a, b) = (
            robot.link_id(&p.link1).unwrap(),
            robot.link_id(&p.link2).unwrap(),
        );
        assert!(robot.links_intersect_exact(&st, a, b), "{p:?}");
    }
    // The shipped SRDF disables the same pairs (it was generated with 2000 samples; the
    // Always pairs of so few samples may differ, there are none in either).
    let shipped = acm::parse_srdf(Robot::builtin_srdf("yumi-inspire").unwrap()).unwrap();
    let key = |p: &acm::DisabledPair| (p.link1.clone(), p.link2.clone(), p.reason.clone());
    let mut a: Vec<_> = shipped.iter().map(key).collect();
    let mut b: Vec<_> = report.pairs.iter().map(key).collect();
    a.sort();
    b.sort();
    assert_eq!(a, b);
}

/// Hand closings cut back at contact ([`Robot::hand_within_contact`]) leave no pair of the
/// hand's own links that the authors' SRDF checks intersecting on the reference meshes (the
/// Inspire hands' own meshes, not the cell hulls the built-in robot checks), over a grid of
/// closures (open, half, closed per joint) of both hands.
#[test]
fn hand_closings_cut_back_at_contact_are_free_on_the_reference_meshes() {
    use signmotion_core::demo::Side;
    let Some(reference) = reference() else { return };
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let meshes = reference_meshes(&reference, &robot);
    let pairs = srdf_checked_pairs(&reference, &robot, &meshes);
    let mut st = robot.new_state();
    let (mut colliding_targets, mut tried) = (0, 0);
    for side in Side::BOTH {
        let range = robot.hand_joints(side);
        // The hand's own links: the left hand's are named link*, the right's Link*.
        let prefix = if side == Side::Left { "link" } else { "Link" };
        let names = robot.link_names();
        let hand_pairs: Vec<(usize, usize)> = pairs
            .iter()
            .copied()
            .filter(|&(a, b)| names[a].starts_with(prefix) && names[b].starts_with(prefix))
            .collect();
        assert!(
            hand_pairs.len() >= 10,
            "{side:?}: {} hand pairs",
            hand_pairs.len()
        );
        let (open, closed) = (robot.hand_neutral(side), robot.hand_closed(side));
        for code in 0..3usize.pow(6) {
            let target: [f64; 6] = std::array::from_fn(|j| {
                let u = [0.0, 0.5, 1.0][code / 3usize.pow(j as u32) % 3];
                (1.0 - u) * open[j] + u * closed[j]
            });
            let mut q = robot.home();
            q[range.clone()].copy_from_slice(&target);
            if intersecting(&robot, &mut st, &q, &meshes, &hand_pairs).is_some() {
                colliding_targets += 1;
            }
            let lim = robot.hand_within_contact(side, &target);
            q[range.clone()].copy_from_slice(&lim.q);
            let hit = intersecting(&robot, &mut st, &q, &meshes, &hand_pairs);
            assert!(
                hit.is_none(),
                "{side:?} target {target:?} -> {lim:?}: {hit:?}"
            );
            tried += 1;
        }
    }
    eprintln!("{tried} targets, {colliding_targets} of them colliding on the reference meshes, none after the cut-back");
    // The check has something to catch: the grid's closed shapes collide uncut.
    assert!(
        colliding_targets > 50,
        "{colliding_targets} colliding targets"
    );
}
