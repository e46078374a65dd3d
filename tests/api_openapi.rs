//! The implementation and `openapi.yaml` agree: every route in the code is in the spec and every
//! operation of the spec answers on the live server (not the fallback's 404, not 405). Response bodies
//! are validated against the spec's schemas by every request the tests make (`TestApp::send`).

mod common;

use std::collections::BTreeSet;

use common::{spawn_app, Spec};
use reqwest::Method;

/// `(METHOD, path)` of every `.route("path", get(..).post(..))` in `src/api/`.
fn routes_in_code() -> BTreeSet<(String, String)> {
    let mut out = BTreeSet::new();
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/src/api");
    for entry in std::fs::read_dir(dir).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        let mut rest = text.as_str();
        while let Some(i) = rest.find(".route(\"") {
            rest = &rest[i + 8..];
            let end = rest.find('"').unwrap();
            let path = rest[..end].to_string();
            // The handler expression runs to the end of the line (one route per line).
            let line = &rest[end..rest.find('\n').unwrap_or(rest.len())];
            for m in ["get", "post", "put", "delete", "patch"] {
                if line.contains(&format!("{m}(")) {
                    out.insert((m.to_uppercase(), path.clone()));
                }
            }
        }
    }
    out
}

#[test]
fn every_route_in_the_code_is_in_the_spec_and_back() {
    let code = routes_in_code();
    let spec = Spec::load().operations();
    assert!(code.len() >= 15, "found only {code:?}");
    let missing: Vec<_> = code.difference(&spec).collect();
    assert!(
        missing.is_empty(),
        "routes missing from openapi.yaml: {missing:?}"
    );
    let extra: Vec<_> = spec.difference(&code).collect();
    assert!(
        extra.is_empty(),
        "operations in openapi.yaml that the code lacks: {extra:?}"
    );
}

#[tokio::test]
async fn every_spec_operation_answers_on_the_live_server() {
    let app = spawn_app().await;
    for (method, template) in app.spec.operations() {
        let path = template
            .replace("{id}", "unknown-id")
            .replace("{slug}", "hello");
        let m = Method::from_bytes(method.as_bytes()).unwrap();
        let mut req = app.client.request(m, app.url(&path));
        if method == "POST" || method == "PUT" {
            req = req.header("content-type", "application/json").body("{}");
        }
        // `send` checks the status is documented for the operation and the body matches.
        let r = app.send(req).await;
        assert_ne!(r.status, 405, "{method} {template}");
        if r.status == 404 {
            assert_ne!(
                r.json()["detail"],
                "route not found",
                "{method} {template} is not routed"
            );
        }
    }
}

#[tokio::test]
async fn the_spec_is_served_and_unknown_routes_are_problems() {
    let app = spawn_app().await;
    let r = app.get("/openapi.yaml").await;
    assert_eq!(r.status, 200);
    let served: serde_json::Value = serde_yaml::from_str(&r.text).unwrap();
    assert_eq!(served, app.spec.doc);
    assert_eq!(served["openapi"], "3.1.0");
    let raw = app.client.get(app.url("/v2/nothing")).send().await.unwrap();
    assert_eq!(raw.status(), 404);
    assert_eq!(raw.headers()["content-type"], "application/problem+json");
}
