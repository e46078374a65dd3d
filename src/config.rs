//! Service configuration: command-line flags, each also settable as a `SIGNMOTION_*` variable.

use std::net::SocketAddr;
use std::path::PathBuf;

/// Default of [`Config::max_work`]: the default options' work at 5000 points, with room.
pub const DEFAULT_MAX_WORK: u64 = 20_000_000;

/// Flags of `signmotion serve`.
#[derive(Debug, Clone, clap::Args)]
pub struct Config {
    /// Address to listen on (port 0 picks a free port; the bound address is printed on stdout).
    #[arg(long, env = "SIGNMOTION_ADDR", default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// Folder of the SQLite store (created when missing).
    #[arg(long, env = "SIGNMOTION_DATA", default_value = "./data")]
    pub data: PathBuf,
    /// Worker threads that run retargeting jobs (default: the number of cores).
    #[arg(long, env = "SIGNMOTION_WORKERS")]
    pub workers: Option<usize>,
    /// Largest number of queued jobs; beyond it `POST /v1/jobs` answers 503 with Retry-After.
    #[arg(long, env = "SIGNMOTION_QUEUE_SIZE", default_value_t = 256)]
    pub queue_size: usize,
    /// Jobs one API key may have queued or running at once; beyond it `POST /v1/jobs` answers 429
    /// with Retry-After (jobs made without a key are bounded by the queue size alone).
    #[arg(
        long,
        env = "SIGNMOTION_MAX_JOBS_PER_KEY",
        default_value_t = 100,
        value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..)
    )]
    pub max_jobs_per_key: usize,
    /// Largest request body in bytes (larger ones get 413).
    #[arg(long, env = "SIGNMOTION_BODY_LIMIT", default_value_t = 16 * 1024 * 1024)]
    pub body_limit: usize,
    /// API keys allowed to change the sign dictionary (comma-separated). None = the dictionary is read-only.
    #[arg(long = "api-key", env = "SIGNMOTION_API_KEYS", value_delimiter = ',')]
    pub api_keys: Vec<String>,
    /// File with one API key per line (blank lines and lines starting with `#` ignored).
    #[arg(long, env = "SIGNMOTION_API_KEYS_FILE")]
    pub api_keys_file: Option<PathBuf>,
    /// Serve without API keys on an address beyond loopback, on purpose: without it such a start is
    /// refused, since anyone who reaches the port could store data and queue or cancel jobs.
    #[arg(
        long,
        env = "SIGNMOTION_ALLOW_ANONYMOUS",
        value_parser = clap::builder::BoolishValueParser::new()
    )]
    pub allow_anonymous: bool,
    /// Origins allowed by CORS (comma-separated; `*` for any). None = no CORS headers.
    #[arg(
        long = "cors-origin",
        env = "SIGNMOTION_CORS_ORIGINS",
        value_delimiter = ','
    )]
    pub cors_origins: Vec<String>,
    /// Seconds a request body may take to arrive (a stalled upload gets 408), and then a request's
    /// handler to answer (503); not applied to event streams.
    #[arg(long, env = "SIGNMOTION_REQUEST_TIMEOUT", default_value_t = 30)]
    pub request_timeout: u64,
    /// Seconds a client has to send a request's line and headers, counted from the first read of
    /// the request (so it also closes a keep-alive connection idle that long): a connection whose
    /// head has not arrived whole by then is closed, so a client dribbling headers cannot hold it.
    #[arg(long, env = "SIGNMOTION_HEADER_TIMEOUT", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    pub header_timeout: u64,
    /// Requests handled at once; beyond it requests are shed with 503 instead of queueing.
    #[arg(long, env = "SIGNMOTION_MAX_CONCURRENCY", default_value_t = 512)]
    pub max_concurrency: usize,
    /// Wall-clock budget of a job's run, in seconds: a job still running after it is stopped (as a
    /// cancel stops it) and ends `failed`, saying it exceeded its time budget.
    #[arg(long, env = "SIGNMOTION_JOB_TIMEOUT", default_value_t = 900, value_parser = clap::value_parser!(u64).range(1..))]
    pub job_timeout: u64,
    /// Largest work a job may ask for, in path-point iterations (`points × max_rounds ×
    /// joint.dense_passes × joint.max_iterations`): a job asking for more is refused with 422 at
    /// submission. The default admits the default options at up to 5000 points (18 million);
    /// the job's time budget (`--job-timeout`) bounds what it actually takes.
    #[arg(long, env = "SIGNMOTION_MAX_WORK", default_value_t = DEFAULT_MAX_WORK, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_work: u64,
    /// Serve the web page at `/` from this folder instead of the copy built into the binary (for
    /// working on the page without rebuilding: `--static static`). It must exist and hold
    /// `index.html`, or the start is refused.
    #[arg(long = "static", env = "SIGNMOTION_STATIC")]
    pub static_dir: Option<PathBuf>,
    /// Times a worker may start a job: a job that was running when the process died this many
    /// times ends `failed` at the next start instead of running again (a job that kills the
    /// process would otherwise kill every restart). A run that a graceful shutdown (SIGTERM) stops
    /// and re-queues gives its attempt back.
    #[arg(long, env = "SIGNMOTION_MAX_ATTEMPTS", default_value_t = 2, value_parser = clap::value_parser!(i64).range(1..))]
    pub max_attempts: i64,
}

