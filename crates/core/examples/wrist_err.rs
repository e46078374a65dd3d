//! Mean wrist and elbow tracking errors of `retarget` on the mirrored mocap files for a few elbow
//! weights: `cargo run --release --example wrist_err -- [WEIGHTS...]`.
use signmotion_core::demo::mocap::{import_csv, MocapOptions};
use signmotion_core::retarget::{retarget, JointOptions, NoObserver, Options};
use signmotion_core::robot::Robot;

fn main() {
    let shared = std::env::var("SIGNMOTION_SHARED").unwrap_or_else(|_| "../shared".into());
    let weights: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let d = |a: &[f64; 3], b: &[f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let mean = |a: &[[f64; 3]], b: &[[f64; 3]], c: &[[f64; 3]], e: &[[f64; 3]]| {
        let s: f64 = a
            .iter()
            .zip(b)
            .chain(c.iter().zip(e))
            .map(|(x, y)| d(x, y))
            .sum();
        s / (a.len() + c.len()) as f64
    };
    for name in ["circle", "pull", "push", "sweep"] {
        let text =
            std::fs::read_to_string(format!("{shared}/data/mocap/left_arm_{name}_motion.csv"))
                .unwrap();
        let demo = import_csv(
            &text,
            &MocapOptions {
                mirror: true,
                ..MocapOptions::default()
            },
        )
        .unwrap()
        .demo;
        for &elbow in &weights {
            let opts = Options {
                joint: JointOptions {
                    elbow,
                    ..JointOptions::default()
                },
                ..Options::default()
            };
            let t = std::time::Instant::now();
            let o = retarget(&robot, &demo, &opts, &mut NoObserver).unwrap();
            let (a, r) = (&o.achieved, &o.reference);
            println!(
                "{name} elbow weight {elbow}: {:.0} ms {:?} rounds {} wrist {:.4} m elbow {:.4} m min_d {:.4}",
                t.elapsed().as_secs_f64() * 1e3,
                o.status,
                o.rounds_used,
                mean(&a.lw, &r.lw, &a.rw, &r.rw),
                mean(&a.le, &r.le, &a.re, &r.re),
                o.feasibility.min_distance
            );
        }
    }
}
