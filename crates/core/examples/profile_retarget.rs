//! Profile of one end-to-end `retarget` (dmp) run: `cargo run --release --example profile_retarget
//! -- [POINTS] [REPEATS] [DEMO]`; prints the stage timings and the per-round history.
use signmotion_core::demo::mocap::{import_csv, MocapOptions};
use signmotion_core::retarget::{retarget, NoObserver, Options};
use signmotion_core::robot::Robot;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let points: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(50);
    let repeats: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let name = args.get(3).cloned().unwrap_or_else(|| "push".into());
    let shared = std::env::var("SIGNMOTION_SHARED").unwrap_or_else(|_| "../shared".into());
    let robot = Robot::builtin("yumi-inspire").unwrap();
    let text =
        std::fs::read_to_string(format!("{shared}/data/mocap/left_arm_{name}_motion.csv")).unwrap();
    let demo = import_csv(
        &text,
        &MocapOptions {
            mirror: true,
            ..MocapOptions::default()
        },
    )
    .unwrap()
    .demo;
    let opts = Options {
        points,
        ..Options::default()
    };
    for _ in 0..repeats {
        let t = std::time::Instant::now();
        let o = retarget(&robot, &demo, &opts, &mut NoObserver).unwrap();
        println!(
            "{name} N={points}: {:.1} ms, status {:?}, rounds {}, min_d {:.4}",
            t.elapsed().as_secs_f64() * 1e3,
            o.status,
            o.rounds_used,
            o.feasibility.min_distance
        );
        for (k, v) in &o.timings_ms {
            println!("  {k:<32} {v:9.2}");
        }
        for (k, v) in &o.counters {
            println!("  {k:<32} {v:9}");
        }
        for r in &o.history {
            println!(
                "  round {} it {} track {:.5} coll {:.2e} smooth {:.5} min_d {:.4} col_seg {} feas {} ({})",
                r.round,
                r.iterations,
                r.tracking_cost,
                r.collision_cost,
                r.smoothness_cost,
                r.min_distance,
                r.colliding_segments,
                r.feasible,
                r.termination
            );
        }
    }
}
