//! The HTTP API: one module per resource, each with its own `router()`, plus the shared state and
//! extractors that turn every bad request into our problem documents.

pub mod demonstrations;
pub mod health;
pub mod jobs;
pub mod robots;
pub mod signs;

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::request::Parts;
use axum::http::{header, HeaderMap, StatusCode};
use serde::de::DeserializeOwned;
use serde::Deserialize;
use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;
use tokio::sync::watch;

use crate::config::Config;
use crate::engine::Engine;
use crate::error::{parse_json, ApiError};
use crate::jobs::Jobs;
use crate::metrics::Metrics;
use crate::store::Store;

/// What every handler can reach.
#[derive(Clone)]
pub struct AppState {
    pub store: Arc<Store>,
    pub jobs: Jobs,
    pub engine: Arc<Engine>,
    pub metrics: Arc<Metrics>,
    pub config: Arc<Config>,
    /// SHA-256 of the configured API keys: every write needs one of them (empty: writes to
    /// demonstrations and jobs are anonymous, the dictionary is read-only).
    pub api_key_hashes: Arc<Vec<Vec<u8>>>,
    /// Becomes `true` when the server shuts down; event streams end on it.
    pub shutdown: watch::Receiver<bool>,
}

/// The request body as bytes, with the body limit's and the transport's failures as problem documents.
pub struct RawBody(pub Bytes);

impl FromRequest<AppState> for RawBody {
    type Rejection = ApiError;
    async fn from_request(req: Request, state: &AppState) -> Result<Self, ApiError> {
        match Bytes::from_request(req, state).await {
            Ok(b) => Ok(RawBody(b)),
            Err(BytesRejection::FailedToBufferBody(e))
                if e.status() == StatusCode::PAYLOAD_TOO_LARGE =>
            {
                Err(ApiError::PayloadTooLarge(state.config.body_limit))
            }
            Err(e) => Err(ApiError::BadRequest(e.body_text())),
        }
    }
}

/// A JSON body: `application/json` required, syntax errors `400`, shape errors `422` with the path.
pub struct AppJson<T>(pub T);

impl<T: DeserializeOwned> FromRequest<AppState> for AppJson<T> {
    type Rejection = ApiError;
    async fn from_request(req: Request, state: &AppState) -> Result<Self, ApiError> {
        require_json(req.headers())?;
        let RawBody(bytes) = RawBody::from_request(req, state).await?;
        Ok(AppJson(parse_json(&bytes)?))
    }
}

/// The media type of a request (lowercase, without parameters), when given.
pub fn content_type(headers: &HeaderMap) -> Option<String> {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .map(|v| {
            v.split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase()
        })
}

/// The JSON media type that request bodies are read as: `application/json` alone (it used to be
/// any `+json` type too, which `openapi.yaml` could not list; the spec names every type a route
/// reads, and `tests/api_media_types.rs` holds the two to each other).
pub fn is_json(media: &str) -> bool {
    media == "application/json"
}

pub fn require_json(headers: &HeaderMap) -> Result<(), ApiError> {
    match content_type(headers) {
        Some(m) if is_json(&m) => Ok(()),
        Some(m) => Err(ApiError::UnsupportedMediaType(format!(
            "expected application/json, got {m}"
        ))),
        None => Err(ApiError::UnsupportedMediaType(
            "expected Content-Type: application/json".into(),
        )),
    }
}

/// Query parameters, with unknown or malformed ones as `400` problem documents.
pub struct AppQuery<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequestParts<S> for AppQuery<T> {
    type Rejection = ApiError;
    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, ApiError> {
        axum::extract::Query::<T>::from_request_parts(parts, state)
            .await
            .map(|q| AppQuery(q.0))
            .map_err(|e| ApiError::BadRequest(e.body_text()))
    }
}

/// `limit` (1-100, default 20) and `offset` (default 0) of a list.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Paging {
    #[serde(default = "default_limit")]
    pub limit: i64,
    #[serde(default)]
    pub offset: i64,
}

/// Largest `offset` of a list (`openapi.yaml` says the same): far beyond any list this service
/// keeps, and a bound the spec can state.
pub const MAX_OFFSET: i64 = 1_000_000_000;

pub fn default_limit() -> i64 {
    20
}

impl Paging {
    /// The paging of a list query whose own struct carries `limit` and `offset` beside its filters
    /// (serde's `flatten` cannot be combined with `deny_unknown_fields`), checked.
    pub fn checked(limit: i64, offset: i64) -> Result<Paging, ApiError> {
        let paging = Paging { limit, offset };
        paging.check()?;
        Ok(paging)
    }

    pub fn check(&self) -> Result<(), ApiError> {
        if !(1..=100).contains(&self.limit) {
            return Err(ApiError::BadRequest(
                "query parameter limit: must be between 1 and 100".into(),
            ));
        }
        if !(0..=MAX_OFFSET).contains(&self.offset) {
            return Err(ApiError::BadRequest(format!(
                "query parameter offset: must be between 0 and {MAX_OFFSET}"
            )));
        }
        Ok(())
    }
}

