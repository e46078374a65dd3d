//! `/v1/signs`: the sign dictionary. Reading is open; adding, replacing and removing need an API key.
//! A sign's trajectory for a robot and method is computed once (a job) and then served from the store.

use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use serde::Deserialize;
use serde_json::{json, Value};
use signmotion_core::retarget::{Method, Options};

use super::jobs::{accepted, not_ready, result_response};
use super::{negotiate, ApiKey, AppJson, AppQuery, AppState, Paging};
use crate::engine::DEFAULT_ROBOT;
use crate::error::ApiError;
use crate::signs::{check, rows, SignDoc};
use crate::store::{Created, JobStatus, NewJob, SignQuery, SignRow};

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/v1/signs", get(list).post(create))
        .route("/v1/signs/{slug}", get(show).put(replace).delete(remove))
        .route("/v1/signs/{slug}/trajectory", get(trajectory))
}

/// A sign's summary (the list's items).
fn summary(row: &SignRow) -> Value {
    json!({
        "slug": row.slug,
        "gloss": row.gloss,
        "language": row.language,
        "meaning": row.meaning,
        "tags": row.tags,
        "provenance": row.provenance["kind"],
        "description": row.provenance["description"],
        "builtin": row.builtin,
        "demonstration_id": row.demonstration_id,
        "created_at": row.created_at,
        "updated_at": row.updated_at,
        "links": {
            "self": format!("/v1/signs/{}", row.slug),
            "trajectory": format!("/v1/signs/{}/trajectory", row.slug),
            "demonstration": format!("/v1/demonstrations/{}", row.demonstration_id),
        },
    })
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ListQuery {
    /// Text searched in slug, gloss, meaning and tags.
    q: Option<String>,
    language: Option<String>,
    tag: Option<String>,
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
    // A search term is text: a control character (SQLite's LIKE ends a pattern at NUL, so `%00`
    // matched every sign) or a term longer than any field is refused.
    for (name, v) in [("q", &q.q), ("language", &q.language), ("tag", &q.tag)] {
        if let Some(v) = v {
            if v.chars().any(char::is_control) {
                return Err(ApiError::BadRequest(format!(
                    "{name}: control characters are not allowed in a search term"
                )));
            }
            if v.chars().count() > 200 {
                return Err(ApiError::BadRequest(format!(
                    "{name}: a search term has at most 200 characters"
                )));
            }
        }
    }
    let nonempty = |s: Option<String>| s.map(|t| t.trim().to_string()).filter(|t| !t.is_empty());
    let query = SignQuery {
        q: nonempty(q.q),
        language: nonempty(q.language),
        tag: nonempty(q.tag),
        limit: paging.limit,
        offset: paging.offset,
    };
    let (rows, total) = state.store.call(move |s| Ok(s.list_signs(&query)?)).await?;
    Ok(Json(super::page(
        rows.iter().map(summary).collect(),
        total,
        &paging,
    )))
}

async fn find(state: &AppState, slug: String) -> Result<SignRow, ApiError> {
    state
        .store
        .call(move |s| Ok(s.get_sign(&slug)?))
        .await?
        .ok_or_else(|| ApiError::NotFound("sign".into()))
}

async fn show(
    State(state): State<AppState>,
    Path(slug): Path<String>,
) -> Result<Json<Value>, ApiError> {
    let row = find(&state, slug).await?;
    let demo_id = row.demonstration_id.clone();
    let (_, body) = state
        .store
        .call(move |s| Ok(s.get_demonstration(&demo_id)?))
        .await?
        .ok_or_else(|| {
            ApiError::Internal(anyhow::anyhow!("sign {} has no demonstration", row.slug))
        })?;
    let mut doc = summary(&row);
    doc["demonstration"] = serde_json::from_str(&body).map_err(anyhow::Error::from)?;
    Ok(Json(doc))
}

/// Checks and stores an entry; `true` when it replaced one.
async fn save(state: &AppState, mut doc: SignDoc) -> Result<(SignRow, bool), ApiError> {
    let st = state.clone();
    tokio::task::spawn_blocking(move || {
        check(&mut doc, &st.engine)?;
        let (sign, demo, body) = rows(&doc, false)?;
        let existed = st.store.put_sign(&sign, &demo, &body)?;
        Ok((st.store.get_sign(&sign.slug)?.unwrap_or(sign), existed))
    })
    .await
    .map_err(|e| anyhow::anyhow!("task failed: {e}"))?
}

async fn create(
    State(state): State<AppState>,
    _key: ApiKey,
    AppJson(doc): AppJson<SignDoc>,
) -> Result<Response, ApiError> {
    let slug = doc.slug.clone().unwrap_or_default();
    let s = slug.clone();
    if state
        .store
        .call(move |st| Ok(st.get_sign(&s)?))
        .await?
        .is_some()
    {
        return Err(ApiError::Conflict(format!(
            "sign {slug} exists; PUT /v1/signs/{slug} replaces it"
        )));
    }
    let (row, _) = save(&state, doc).await?;
    let location = format!("/v1/signs/{}", row.slug);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, location)],
        Json(summary(&row)),
    )
        .into_response())
}

