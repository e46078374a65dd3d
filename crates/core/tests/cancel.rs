//! Every method answers a stop promptly (issue #16: the service maps a job's cancel and SIGTERM to
//! `should_stop`). No test here times anything: promptness is checked by what it implies and what
//! can be counted. A run asks before every unit of its long work (a path point of an evaluation, a
//! collision pair's measure, a densely checked segment, an IK frame, a block of the affine fit's
//! normal equations, a row of a Fréchet distance), so its questions outnumber those units; and once
//! it has been told to stop it does no more of that work, asks at most twice more and returns
//! `Cancelled` with finite numbers.

use signmotion_core::demo::Demonstration;
use signmotion_core::retarget::{retarget, Method, Observer, Options, Outcome, Status};
use signmotion_core::robot::Robot;

/// Says stop from its `after + 1`-th question on (never when `after` is `None`), and counts.
struct Stopper {
    after: Option<usize>,
    asked: usize,
    /// Questions answered `false`.
    answered_false: usize,
    /// Questions after the first `true`.
    asked_after_stop: usize,
}

impl Stopper {
    fn new(after: Option<usize>) -> Self {
        Stopper {
            after,
            asked: 0,
            answered_false: 0,
            asked_after_stop: 0,
        }
    }
}

impl Observer for Stopper {
    fn should_stop(&mut self) -> bool {
        self.asked += 1;
        let stop = self.after.is_some_and(|a| self.asked > a);
        if !stop {
            self.answered_false += 1;
        } else if self.asked > self.after.unwrap() + 1 {
            self.asked_after_stop += 1;
        }
        stop
    }
}

fn hello() -> Demonstration {
    let sign: serde_json::Value =
        serde_json::from_str(include_str!("../../../assets/signs/hello.json")).unwrap();
    serde_json::from_value(sign["demonstration"].clone()).unwrap()
}

fn run(options: &Options, after: Option<usize>) -> (Outcome, Stopper) {
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let mut obs = Stopper::new(after);
    let out = retarget(&robot, &hello(), options, &mut obs)
        .unwrap_or_else(|e| panic!("{:?} after {after:?}: {e}", options.method));
    (out, obs)
}

/// What every cancelled run must be: `Cancelled`, answered with at most two more questions, no NaN
/// anywhere (serde_json writes a NaN as `null`).
fn assert_cancelled_promptly(what: &str, out: &Outcome, obs: &Stopper) {
    assert_eq!(out.status, Status::Cancelled, "{what}");
    assert!(
        obs.asked_after_stop <= 2,
        "{what}: asked {} more times after the stop",
        obs.asked_after_stop
    );
    assert!(
        out.positions.iter().flatten().all(|v| v.is_finite()),
        "{what}"
    );
    assert!(out.times.iter().all(|v| v.is_finite()), "{what}");
    assert!(out.feasibility.min_distance.is_finite(), "{what}");
    for r in &out.history {
        for c in [
            r.tracking_cost,
            r.collision_cost,
            r.smoothness_cost,
            r.limit_cost,
        ] {
            assert!(c.is_finite(), "{what}: round {} {r:?}", r.round);
        }
    }
    fn no_null(v: &serde_json::Value, path: &str, what: &str) {
        match v {
            serde_json::Value::Null => panic!("{what}: {path} is null"),
            serde_json::Value::Array(a) => a
                .iter()
                .enumerate()
                .for_each(|(i, x)| no_null(x, &format!("{path}[{i}]"), what)),
            serde_json::Value::Object(o) => o
                .iter()
                .for_each(|(k, x)| no_null(x, &format!("{path}.{k}"), what)),
            _ => {}
        }
    }
    no_null(&serde_json::to_value(out).unwrap(), "", what);
}

