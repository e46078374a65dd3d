//! `signmotion bench trk`: the fixed TRK-N problem of `../shared/bench/TRK-N.md`, solved for each
//! mocap file and N, printed as the table that file asks for.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use signmotion_core::robot::Robot;
use signmotion_core::trk;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Solve TRK-N for every demo and N; print cost, errors, iterations and median solve time.
    Trk(TrkArgs),
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Format {
    Json,
    Markdown,
}

#[derive(Debug, Args)]
pub struct TrkArgs {
    /// Numbers of frames, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "50,100,200,400")]
    pub n: Vec<usize>,
    #[arg(long, value_enum, default_value = "markdown")]
    pub format: Format,
    /// How the problem is solved: frame by frame first, then all frames (`warm-start`), or all
    /// frames straight from the initial guess (`direct`).
    #[arg(long, value_enum, default_value = "warm-start")]
    pub solver: Solver,
    /// Timed solves per (demo, N); the median is reported.
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// The shared data directory (default: $SIGNMOTION_SHARED, else ../shared).
    #[arg(long, env = "SIGNMOTION_SHARED", default_value = "../shared")]
    pub shared: PathBuf,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Solver {
    WarmStart,
    Direct,
}

impl From<Solver> for trk::TrkSolver {
    fn from(s: Solver) -> Self {
        match s {
            Solver::WarmStart => trk::TrkSolver::WarmStart,
            Solver::Direct => trk::TrkSolver::Direct,
        }
    }
}

const DEMOS: [&str; 4] = ["circle", "pull", "push", "sweep"];

#[derive(serde::Serialize)]
struct Row {
    demo: String,
    #[serde(flatten)]
    run: trk::TrkRun,
    median_solve_ms: f64,
}

pub fn run(cmd: BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Trk(args) => trk_table(args),
    }
}

fn trk_table(args: TrkArgs) -> Result<()> {
    if args.n.iter().any(|&n| n < 2) {
        bail!("--n: every N must be at least 2");
    }
    if args.runs == 0 {
        bail!("--runs must be at least 1");
    }
    let robot = Robot::builtin("yumi-inspire").context("loading the built-in robot")?;
    let mut rows = Vec::new();
    for demo in DEMOS {
        let path = args
            .shared
            .join(format!("data/mocap/left_arm_{demo}_motion.csv"));
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "reading {} (set --shared or SIGNMOTION_SHARED)",
                path.display()
            )
        })?;
        let data = trk::parse_rows(&text).with_context(|| format!("{}", path.display()))?;
        for &n in &args.n {
            let mut times = Vec::with_capacity(args.runs);
            let mut last = None;
            for _ in 0..args.runs {
                let t0 = Instant::now();
                let (run, _, _) = trk::solve_trk(&robot, &data, n, args.solver.into())?;
                times.push(t0.elapsed().as_secs_f64() * 1e3);
                last = Some(run);
            }
            times.sort_by(f64::total_cmp);
            let run = last.expect("runs >= 1");
            eprintln!(
                "{demo} N={n}: final cost {:.6} in {:.2} ms",
                run.final_cost,
                times[times.len() / 2]
            );
            rows.push(Row {
                demo: demo.to_string(),
                run,
                median_solve_ms: times[times.len() / 2],
            });
        }
    }
    match args.format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&rows)?),
        Format::Markdown => {
            println!("| demo | N | initial cost | final cost | wrist pos err (m) | wrist ori err (rad) | elbow err (m) | iterations | frame iterations | median solve (ms) |");
            println!("|---|---|---|---|---|---|---|---|---|---|");
            for r in &rows {
                println!(
                    "| {} | {} | {:.8} | {:.6} | {:.4} | {:.4} | {:.4} | {} | {} | {:.2} |",
                    r.demo,
                    r.run.n,
                    r.run.initial_cost,
                    r.run.final_cost,
                    r.run.wrist_position_error,
                    r.run.wrist_orientation_error,
                    r.run.elbow_error,
                    r.run.iterations,
                    r.run.frame_iterations,
                    r.median_solve_ms
                );
            }
        }
    }
    Ok(())
}
