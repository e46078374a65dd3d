//! `/v1/jobs`: queue a retargeting job, follow it (status, Server-Sent Events), cancel it, and get its
//! trajectory (the result document, CSV, or an output a robot can run: ROS 2 JointTrajectory, ABB RAPID,
//! Inspire hand targets, samples at a controller's rate).

use std::convert::Infallible;
use std::sync::Arc;

use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use futures_util::{stream, Stream, StreamExt};
use serde::Deserialize;
use serde_json::{json, Value};
use sha2::{Digest, Sha256};
use signmotion_core::demo::Demonstration;
use signmotion_core::export::ros::Selection;
use signmotion_core::export::{self, sample, ExportError, Trajectory};
use signmotion_core::retarget::{Method, Options, RetargetError};
use tokio::sync::broadcast::error::RecvError;

use super::{require_json, AppQuery, AppState, Caller, Format, Paging, RawBody};
use crate::engine::DEFAULT_ROBOT;
use crate::error::{parse_json, ApiError};
use crate::export::ExportFormat;
use crate::jobs::JobEvent;
use crate::store::{Created, JobDeletion, JobRow, JobStatus, NewJob};

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/v1/jobs", get(list).post(create))
        .route("/v1/jobs/{id}", get(show).delete(delete))
        .route("/v1/jobs/{id}/trajectory", get(trajectory))
}

/// Routes without a request timeout (long-lived streams).
pub fn streams() -> Router<AppState> {
    Router::new().route("/v1/jobs/{id}/events", get(events))
}

/// The body of `POST /v1/jobs`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JobRequest {
    /// A stored demonstration ...
    demonstration_id: Option<String>,
    /// ... or one given inline (stored too).
    demonstration: Option<Demonstration>,
    /// Robot id; default `yumi-inspire`.
    robot: Option<String>,
    /// Method; overrides `options.method`.
    method: Option<Method>,
    options: Option<Options>,
}

/// The job document.
pub fn view(row: &JobRow) -> Value {
    let parse = |s: &Option<String>| {
        s.as_deref()
            .and_then(|t| serde_json::from_str::<Value>(t).ok())
    };
    let mut links = json!({
        "self": format!("/v1/jobs/{}", row.id),
        "events": format!("/v1/jobs/{}/events", row.id),
        "demonstration": format!("/v1/demonstrations/{}", row.demonstration_id),
    });
    if row.status == JobStatus::Succeeded {
        links["trajectory"] = json!(format!("/v1/jobs/{}/trajectory", row.id));
    }
    json!({
        "id": row.id,
        "status": row.status,
        "demonstration_id": row.demonstration_id,
        "robot": row.robot,
        "method": row.method,
        "options": parse(&Some(row.options.clone())),
        "progress": parse(&row.progress),
        "error": parse(&row.error),
        "outcome": row.outcome,
        "cancel_requested": row.cancel_requested,
        "attempts": row.attempts,
        "sign": row.sign_slug,
        "created_at": row.created_at,
        "started_at": row.started_at,
        "finished_at": row.finished_at,
        "warnings": super::demonstrations::warnings(&row.warnings),
        "links": links,
    })
}

/// `202 Accepted` with the job and its `Location`.
pub fn accepted(row: &JobRow) -> Response {
    let location = format!("/v1/jobs/{}", row.id);
    (
        StatusCode::ACCEPTED,
        [(header::LOCATION, location)],
        Json(view(row)),
    )
        .into_response()
}

