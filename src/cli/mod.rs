//! The `signmotion` command. Each subcommand lives in its own module.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod robot;

#[derive(Debug, Parser)]
#[command(name = "signmotion", version, about = "Teach robots to sign: retarget sign-language demonstrations to a dual-arm robot")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Robot models: `robot show`.
    Robot(robot::RobotCommand),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Robot(c) => robot::run(c),
    }
}
