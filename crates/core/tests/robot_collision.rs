//! Collision distances, gradients and the dense segment check of the built-in robot, against
//! brute-force references computed from the model's public view (primitives + link poses).

mod common;

use common::Rng;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use signmotion_core::demo::Side;
use signmotion_core::robot::view::ShapeView;
use signmotion_core::robot::{PairKind, Robot};

/// A primitive in the base frame, for the brute-force reference.
enum Prim {
    Capsule(Vector3<f64>, Vector3<f64>, f64),
    Box(Isometry3<f64>, Vector3<f64>),
}

fn iso7(p: &[f64; 7]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(p[3], p[4], p[5], p[6])),
    )
}

/// World primitives of every link from `view()` and `link_poses_view()`.
fn world_prims(robot: &Robot, q: &[f64]) -> Vec<Vec<Prim>> {
    let mut st = robot.new_state();
    robot.fk(q, &mut st);
    let poses = robot.link_poses_view(&st);
    robot
        .view()
        .links
        .iter()
        .zip(&poses)
        .map(|(l, p)| {
            let lp = iso7(p);
            l.shapes
                .iter()
                .map(|s| match s {
                    ShapeView::Capsule {
                        radius,
                        length,
                        pose,
                    } => {
                        let w = lp * iso7(pose);
                        let h = Vector3::new(0.0, 0.0, length / 2.0);
                        Prim::Capsule(
                            (w * Point3::from(-h)).coords,
                            (w * Point3::from(h)).coords,
                            *radius,
                        )
                    }
                    ShapeView::Sphere { radius, pose } => {
                        let c = (lp * iso7(pose)).translation.vector;
                        Prim::Capsule(c, c, *radius)
                    }
                    ShapeView::Box { size, pose } => {
                        Prim::Box(lp * iso7(pose), Vector3::from(*size) / 2.0)
                    }
                    ShapeView::Cylinder { .. } => panic!("no cylinders in the built-in robot"),
                })
                .collect()
        })
        .collect()
}

fn point_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = b - a;
    let t = if d.norm_squared() > 0.0 {
        ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + d * t)).norm()
}

fn point_box(p: &Vector3<f64>, iso: &Isometry3<f64>, h: &Vector3<f64>) -> f64 {
    let l = iso.inverse() * Point3::from(*p);
    l.coords.zip_map(h, |x, hh| (x.abs() - hh).max(0.0)).norm()
}

/// Penetration depth of a segment and a box when they intersect (None when they don't), by brute
/// force: the origin's distance to the boundary of their Minkowski difference, the convex hull of the
/// 16 differences of a segment endpoint and a box corner, whose facets are found by trying every
/// plane through three of those points.
fn segment_box_depth(
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    iso: &Isometry3<f64>,
    h: &Vector3<f64>,
) -> Option<f64> {
    let mut pts = Vec::new();
    for e in [p, q] {
        for c in 0..8 {
            let corner = Vector3::new(
                if c & 1 == 0 { -h.x } else { h.x },
                if c & 2 == 0 { -h.y } else { h.y },
                if c & 4 == 0 { -h.z } else { h.z },
            );
            pts.push(e - (iso * Point3::from(corner)).coords);
        }
    }
    let mut depth = f64::INFINITY;
    for i in 0..pts.len() {
        for j in i + 1..pts.len() {
            for k in j + 1..pts.len() {
                let n = (pts[j] - pts[i]).cross(&(pts[k] - pts[i]));
                if n.norm() < 1e-9 {
                    continue;
                }
                let n = n.normalize();
                let o = n.dot(&pts[i]);
                // A facet if every point is on one side; its outward normal points away from them.
                let side = |sgn: f64| pts.iter().all(|x| sgn * (n.dot(x) - o) <= 1e-12);
                if side(1.0) {
                    depth = depth.min(o);
                } else if side(-1.0) {
                    depth = depth.min(-o);
                }
            }
        }
    }
    (depth >= 0.0).then_some(depth)
}