async fn create(
    State(state): State<AppState>,
    Caller(owner): Caller,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    require_json(&headers)?;
    let key = match headers.get("idempotency-key") {
        Some(v) => {
            let k = v.to_str().map_err(|_| {
                ApiError::BadRequest("Idempotency-Key must be visible ASCII".into())
            })?;
            let k = k.trim().trim_matches('"');
            if k.is_empty() || k.len() > 255 {
                return Err(ApiError::BadRequest(
                    "Idempotency-Key must be 1-255 characters".into(),
                ));
            }
            // Each API key has its own Idempotency-Keys: another key's same key is another request.
            Some(match &owner {
                Some(o) => format!("{o}:{k}"),
                None => k.to_string(),
            })
        }
        None => None,
    };
    let st = state.clone();
    let created = tokio::task::spawn_blocking(move || -> Result<Created, ApiError> {
        let req: JobRequest = parse_json(&bytes)?;
        let hash = format!("{:x}", Sha256::digest(&bytes));
        let robot = req
            .robot
            .clone()
            .unwrap_or_else(|| DEFAULT_ROBOT.to_string());
        if !st.engine.has_robot(&robot) {
            return Err(ApiError::InvalidBody {
                path: "robot".into(),
                message: format!(
                    "unknown robot {robot:?}; known: {}",
                    st.engine.robot_ids().join(", ")
                ),
                frame: None,
            });
        }
        let mut options = req.options.clone().unwrap_or_default();
        if let Some(m) = req.method {
            options.method = m;
        }
        // Options out of their bounds are refused here, not by a job failing later.
        options.validate().map_err(|e| match e {
            RetargetError::InvalidOptions { field, message } => ApiError::InvalidBody {
                path: format!("options.{field}"),
                message,
                frame: None,
            },
            other => ApiError::from(anyhow::anyhow!("{other}")),
        })?;
        // The work a job may ask for is bounded too: each field within its bounds may still
        // multiply to hours.
        let work = options.work();
        if work > st.config.max_work {
            return Err(ApiError::InvalidBody {
                path: "options".into(),
                message: format!(
                    "asks for {work} path-point iterations (points × max_rounds × \
                     joint.dense_passes × joint.max_iterations), above this service's ceiling of \
                     {} (--max-work); lower one of them",
                    st.config.max_work
                ),
                frame: None,
            });
        }
        let demonstration_id = match (&req.demonstration_id, &req.demonstration) {
            (Some(id), None) => id.clone(),
            (None, Some(demo)) => {
                // A retry of a request already accepted must not store its demonstration again.
                if let Some(k) = &key {
                    if let Some(row) = st.store.find_idempotent(k, &hash)? {
                        return Ok(row);
                    }
                }
                // A job over its key's quota must not leave its demonstration behind (the
                // transaction that creates the job checks the quota again).
                if let Some(o) = &owner {
                    let active = st.store.active_jobs(o)?;
                    if active >= st.config.max_jobs_per_key {
                        return Err(ApiError::QuotaExceeded(active));
                    }
                }
                super::demonstrations::store_demonstration(
                    &st,
                    demo,
                    &options.validation_limits(),
                    owner.as_deref(),
                )
                .map_err(|e| match e {
                    ApiError::InvalidDemonstration(mut d) => {
                        d.path = format!("demonstration.{}", d.path);
                        ApiError::InvalidDemonstration(d)
                    }
                    other => other,
                })?
                .id
            }
            _ => {
                return Err(ApiError::InvalidBody {
                    path: "$".into(),
                    message: "give exactly one of demonstration_id and demonstration".into(),
                    frame: None,
                })
            }
        };
        let job = NewJob {
            demonstration_id,
            robot,
            method: options.method.as_str().to_string(),
            options: serde_json::to_string(&options).map_err(anyhow::Error::from)?,
            sign_slug: None,
            owner,
        };
        Ok(st.store.create_job(
            &job,
            key.as_deref().map(|k| (k, hash.as_str())),
            st.config.queue_size,
            st.config.max_jobs_per_key,
        )?)
    })
    .await
    .map_err(|e| anyhow::anyhow!("task failed: {e}"))??;
    match created {
        Created::New(row) => {
            state.jobs.notify();
            Ok(accepted(&row))
        }
        Created::Existing(row) => {
            let mut res = accepted(&row);
            res.headers_mut()
                .insert("idempotent-replayed", HeaderValue::from_static("true"));
            Ok(res)
        }
        Created::KeyReused => Err(ApiError::InvalidBody {
            path: "Idempotency-Key".into(),
            message: "this key was used with a different request".into(),
            frame: None,
        }),
        Created::QueueFull(n) => Err(ApiError::QueueFull(n)),
        Created::QuotaExceeded(n) => Err(ApiError::QuotaExceeded(n)),
        Created::NoDemonstration(id) => Err(ApiError::InvalidBody {
            path: "demonstration_id".into(),
            message: format!("no demonstration {id}"),
            frame: None,
        }),
    }
}