async fn replace(
    State(state): State<AppState>,
    Path(slug): Path<String>,
    _key: ApiKey,
    AppJson(mut doc): AppJson<SignDoc>,
) -> Result<Response, ApiError> {
    match &doc.slug {
        Some(s) if *s != slug => {
            return Err(ApiError::InvalidBody {
                path: "slug".into(),
                message: format!("{s:?} differs from the path's {slug:?}"),
                frame: None,
            })
        }
        _ => doc.slug = Some(slug),
    }
    let (row, existed) = save(&state, doc).await?;
    let status = if existed {
        StatusCode::OK
    } else {
        StatusCode::CREATED
    };
    Ok((
        status,
        [(header::LOCATION, format!("/v1/signs/{}", row.slug))],
        Json(summary(&row)),
    )
        .into_response())
}

async fn remove(
    State(state): State<AppState>,
    Path(slug): Path<String>,
    _key: ApiKey,
) -> Result<StatusCode, ApiError> {
    if state.store.call(move |s| Ok(s.delete_sign(&slug)?)).await? {
        Ok(StatusCode::NO_CONTENT)
    } else {
        Err(ApiError::NotFound("sign".into()))
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrajectoryQuery {
    robot: Option<String>,
    method: Option<String>,
}

async fn trajectory(
    State(state): State<AppState>,
    Path(slug): Path<String>,
    AppQuery(q): AppQuery<TrajectoryQuery>,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    let format = negotiate(&headers)?;
    // An empty `method=` or `robot=` is none of the spec's values: a 400 (it was taken for the
    // default).
    let method: Method = match q.method.as_deref() {
        None => Method::default(),
        Some(m) => m
            .parse()
            .map_err(|e| ApiError::BadRequest(format!("query parameter method: {e}")))?,
    };
    let robot = q.robot.unwrap_or_else(|| DEFAULT_ROBOT.to_string());
    if !state.engine.has_robot(&robot) {
        return Err(ApiError::BadRequest(format!(
            "query parameter robot: unknown robot {robot:?}; known: {}",
            state.engine.robot_ids().join(", ")
        )));
    }
    let sign = find(&state, slug).await?;
    let options = Options {
        method,
        ..Options::default()
    };
    let job = NewJob {
        demonstration_id: sign.demonstration_id.clone(),
        robot,
        method: method.as_str().to_string(),
        options: serde_json::to_string(&options).map_err(anyhow::Error::from)?,
        sign_slug: Some(sign.slug.clone()),
        owner: None,
    };
    let queue_size = state.config.queue_size;
    let created = state
        .store
        .call(move |s| Ok(s.sign_trajectory_job(&sign.slug, &job, queue_size)?))
        .await?;
    match created {
        Created::New(row) => {
            state.jobs.notify();
            Ok(accepted(&row))
        }
        Created::Existing(row) if row.status == JobStatus::Succeeded => {
            // Where the same trajectory is, with its other formats (`?format=`): the job's.
            let mut res = result_response(&state, &row, format).await?;
            if let Ok(v) = HeaderValue::from_str(&format!("/v1/jobs/{}/trajectory", row.id)) {
                res.headers_mut().insert(header::CONTENT_LOCATION, v);
            }
            Ok(res)
        }
        Created::Existing(row) if !row.status.is_terminal() => Ok(accepted(&row)),
        Created::Existing(row) => Err(not_ready(&row)),
        Created::QueueFull(n) => Err(ApiError::QueueFull(n)),
        // The sign was removed while its job was being made.
        Created::NoDemonstration(_) => Err(ApiError::NotFound("sign".into())),
        Created::KeyReused | Created::QuotaExceeded(_) => Err(ApiError::Internal(anyhow::anyhow!(
            "unexpected result for a sign's job (it has neither an idempotency key nor an owner)"
        ))),
    }
}
