//! The `signmotion` command. Each subcommand lives in its own module.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod bench;
pub mod evaluate;
pub mod import;
pub mod input;
pub mod retarget;
pub mod robot;
pub mod serve;

#[derive(Debug, Parser)]
#[command(
    name = "signmotion",
    version,
    about = "Teach robots to sign: retarget sign-language demonstrations to a dual-arm robot"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Robot models: `robot show`.
    Robot(robot::RobotCommand),
    /// Run the HTTP service.
    Serve(crate::config::Config),
    /// Exit 0 when the service answers 2xx (for a container HEALTHCHECK).
    Healthcheck(serve::HealthcheckArgs),
    /// Convert a mocap CSV, a .pose file or a demonstration JSON into a validated demonstration JSON.
    Import(import::ImportArgs),
    /// Retarget a demonstration to the robot; writes the result document.
    Retarget(retarget::RetargetArgs),
    /// Benchmarks (`bench trk`: the TRK-N problem).
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// Retarget every input with every method and print the comparison tables (paper Section IV).
    Evaluate(evaluate::EvaluateArgs),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Robot(c) => robot::run(c),
        Command::Serve(config) => serve::serve(config),
        Command::Healthcheck(args) => serve::healthcheck(args),
        Command::Import(args) => import::run(&args),
        Command::Retarget(args) => report(retarget::run(args)),
        Command::Bench(cmd) => report(bench::run(cmd)),
        Command::Evaluate(args) => evaluate::run(args),
    }
}

/// Exit status of the analysis subcommands: 0 on success, 2 with the error chain on stderr.
fn report(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
