//! The service's one error type, rendered as an `application/problem+json` document (RFC 9457).
//!
//! Every handler returns `Result<_, ApiError>`; layers (timeout, load shedding) and extractors
//! (body limit, malformed JSON) map their failures into it too, so a client always gets the same
//! format. Internal errors are logged with their cause and shown only as "internal error".

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use signmotion_core::demo::validate::DemoError;

/// Media type of problem documents.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// What went wrong, from the client's point of view.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// A request that cannot be understood (bad query parameter, bad header).
    #[error("{0}")]
    BadRequest(String),
    /// The body is not well-formed JSON.
    #[error("malformed JSON at line {line}, column {column}: {message}")]
    MalformedJson {
        message: String,
        line: usize,
        column: usize,
    },
    /// Well-formed JSON (or CSV, ...) that does not fit the expected shape.
    #[error("{path}: {message}")]
    InvalidBody {
        path: String,
        message: String,
        frame: Option<usize>,
    },
    /// A demonstration that parses but is not valid (non-unit quaternion, time not increasing, ...).
    #[error("invalid demonstration: {0}")]
    InvalidDemonstration(DemoError),
    #[error("{0} not found")]
    NotFound(String),
    /// The path exists, the method does not (the `Allow` header lists those that do).
    #[error("{0} is not allowed here; see the Allow header for the methods that are")]
    MethodNotAllowed(String),
    #[error("request body larger than the limit of {0} bytes")]
    PayloadTooLarge(usize),
    #[error("{0}")]
    UnsupportedMediaType(String),
    #[error("{0}")]
    NotAcceptable(String),
    #[error("{0}")]
    Conflict(String),
    /// Missing or wrong API key: which of the two.
    #[error("{0}")]
    Unauthorized(&'static str),
    /// A key that may not change this resource: another key created it.
    #[error("{0}")]
    Forbidden(String),
    /// Writes to the dictionary on an instance with no API keys configured.
    #[error("this instance has no API keys configured, so the sign dictionary is read-only")]
    WritesDisabled,
    /// The key has this many jobs queued or running already: its quota.
    #[error(
        "this API key has {0} jobs queued or running, its quota (--max-jobs-per-key); retry when one has ended"
    )]
    QuotaExceeded(usize),
    /// The job queue is full.
    #[error("the job queue is full ({0} jobs waiting); retry later")]
    QueueFull(usize),
    /// Too many requests in flight (load shedding).
    #[error("the server is overloaded; retry later")]
    Overloaded,
    #[error("the request took too long")]
    Timeout,
    /// The request body did not arrive within `--request-timeout` seconds (a stalled upload).
    #[error("the request body did not arrive within {0} s (--request-timeout)")]
    RequestTimeout(u64),
    #[error("{0}")]
    Unavailable(String),
    /// A bug or an I/O failure: logged, never shown.
    #[error("internal error")]
    Internal(#[from] anyhow::Error),
}

/// The problem document. Extension members `path` and `frame` say where a body was wrong.
#[derive(Debug, Serialize)]
struct Problem<'a> {
    #[serde(rename = "type")]
    kind: String,
    title: &'a str,
    status: u16,
    detail: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    path: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    frame: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    line: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    column: Option<usize>,
}

