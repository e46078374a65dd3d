//! The job runner: a fixed pool of `std::thread` workers (never the async runtime's threads) fed from
//! the queue kept in the database (see [`crate::store`]), so a job accepted survives a crash.
//!
//! A condition variable is only the wake-up: a new job notifies one worker, and idle workers also look
//! at the queue every few seconds. Each running job has a cancel flag; the core's [`Observer`] reports
//! progress (broadcast to event-stream subscribers, and written to the store at most every 200 ms) and
//! asks the flag between iterations. On shutdown every running job is asked to stop and is put back in
//! the queue, its attempt given back (see [`Store::requeue`]), to run again at the next start (by
//! the shutdown itself when its method has not stopped within the grace period). A job still running
//! when its wall-clock budget (`--job-timeout`) is spent is stopped the same way, by the observer,
//! and ends `failed`.

use std::collections::HashMap;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serde_json::json;
use signmotion_core::demo::Demonstration;
use signmotion_core::retarget::{Observer, Options, Outcome, Progress, RetargetError, Status};
use tokio::sync::broadcast;

use crate::engine::Engine;
use crate::metrics::Metrics;
use crate::store::{JobEnd, JobRow, JobStatus, Store};

/// Something that happened to a job, for its event stream.
#[derive(Debug, Clone)]
pub enum JobEvent {
    Progress {
        job: Arc<str>,
        progress: Progress,
    },
    /// The job changed status (the new row).
    Status {
        job: Arc<str>,
        row: Box<JobRow>,
    },
}

impl JobEvent {
    pub fn job_id(&self) -> &str {
        match self {
            JobEvent::Progress { job, .. } | JobEvent::Status { job, .. } => job,
        }
    }
}

struct Shared {
    store: Arc<Store>,
    engine: Arc<Engine>,
    metrics: Arc<Metrics>,
    /// How long one run of a job may take before it is stopped and fails.
    job_timeout: Duration,
    /// Wake-up generation counter; bumped on every new job.
    wake: Mutex<u64>,
    cond: Condvar,
    shutdown: AtomicBool,
    /// Cancel flags of the running jobs.
    running: Mutex<HashMap<String, Arc<AtomicBool>>>,
    events: broadcast::Sender<JobEvent>,
}

/// Handle on the worker pool.
#[derive(Clone)]
pub struct Jobs {
    shared: Arc<Shared>,
    workers: usize,
    threads: Arc<Mutex<Vec<JoinHandle<()>>>>,
}

impl Jobs {
    /// Starts `workers` threads; a run of a job may take `job_timeout`.
    pub fn start(
        store: Arc<Store>,
        engine: Arc<Engine>,
        metrics: Arc<Metrics>,
        workers: usize,
        job_timeout: Duration,
    ) -> Jobs {
        let (events, _) = broadcast::channel(1024);
        let shared = Arc::new(Shared {
            store,
            engine,
            metrics,
            job_timeout,
            wake: Mutex::new(0),
            cond: Condvar::new(),
            shutdown: AtomicBool::new(false),
            running: Mutex::new(HashMap::new()),
            events,
        });
        let threads = (0..workers)
            .map(|i| {
                let s = shared.clone();
                std::thread::Builder::new()
                    .name(format!("worker-{i}"))
                    .spawn(move || {
                        lower_priority();
                        worker(&s)
                    })
                    .expect("spawn worker thread")
            })
            .collect();
        Jobs {
            shared,
            workers,
            threads: Arc::new(Mutex::new(threads)),
        }
    }

    pub fn workers(&self) -> usize {
        self.workers
    }

    /// Wakes a worker: a job was queued.
    pub fn notify(&self) {
        if let Ok(mut g) = self.shared.wake.lock() {
            *g += 1;
        }
        self.shared.cond.notify_one();
    }

    /// Asks a running job to stop; `false` when it is not running here.
    pub fn cancel(&self, id: &str) -> bool {
        match self
            .shared
            .running
            .lock()
            .ok()
            .and_then(|r| r.get(id).cloned())
        {
            Some(flag) => {
                flag.store(true, Ordering::SeqCst);
                true
            }
            None => false,
        }
    }

    pub fn subscribe(&self) -> broadcast::Receiver<JobEvent> {
        self.shared.events.subscribe()
    }

    /// Tells subscribers about a status change made outside a worker (a queued job cancelled).
    pub fn announce(&self, row: &JobRow) {
        let _ = self.shared.events.send(JobEvent::Status {
            job: row.id.as_str().into(),
            row: Box::new(row.clone()),
        });
    }

