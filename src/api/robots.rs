//! `/v1/robots`: the robots this build knows, with joints, limits and the geometry for the 3D view.

use axum::extract::{Path, State};
use axum::routing::get;
use axum::{Json, Router};
use serde_json::Value;

use super::AppState;
use crate::error::ApiError;

pub fn router() -> Router<AppState> {
    Router::new()
        .route("/v1/robots", get(list))
        .route("/v1/robots/{id}", get(show))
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