impl ApiError {
    pub fn status(&self) -> StatusCode {
        use ApiError::*;
        match self {
            BadRequest(_) | MalformedJson { .. } => StatusCode::BAD_REQUEST,
            InvalidBody { .. } | InvalidDemonstration(_) => StatusCode::UNPROCESSABLE_ENTITY,
            NotFound(_) => StatusCode::NOT_FOUND,
            MethodNotAllowed(_) => StatusCode::METHOD_NOT_ALLOWED,
            PayloadTooLarge(_) => StatusCode::PAYLOAD_TOO_LARGE,
            UnsupportedMediaType(_) => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            NotAcceptable(_) => StatusCode::NOT_ACCEPTABLE,
            Conflict(_) => StatusCode::CONFLICT,
            Unauthorized(_) => StatusCode::UNAUTHORIZED,
            Forbidden(_) | WritesDisabled => StatusCode::FORBIDDEN,
            QuotaExceeded(_) => StatusCode::TOO_MANY_REQUESTS,
            RequestTimeout(_) => StatusCode::REQUEST_TIMEOUT,
            QueueFull(_) | Overloaded | Timeout | Unavailable(_) => StatusCode::SERVICE_UNAVAILABLE,
            Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// Short machine-readable name of the problem type (the tail of its `type` URI).
    pub fn slug(&self) -> &'static str {
        use ApiError::*;
        match self {
            BadRequest(_) => "bad-request",
            MalformedJson { .. } => "malformed-json",
            InvalidBody { .. } => "invalid-body",
            InvalidDemonstration(_) => "invalid-demonstration",
            NotFound(_) => "not-found",
            MethodNotAllowed(_) => "method-not-allowed",
            PayloadTooLarge(_) => "payload-too-large",
            UnsupportedMediaType(_) => "unsupported-media-type",
            NotAcceptable(_) => "not-acceptable",
            Conflict(_) => "conflict",
            Unauthorized(_) => "unauthorized",
            Forbidden(_) => "forbidden",
            WritesDisabled => "writes-disabled",
            QuotaExceeded(_) => "quota-exceeded",
            QueueFull(_) => "queue-full",
            Overloaded => "overloaded",
            Timeout => "timeout",
            RequestTimeout(_) => "request-timeout",
            Unavailable(_) => "unavailable",
            Internal(_) => "internal",
        }
    }

    fn title(&self) -> &'static str {
        use ApiError::*;
        match self {
            BadRequest(_) => "Bad request",
            MalformedJson { .. } => "Malformed JSON",
            InvalidBody { .. } => "Invalid request body",
            InvalidDemonstration(_) => "Invalid demonstration",
            NotFound(_) => "Not found",
            MethodNotAllowed(_) => "Method not allowed",
            PayloadTooLarge(_) => "Payload too large",
            UnsupportedMediaType(_) => "Unsupported media type",
            NotAcceptable(_) => "Not acceptable",
            Conflict(_) => "Conflict",
            Unauthorized(_) => "Unauthorized",
            Forbidden(_) => "Forbidden",
            WritesDisabled => "Writes disabled",
            QuotaExceeded(_) => "Quota exceeded",
            QueueFull(_) => "Queue full",
            Overloaded => "Overloaded",
            Timeout => "Timeout",
            RequestTimeout(_) => "Request timeout",
            Unavailable(_) => "Unavailable",
            Internal(_) => "Internal error",
        }
    }
}

impl From<DemoError> for ApiError {
    fn from(e: DemoError) -> Self {
        ApiError::InvalidDemonstration(e)
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = self.status();
        if let ApiError::Internal(e) = &self {
            tracing::error!(error = ?e, "internal error");
        }
        let (path, frame, line, column, detail) = match &self {
            ApiError::InvalidBody {
                path,
                message,
                frame,
            } => (
                Some(path.as_str()),
                *frame,
                None,
                None,
                format!("{path}: {message}"),
            ),
            ApiError::InvalidDemonstration(e) => {
                (Some(e.path.as_str()), e.frame, None, None, e.to_string())
            }
            ApiError::MalformedJson { line, column, .. } => {
                (None, None, Some(*line), Some(*column), self.to_string())
            }
            _ => (None, None, None, None, self.to_string()),
        };
        let body = Problem {
            kind: format!("urn:signmotion:problem:{}", self.slug()),
            title: self.title(),
            status: status.as_u16(),
            detail,
            path,
            frame,
            line,
            column,
        };
        let mut res = (status, serde_json::to_string(&body).unwrap_or_default()).into_response();
        let headers = res.headers_mut();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        match &self {
            ApiError::QueueFull(_) => {
                headers.insert(header::RETRY_AFTER, HeaderValue::from_static("5"));
            }
            ApiError::QuotaExceeded(_) => {
                headers.insert(header::RETRY_AFTER, HeaderValue::from_static("10"));
            }
            ApiError::Overloaded | ApiError::Unavailable(_) | ApiError::Timeout => {
                headers.insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
            }
            ApiError::Unauthorized(_) => {
                headers.insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
            }
            // The rest of the body is never read: the connection cannot carry another request.
            ApiError::RequestTimeout(_) => {
                headers.insert(header::CONNECTION, HeaderValue::from_static("close"));
            }
            _ => {}
        }
        res
    }
}