/// Brute force: dense samples along one segment, exact distance of each to the other primitive.
fn brute(a: &Prim, b: &Prim) -> f64 {
    const N: usize = 4000;
    let sample = |p: &Vector3<f64>, q: &Vector3<f64>, k: usize| p + (q - p) * (k as f64 / N as f64);
    match (a, b) {
        (Prim::Capsule(p1, q1, r1), Prim::Capsule(p2, q2, r2)) => {
            (0..=N)
                .map(|k| point_segment(&sample(p1, q1, k), p2, q2))
                .fold(f64::INFINITY, f64::min)
                - r1
                - r2
        }
        (Prim::Capsule(p, q, r), Prim::Box(iso, h))
        | (Prim::Box(iso, h), Prim::Capsule(p, q, r)) => {
            if let Some(depth) = segment_box_depth(p, q, iso, h) {
                return -depth - r;
            }
            (0..=N)
                .map(|k| point_box(&sample(p, q, k), iso, h))
                .fold(f64::INFINITY, f64::min)
                - r
        }
        (Prim::Box(..), Prim::Box(..)) => panic!("no box-box pairs in the built-in robot"),
    }
}

fn brute_pair(prims: &[Vec<Prim>], a: usize, b: usize) -> f64 {
    let mut best = f64::INFINITY;
    for x in &prims[a] {
        for y in &prims[b] {
            best = best.min(brute(x, y));
        }
    }
    best
}

/// Distance of a point to a link's geometry surface (0 when on it).
fn surface_distance(prims: &[Prim], p: &Vector3<f64>) -> f64 {
    prims
        .iter()
        .map(|x| match x {
            Prim::Capsule(a, b, r) => (point_segment(p, a, b) - r).abs(),
            Prim::Box(iso, h) => {
                let l = iso.inverse() * Point3::from(*p);
                let out = l.coords.zip_map(h, |x, hh| (x.abs() - hh).max(0.0)).norm();
                let inside = (l.x.abs() - h.x).max(l.y.abs() - h.y).max(l.z.abs() - h.z);
                if out > 0.0 {
                    out
                } else {
                    inside.abs()
                }
            }
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn distances_match_brute_force_on_random_configurations() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    let mut rng = Rng(11);
    let mut out = Vec::new();
    let mut checked = 0;
    let mut penetrating = 0;
    let mut penetrating_body = 0;
    for k in 0..20 {
        let q = if k == 0 {
            vec![0.0; robot.dof()]
        } else {
            rng.config(&robot)
        };
        robot.fk(&q, &mut st);
        robot.distances(&st, f64::INFINITY, &mut out);
        assert_eq!(
            out.len(),
            robot.pairs().len(),
            "an infinite cutoff reports every pair"
        );
        let prims = world_prims(&robot, &q);
        for pd in &out {
            let want = brute_pair(&prims, pd.a, pd.b);
            let names = (&robot.link_names()[pd.a], &robot.link_names()[pd.b]);
            // Penetrating pairs too: the signed distance is minus the penetration depth.
            assert!(
                (pd.distance - want).abs() < 1e-6,
                "{names:?}: {} vs brute force {want}",
                pd.distance
            );
            // Witness points on the surfaces, apart by the distance along the normal.
            assert!(
                surface_distance(&prims[pd.a], &pd.point_a) < 1e-9,
                "{names:?}: point_a off the surface"
            );
            assert!(
                surface_distance(&prims[pd.b], &pd.point_b) < 1e-9,
                "{names:?}: point_b off the surface"
            );
            assert!(
                ((pd.point_b - pd.point_a) - pd.normal * pd.distance).norm() < 1e-9,
                "{names:?}: witness"
            );
            if pd.distance > 0.0 {
                checked += 1;
            } else {
                penetrating += 1;
                if robot.pair_kinds()[pd.pair] == PairKind::HandBody
                    || robot.pair_kinds()[pd.pair] == PairKind::ArmBody
                {
                    penetrating_body += 1;
                }
            }
            assert!((pd.normal.norm() - 1.0).abs() < 1e-12);
        }
        // A finite cutoff reports exactly the pairs below it.
        let mut near = Vec::new();
        robot.distances(&st, 0.05, &mut near);
        let want: Vec<usize> = out
            .iter()
            .filter(|d| d.distance < 0.05)
            .map(|d| d.pair)
            .collect();
        assert_eq!(near.iter().map(|d| d.pair).collect::<Vec<_>>(), want);
        // min_distance is the minimum.
        let m = robot.min_distance(&st);
        let lo = out
            .iter()
            .map(|d| d.distance + robot.pair_allowance(d.pair))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(m.distance, lo);
    }
    assert!(
        checked > 5000 && penetrating > 20 && penetrating_body >= 5,
        "checked {checked}, penetrating {penetrating} ({penetrating_body} with the body)"
    );
}

#[test]
fn pair_set_covers_the_required_kinds_and_skips_adjacent_links() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let names = robot.link_names();
    let has = |a: &str, b: &str| {
        robot
            .pairs()
            .iter()
            .any(|&(x, y)| (names[x] == a && names[y] == b) || (names[x] == b && names[y] == a))
    };
    for k in [
        PairKind::ArmArm,
        PairKind::ArmBody,
        PairKind::HandHand,
        PairKind::FingerFinger,
        PairKind::HandBody,
        PairKind::ArmHand,
        PairKind::ArmSelf,
        PairKind::HandSelf,
    ] {
        assert!(robot.pair_kinds().contains(&k), "{k:?} missing");
    }
    assert!(has("yumi_link_5_l", "yumi_link_5_r"));
    assert!(has("link22", "Link33"));
    assert!(has("link111", "Link111"));
    assert!(has("yumi_body", "link111"));
    assert!(has("yumi_body", "yumi_link_4_r"));
    assert!(
        has("yumi_link_5_l", "link11"),
        "a finger can fold back onto its own forearm"
    );
    // Adjacent / configured as never colliding.
    assert!(!has("yumi_body", "yumi_link_1_l"));
    assert!(!has("yumi_link_3_l", "yumi_link_4_l"));
    assert!(
        !has("yumi_link_7_l", "link111"),
        "adjacent through the geometry-less hand base"
    );
    // Within one arm and one hand (the authors' SRDF checks these too).
    assert!(
        has("yumi_link_1_l", "yumi_link_5_l"),
        "the forearm folds onto the shoulder link"
    );
    assert!(has("yumi_body", "yumi_link_2_r"));
    assert!(has("link1", "link2"), "neighbouring fingers of one hand");
    assert!(has("Link111", "Link51"), "the thumb against its own palm");
}

#[test]
fn home_is_collision_free() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    robot.fk(&robot.home(), &mut st);
    let m = robot.min_distance(&st);
    // The near pairs' allowance brings them to the margin exactly; every other pair is farther.
    assert!(
        m.distance > signmotion_core::robot::collision::ALLOWANCE_MARGIN - 1e-9,
        "home: {} - {} at {}",
        robot.link_names()[m.a],
        robot.link_names()[m.b],
        m.distance
    );
    let prims = world_prims(&robot, &robot.home());
    let brute_min = robot
        .pairs()
        .iter()
        .enumerate()
        .map(|(p, &(a, b))| brute_pair(&prims, a, b) + robot.pair_allowance(p))
        .fold(f64::INFINITY, f64::min);
    assert!((brute_min - m.distance).abs() < 1e-6);
}

