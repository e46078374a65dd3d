//! The web page: the files of `static/` (HTML, CSS, ES modules, the vendored three.js and uPlot),
//! built into the binary, so that `signmotion serve` shows the page from any working directory and
//! the container needs no copy of the folder. `--static DIR` serves a folder instead, for working
//! on the page without rebuilding ([`check_static_dir`] refuses a folder that is not one).
//!
//! An embedded file is answered with its media type (by its extension), an `ETag` (from its
//! SHA-256) and `Cache-Control: no-cache`, so a browser keeps it and revalidates it
//! (`If-None-Match` gets a 304) and a new binary's page is never hidden behind an old copy. A
//! path that names no file is a problem document 404, as every unknown route is.

use std::path::Path;

use axum::body::Body;
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode, Uri};
use axum::response::{IntoResponse, Response};

use crate::error::ApiError;

/// `static/`, embedded at build time (in debug builds too: `debug-embed`).
#[derive(rust_embed::Embed)]
#[folder = "static/"]
struct Page;

/// Refuses a `--static` folder that does not exist or has no `index.html`: a typo there would
/// otherwise serve a 404 at `/` without a word.
pub fn check_static_dir(dir: &Path) -> anyhow::Result<()> {
    if !dir.is_dir() {
        anyhow::bail!(
            "--static {}: no such directory (the web page is built into the binary; --static / \
             SIGNMOTION_STATIC is only for serving a page folder being worked on, such as the \
             repository's static/)",
            dir.display()
        );
    }
    if !dir.join("index.html").is_file() {
        anyhow::bail!(
            "--static {}: the folder has no index.html, so it is not a page to serve at /",
            dir.display()
        );
    }
    Ok(())
}

/// The embedded file at `uri` (`/` and a path ending in `/` mean its `index.html`), or a 404
/// problem document.
pub async fn embedded(method: Method, uri: Uri, headers: HeaderMap) -> Response {
    let path = uri.path().trim_start_matches('/');
    let path = if path.is_empty() || path.ends_with('/') {
        format!("{path}index.html")
    } else {
        path.to_string()
    };
    let Some(file) = Page::get(&path) else {
        return ApiError::NotFound("route".into()).into_response();
    };
    if method != Method::GET && method != Method::HEAD {
        let mut res = ApiError::MethodNotAllowed(method.to_string()).into_response();
        res.headers_mut()
            .insert(header::ALLOW, HeaderValue::from_static("GET,HEAD"));
        return res;
    }
    let hash = file.metadata.sha256_hash();
    // Weak: the compression layer may send the same file gzipped, whose bytes differ.
    let tag = format!(
        "\"{}\"",
        hash[..16]
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect::<String>()
    );
    // If-None-Match compares weakly (RFC 9110, 13.1.2): `W/` aside, the same tag.
    let cached = headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| {
            v.split(',')
                .map(|t| t.trim().trim_start_matches("W/"))
                .any(|t| t == "*" || t == tag)
        });
    let etag = HeaderValue::from_str(&format!("W/{tag}")).expect("hex is a valid header value");
    let mut res = if cached {
        StatusCode::NOT_MODIFIED.into_response()
    } else {
        let mut res = Body::from(file.data).into_response();
        let media = HeaderValue::from_str(file.metadata.mimetype())
            .unwrap_or(HeaderValue::from_static("application/octet-stream"));
        res.headers_mut().insert(header::CONTENT_TYPE, media);
        res
    };
    res.headers_mut().insert(header::ETAG, etag);
    res.headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_and_its_modules_are_embedded() {
        for path in [
            "index.html",
            "js/app.js",
            "css/app.css",
            "vendor/three/three.module.js",
        ] {
            let file = Page::get(path).unwrap_or_else(|| panic!("{path} is not embedded"));
            let on_disk = std::fs::read(
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("static")
                    .join(path),
            )
            .unwrap();
            assert_eq!(file.data.as_ref(), on_disk.as_slice(), "{path}");
        }
    }
}
