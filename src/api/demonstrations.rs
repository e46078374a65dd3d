//! `/v1/demonstrations`: store a demonstration, get one, list them, delete one.

use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use serde_json::{json, Value};
use signmotion_core::demo::validate::ValidationLimits;
use signmotion_core::demo::Demonstration;
use signmotion_core::pose::{PoseError, PoseImportOptions};

use super::{content_type, is_json, AppQuery, AppState, Caller, Paging, RawBody};
use crate::error::{parse_json, ApiError};
use crate::input::{Files, InputOptions};
use crate::signs::demo_row;
use crate::store::{DemoDeletion, DemoRow};

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/v1/demonstrations", get(list).post(create))
        .route("/v1/demonstrations/{id}", get(show).delete(remove))
}

/// A stored list of warnings as JSON (an empty list when there are none).
pub fn warnings(stored: &Option<String>) -> Value {
    stored
        .as_deref()
        .and_then(|t| serde_json::from_str(t).ok())
        .unwrap_or_else(|| json!([]))
}

/// The summary of a stored demonstration.
pub fn summary(row: &DemoRow) -> Value {
    json!({
        "id": row.id,
        "name": row.name,
        "source": row.source,
        "frames": row.frames,
        "duration": row.duration,
        "created_at": row.created_at,
        "warnings": warnings(&row.warnings),
        "links": { "self": format!("/v1/demonstrations/{}", row.id) },
    })
}

/// Parses a body by its content type (the native JSON, a mocap CSV, or a `.pose` file) and
/// validates it with the query's limits (a CSV's errors then name its lines).
fn decode(
    state: &AppState,
    media: Option<&str>,
    query: &InputOptions,
    bytes: &[u8],
) -> Result<Demonstration, ApiError> {
    let limits = query.validation_limits();
    match media {
        Some(m) if is_json(m) => Ok(state.engine.validate(&parse_json(bytes)?, &limits)?),
        Some("text/csv") => {
            let text = std::str::from_utf8(bytes).map_err(|e| ApiError::InvalidBody {
                path: "$".into(),
                message: format!("CSV is not UTF-8: {e}"),
                frame: None,
            })?;
            let opts = query
                .mocap_options(Files::Refused)
                .map_err(|e| ApiError::BadRequest(e.to_string()))?;
            Ok(state.engine.import_csv(text, &opts, &limits)?)
        }
        Some("application/octet-stream" | "application/x-pose") => {
            // A well-formed option that this body cannot take: 422, as a CSV's inapplicable
            // options are (and not a 400, which says the request itself is malformed).
            if query.mirror {
                return Err(ApiError::InvalidBody {
                    path: "mirror".into(),
                    message: "applies to one-armed mocap CSV files, not to .pose clips".into(),
                    frame: None,
                });
            }
            let opts = PoseImportOptions { name: query.name.clone(), ..PoseImportOptions::default() };
            let demo = state.engine.import_pose(bytes, &opts).map_err(|e| {
                let frame = match &e {
                    PoseError::GapTooLong { start, .. } => Some(*start),
                    PoseError::NonFinite { frame, .. } => Some(*frame),
                    _ => None,
                };
                ApiError::InvalidBody { path: "$".into(), message: e.to_string(), frame }
            })?;
            Ok(state.engine.validate(&demo, &limits)?)
        }
        Some(m) => Err(ApiError::UnsupportedMediaType(format!(
            "cannot import {m}; send application/json (signmotion.demonstration/v1), text/csv (mocap) or \
             application/x-pose (.pose)"
        ))),
        None => Err(ApiError::UnsupportedMediaType("missing Content-Type".into())),
    }
}

/// Validates and stores a parsed demonstration for the key with owner id `owner` (blocking: call
/// from the blocking pool).
pub fn store_demonstration(
    state: &AppState,
    demo: &Demonstration,
    limits: &ValidationLimits,
    owner: Option<&str>,
) -> Result<DemoRow, ApiError> {
    store_validated(state, &state.engine.validate(demo, limits)?, owner)
}