#[test]
fn crossed_arms_collide_with_the_right_pair_named() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    // The left arm reaches across to the right (wrist at y < 0), the right arm to the left: the
    // forearms cross in front of the body.
    let mut q = robot.home();
    q[..14].copy_from_slice(&[
        0.8, -0.1, -1.3, 0.5, 4.3, 1.5, 3.8, 1.5, 0.2, -1.0, -0.2, -0.5, -0.7, -3.2,
    ]);
    robot.fk(&q, &mut st);
    assert!(robot.wrist_pose(&st, Side::Left).translation.y < -0.05);
    assert!(robot.wrist_pose(&st, Side::Right).translation.y > 0.05);
    let m = robot.min_distance(&st);
    let names = (
        robot.link_names()[m.a].as_str(),
        robot.link_names()[m.b].as_str(),
    );
    assert!(m.distance < -0.01, "{names:?} {}", m.distance);
    // The deepest pair by brute force over all checked pairs.
    let prims = world_prims(&robot, &q);
    let (bp, bd) = robot
        .pairs()
        .iter()
        .map(|&(a, b)| ((a, b), brute_pair(&prims, a, b)))
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap();
    assert_eq!((m.a, m.b), bp);
    assert!((bd - m.distance).abs() < 1e-6);
    // One arm's elbow link against the other's forearm (which of the two symmetric crossings is
    // the deeper depends on the fitted proxies' last tenth of a millimetre).
    assert!(
        names == ("yumi_link_4_l", "yumi_link_5_r") || names == ("yumi_link_4_r", "yumi_link_5_l"),
        "an elbow link vs the other arm's forearm: {names:?}"
    );
    let kind = robot.pair_kinds()[m.pair];
    assert_eq!(kind, PairKind::ArmArm);
}

