//! `openapi.yaml` and the server agree on the media types each route reads: every media type a
//! request body lists is read (not a 415), and each has an example, which is sent as it is (the
//! examples with a value are accepted; a binary type's example has none, so bytes that are no clip
//! are sent and answered by that importer); a type the route does not list, of those any route
//! lists and a few others, is a 415.

mod common;

use common::spawn_app_with;
use serde_json::Value;

const KEY: &str = "media-types-test-key";

/// Media types a route may be sent: each route lists some in `openapi.yaml`, and must refuse the rest.
const CANDIDATES: [&str; 9] = [
    "application/json",
    "text/csv",
    "application/x-pose",
    "application/octet-stream",
    "text/plain",
    "application/xml",
    "application/vnd.signmotion+json",
    "application/x-www-form-urlencoded",
    "multipart/form-data",
];

#[tokio::test]
async fn every_listed_media_type_is_read_and_others_are_415() {
    let app = spawn_app_with(|c| c.api_keys = vec![KEY.into()]).await;
    let mut operations = 0;
    let mut media_types = Vec::new();
    // The demonstration stored by the first example stands in for the id of a job's example.
    let mut stored_demo: Option<String> = None;
    for (method, template) in app.spec.operations() {
        let op = &app.spec.doc["paths"][&template][method.to_lowercase()];
        let Some(content) = op["requestBody"]["content"].as_object() else {
            continue;
        };
        operations += 1;
        let path = template.replace("{slug}", "media-type-test");
        let request = |media: &str, body: Vec<u8>| {
            let m = reqwest::Method::from_bytes(method.as_bytes()).unwrap();
            app.client
                .request(m, app.url(&path))
                .bearer_auth(KEY)
                .header("content-type", media)
                .body(body)
        };
        for (media, entry) in content {
            assert!(
                CANDIDATES.contains(&media.as_str()),
                "{method} {template}: {media} is missing from CANDIDATES"
            );
            media_types.push(format!("{method} {template} {media}"));
            let examples = entry["examples"]
                .as_object()
                .filter(|e| !e.is_empty())
                .unwrap_or_else(|| panic!("{method} {template}: {media} has no example"));
            for (name, example) in examples {
                let what = format!("{method} {template} {media}, example {name}");
                let r = match example.get("value") {
                    Some(value) => {
                        let body = match value {
                            Value::String(text) => text.clone().into_bytes(),
                            v => {
                                let mut v = v.clone();
                                if let (Some(id), Some(slot)) =
                                    (&stored_demo, v.get_mut("demonstration_id"))
                                {
                                    *slot = Value::String(id.clone());
                                }
                                serde_json::to_vec(&v).unwrap()
                            }
                        };
                        // `send` checks that the status is documented and the body matches.
                        let r = app.send(request(media, body)).await;
                        assert!(r.status.is_success(), "{what}: {} {}", r.status, r.text);
                        if template == "/v1/demonstrations" {
                            stored_demo = Some(r.json()["id"].as_str().unwrap().to_string());
                        }
                        r
                    }
                    None => {
                        assert_eq!(
                            entry["schema"]["format"], "binary",
                            "{what}: only a binary type's example may go without a value"
                        );
                        let r = app.send(request(media, b"no clip".to_vec())).await;
                        let p = r.problem(422);
                        assert!(
                            p["detail"].as_str().unwrap().contains(".pose"),
                            "{what}: read by the .pose importer: {p}"
                        );
                        r
                    }
                };
                assert_ne!(r.status, 415, "{what}");
            }
            // Parameters of the media type are no part of it.
            if media == "application/json" {
                let r = app
                    .send(request("application/json; charset=utf-8", b"{".to_vec()))
                    .await;
                r.problem(400);
            }
        }
        // Every type some route reads, and others a client might send: those this route does not
        // list are refused.
        for other in CANDIDATES.iter().filter(|m| !content.contains_key(**m)) {
            let r = app.send(request(other, b"{}".to_vec())).await;
            assert_eq!(
                r.status, 415,
                "{method} {template}: the server reads {other}, which openapi.yaml does not list \
                 for it: {}",
                r.text
            );
            let p = r.problem(415);
            assert!(
                p["detail"].as_str().unwrap().contains(other),
                "{method} {template} {other}: {p}"
            );
        }
    }
    assert_eq!(operations, 4, "the operations with a request body");
    assert!(
        media_types
            .iter()
            .any(|m| m.ends_with("/v1/demonstrations text/csv"))
            && media_types
                .iter()
                .any(|m| m.ends_with("/v1/demonstrations application/x-pose")),
        "{media_types:?}"
    );
    eprintln!("media types checked: {media_types:#?}");
}
