//! The server: [`app`] builds the router with its layers (what tests serve on port 0); [`Server`]
//! opens the store, starts the workers and serves; [`serve`] runs it until SIGTERM or Ctrl-C.
//!
//! Layers, outermost first: request tracing, CORS, compression, the body limit, metrics; then, on every
//! route but the health ones (which answer even when the pool is full), load shedding over a global
//! concurrency limit (overload answers 503 at once instead of queueing); on the plain routes the body
//! is read whole within the request timeout (408 when it does not arrive), then the handler has a
//! request timeout of its own (503); the event streams have neither. Before all of it, a request's
//! line and headers must arrive within `--header-timeout`, or its connection is closed
//! (`serve_http`).

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::body::Body;
use axum::error_handling::HandleErrorLayer;
use axum::extract::{DefaultBodyLimit, FromRequest, MatchedPath, Request, State};
use axum::handler::HandlerWithoutStateExt;
use axum::http::{HeaderValue, Method};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::Router;
use tokio::sync::watch;
use tower::limit::GlobalConcurrencyLimitLayer;
use tower::BoxError;
use tower::ServiceBuilder;
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, Any, CorsLayer};
use tower_http::services::ServeDir;
use tower_http::trace::TraceLayer;

use crate::api::{self, hash_key, AppState, RawBody};
use crate::config::Config;
use crate::engine::Engine;
use crate::error::ApiError;
use crate::jobs::Jobs;
use crate::metrics::Metrics;
use crate::store::Store;

/// How long a shutdown waits for in-flight requests and running jobs: SIGTERM ends the process
/// within about this (a container runtime kills it 10 s after SIGTERM; the service promises 5 s).
pub const SHUTDOWN_GRACE: Duration = Duration::from_secs(3);

/// The application: every route with its layers.
pub fn app(state: AppState) -> Router {
    let config = state.config.clone();
    let (plain, streams, health) = api::routes();
    let timeout = || {
        ServiceBuilder::new()
            .layer(HandleErrorLayer::new(layer_error))
            .timeout(Duration::from_secs(config.request_timeout.max(1)))
    };
    let routed = Router::new()
        .merge(
            plain
                .layer(timeout())
                .layer(middleware::from_fn_with_state(state.clone(), read_body)),
        )
        .merge(streams)
        // A known path with an unknown method: a problem document too (axum adds the Allow header).
        .method_not_allowed_fallback(method_not_allowed);
    // The web page at `/`: the files built into the binary (`web`), or those of the `--static`
    // folder; any other path is a problem document 404.
    let routed = match &config.static_dir {
        Some(dir) => {
            routed.fallback_service(ServeDir::new(dir).not_found_service(fallback.into_service()))
        }
        None => routed.fallback(crate::web::embedded),
    };
    let limited = routed.layer(
        ServiceBuilder::new()
            .layer(HandleErrorLayer::new(layer_error))
            .load_shed()
            .layer(GlobalConcurrencyLimitLayer::new(
                config.max_concurrency.max(1),
            )),
    );
    Router::new()
        // Outside the concurrency limit: health and readiness answer while the pool is full.
        .merge(
            health
                .method_not_allowed_fallback(method_not_allowed)
                .layer(timeout()),
        )
        .merge(limited)
        .layer(middleware::from_fn_with_state(state.clone(), track))
        .layer(DefaultBodyLimit::max(config.body_limit))
        .layer(CompressionLayer::new())
        .layer(cors(&config.cors_origins))
        .layer(TraceLayer::new_for_http())
        .with_state(state)
}

/// Reads the whole request body before the handler runs (and before its timeout starts): a body
/// still not received after `--request-timeout` is a 408, so a stalled upload is answered as one
/// and gives its place in the request pool back.
async fn read_body(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let (parts, body) = req.into_parts();
    let secs = state.config.request_timeout.max(1);
    let read = RawBody::from_request(Request::from_parts(parts.clone(), body), &state);
    match tokio::time::timeout(Duration::from_secs(secs), read).await {
        Ok(Ok(RawBody(bytes))) => {
            next.run(Request::from_parts(parts, Body::from(bytes)))
                .await
        }
        Ok(Err(e)) => e.into_response(),
        Err(_) => ApiError::RequestTimeout(secs).into_response(),
    }
}

fn cors(origins: &[String]) -> CorsLayer {
    let layer = CorsLayer::new()
        .allow_methods([Method::GET, Method::POST, Method::PUT, Method::DELETE])
        .allow_headers(Any)
        .expose_headers([
            axum::http::header::LOCATION,
            axum::http::header::RETRY_AFTER,
        ]);
    if origins.iter().any(|o| o == "*") {
        layer.allow_origin(Any)
    } else {
        let list: Vec<HeaderValue> = origins
            .iter()
            .filter_map(|o| HeaderValue::from_str(o).ok())
            .collect();
        layer.allow_origin(AllowOrigin::list(list))
    }
}