/// A page of a list.
pub fn page<T: serde::Serialize>(items: Vec<T>, total: i64, paging: &Paging) -> serde_json::Value {
    serde_json::json!({ "items": items, "total": total, "limit": paging.limit, "offset": paging.offset })
}

/// Proof that the request carries a configured API key (`Authorization: Bearer <key>` or `X-API-Key`):
/// what writes to the sign dictionary need. With no keys configured the dictionary is read-only (403).
pub struct ApiKey;

impl FromRequestParts<AppState> for ApiKey {
    type Rejection = ApiError;
    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, ApiError> {
        if state.api_key_hashes.is_empty() {
            return Err(ApiError::WritesDisabled);
        }
        authenticate(parts, state).map(|_| ApiKey)
    }
}

/// Who makes a write to demonstrations and jobs. With API keys configured the request must carry one
/// (401 otherwise) and the caller is that key's owner id; with none configured every request is
/// anonymous, as on a loopback-only instance.
pub struct Caller(pub Option<String>);

impl FromRequestParts<AppState> for Caller {
    type Rejection = ApiError;
    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, ApiError> {
        if state.api_key_hashes.is_empty() {
            return Ok(Caller(None));
        }
        authenticate(parts, state).map(|owner| Caller(Some(owner)))
    }
}

/// Checks the request's key against the configured ones; its owner id when it is one of them.
fn authenticate(parts: &Parts, state: &AppState) -> Result<String, ApiError> {
    let presented = parts
        .headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        // The scheme name is case-insensitive (RFC 9110, 11.1): `bearer KEY` is `Bearer KEY`.
        .and_then(|v| v.trim_start().split_once(' '))
        .filter(|(scheme, _)| scheme.eq_ignore_ascii_case("bearer"))
        .map(|(_, key)| key)
        .or_else(|| parts.headers.get("x-api-key").and_then(|v| v.to_str().ok()))
        .ok_or(ApiError::Unauthorized(
            "this instance needs an API key for writes: send Authorization: Bearer <key> or X-API-Key",
        ))?;
    let hash = hash_key(presented.trim());
    // Constant time per comparison, and every stored hash compared.
    let ok = state
        .api_key_hashes
        .iter()
        .fold(subtle::Choice::from(0u8), |acc, h| {
            acc | h.as_slice().ct_eq(&hash[..])
        });
    if bool::from(ok) {
        Ok(owner_id(&hash))
    } else {
        Err(ApiError::Unauthorized(
            "the API key given is not one of this instance's keys",
        ))
    }
}

/// The owner id stored with the demonstrations and jobs a key creates: the hex SHA-256 of the key
/// (never the key itself; the `api_keys` table holds the same digest).
pub fn owner_id(hash: &[u8; 32]) -> String {
    hash.iter().map(|b| format!("{b:02x}")).collect()
}

pub fn hash_key(key: &str) -> [u8; 32] {
    Sha256::digest(key.as_bytes()).into()
}

/// What the client accepts of JSON and CSV (for trajectories).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Json,
    Csv,
}

/// The media types an `Accept` header names (lower case, parameters dropped) and the header
/// itself; `None` without one.
pub fn accepted_types(headers: &HeaderMap) -> Option<(Vec<String>, &str)> {
    let accept = headers.get(header::ACCEPT).and_then(|v| v.to_str().ok())?;
    let types = accept
        .split(',')
        .map(|t| {
            t.split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase()
        })
        .collect();
    Some((types, accept))
}

/// Whether `types` accept JSON: `application/json`, a wildcard, or an empty entry.
pub fn accepts_json(types: &[String]) -> bool {
    types
        .iter()
        .any(|t| t == "application/json" || t == "*/*" || t == "application/*" || t.is_empty())
}

/// `Accept: text/csv` gives CSV; JSON otherwise; an `Accept` allowing neither is `406`.
pub fn negotiate(headers: &HeaderMap) -> Result<Format, ApiError> {
    let Some((types, accept)) = accepted_types(headers) else {
        return Ok(Format::Json);
    };
    if types.iter().any(|t| t == "text/csv") {
        Ok(Format::Csv)
    } else if accepts_json(&types) {
        Ok(Format::Json)
    } else {
        Err(ApiError::NotAcceptable(format!(
            "can produce application/json or text/csv, not {accept}"
        )))
    }
}

/// The router of every resource (without the cross-cutting layers; see [`crate::server::app`]): the
/// plain routes, the event streams, and the health routes (kept apart so that they answer even when
/// the request pool is full).
pub fn routes() -> (
    axum::Router<AppState>,
    axum::Router<AppState>,
    axum::Router<AppState>,
) {
    let plain = axum::Router::new()
        .merge(demonstrations::router())
        .merge(jobs::router())
        .merge(signs::router())
        .merge(robots::router());
    (plain, jobs::streams(), health::router())
}
