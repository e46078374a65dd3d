//! How promptly a run answers a stop request (issue #16): `cargo run --release --example
//! cancel_latency -- [METHOD] [POINTS] [PRESET] [STOP_MS,..] [DEMO]`.
//!
//! METHOD is `dmp`, `pure-ik`, `position-scaling`, `affine` or `all`; PRESET `default` or `long`
//! (the service tests' long job: 30 rounds, cost tolerance 1e-12, 10000 iterations); STOP_MS the
//! times after the start at which the observer starts answering `true` (`never` for a run to its
//! end). For each run it prints the stop-to-return latency (from the first `true` to `retarget`'s
//! return) and the longest interval between two consecutive `should_stop` questions over the run,
//! with the stages on either side of it: that interval bounds the latency of a stop arriving at any
//! time.
use std::time::{Duration, Instant};

use signmotion_core::demo::mocap::{import_csv, MocapOptions};
use signmotion_core::retarget::{retarget, Method, Observer, Options, Progress, Stage};
use signmotion_core::robot::Robot;

/// Round and stage of the last progress report.
type At = (usize, Stage);

struct Timed {
    start: Instant,
    stop_after: Option<Duration>,
    first_true: Option<Instant>,
    asked_after_true: usize,
    last_poll: Instant,
    stage: (usize, Stage),
    stage_at_last_poll: (usize, Stage),
    max_gap: (Duration, (usize, Stage), (usize, Stage)),
    polls: usize,
    /// Every interval over 100 ms: (ms, iteration reported before it, stage before, stage after).
    long_gaps: Vec<(f64, usize, At, At)>,
    iteration: usize,
}

impl Timed {
    fn new(stop_after: Option<Duration>) -> Self {
        let now = Instant::now();
        Timed {
            start: now,
            stop_after,
            first_true: None,
            asked_after_true: 0,
            last_poll: now,
            stage: (0, Stage::Preprocess),
            stage_at_last_poll: (0, Stage::Preprocess),
            max_gap: (
                Duration::ZERO,
                (0, Stage::Preprocess),
                (0, Stage::Preprocess),
            ),
            polls: 0,
            long_gaps: Vec::new(),
            iteration: 0,
        }
    }
}

impl Observer for Timed {
    fn progress(&mut self, p: &Progress) {
        self.stage = (p.round, p.stage);
        self.iteration = p.iteration;
    }
    fn should_stop(&mut self) -> bool {
        let now = Instant::now();
        self.polls += 1;
        let gap = now - self.last_poll;
        if gap > self.max_gap.0 {
            self.max_gap = (gap, self.stage_at_last_poll, self.stage);
        }
        if gap > Duration::from_millis(100) {
            self.long_gaps
                .push((ms(gap), self.iteration, self.stage_at_last_poll, self.stage));
        }
        self.last_poll = now;
        self.stage_at_last_poll = self.stage;
        let stop = self.stop_after.is_some_and(|d| now - self.start >= d);
        if stop {
            if self.first_true.is_none() {
                self.first_true = Some(now);
            } else {
                self.asked_after_true += 1;
            }
        }
        stop
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let methods: Vec<Method> = match args.get(1).map(String::as_str).unwrap_or("all") {
        "all" => Method::ALL.to_vec(),
        m => vec![m.parse().unwrap()],
    };
    let points: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(400);
    let preset = args.get(3).cloned().unwrap_or_else(|| "default".into());
    let stops: Vec<Option<Duration>> = args
        .get(4)
        .map(String::as_str)
        .unwrap_or("200,1000,3000")
        .split(',')
        .map(|s| match s {
            "never" => None,
            s => Some(Duration::from_millis(s.parse().unwrap())),
        })
        .collect();
    let name = args.get(5).cloned().unwrap_or_else(|| "push".into());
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
    println!(
        "| method | input | points | options | stop at (ms) | run (ms) | status | stop->return (ms) | polls after stop | longest poll gap (ms) | gap between |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for method in methods {
        let mut opts = Options {
            method,
            points,
            ..Options::default()
        };
        if preset == "long" {
            opts.max_rounds = 30;
            opts.joint.cost_tolerance = 1e-12;
            opts.joint.max_iterations = 10_000;
        }
        for &stop in &stops {
            let mut obs = Timed::new(stop);
            let o = retarget(&robot, &demo, &opts, &mut obs).unwrap();
            let end = Instant::now();
            // The tail from the last question to the return is a gap too.
            let tail = end - obs.last_poll;
            if tail > obs.max_gap.0 {
                obs.max_gap = (tail, obs.stage_at_last_poll, (0, Stage::Done));
            }
            assert!(o.positions.iter().flatten().all(|v| v.is_finite()));
            let latency = obs
                .first_true
                .map(|t| format!("{:.1}", ms(end - t)))
                .unwrap_or_else(|| "-".into());
            let (g, a, b) = obs.max_gap;
            println!(
                "| {} | {name} | {points} | {preset} | {} | {:.0} | {:?} | {latency} | {} | {:.1} | {:?} r{} -> {:?} r{} |",
                method.as_str(),
                stop.map(|d| ms(d).to_string()).unwrap_or_else(|| "never".into()),
                ms(end - obs.start),
                o.status,
                obs.asked_after_true,
                ms(g),
                a.1,
                a.0,
                b.1,
                b.0,
            );
            if std::env::var_os("VERBOSE").is_some() {
                for (k, v) in &o.timings_ms {
                    eprintln!("  {k:<32} {v:9.2}");
                }
                for (k, v) in &o.counters {
                    eprintln!("  {k:<32} {v:9}");
                }
                for g in &obs.long_gaps {
                    eprintln!(
                        "  gap {:.1} ms after iteration {} ({:?} -> {:?})",
                        g.0, g.1, g.2, g.3
                    );
                }
            }
        }
    }
}