async fn fallback() -> ApiError {
    ApiError::NotFound("route".into())
}

async fn method_not_allowed(method: Method) -> ApiError {
    ApiError::MethodNotAllowed(method.to_string())
}

/// Errors of the tower layers (timeout, load shedding) as problem documents.
async fn layer_error(err: BoxError) -> ApiError {
    if err.is::<tower::timeout::error::Elapsed>() {
        ApiError::Timeout
    } else if err.is::<tower::load_shed::error::Overloaded>() {
        ApiError::Overloaded
    } else {
        ApiError::Internal(anyhow::anyhow!("layer error: {err}"))
    }
}

/// Counts requests and their latency by route template.
async fn track(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let started = Instant::now();
    let method = req.method().as_str().to_string();
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map_or("unmatched", |p| p.as_str())
        .to_string();
    let res = next.run(req).await;
    state.metrics.record_request(
        &method,
        &route,
        res.status().as_u16(),
        started.elapsed().as_secs_f64(),
    );
    res
}

/// Opens the store (re-queueing jobs a crash left running), loads new built-in signs and the API keys,
/// and starts the workers.
pub fn open_state(config: Config, shutdown: watch::Receiver<bool>) -> anyhow::Result<AppState> {
    let store = Arc::new(Store::open(&config.data)?);
    let recovered = store.recover(config.max_attempts)?;
    if recovered.requeued > 0 {
        tracing::info!(
            requeued = recovered.requeued,
            "jobs left running by the last process run again"
        );
    }
    if recovered.failed > 0 {
        tracing::warn!(
            failed = recovered.failed,
            max_attempts = config.max_attempts,
            "jobs left running by the last process used up their attempts and end failed"
        );
    }
    let engine = Arc::new(Engine::new());
    let seeded = crate::signs::seed(&store, &engine)?;
    if seeded > 0 {
        tracing::info!(seeded, "built-in signs loaded");
    }
    let hashes: Vec<[u8; 32]> = config.all_api_keys()?.iter().map(|k| hash_key(k)).collect();
    store.replace_api_keys(&hashes)?;
    let api_key_hashes = Arc::new(store.api_key_hashes()?);
    let metrics = Arc::new(Metrics::default());
    let jobs = Jobs::start(
        store.clone(),
        engine.clone(),
        metrics.clone(),
        config.worker_count(),
        Duration::from_secs(config.job_timeout),
    );
    Ok(AppState {
        store,
        jobs,
        engine,
        metrics,
        config: Arc::new(config),
        api_key_hashes,
        shutdown,
    })
}

/// A running server.
pub struct Server {
    /// The bound address (the real port when the configuration asked for port 0).
    pub addr: SocketAddr,
    pub state: AppState,
    shutdown: watch::Sender<bool>,
    http: tokio::task::JoinHandle<std::io::Result<()>>,
}

impl Server {
    /// Binds, opens the state and starts serving in the background. Serving without API keys beyond
    /// loopback is refused before anything else unless asked for ([`Config::check_exposure`]).
    pub async fn start(config: Config) -> anyhow::Result<Server> {
        let keys = config.all_api_keys()?;
        config.check_exposure(&keys)?;
        if let Some(dir) = &config.static_dir {
            crate::web::check_static_dir(dir)?;
        }
        if keys.is_empty() && !config.addr.ip().is_loopback() {
            tracing::warn!(addr = %config.addr, "serving without API keys beyond loopback (--allow-anonymous)");
        }
        let (tx, rx) = watch::channel(false);
        let listener = tokio::net::TcpListener::bind(config.addr).await?;
        let addr = listener.local_addr()?;
        let state = tokio::task::spawn_blocking({
            let rx = rx.clone();
            move || open_state(config, rx)
        })
        .await??;
        let router = app(state.clone());
        let header_timeout = Duration::from_secs(state.config.header_timeout.max(1));
        let http = tokio::spawn(serve_http(listener, router, header_timeout, rx.clone()));
        Ok(Server {
            addr,
            state,
            shutdown: tx,
            http,
        })
    }

    /// Tells every task to stop: the HTTP server stops accepting, event streams end, running jobs are
    /// asked to stop (and are re-queued).
    pub fn trigger_shutdown(&self) {
        let _ = self.shutdown.send(true);
    }