/// `GET /v1/jobs`: paging plus an optional status filter.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ListQuery {
    status: Option<String>,
    #[serde(default = "super::default_limit")]
    limit: i64,
    #[serde(default)]
    offset: i64,
}

async fn list(
    State(state): State<AppState>,
    AppQuery(q): AppQuery<ListQuery>,
) -> Result<Json<Value>, ApiError> {
    let paging = Paging::checked(q.limit, q.offset)?;
    // An empty `status=` is not one of the spec's statuses: a 400 like any other (it was taken
    // for no filter).
    let status = match q.status.as_deref() {
        None => None,
        Some(s) => Some(JobStatus::from_name(s).ok_or_else(|| {
            let names: Vec<&str> = JobStatus::ALL.iter().map(|j| j.as_str()).collect();
            ApiError::BadRequest(format!(
                "query parameter status: {s:?} is not one of {}",
                names.join(", ")
            ))
        })?),
    };
    let p = paging.clone();
    let (rows, total) = state
        .store
        .call(move |s| Ok(s.list_jobs(status, p.limit, p.offset)?))
        .await?;
    Ok(Json(super::page(
        rows.iter().map(view).collect(),
        total,
        &paging,
    )))
}

async fn get_job(state: &AppState, id: String) -> Result<JobRow, ApiError> {
    state
        .store
        .call(move |s| Ok(s.get_job(&id)?))
        .await?
        .ok_or_else(|| ApiError::NotFound("job".into()))
}

async fn show(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    Ok(Json(view(&get_job(&state, id).await?)))
}

/// `DELETE /v1/jobs/{id}`: cancels a queued or running job (as it always did: the job stays,
/// `cancelled`, so its followers see how it ended), removes a finished one with its result.
async fn delete(
    State(state): State<AppState>,
    Path(id): Path<String>,
    Caller(caller): Caller,
) -> Result<Response, ApiError> {
    let id2 = id.clone();
    let outcome = state
        .store
        .call(move |s| Ok(s.delete_job(&id2, caller.as_deref())?))
        .await?;
    match outcome {
        JobDeletion::Cancelled(row) => {
            state.jobs.announce(&row);
            Ok(Json(view(&row)).into_response())
        }
        JobDeletion::Requested(row) => {
            state.jobs.cancel(&id);
            Ok((StatusCode::ACCEPTED, Json(view(&row))).into_response())
        }
        JobDeletion::Removed => Ok(StatusCode::NO_CONTENT.into_response()),
        JobDeletion::SignTrajectory(slug) => Err(ApiError::Conflict(format!(
            "job {id} holds the cached trajectory of sign {slug}; it is dropped when the sign is \
             replaced or removed"
        ))),
        JobDeletion::NotOwner(row) => Err(ApiError::Forbidden(format!(
            "job {} was created with another API key; only that key may cancel or delete it",
            row.id
        ))),
        JobDeletion::NotFound => Err(ApiError::NotFound("job".into())),
    }
}

/// The stored result document of a succeeded job.
async fn stored_result(state: &AppState, row: &JobRow) -> Result<String, ApiError> {
    let id = row.id.clone();
    state
        .store
        .call(move |s| Ok(s.get_result(&id)?))
        .await?
        .ok_or_else(|| {
            ApiError::Internal(anyhow::anyhow!(
                "job {} succeeded but has no result",
                row.id
            ))
        })
}

/// The stored result document of a succeeded job, as JSON or CSV.
pub async fn result_response(
    state: &AppState,
    row: &JobRow,
    format: Format,
) -> Result<Response, ApiError> {
    let body = stored_result(state, row).await?;
    match format {
        Format::Json => Ok(([(header::CONTENT_TYPE, "application/json")], body).into_response()),
        Format::Csv => {
            let csv = tokio::task::spawn_blocking(move || to_csv(&body))
                .await
                .map_err(|e| anyhow::anyhow!("task failed: {e}"))??;
            Ok(([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], csv).into_response())
        }
    }
}

