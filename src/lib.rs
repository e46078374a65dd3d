//! signmotion: the command-line tool and the HTTP service around `signmotion-core`.
//!
//! - [`cli`]: the `signmotion` command and its subcommands (`serve`, `healthcheck`, ...).
//! - [`config`]: the service's flags and `SIGNMOTION_*` variables.
//! - [`server`]: the router with its layers (`app`), start, graceful shutdown.
//! - [`api`]: one module per resource (demonstrations, jobs, signs, robots, health/metrics/openapi).
//! - [`input`]: the input options (hand offset, rate, mirror, ...), one set for the command line
//!   and the upload.
//! - [`error`]: the one error type, rendered as RFC 9457 problem documents.
//! - [`store`]: SQLite (WAL): demonstrations, jobs (the durable queue), results, signs, API keys.
//! - [`jobs`]: the worker threads that run retargeting jobs, cancellation and progress events.
//! - [`signs`]: the sign dictionary's entry format and the built-in signs.
//! - [`engine`]: the one place that calls `signmotion-core`.
//! - [`export`]: the outputs a robot can run (ROS, RAPID, Inspire, samples), by format name.
//! - [`metrics`]: Prometheus text exposition.
//! - [`web`]: the web page, built into the binary (or a `--static` folder).

pub mod api;
pub mod cli;
pub mod config;
pub mod engine;
pub mod error;
pub mod export;
pub mod input;
pub mod jobs;
pub mod metrics;
pub mod server;
pub mod signs;
pub mod store;
pub mod web;