/// `dmp`: step 1's evaluations ask before every path point and collision pair, its dense checks and
/// the round's check before every segment, the similarity before every row of a Fréchet distance.
/// So a whole run asks at least once per distance query, densely checked segment and Fréchet row;
/// and a run stopped anywhere (in the initial guess, a trajectory solve, a dense check, the round's
/// check, the similarity) makes no distance query nor checks a segment after the stop: its work
/// counters stay within the questions answered before it. (The final evaluation of a cut-short
/// solve used to measure every path point again, 1-4 s at 400 points.)
#[test]
fn a_dmp_run_asks_before_each_unit_of_work_and_does_none_after_a_stop() {
    let options = Options {
        points: 30,
        max_rounds: 2,
        ..Options::default()
    };
    let (full, obs) = run(&options, None);
    assert_ne!(full.status, Status::Cancelled);
    let work = |o: &Outcome| o.counters["distance_queries"] + o.counters["dense_segments"];
    let points = full.positions.len() as u64;
    // The round checks' segments and the similarity's eleven distances of `points` rows each.
    let checks = full.history.len() as u64 * (points - 1);
    assert!(
        obs.asked as u64 >= work(&full) + checks + 11 * points,
        "{} questions for {} units of step-1 work, {checks} checked segments and {} Fréchet rows",
        obs.asked,
        work(&full),
        11 * points
    );
    let total = obs.asked;
    for k in [
        0,
        1,
        5,
        total / 20,
        total / 5,
        total / 3,
        total / 2,
        3 * total / 4,
        total - 5,
        total - 1,
    ] {
        let (out, obs) = run(&options, Some(k));
        let what = format!("dmp stopped at question {} of {total}", k + 1);
        assert_cancelled_promptly(&what, &out, &obs);
        assert!(
            work(&out) <= obs.answered_false as u64,
            "{what}: {} distance queries and dense segments for {} questions answered before the stop",
            work(&out),
            obs.answered_false
        );
        assert!(out.similarity.is_none(), "{what}");
    }
}

/// `pure-ik` and `position-scaling`: the IK asks before every path point, the check before every
/// segment, the similarity before every Fréchet row; a stop in any of them ends the run there.
#[test]
fn an_ik_baseline_asks_before_each_point_segment_and_frechet_row() {
    for method in [Method::PureIk, Method::PositionScaling] {
        let options = Options {
            method,
            points: 120,
            ..Options::default()
        };
        let (full, obs) = run(&options, None);
        assert_ne!(full.status, Status::Cancelled, "{method:?}");
        let n = full.positions.len();
        assert!(
            obs.asked >= n + (n - 1) + 11 * n,
            "{method:?}: {} questions for {n} points",
            obs.asked
        );
        let total = obs.asked;
        // In the IK, in the check (from question n + 1), in the similarity (the last 11 n).
        for k in [3, n + 10, n + n / 2, total - 11 * n + 5, total - 1] {
            let (out, obs) = run(&options, Some(k));
            let what = format!("{method:?} stopped at question {} of {total}", k + 1);
            assert_cancelled_promptly(&what, &out, &obs);
            assert!(out.similarity.is_none(), "{what}");
            if k < n {
                assert!(
                    out.history[0]
                        .termination
                        .starts_with(&format!("stopped after {k} of {n} path points")),
                    "{what}: {}",
                    out.history[0].termination
                );
            }
            if k < total - 11 * n {
                // Stopped before the check's end: not proven free.
                assert_eq!(out.feasibility.checked_configurations, 0, "{what}");
                assert!(!out.feasibility.feasible, "{what}");
            }
        }
    }
}

/// `affine`: the human arm fit asks before every frame, the LM before every iteration, after each
/// trial and between the blocks of its normal equations (2048 rows: at 3000 points the product
/// took most of an iteration's 0.3-0.9 s). A stop in the first arm's human fit leaves both arms
/// unfitted; one in its LM ends the fit within the iterations asked about.
#[test]
fn the_affine_fit_asks_in_its_human_fit_and_inside_its_iterations() {
    let n = 200;
    let options = Options {
        method: Method::Affine,
        points: n,
        ..Options::default()
    };
    // In the first arm's human fit.
    let (out, obs) = run(&options, Some(n / 2));
    assert_cancelled_promptly("affine in the human fit", &out, &obs);
    let report = &out.history[0];
    assert_eq!(report.iterations, 0, "{}", report.termination);
    assert!(
        report.termination.contains("stopped in the human fit"),
        "{}",
        report.termination
    );
    // In the first arm's LM: n questions for the fit, one between the two blocks of the first
    // normal equations (200 points: 2656 rows), then at least two per iteration (before it, after
    // its trial; an accepted one also after its Jacobian and between the blocks).
    for extra in [1, 2, 10, 41] {
        let (out, obs) = run(&options, Some(n + extra));
        let what = format!("affine stopped {extra} questions into its LM");
        assert_cancelled_promptly(&what, &out, &obs);
        let report = &out.history[0];
        assert!(
            2 * report.iterations <= extra,
            "{what}: {} iterations",
            report.iterations
        );
        assert!(report.termination.contains("stopped"), "{what}");
        assert!(!out.feasibility.feasible, "{what}");
    }
}