/// The joint trajectory as CSV: `time`, then one column per joint (radians).
fn to_csv(result: &str) -> Result<String, ApiError> {
    let t: Trajectory = serde_json::from_str(result).map_err(anyhow::Error::from)?;
    Ok(export::csv::path_points(&t))
}

/// A job that has no trajectory (yet): why, as a problem.
pub fn not_ready(row: &JobRow) -> ApiError {
    match row.status {
        JobStatus::Failed => {
            let detail = row
                .error
                .as_deref()
                .and_then(|e| serde_json::from_str::<Value>(e).ok())
                .and_then(|e| e["detail"].as_str().map(String::from))
                .unwrap_or_default();
            ApiError::Conflict(format!("job {} failed: {detail}", row.id))
        }
        s => ApiError::Conflict(format!(
            "job {} is {}; it has no trajectory",
            row.id,
            s.as_str()
        )),
    }
}

/// `GET /v1/jobs/{id}/trajectory`: `format`, `rate` (Hz) and `group` (joint-trajectory only).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExportQuery {
    format: Option<String>,
    rate: Option<String>,
    group: Option<String>,
}

async fn trajectory(
    State(state): State<AppState>,
    Path(id): Path<String>,
    AppQuery(q): AppQuery<ExportQuery>,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    let format = match q.format.as_deref() {
        Some(name) => ExportFormat::from_name(name).ok_or_else(|| {
            ApiError::BadRequest(format!(
                "query parameter format: {name:?} is not one of {}",
                ExportFormat::NAMES.join(", ")
            ))
        })?,
        None => negotiate_export(&headers)?,
    };
    let rate = match q.rate.as_deref() {
        None => None,
        Some(r) => {
            let v: f64 = r.trim().parse().map_err(|_| {
                ApiError::BadRequest(format!(
                    "query parameter rate: {r:?} is not a number (samples per second, {} to {})",
                    sample::MIN_RATE,
                    sample::MAX_RATE
                ))
            })?;
            sample::check_rate(v).map_err(export_error)?;
            Some(v)
        }
    };
    let selection = match q.group.as_deref() {
        None => Selection::All,
        Some(g) => Selection::from_name(g).map_err(export_error)?,
    };
    let row = get_job(&state, id).await?;
    if row.status != JobStatus::Succeeded {
        return Err(not_ready(&row));
    }
    let plain = match (format, rate) {
        (ExportFormat::Json, None) => Some(Format::Json),
        (ExportFormat::Csv, None) => Some(Format::Csv),
        _ => None,
    };
    if let Some(f) = plain {
        return result_response(&state, &row, f).await;
    }
    let body = stored_result(&state, &row).await?;
    let robot = state.engine.clone();
    tokio::task::spawn_blocking(move || {
        export_response(&robot, &row, &body, format, rate, selection)
    })
    .await
    .map_err(|e| anyhow::anyhow!("task failed: {e}"))?
}

/// From `Accept` when no `format` is given: a specific type the client names (CSV, YAML, zip,
/// the ROS or Inspire JSON types) before JSON; JSON for `application/json`, wildcards or no
/// `Accept`; `406` when it allows none of them.
pub fn negotiate_export(headers: &HeaderMap) -> Result<ExportFormat, ApiError> {
    let Some((types, accept)) = super::accepted_types(headers) else {
        return Ok(ExportFormat::Json);
    };
    let has = |m: &str| types.iter().any(|t| t == m);
    Ok(if has("text/csv") {
        ExportFormat::Csv
    } else if has("application/yaml") {
        ExportFormat::JointTrajectoryYaml
    } else if has("application/zip") {
        ExportFormat::Rapid
    } else if has(crate::export::JOINT_TRAJECTORY_JSON) {
        ExportFormat::JointTrajectory
    } else if has(crate::export::INSPIRE_JSON) {
        ExportFormat::Inspire
    } else if super::accepts_json(&types) {
        ExportFormat::Json
    } else {
        return Err(ApiError::NotAcceptable(format!(
            "can produce application/json, text/csv, application/yaml, application/zip, \
             {} or {}, not {accept}",
            crate::export::JOINT_TRAJECTORY_JSON,
            crate::export::INSPIRE_JSON
        )));
    })
}