    pub fn is_running(&self) -> bool {
        !self.shared.shutdown.load(Ordering::SeqCst)
            && self
                .threads
                .lock()
                .map(|t| t.iter().all(|h| !h.is_finished()))
                .unwrap_or(false)
    }

    /// Stops the pool: running jobs are asked to stop and re-queued; waits for every thread, for at
    /// most `grace`. A job whose method has not stopped by then is re-queued here instead, and its
    /// thread is left to end with the process, whatever it computes after that dropped (so a method
    /// slow to observe the request cannot hold the process past a container's stop timeout, nor be
    /// counted as a worker death at the next start).
    pub fn shutdown(&self, grace: Duration) {
        let deadline = Instant::now() + grace;
        self.shared.shutdown.store(true, Ordering::SeqCst);
        if let Ok(r) = self.shared.running.lock() {
            for flag in r.values() {
                flag.store(true, Ordering::SeqCst);
            }
        }
        self.shared.cond.notify_all();
        let threads: Vec<_> = self
            .threads
            .lock()
            .map(|mut t| t.drain(..).collect())
            .unwrap_or_default();
        for t in threads {
            while !t.is_finished() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(10));
            }
            if t.is_finished() {
                let _ = t.join();
            }
        }
        // Taken out of `running`: a run that ends after this leaves the row alone (see `run`).
        let left: Vec<String> = self
            .shared
            .running
            .lock()
            .map(|mut r| r.drain().map(|(id, _)| id).collect())
            .unwrap_or_default();
        for id in left {
            match self.shared.store.requeue(&id) {
                Ok(Some(row)) => {
                    tracing::warn!(job = %id, grace_ms = grace.as_millis() as u64, "job still running at the end of the shutdown grace period; re-queued");
                    self.announce(&row);
                }
                Ok(None) => {}
                Err(e) => {
                    tracing::error!(job = %id, error = ?e, "cannot re-queue a job at shutdown")
                }
            }
        }
    }
}

fn worker(s: &Shared) {
    // Whether this worker ran a job since it last gave freed memory back.
    let mut ran = false;
    let mut trimmed = Instant::now();
    while !s.shutdown.load(Ordering::SeqCst) {
        let generation = s.wake.lock().map(|g| *g).unwrap_or(0);
        match s.store.claim_next() {
            Ok(Some(job)) => {
                run(s, job);
                ran = true;
            }
            Ok(None) => {
                // Idle: give the memory freed by the jobs (and, every so often, by the request
                // threads) back to the system rather than keep it in the allocator's free lists.
                if ran || trimmed.elapsed() >= TRIM_EVERY {
                    release_free_memory();
                    ran = false;
                    trimmed = Instant::now();
                }
                let Ok(g) = s.wake.lock() else { return };
                let _ = s.cond.wait_timeout_while(g, Duration::from_secs(2), |g| {
                    *g == generation && !s.shutdown.load(Ordering::SeqCst)
                });
            }
            Err(e) => {
                tracing::error!(error = ?e, "cannot claim a job");
                std::thread::sleep(Duration::from_secs(1));
            }
        }
    }
}

/// How often an idle worker gives freed memory back when it has run no job since the last time
/// (what the request threads freed: a burst of requests leaves tens of MB in glibc's free lists).
const TRIM_EVERY: Duration = Duration::from_secs(10);

/// Returns the allocator's free pages to the system (glibc's `malloc_trim`, every arena). A job's
/// working memory is freed at its end but glibc keeps most of it, so the process's RSS stays at its
/// peak; after a burst of `GET`s at 200 connections this gave back 19 of 30 MB. It takes a few ms,
/// and runs only when a worker goes idle. A no-op elsewhere.
pub fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only walks glibc's own heaps; any thread may call it at any time.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// How much nicer than the rest of the process a worker thread runs (Linux `nice` scale, 0-19).
///
/// Workers are CPU-bound for seconds at a time; the async runtime's threads answer requests in
/// microseconds. With every core busy retargeting, an equal-priority request thread waits for a time
/// slice; at nice 10 a worker has about a tenth of a request thread's weight, so the scheduler runs a
/// woken request thread at once and the workers still get every otherwise idle cycle (their throughput
/// is unchanged when nothing else runs).
const WORKER_NICE: i32 = 10;