impl Config {
    /// A configuration for tests and embedding: defaults, with the given data folder.
    pub fn for_data(data: PathBuf) -> Config {
        Config {
            addr: "127.0.0.1:0".parse().expect("literal address"),
            data,
            workers: None,
            queue_size: 256,
            max_jobs_per_key: 100,
            body_limit: 16 * 1024 * 1024,
            api_keys: Vec::new(),
            api_keys_file: None,
            allow_anonymous: false,
            cors_origins: Vec::new(),
            request_timeout: 30,
            header_timeout: 10,
            job_timeout: 900,
            max_work: DEFAULT_MAX_WORK,
            max_attempts: 2,
            max_concurrency: 512,
            static_dir: None,
        }
    }

    pub fn worker_count(&self) -> usize {
        self.workers
            .unwrap_or_else(|| {
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(1)
            })
            .max(1)
    }

    /// Every configured API key: the flag/variable ones and those in the keys file.
    pub fn all_api_keys(&self) -> anyhow::Result<Vec<String>> {
        let mut keys: Vec<String> = self.api_keys.iter().map(|k| k.trim().to_string()).collect();
        if let Some(path) = &self.api_keys_file {
            let text = std::fs::read_to_string(path).map_err(|e| {
                anyhow::anyhow!("cannot read API keys file {}: {e}", path.display())
            })?;
            keys.extend(
                text.lines()
                    .map(str::trim)
                    .filter(|l| !l.is_empty() && !l.starts_with('#'))
                    .map(String::from),
            );
        }
        keys.retain(|k| !k.is_empty());
        Ok(keys)
    }

    /// Refuses to serve anonymously beyond loopback: with no API key configured, an address that is
    /// not a loopback one needs `--allow-anonymous`.
    pub fn check_exposure(&self, keys: &[String]) -> anyhow::Result<()> {
        if keys.is_empty() && !self.addr.ip().is_loopback() && !self.allow_anonymous {
            anyhow::bail!(
                "refusing to listen on {} without an API key: anyone who can reach it could store \
                 data and queue or cancel jobs. Configure keys (--api-key, SIGNMOTION_API_KEYS or \
                 --api-keys-file), listen on a loopback address (--addr 127.0.0.1:8080), or pass \
                 --allow-anonymous (SIGNMOTION_ALLOW_ANONYMOUS=1) to serve without keys on purpose",
                self.addr
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(addr: &str, allow_anonymous: bool) -> Config {
        Config {
            addr: addr.parse().unwrap(),
            allow_anonymous,
            ..Config::for_data(PathBuf::from("unused"))
        }
    }

    #[test]
    fn anonymous_serving_beyond_loopback_needs_to_be_asked_for() {
        let key = ["k".to_string()];
        for addr in ["127.0.0.1:8080", "127.0.0.2:0", "[::1]:8080"] {
            assert!(at(addr, false).check_exposure(&[]).is_ok(), "{addr}");
        }
        for addr in ["0.0.0.0:8080", "[::]:8080", "192.168.1.10:8080"] {
            let e = at(addr, false).check_exposure(&[]).unwrap_err().to_string();
            assert!(e.contains(addr) && e.contains("--allow-anonymous"), "{e}");
            assert!(at(addr, true).check_exposure(&[]).is_ok(), "{addr} allowed");
            assert!(
                at(addr, false).check_exposure(&key).is_ok(),
                "{addr} with a key"
            );
        }
    }
}