fn export_error(e: ExportError) -> ApiError {
    match e {
        ExportError::Parameter { parameter, message } => {
            ApiError::BadRequest(format!("query parameter {parameter}: {message}"))
        }
        other => ApiError::Conflict(format!("this trajectory cannot be exported: {other}")),
    }
}

/// Samples the job's trajectory and writes it in `format` (CPU-bound: a worker thread).
fn export_response(
    engine: &crate::engine::Engine,
    row: &JobRow,
    result: &str,
    format: ExportFormat,
    rate: Option<f64>,
    selection: Selection,
) -> Result<Response, ApiError> {
    let traj: Trajectory = serde_json::from_str(result).map_err(anyhow::Error::from)?;
    let robot = engine
        .robot(&row.robot)
        .map_err(|e| ApiError::Internal(anyhow::anyhow!("{e}")))?;
    let label = match &row.sign_slug {
        Some(slug) => format!("sign {slug}, job {}", row.id),
        None => format!("job {}", row.id),
    };
    let stem = match &row.sign_slug {
        Some(slug) => format!("{slug}-{}", row.method),
        None => format!("job-{}", row.id),
    };
    let out = crate::export::render(&robot, &traj, format, rate, selection, &label)
        .map_err(export_error)?;
    let mut res = ([(header::CONTENT_TYPE, out.media)], out.body).into_response();
    let h = res.headers_mut();
    let value = |s: String| HeaderValue::from_str(&s).map_err(anyhow::Error::from);
    h.insert("x-signmotion-rate", value(out.rate.to_string())?);
    h.insert(
        "x-signmotion-time-scale",
        value(out.time_scale.to_string())?,
    );
    h.insert(
        header::CONTENT_DISPOSITION,
        value(format!(
            "attachment; filename=\"{}\"",
            crate::export::file_name(&stem, format, out.rate)
        ))?,
    );
    Ok(res)
}

fn status_event(row: &JobRow) -> Event {
    Event::default().event("status").data(view(row).to_string())
}

async fn events(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    // Subscribe before reading the job, so no change between the two is missed.
    let rx = state.jobs.subscribe();
    let row = get_job(&state, id.clone()).await?;
    let first = status_event(&row);
    let done = row.status.is_terminal();
    let id: Arc<str> = id.into();
    let st = state.clone();
    let updates = stream::unfold((rx, done), move |(mut rx, done)| {
        let id = id.clone();
        let st = st.clone();
        async move {
            if done {
                return None;
            }
            loop {
                match rx.recv().await {
                    Ok(ev) if ev.job_id() == &*id => {
                        return Some(match ev {
                            JobEvent::Progress { progress, .. } => {
                                let data = serde_json::to_string(&progress).unwrap_or_default();
                                (Event::default().event("progress").data(data), (rx, false))
                            }
                            JobEvent::Status { row, .. } => {
                                (status_event(&row), (rx, row.status.is_terminal()))
                            }
                        });
                    }
                    Ok(_) => continue,
                    // Missed events: the store has the current state.
                    Err(RecvError::Lagged(_)) => {
                        let id = id.to_string();
                        if let Ok(Some(row)) = st.store.call(move |s| Ok(s.get_job(&id)?)).await {
                            let end = row.status.is_terminal();
                            return Some((status_event(&row), (rx, end)));
                        }
                    }
                    Err(RecvError::Closed) => return None,
                }
            }
        }
    });
    let mut shutdown = state.shutdown.clone();
    let stop = async move {
        let _ = shutdown.wait_for(|v| *v).await;
    };
    let stream = stream::once(async move { first })
        .chain(updates)
        .take_until(stop)
        .map(Ok);
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}
