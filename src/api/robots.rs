//! `/v1/robots`: the robots this build knows, with joints, limits and the geometry for the 3D view
//! (primitives in the robot's document, the link meshes simplified for display in `/meshes`).

use axum::extract::{Path, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use serde_json::Value;

use super::AppState;
use crate::error::ApiError;

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/v1/robots", get(list))
        .route("/v1/robots/{id}", get(show))
        .route("/v1/robots/{id}/meshes", get(meshes))
}

async fn list(State(state): State<AppState>) -> Result<Json<Value>, ApiError> {
    let engine = state.engine.clone();
    let items = tokio::task::spawn_blocking(move || {
        engine
            .robot_ids()
            .iter()
            .filter_map(|id| engine.robot_document(id, false))
            .collect::<Vec<_>>()
    })
    .await
    .map_err(|e| anyhow::anyhow!("task failed: {e}"))?;
    let total = items.len();
    Ok(Json(serde_json::json!({ "items": items, "total": total })))
}

async fn show(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    let engine = state.engine.clone();
    tokio::task::spawn_blocking(move || engine.robot_document(&id, true))
        .await
        .map_err(|e| anyhow::anyhow!("task failed: {e}"))?
        .map(Json)
        .ok_or_else(|| ApiError::NotFound("robot".into()))
}

/// The link meshes simplified for display (computed on the first request, then cached).
async fn meshes(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let engine = state.engine.clone();
    let body = tokio::task::spawn_blocking(move || engine.robot_meshes(&id))
        .await
        .map_err(|e| anyhow::anyhow!("task failed: {e}"))?
        .ok_or_else(|| ApiError::NotFound("robot".into()))?;
    Ok(([(header::CONTENT_TYPE, "application/json")], body).into_response())
}