    /// Stops (see [`Server::trigger_shutdown`]) and waits for the HTTP server and every worker, for
    /// [`SHUTDOWN_GRACE`] at most: in-flight requests still going then are dropped, and jobs still
    /// running are re-queued without waiting for their method to stop.
    pub async fn stop(self) -> anyhow::Result<()> {
        self.trigger_shutdown();
        let jobs = self.state.jobs.clone();
        let workers = tokio::task::spawn_blocking(move || jobs.shutdown(SHUTDOWN_GRACE));
        let mut http = self.http;
        let served = match tokio::time::timeout(SHUTDOWN_GRACE, &mut http).await {
            Ok(served) => Some(served),
            Err(_) => {
                tracing::warn!(
                    grace_ms = SHUTDOWN_GRACE.as_millis() as u64,
                    "requests still in flight at the end of the shutdown grace period; dropped"
                );
                http.abort();
                None
            }
        };
        workers.await?;
        if let Some(served) = served {
            served??;
        }
        Ok(())
    }
}

/// Serves HTTP/1.1 on `listener` until `stop` turns true, then waits for the open connections to
/// end (each is told to close after its current request; event streams end on the same signal).
///
/// `axum::serve` sets no timer on hyper's connections, so a client could hold one forever by
/// dribbling a request's head. Here every connection gets `header_timeout`: a request line and
/// headers not received whole within it (counted from the first read of a request, so it also bounds
/// an idle keep-alive connection) close the connection. The body's own timeout is `read_body`'s.
async fn serve_http(
    listener: tokio::net::TcpListener,
    router: Router,
    header_timeout: Duration,
    mut stop: watch::Receiver<bool>,
) -> std::io::Result<()> {
    use hyper_util::rt::{TokioIo, TokioTimer};
    use hyper_util::service::TowerToHyperService;

    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(header_timeout);
    // Every connection task holds a receiver; `closed()` resolves when the last one has ended.
    let (close_tx, close_rx) = watch::channel(());
    loop {
        let accepted = tokio::select! {
            accepted = listener.accept() => accepted,
            _ = stopped(&mut stop) => break,
        };
        let (stream, peer) = match accepted {
            Ok(c) => c,
            Err(e) => {
                // Per-connection errors (reset before accept) are skipped; others (out of file
                // descriptors) are waited out, as `axum::serve` does, instead of spinning.
                if !is_connection_error(&e) {
                    tracing::error!(error = %e, "accept failed; retrying in 1 s");
                    tokio::time::sleep(Duration::from_secs(1)).await;
                }
                continue;
            }
        };
        let _ = stream.set_nodelay(true);
        let conn = builder.serve_connection(
            TokioIo::new(stream),
            TowerToHyperService::new(router.clone()),
        );
        let mut stop = stop.clone();
        let close_rx = close_rx.clone();
        tokio::spawn(async move {
            let mut conn = std::pin::pin!(conn);
            let mut stopping = false;
            loop {
                tokio::select! {
                    served = conn.as_mut() => {
                        if let Err(e) = served {
                            if e.is_timeout() {
                                tracing::debug!(%peer, "request head not received within the header timeout; connection closed");
                            } else {
                                tracing::trace!(%peer, error = %e, "connection ended with an error");
                            }
                        }
                        break;
                    }
                    _ = stopped(&mut stop), if !stopping => {
                        stopping = true;
                        conn.as_mut().graceful_shutdown();
                    }
                }
            }
            drop(close_rx);
        });
    }
    drop(close_rx);
    drop(listener);
    close_tx.closed().await;
    Ok(())
}

/// Resolves once the shutdown signal is on (or its sender is gone).
async fn stopped(stop: &mut watch::Receiver<bool>) {
    let _ = stop.wait_for(|v| *v).await;
}

fn is_connection_error(e: &std::io::Error) -> bool {
    use std::io::ErrorKind;
    matches!(
        e.kind(),
        ErrorKind::ConnectionRefused | ErrorKind::ConnectionAborted | ErrorKind::ConnectionReset
    )
}

/// Resolves on SIGTERM (what a container runtime sends) or Ctrl-C.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = term => {},
    }
}

/// Runs the service until SIGTERM or Ctrl-C. The bound address is printed on stdout
/// (`listening on http://ADDR`) for scripts and tests that asked for port 0.
pub async fn serve(config: Config) -> anyhow::Result<()> {
    let server = Server::start(config).await?;
    {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        writeln!(out, "listening on http://{}", server.addr)?;
        out.flush()?;
    }
    tracing::info!(addr = %server.addr, workers = server.state.jobs.workers(), "serving");
    shutdown_signal().await;
    tracing::info!("shutting down");
    server.stop().await?;
    tracing::info!("stopped");
    Ok(())
}
