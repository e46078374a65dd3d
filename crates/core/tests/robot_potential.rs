//! The optimisers' collision potential measures the pairs of one side of the robot (an arm with
//! its hand, an arm against the torso) on the links' convex pieces, not on the fitted proxies
//! that enclose whole meshes: these invariants keep it a tight lower bound of the meshes'
//! distance with a gradient that is the distance's derivative.
mod common;

use signmotion_core::robot::{KinState, PairDistance, PairMemo, Robot};

/// Margin of the potential in these tests (m).
const MARGIN: f64 = 0.05;

/// At configuration `q` (posed into `st`): every pair the potential measures on its pieces and
/// finds within `MARGIN`, as (the proxies' result, the potential's result, its margin).
fn measured_on_pieces(
    robot: &Robot,
    q: &[f64],
    st: &mut KinState,
) -> Vec<(PairDistance, PairDistance, f64)> {
    robot.fk(q, st);
    let mut pds = Vec::new();
    robot.distances(st, MARGIN, &mut pds);
    pds.into_iter()
        .filter(|pd| robot.pair_on_pieces(pd.pair))
        .filter_map(|pd| {
            let (r, m) = robot.potential_distance(st, q, &pd, MARGIN, &mut PairMemo::default())?;
            Some((pd, r, m))
        })
        .collect()
}

/// The distance the potential measures for the pairs it measures on pieces lies between the
/// proxies' (which enclose the meshes) and the meshes' own (the pieces enclose the meshes'
/// surfaces), and is a centimetre or more above the proxies' for many pairs.
#[test]
fn the_potential_distance_is_a_lower_bound_of_the_meshes_and_no_looser_than_the_proxies() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let dof = robot.dof();
    let mut rng = common::Rng(0x9e37_79b9_7f4a_7c15);
    let mut st = robot.new_state();
    let (mut measured, mut tighter) = (0, 0);
    for trial in 0..40 {
        let q = if trial == 0 {
            robot.home()
        } else {
            rng.arm_config(&robot)
        };
        assert_eq!(q.len(), dof);
        for (pd, r, m) in measured_on_pieces(&robot, &q, &mut st) {
            assert!(m <= MARGIN && m > 0.0, "margin {m}");
            // The meshes' distance if below the measure (plus a micrometre), else that.
            let mesh = robot.links_distance_below(&st, pd.a, pd.b, r.distance + 1e-6);
            let names = robot.link_names();
            let what = format!("{} / {} at trial {trial}", names[pd.a], names[pd.b]);
            assert!(
                r.distance >= pd.distance - 1e-12,
                "{what}: measured {} < proxies {}",
                r.distance,
                pd.distance
            );
            assert!(
                r.distance <= mesh + 1e-6,
                "{what}: measured {} > meshes {mesh}",
                r.distance
            );
            measured += 1;
            if r.distance > pd.distance + 0.01 {
                tighter += 1;
            }
        }
    }
    println!(
        "{measured} pairs measured on pieces, {tighter} a centimetre or more above the proxies"
    );
    assert!(measured > 100, "only {measured} pairs measured on pieces");
    // The point of it: for many near pairs the proxies are a centimetre or more too close.
    assert!(
        tighter * 10 > measured,
        "{tighter} of {measured} pairs tighter by 1 cm"
    );
}

/// `distance_gradient` at the pieces' witness points is the derivative of the pieces' distance.
#[test]
fn the_pieces_distance_gradient_matches_finite_differences() {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let dof = robot.dof();
    let mut rng = common::Rng(0x2545_f491_4f6c_dd1d);
    let mut st = robot.new_state();
    let mut grad = vec![0.0; dof];
    let distance_at = |q: &[f64], pair: usize| -> Option<f64> {
        measured_on_pieces(&robot, q, &mut robot.new_state())
            .into_iter()
            .find(|(pd, _, _)| pd.pair == pair)
            .map(|(_, r, _)| r.distance)
    };
    let mut checked = 0;
    for _ in 0..60 {
        if checked >= 12 {
            break;
        }
        let q = rng.arm_config(&robot);
        for (pd, r, _) in measured_on_pieces(&robot, &q, &mut st) {
            if r.distance < 1e-3 || r.distance > 0.045 || checked >= 12 {
                continue;
            }
            robot.distance_gradient(&st, &r, &mut grad);
            // Polytopes' distance has kinks (a face parallel to a face, an edge to an edge,
            // where the closest points jump): the analytic derivative must match the difference
            // on one side at least.
            let h = 1e-6;
            let d0 = r.distance;
            let mut fwd = vec![0.0; dof];
            let mut bwd = vec![0.0; dof];
            let mut ok = true;
            for j in 0..dof {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                let (Some(dp), Some(dm)) = (distance_at(&qp, pd.pair), distance_at(&qm, pd.pair))
                else {
                    ok = false;
                    break;
                };
                fwd[j] = (dp - d0) / h;
                bwd[j] = (d0 - dm) / h;
            }
            if !ok {
                continue;
            }
            for j in 0..dof {
                let tol = 1e-4 + 1e-3 * grad[j].abs();
                assert!(
                    (fwd[j] - grad[j]).abs() <= tol || (bwd[j] - grad[j]).abs() <= tol,
                    "pair {} / {}, joint {j}: analytic {} forward {} backward {}",
                    robot.link_names()[pd.a],
                    robot.link_names()[pd.b],
                    grad[j],
                    fwd[j],
                    bwd[j]
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 10, "only {checked} pairs checked");
}