/// Lowers the calling thread's scheduling priority to [`WORKER_NICE`]. Linux applies `setpriority` with
/// a thread id to that thread alone. Failing to do so only costs latency, so it is logged, not fatal.
fn lower_priority() {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: gettid and setpriority take plain integers and touch no memory of ours.
        let rc = unsafe {
            let tid = libc::gettid();
            libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, WORKER_NICE)
        };
        if rc != 0 {
            tracing::warn!(error = %std::io::Error::last_os_error(), "cannot lower the worker thread's priority");
        }
    }
}

/// Forwards progress to subscribers and the store, and asks the cancel flag.
struct JobObserver<'a> {
    /// The job's id, for its events and its row.
    id: Arc<str>,
    /// The store and the event channel.
    shared: &'a Shared,
    /// Set by `DELETE /v1/jobs/{id}` or by shutdown.
    cancel: Arc<AtomicBool>,
    /// When the run's time budget is spent.
    deadline: Instant,
    /// Whether the run was asked to stop because its budget was spent (not by a cancel).
    timed_out: bool,
    /// When progress was last written to the store, or the job started: progress is written at most
    /// every 200 ms, so a job shorter than that commits only twice (claimed, finished).
    last_write: Instant,
    /// The newest report not yet written to the store; written with the job's end, so a finished job
    /// shows its last progress rather than whichever report the throttle let through.
    unwritten: Option<Progress>,
}

impl JobObserver<'_> {
    fn write(&self, p: &Progress) {
        if let Ok(text) = serde_json::to_string(p) {
            if let Err(e) = self.shared.store.set_progress(&self.id, &text) {
                tracing::warn!(job = %self.id, error = ?e, "cannot store progress");
            }
        }
    }

    /// The newest report the throttle held back, as JSON, for the job's final transaction.
    fn take_unwritten(&mut self) -> Option<String> {
        self.unwritten
            .take()
            .and_then(|p| serde_json::to_string(&p).ok())
    }
}

impl Observer for JobObserver<'_> {
    fn progress(&mut self, p: &Progress) {
        let _ = self.shared.events.send(JobEvent::Progress {
            job: self.id.clone(),
            progress: p.clone(),
        });
        if self.last_write.elapsed() >= Duration::from_millis(200) {
            self.last_write = Instant::now();
            self.unwritten = None;
            self.write(p);
        } else {
            self.unwritten = Some(p.clone());
        }
    }

    fn should_stop(&mut self) -> bool {
        if self.cancel.load(Ordering::SeqCst) {
            return true;
        }
        if Instant::now() >= self.deadline {
            self.timed_out = true;
        }
        self.timed_out
    }
}

/// The failure document stored in a failed job (the same members as a problem document).
fn failure(e: &RetargetError) -> serde_json::Value {
    match e {
        RetargetError::InvalidDemonstration(d) => json!({
            "title": "Invalid demonstration", "detail": d.to_string(), "path": d.path, "frame": d.frame
        }),
        RetargetError::InvalidOptions { field, message } => json!({
            "title": "Invalid options", "detail": e.to_string(), "path": format!("options.{field}"), "message": message
        }),
        RetargetError::MethodUnavailable(_) => {
            json!({"title": "Method unavailable", "detail": e.to_string()})
        }
        RetargetError::Internal(_) => {
            json!({"title": "Internal error", "detail": "internal error"})
        }
    }
}

