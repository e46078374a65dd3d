//! signmotion: the command-line tool and the HTTP service around `signmotion-core`.
//!
//! - [`cli`]: the `signmotion` command and its subcommands.

pub mod cli;