#[test]
fn distance_gradients_match_central_differences() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let (mut st, mut sp, mut sm) = (robot.new_state(), robot.new_state(), robot.new_state());
    let mut rng = Rng(3);
    let mut out = Vec::new();
    let (mut op, mut om) = (Vec::new(), Vec::new());
    let mut grad = vec![0.0; robot.dof()];
    let h = 1e-6;
    let mut checked = 0;
    for k in 0..6 {
        let q = if k == 0 {
            vec![0.0; robot.dof()]
        } else {
            rng.config(&robot)
        };
        robot.fk(&q, &mut st);
        robot.distances(&st, f64::INFINITY, &mut out);
        // Every 7th pair, to keep the test quick, plus all penetrating ones.
        for pd in out.iter().filter(|d| d.pair % 7 == 0 || d.distance < 0.0) {
            robot.distance_gradient(&st, pd, &mut grad);
            for i in 0..robot.dof() {
                let mut qp = q.clone();
                qp[i] += h;
                let mut qm = q.clone();
                qm[i] -= h;
                robot.fk(&qp, &mut sp);
                robot.fk(&qm, &mut sm);
                robot.distances(&sp, f64::INFINITY, &mut op);
                robot.distances(&sm, f64::INFINITY, &mut om);
                let fd = (op[pd.pair].distance - om[pd.pair].distance) / (2.0 * h);
                assert!(
                    (grad[i] - fd).abs() < 1e-6,
                    "{} - {} (d = {}) var {i}: analytic {} vs FD {fd}",
                    robot.link_names()[pd.a],
                    robot.link_names()[pd.b],
                    pd.distance,
                    grad[i]
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 200, "{checked}");
}

/// A segment through a colliding configuration whose endpoints are both free: a random colliding
/// configuration, moved both ways along a random direction until free.
fn segment_through_collision(robot: &Robot, rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
    let mut st = robot.new_state();
    let free = |q: &[f64], st: &mut signmotion_core::robot::KinState| {
        robot.fk(q, st);
        robot.min_distance(st).distance > 0.0
    };
    loop {
        let qc = rng.arm_config(robot);
        if free(&qc, &mut st) {
            continue;
        }
        let hands: Vec<usize> = Side::BOTH
            .into_iter()
            .flat_map(|s| robot.hand_joints(s))
            .collect();
        let d: Vec<f64> = (0..robot.dof())
            .map(|j| {
                if hands.contains(&j) {
                    0.0
                } else {
                    rng.next() - 0.5
                }
            })
            .collect();
        for step in 1..=20 {
            // Unclamped, so that the segment passes through the colliding configuration, at
            // s = 1 / 2.37 (off any uniform grid of 10 or 20 steps).
            let a = 0.05 * step as f64;
            let qa: Vec<f64> = qc.iter().zip(&d).map(|(x, y)| x + a * y).collect();
            let qb: Vec<f64> = qc.iter().zip(&d).map(|(x, y)| x - 1.37 * a * y).collect();
            if !inside(robot, &qa) || !inside(robot, &qb) {
                break;
            }
            if free(&qa, &mut st) && free(&qb, &mut st) {
                return (qa, qb);
            }
        }
    }
}

#[test]
fn dense_check_finds_a_collision_between_free_endpoints() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    let mut rng = Rng(1234);
    for _ in 0..5 {
        let (qa, qb) = segment_through_collision(&robot, &mut rng);
        let res = robot.check_segment(&qa, &qb, &mut st, 1e-3);
        assert!(res.collides, "{res:?}");
        assert!(res.at > 0.0 && res.at < 1.0);
        assert!(res.configurations > 2);
        // The reported place really collides, with the reported pair.
        let q: Vec<f64> = qa
            .iter()
            .zip(&qb)
            .map(|(a, b)| a + res.at * (b - a))
            .collect();
        robot.fk(&q, &mut st);
        let m = robot.min_distance(&st);
        assert!(m.distance < 0.0 && (m.distance - res.min_distance).abs() < 1e-12);
        assert_eq!(res.pair, Some((m.a, m.b)));
    }
    // A free segment: from home a little way.
    let qa = robot.home();
    let mut qb = qa.clone();
    qb[0] += 0.3;
    qb[7] -= 0.3;
    let res = robot.check_segment(&qa, &qb, &mut st, 1e-3);
    assert!(!res.collides && res.min_distance > 0.0, "{res:?}");
}

#[test]
fn dense_check_cannot_step_over_thin_collisions() {
    // Segments through collisions and random short segments; fine uniform sampling is the
    // reference. Whenever it finds a penetration deeper than the margin, the dense check must report
    // a collision; when the dense check says free, no sample may be closer than min_distance - margin.
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    let mut rng = Rng(99);
    let margin = 1e-3;
    let (mut hits, mut frees, mut coarse_misses) = (0, 0, 0);
    for k in 0..40 {
        let (qa, qb) = if k % 2 == 0 {
            segment_through_collision(&robot, &mut rng)
        } else {
            let qa = robot.home();
            let qb: Vec<f64> = qa
                .iter()
                .enumerate()
                .map(|(i, x)| {
                    (x + (rng.next() - 0.5) * 0.8).clamp(robot.lower()[i], robot.upper()[i])
                })
                .collect();
            (qa, qb)
        };
        let n = 2000;
        let mut fine_min = f64::INFINITY;
        let mut coarse_min = f64::INFINITY;
        for k in 0..=n {
            let s = k as f64 / n as f64;
            let q: Vec<f64> = qa.iter().zip(&qb).map(|(a, b)| a + s * (b - a)).collect();
            robot.fk(&q, &mut st);
            let d = robot.min_distance(&st).distance;
            fine_min = fine_min.min(d);
            if k % 200 == 0 {
                coarse_min = coarse_min.min(d);
            }
        }
        let res = robot.check_segment(&qa, &qb, &mut st, margin);
        if fine_min < -margin {
            assert!(
                res.collides,
                "fine sampling finds {fine_min}, the dense check {res:?}"
            );
            hits += 1;
            if coarse_min >= 0.0 {
                coarse_misses += 1;
            }
        }
        if !res.collides {
            assert!(
                fine_min >= res.min_distance - margin,
                "fine {fine_min} < reported {} - margin",
                res.min_distance
            );
            frees += 1;
        }
    }
    assert!(hits >= 8 && frees >= 4, "hits {hits}, frees {frees}");
    eprintln!(
        "{hits} colliding segments ({coarse_misses} missed by 11 uniform samples), {frees} free"
    );
}

/// The configuration a fraction `s` of the way from `a` to `b`.
fn lerp(a: &[f64], b: &[f64], s: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect()
}

/// Every joint within its position limits.
fn inside(robot: &Robot, q: &[f64]) -> bool {
    q.iter()
        .enumerate()
        .all(|(i, x)| *x >= robot.lower()[i] && *x <= robot.upper()[i])
}

/// On the way from `home` (free) to `qc` (colliding): a configuration 2 mm or more deep just past the
/// first contact (bisection to the contact, then small steps in), and its fraction of the way.
fn past_first_contact(
    depth: &mut impl FnMut(&[f64]) -> f64,
    home: &[f64],
    qc: &[f64],
) -> (f64, Vec<f64>) {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if depth(&lerp(home, qc, mid)) >= 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut s = hi;
    let mut q = lerp(home, qc, s);
    while depth(&q) > -0.002 && s < 1.0 {
        s += 2e-5;
        q = lerp(home, qc, s);
    }
    (hi, q)
}

#[test]
fn dense_check_finds_a_thin_collision_that_uniform_sampling_misses() {
    // Fingers of the two hands touching 2-4 mm deep; then one arm joint swings so that the fingers
    // sweep past each other: a brief, thin collision in the middle of a long segment.
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    let mut probe = robot.new_state();
    let mut rng = Rng(2024);
    let mut dist = |q: &[f64]| {
        robot.fk(q, &mut probe);
        let m = robot.min_distance(&probe);
        (m.distance, m.pair)
    };
    let home = robot.home();
    let mut shown = 0;
    let mut stats = [0; 4];
    for _ in 0..4000 {
        // First contact on the way from home to a random configuration, pushed 2-4 mm deep.
        let qc = rng.config(&robot);
        if dist(&qc).0 >= 0.0 {
            continue;
        }
        let (contact, q_star) = past_first_contact(&mut |q| dist(q).0, &home, &qc);
        let (_, pair) = dist(&lerp(&home, &qc, contact));
        if robot.pair_kinds()[pair] != PairKind::FingerFinger {
            stats[0] += 1;
            continue;
        }
        let depth = dist(&q_star).0;
        if !(-0.004..=-0.002).contains(&depth) {
            stats[1] += 1;
            continue;
        }
        for (j, amp) in [0, 2, 4, 6, 7, 9, 11, 13]
            .iter()
            .flat_map(|&j| [(j, 0.3), (j, 0.6), (j, 1.0)])
        {
            let mut qa = q_star.clone();
            let mut qb = q_star.clone();
            qa[j] += amp;
            qb[j] -= 1.37 * amp;
            if !inside(&robot, &qa)
                || !inside(&robot, &qb)
                || dist(&qa).0 <= 0.0
                || dist(&qb).0 <= 0.0
            {
                stats[2] += 1;
                continue;
            }
            // Eleven uniform samples see nothing...
            if (0..=10).any(|k| dist(&lerp(&qa, &qb, k as f64 / 10.0)).0 < 0.0) {
                stats[3] += 1;
                continue;
            }
            // ... but the segment does pass through the penetration, and the dense check finds it.
            assert!((dist(&lerp(&qa, &qb, 1.0 / 2.37)).0 - depth).abs() < 1e-9);
            let res = robot.check_segment(&qa, &qb, &mut st, 1e-3);
            assert!(res.collides, "missed a {depth} m penetration: {res:?}");
            shown += 1;
            if shown == 3 {
                return;
            }
            break;
        }
    }
    panic!("could not construct thin collisions ({shown} found; rejected: not finger-finger {}, depth {}, endpoints {}, coarse hit {})", stats[0], stats[1], stats[2], stats[3]);
}

#[test]
fn dense_check_of_non_finite_configurations_is_not_called_free() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut st = robot.new_state();
    let qa = robot.home();
    for bad in [f64::NAN, f64::INFINITY] {
        let mut qb = qa.clone();
        qb[3] = bad;
        let res = robot.check_segment(&qa, &qb, &mut st, 1e-3);
        assert!(
            res.collides && res.min_distance.is_nan() && res.pair.is_none(),
            "{res:?}"
        );
    }
}