fn run(s: &Shared, job: JobRow) {
    let id: Arc<str> = job.id.as_str().into();
    let cancel = Arc::new(AtomicBool::new(
        job.cancel_requested || s.shutdown.load(Ordering::SeqCst),
    ));
    if let Ok(mut r) = s.running.lock() {
        r.insert(job.id.clone(), cancel.clone());
    }
    let _ = s.events.send(JobEvent::Status {
        job: id.clone(),
        row: Box::new(job.clone()),
    });
    tracing::info!(job = %id, robot = %job.robot, method = %job.method, attempt = job.attempts, "job started");
    let started = Instant::now();
    let mut obs = JobObserver {
        id: id.clone(),
        shared: s,
        cancel: cancel.clone(),
        deadline: started + s.job_timeout,
        timed_out: false,
        last_write: started,
        unwritten: None,
    };
    let result = prepare(s, &job).and_then(|(demo, options)| {
        std::panic::catch_unwind(AssertUnwindSafe(|| {
            s.engine.retarget(&job.robot, &demo, &options, &mut obs)
        }))
        .unwrap_or_else(|panic| {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(RetargetError::Internal(format!(
                "the engine panicked: {msg}"
            )))
        })
    });

    let requeued_by_shutdown = s
        .running
        .lock()
        .map(|mut r| r.remove(&job.id).is_none())
        .unwrap_or(false);
    if requeued_by_shutdown {
        // The shutdown stopped waiting for this run and put the job back in the queue; another
        // process (or server) may have claimed it since.
        tracing::info!(job = %id, "job ended after the shutdown re-queued it; this run is dropped");
        return;
    }
    let seconds = started.elapsed().as_secs_f64();
    let last_progress = obs.take_unwritten();
    let progress_json = last_progress.as_deref();
    let cancelled_by_user = s
        .store
        .get_job(&job.id)
        .ok()
        .flatten()
        .is_some_and(|j| j.cancel_requested);
    let stopped = matches!(&result, Ok(outcome) if outcome.status == Status::Cancelled);
    // A failed end with its problem document.
    let fail = |doc: &str| {
        s.store
            .finish_job(
                &job.id,
                &JobEnd {
                    error_json: Some(doc),
                    progress_json,
                    ..JobEnd::new(JobStatus::Failed)
                },
            )
            .map(Some)
    };
    let stored = match result {
        Ok(_) if stopped && cancelled_by_user => s
            .store
            .finish_job(
                &job.id,
                &JobEnd {
                    progress_json,
                    ..JobEnd::new(JobStatus::Cancelled)
                },
            )
            .map(Some),
        Ok(_) if stopped && obs.timed_out => {
            let budget = s.job_timeout.as_secs();
            tracing::warn!(job = %id, budget, "job stopped: it exceeded its time budget");
            let doc = json!({
                "title": "Time budget exceeded",
                "detail": format!(
                    "the job exceeded its time budget of {budget} s (--job-timeout) and was stopped"
                ),
            })
            .to_string();
            fail(&doc)
        }
        Ok(_) if stopped => {
            // Stopped by shutdown: run again at the next start.
            tracing::info!(job = %id, "job interrupted by shutdown; re-queued");
            s.store.requeue(&job.id)
        }
        Ok(outcome) => store_outcome(s, &job.id, &outcome, progress_json).map(Some),
        Err(e) => {
            if let RetargetError::Internal(msg) = &e {
                tracing::error!(job = %id, error = %msg, "job failed with an internal error");
            }
            fail(&failure(&e).to_string())
        }
    };
    // The row as it was stored (not read again: a finished job may be deleted at once, and its
    // followers must still hear how it ended).
    match stored {
        Ok(row) => {
            let status = row.as_ref().map_or(JobStatus::Queued, |r| r.status);
            if status != JobStatus::Queued {
                s.metrics
                    .record_retarget(&job.method, status.as_str(), seconds);
            }
            tracing::info!(job = %id, status = status.as_str(), seconds, "job ended");
            if let Some(row) = row {
                let _ = s.events.send(JobEvent::Status {
                    job: id,
                    row: Box::new(row),
                });
            }
        }
        Err(e) => tracing::error!(job = %id, error = ?e, "cannot store the end of a job"),
    }
}

/// Loads the job's demonstration and options.
fn prepare(s: &Shared, job: &JobRow) -> Result<(Demonstration, Options), RetargetError> {
    let (_, body) = s
        .store
        .get_demonstration(&job.demonstration_id)
        .map_err(|e| RetargetError::Internal(format!("store: {e:#}")))?
        .ok_or_else(|| {
            RetargetError::Internal(format!("demonstration {} is missing", job.demonstration_id))
        })?;
    let demo: Demonstration = serde_json::from_str(&body)
        .map_err(|e| RetargetError::Internal(format!("stored demonstration: {e}")))?;
    let options: Options =
        serde_json::from_str(&job.options).map_err(|e| RetargetError::InvalidOptions {
            field: "options".into(),
            message: e.to_string(),
        })?;
    Ok((demo, options))
}

fn store_outcome(
    s: &Shared,
    id: &str,
    outcome: &Outcome,
    progress_json: Option<&str>,
) -> anyhow::Result<JobRow> {
    let body = serde_json::to_string(outcome)?;
    let verdict = match outcome.status {
        Status::Feasible => "feasible",
        _ => "infeasible",
    };
    s.store.finish_job(
        id,
        &JobEnd {
            outcome: Some(verdict),
            result: Some(&body),
            progress_json,
            ..JobEnd::new(JobStatus::Succeeded)
        },
    )
}