/// Parses a JSON body into `T`: syntax errors are `400` (with line and column), shape errors `422`
/// (with the JSON path of the offending value, and its frame index when it is inside `frames[i]`).
pub fn parse_json<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let result: Result<T, _> = serde_path_to_error::deserialize(&mut de);
    match result {
        Ok(v) => {
            // Trailing garbage after the document.
            de.end().map_err(|e| ApiError::MalformedJson {
                message: e.to_string(),
                line: e.line(),
                column: e.column(),
            })?;
            Ok(v)
        }
        Err(err) => {
            let path = err.path().to_string();
            let inner = err.into_inner();
            use serde_json::error::Category;
            match inner.classify() {
                Category::Syntax | Category::Eof | Category::Io => Err(ApiError::MalformedJson {
                    message: strip_position(&inner.to_string()),
                    line: inner.line(),
                    column: inner.column(),
                }),
                Category::Data => Err(ApiError::InvalidBody {
                    frame: frame_of(&path),
                    // The document itself: "." from serde_path_to_error, or "" under an empty key
                    // at the top (`{"": ...`).
                    path: if path == "." || path.is_empty() {
                        "$".into()
                    } else {
                        path
                    },
                    message: strip_position(&inner.to_string()),
                }),
            }
        }
    }
}

/// serde_json appends " at line L column C"; the problem document carries those separately.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// The frame index in a path such as `frames[12].left.wrist` (or `demonstration.frames[3].t`).
pub fn frame_of(path: &str) -> Option<usize> {
    let i = path.find("frames[")? + "frames[".len();
    let rest = &path[i..];
    rest[..rest.find(']')?].parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Doc {
        frames: Vec<F>,
    }
    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct F {
        t: f64,
    }

    #[test]
    fn syntax_errors_are_400_with_position() {
        let e = parse_json::<Doc>(b"{\"frames\": [\n{\"t\": }").unwrap_err();
        assert_eq!(e.status(), StatusCode::BAD_REQUEST);
        match e {
            ApiError::MalformedJson { line, .. } => assert_eq!(line, 2),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn data_errors_are_422_with_path_and_frame() {
        let e = parse_json::<Doc>(br#"{"frames": [{"t": 0}, {"t": "x"}]}"#).unwrap_err();
        assert_eq!(e.status(), StatusCode::UNPROCESSABLE_ENTITY);
        match e {
            ApiError::InvalidBody { path, frame, .. } => {
                assert_eq!(path, "frames[1].t");
                assert_eq!(frame, Some(1));
            }
            other => panic!("{other:?}"),
        }
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Strict {
        t: f64,
    }

    /// Found by fuzzing (fuzz/README.md): the error of a value under an empty key at the top had
    /// the empty path.
    #[test]
    fn an_error_under_an_empty_top_level_key_is_at_the_document() {
        let e = parse_json::<Strict>(br#"{"": 1}"#).unwrap_err();
        match e {
            ApiError::InvalidBody { path, .. } => assert_eq!(path, "$"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn trailing_garbage_is_malformed() {
        let e = parse_json::<Doc>(br#"{"frames": []} x"#).unwrap_err();
        assert_eq!(e.status(), StatusCode::BAD_REQUEST);
    }
}
