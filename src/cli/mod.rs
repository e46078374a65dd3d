//! The `signmotion` command. Each subcommand lives in its own module.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod import;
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
    /// Run the HTTP service.
    Serve(crate::config::Config),
    /// Exit 0 when the service answers 2xx (for a container HEALTHCHECK).
    Healthcheck(serve::HealthcheckArgs),
    /// Convert a mocap CSV (or a demonstration JSON) into a validated demonstration JSON.
    Import(import::ImportArgs),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Serve(config) => serve::serve(config),
        Command::Healthcheck(args) => serve::healthcheck(args),
        Command::Import(args) => import::run(&args),
    }
}