/// Stores a validated demonstration (blocking).
fn store_validated(
    state: &AppState,
    demo: &Demonstration,
    owner: Option<&str>,
) -> Result<DemoRow, ApiError> {
    let row = demo_row(demo);
    let body = serde_json::to_string(demo).map_err(anyhow::Error::from)?;
    state.store.insert_demonstration(&row, &body, owner)?;
    Ok(row)
}

async fn create(
    State(state): State<AppState>,
    Caller(owner): Caller,
    AppQuery(query): AppQuery<InputOptions>,
    headers: HeaderMap,
    RawBody(bytes): RawBody,
) -> Result<Response, ApiError> {
    // The query's options are checked whatever the body's format (a JSON body ignores most): a
    // malformed one is a 400; a rate out of its bounds or a quaternion of infinite numbers (`1e999`
    // fits the spec's pattern) is the 422 naming it that the CSV importer gives.
    query
        .mocap_options(Files::Refused)
        .map_err(|e| ApiError::BadRequest(format!("query parameter {e}")))?;
    query.check(Files::Refused).map_err(|e| match e.option {
        "rate_hz" | "hand_offset" => ApiError::InvalidBody {
            path: e.option.into(),
            message: e.message,
            frame: None,
        },
        _ => ApiError::BadRequest(format!("query parameter {e}")),
    })?;
    let media = content_type(&headers);
    let st = state.clone();
    let row = tokio::task::spawn_blocking(move || {
        let demo = decode(&st, media.as_deref(), &query, &bytes)?;
        store_validated(&st, &demo, owner.as_deref())
    })
    .await
    .map_err(|e| anyhow::anyhow!("task failed: {e}"))??;
    let location = format!("/v1/demonstrations/{}", row.id);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, location)],
        Json(summary(&row)),
    )
        .into_response())
}

async fn show(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    let found = state
        .store
        .call(move |s| Ok(s.get_demonstration(&id)?))
        .await?;
    let (row, body) = found.ok_or_else(|| ApiError::NotFound("demonstration".into()))?;
    let mut doc = summary(&row);
    doc["demonstration"] = serde_json::from_str(&body).map_err(anyhow::Error::from)?;
    Ok(Json(doc).into_response())
}

/// `DELETE /v1/demonstrations/{id}`: the demonstration and the finished jobs made from it go; refused
/// (409) while a job queued or running uses it, or a sign shows it.
async fn remove(
    State(state): State<AppState>,
    Path(id): Path<String>,
    Caller(caller): Caller,
) -> Result<StatusCode, ApiError> {
    let id2 = id.clone();
    let outcome = state
        .store
        .call(move |s| Ok(s.delete_demonstration(&id2, caller.as_deref())?))
        .await?;
    match outcome {
        DemoDeletion::Deleted => Ok(StatusCode::NO_CONTENT),
        DemoDeletion::NotOwner => Err(ApiError::Forbidden(format!(
            "demonstration {id} was stored with another API key; only that key may delete it"
        ))),
        DemoDeletion::Sign(slug) => Err(ApiError::Conflict(format!(
            "demonstration {id} is the motion of sign {slug}; DELETE /v1/signs/{slug} removes the sign"
        ))),
        DemoDeletion::InUse(jobs) => {
            let shown: Vec<&str> = jobs.iter().take(5).map(String::as_str).collect();
            Err(ApiError::Conflict(format!(
                "demonstration {id} is used by {} job(s) queued or running ({}{}); cancel them \
                 first (DELETE /v1/jobs/{{id}})",
                jobs.len(),
                shown.join(", "),
                if jobs.len() > shown.len() { ", ..." } else { "" }
            )))
        }
        DemoDeletion::NotFound => Err(ApiError::NotFound("demonstration".into())),
    }
}

async fn list(
    State(state): State<AppState>,
    AppQuery(paging): AppQuery<Paging>,
) -> Result<Json<Value>, ApiError> {
    paging.check()?;
    let p = paging.clone();
    let (rows, total) = state
        .store
        .call(move |s| Ok(s.list_demonstrations(p.limit, p.offset)?))
        .await?;
    let items: Vec<Value> = rows.iter().map(summary).collect();
    Ok(Json(super::page(items, total, &paging)))
}
