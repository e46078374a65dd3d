//! `signmotion import INPUT [-o demo.json] [input options]`: converts a supported input (a mocap
//! CSV, a `.pose` clip, or a demonstration JSON to normalise) into a validated demonstration JSON
//! document.

use std::path::PathBuf;
use std::process::ExitCode;

use super::input::load;
use crate::input::InputOptions;

/// Arguments of `import`.
#[derive(Debug, clap::Args)]
pub struct ImportArgs {
    /// Input: a mocap CSV (`.csv`), a MediaPipe Holistic clip (`.pose`) or a demonstration JSON
    /// (`.json`, validated and normalised).
    pub input: PathBuf,
    /// Output file (default: standard output).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub read: InputOptions,
}

/// Runs `import`.
pub fn run(args: &ImportArgs) -> ExitCode {
    let (demo, summary) = match load(&args.input, &args.read) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let json = match serde_json::to_string_pretty(&demo) {
        Ok(j) => j + "\n",
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    match &args.output {
        Some(p) => {
            if let Err(e) = std::fs::write(p, json) {
                eprintln!("error: {}: {e}", p.display());
                return ExitCode::FAILURE;
            }
            eprintln!("{}: {summary} -> {}", args.input.display(), p.display());
        }
        None => print!("{json}"),
    }
    ExitCode::SUCCESS
}
