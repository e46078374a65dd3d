//! Hands that must not meet (#14): a mirrored one-armed capture whose wrists are moved towards the
//! midline until their paths cross (the human's wrists pass through each other) still retargets to a
//! feasible trajectory within a few rounds, and the robot's hands are kept apart no more than the
//! crossing needs.

mod common;

use signmotion_core::demo::Demonstration;
use signmotion_core::metrics::Similarity;
use signmotion_core::retarget::{retarget, NoObserver, Options, Status};
use signmotion_core::robot::Robot;

fn closest_wrists(demo: &Demonstration) -> f64 {
    demo.frames
        .iter()
        .map(|f| {
            (0..3)
                .map(|i| (f.left.wrist[i] - f.right.wrist[i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Rounds the crossed cases may take. Three until step 1's collision trust region
/// (`JointSettings::trust_region`): its shortened steps leave more of a crossing to the loop, and
/// the crossed sweep takes 5 (push 3), while the shared inputs themselves became feasible in one
/// round each (the mirrored circle took 3, the sweep 2) and closer to the human.
const CROSSED_ROUNDS: usize = 5;

/// The mirrored `motion` moved x1.3 towards the midline (its wrists cross), retargeted with the
/// defaults and checked feasible within [`CROSSED_ROUNDS`]; with the base demonstration, for
/// further checks. `None` when the shared data is absent.
fn crossed_within_the_rounds(motion: &str) -> Option<(Demonstration, Similarity)> {
    let shared = common::shared_with("data/mocap")?;
    let base =
        common::mirrored_mocap(&shared.join(format!("data/mocap/left_arm_{motion}_motion.csv")));
    let demo = common::crossing(&base, 1.3);
    let closest = closest_wrists(&demo);
    assert!(
        closest < 0.01,
        "{motion}: the case must cross: wrists closest {closest} m"
    );
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let o = retarget(&robot, &demo, &Options::default(), &mut NoObserver).unwrap();
    let sim = Similarity::of_outcome(&o).unwrap();
    println!(
        "{motion}: status {:?}, rounds {}, clearance {:.4} m, LRW Frechet {:.3} m",
        o.status, o.rounds_used, o.feasibility.min_distance, sim.frechet.lrw
    );
    assert_eq!(o.status, Status::Feasible, "{motion}");
    assert!(
        o.feasibility.feasible && o.feasibility.collision_free,
        "{motion}"
    );
    assert!(
        o.rounds_used <= CROSSED_ROUNDS,
        "{motion}: {} rounds",
        o.rounds_used
    );
    Some((base, sim))
}

/// The mirrored push moved x1.3 towards the midline: the wrists come within 6 mm of each other and
/// the left one ends up on the right of the right one. Warm-started from the previous round, the
/// loop carried the first round's pass-through (one arm through the other within a segment) for 5
/// rounds; re-seeded from per-point IK on the moved references after a colliding round, it is
/// feasible in 2 (3 since the potential measures an arm against itself on the meshes' pieces).
#[test]
fn a_mirrored_capture_crossing_the_midline_ends_feasible_within_five_rounds() {
    let Some((base, sim)) = crossed_within_the_rounds("push") else {
        return;
    };
    // Kept apart no more than needed: the same push moved only until the mean paths meet (x1.0),
    // solved by step 1 alone (one round: the references as the demonstration gives them, before
    // steps 2-3 move anything), shows in its LRW Frechet distance (0.50 m on the proxies, 0.45 m on
    // the pieces) what reach alone costs this motion; the crossed case, whose extra separation
    // comes from the loop, must not exceed it (it is 0.35 m; shifting LRW far, e.g. tripling step
    // 2, would).
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let reach = retarget(
        &robot,
        &common::crossing(&base, 1.0),
        &Options {
            max_rounds: 1,
            ..Options::default()
        },
        &mut NoObserver,
    )
    .unwrap();
    assert_eq!(reach.rounds_used, 1);
    let bound = Similarity::of_outcome(&reach).unwrap().frechet.lrw;
    assert!(
        sim.frechet.lrw <= bound,
        "LRW Frechet {} m > {bound} m: the hands were pushed apart further than the crossing needs",
        sim.frechet.lrw
    );
}

/// The mirrored sweep moved x1.3 towards the midline: the wrists' paths cross. Without the ratchet
/// of step 3 after a colliding round (step 3 free to take back step 2's shift of LRW, Eq. 7 being
/// quartic in the accumulated shift), the rounds settled at about 6 cm of kept LRW shift and the
/// loop needed 6 rounds; with it, it is feasible within 3.
#[test]
fn a_mirrored_sweep_crossing_the_midline_ends_feasible_within_five_rounds() {
    crossed_within_the_rounds("sweep");
}