#[test]
fn distance_gradients_of_penetrating_pairs_match_central_differences() {
    // Penetrating pairs of random configurations: capsule-capsule (arms, fingers) and capsule-box
    // (body vs arm, palm, fingers). The signed distance is not differentiable everywhere: where two
    // faces are equally deep, where the closest primitive pair of a link pair changes, where capsule
    // axes cross. Such a kink within the step shows as one-sided differences that disagree by far more
    // than the curvature of a smooth function allows; those (pair, variable) checks are skipped and
    // counted, and must stay rare.
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let (mut st, mut sp) = (robot.new_state(), robot.new_state());
    let mut rng = Rng(77);
    let mut out = Vec::new();
    let mut tmp = Vec::new();
    let mut grad = vec![0.0; robot.dof()];
    let h = 1e-6;
    let mut dist = |q: &[f64], pair: usize| {
        robot.fk(q, &mut sp);
        robot.distances(&sp, f64::INFINITY, &mut tmp);
        tmp[pair].distance
    };
    let (mut with_box, mut capsules, mut skipped, mut total) = (0, 0, 0, 0);
    let mut configs = 0;
    while (with_box < 40 || capsules < 40) && configs < 400 {
        configs += 1;
        let q = rng.config(&robot);
        robot.fk(&q, &mut st);
        robot.distances(&st, f64::INFINITY, &mut out);
        for pd in out.iter().filter(|d| d.distance < -1e-4) {
            let body = matches!(
                robot.pair_kinds()[pd.pair],
                PairKind::ArmBody | PairKind::HandBody
            );
            if (body && with_box >= 40) || (!body && capsules >= 40) {
                continue;
            }
            robot.distance_gradient(&st, pd, &mut grad);
            for i in 0..robot.dof() {
                let mut qp = q.clone();
                qp[i] += h;
                let mut qm = q.clone();
                qm[i] -= h;
                let (dp, dm) = (dist(&qp, pd.pair), dist(&qm, pd.pair));
                total += 1;
                let (fwd, bwd) = ((dp - pd.distance) / h, (pd.distance - dm) / h);
                if (fwd - bwd).abs() > 1e-3 {
                    skipped += 1;
                    continue;
                }
                let fd = (dp - dm) / (2.0 * h);
                assert!(
                    (grad[i] - fd).abs() < 1e-6,
                    "{} - {} (d = {}) var {i}: analytic {} vs FD {fd}",
                    robot.link_names()[pd.a],
                    robot.link_names()[pd.b],
                    pd.distance,
                    grad[i]
                );
            }
            if body {
                with_box += 1;
            } else {
                capsules += 1;
            }
        }
    }
    assert!(
        with_box >= 40 && capsules >= 40,
        "penetrating pairs found: {with_box} with the body, {capsules} others"
    );
    assert!(
        skipped * 50 < total,
        "{skipped} of {total} checks skipped as non-differentiable"
    );
    eprintln!("{skipped} of {total} checks skipped as non-differentiable");
}
