//! What the schema fuzzer (`scripts/schemathesis.sh`, Schemathesis with every check against the real
//! server) found where the server, not `openapi.yaml`, was wrong: each test guards one of them, on
//! the real server, with every response checked against the spec (`TestApp::send`).

mod common;

use common::{demo, sign, spawn_app, spawn_app_with};
use serde_json::json;

/// `offset` has a maximum in the spec (so that a valid offset is one the server can take: an
/// offset past i64 was a 400 for a schema-valid request); past it the server says 400, at it 200.
#[tokio::test]
async fn an_offset_past_the_specs_maximum_is_a_400_and_the_maximum_itself_a_page() {
    let app = spawn_app().await;
    let max = signmotion::api::MAX_OFFSET;
    let spec_max = &app.spec.doc["components"]["parameters"]["offset"]["schema"]["maximum"];
    assert_eq!(
        spec_max.as_i64(),
        Some(max),
        "openapi.yaml's offset maximum"
    );
    for list in ["/v1/demonstrations", "/v1/jobs", "/v1/signs"] {
        let r = app.get(&format!("{list}?offset={}", max + 1)).await;
        let p = r.problem(400);
        assert!(
            p["detail"].as_str().unwrap().contains("offset"),
            "{list}: {p}"
        );
        let r = app.get(&format!("{list}?offset={max}")).await;
        assert_eq!(r.status, 200, "{list}: {}", r.text);
        assert_eq!(r.json()["items"], json!([]), "{list}");
        assert_eq!(r.json()["offset"], max, "{list}");
    }
}

/// The upload's query parameters are checked whatever the body's format: a JSON body used to make
/// `hand_offset`, `frame`, `rate_hz`, `glove_calibration` and `max_frames` moot, so values the spec
/// forbids were accepted (201) instead of refused (400; 422 for a rate or a quaternion, as a CSV
/// gets from its importer), and a schema-valid `1e999` in a hand offset is a 422, not a 400.
#[tokio::test]
async fn an_uploads_query_options_are_checked_whatever_the_bodys_format() {
    let app = spawn_app().await;
    let upload = |query: &str| {
        app.client
            .post(app.url(&format!("/v1/demonstrations?{query}")))
            .json(&demo(10))
    };
    for (query, option) in [
        ("hand_offset=sideways", "hand_offset"),
        ("hand_offset=1,0,0", "hand_offset"),
        ("max_frames=1", "max_frames"),
        ("max_frames=1000001", "max_frames"),
        ("frame=world", "frame"),
        ("glove_calibration=%2Fetc%2Fpasswd", "glove_calibration"),
    ] {
        let r = app.send(upload(query)).await;
        let p = r.problem(400);
        assert!(
            p["detail"].as_str().unwrap().contains(option),
            "{query}: {p}"
        );
    }
    // A rate out of its bounds is the 422 naming `rate_hz` that a CSV gets from its importer.
    // So is a quaternion of numbers that are not finite (`1e999` fits the spec's pattern).
    for (query, path) in [
        ("rate_hz=1000000", "rate_hz"),
        ("rate_hz=0.01", "rate_hz"),
        ("rate=inf", "rate_hz"),
        ("hand_offset=1e999,0,0,0", "hand_offset"),
        ("hand_offset=NaN,0,0,0", "hand_offset"),
    ] {
        let p = app.send(upload(query)).await.problem(422);
        assert_eq!(p["path"], path, "{query}: {p}");
    }
    // In bounds, they are taken (and moot for a JSON body).
    let r = app
        .send(upload(
            "hand_offset=1,0,0,0&rate_hz=10000&max_frames=2000&frame=torso\
             &glove_calibration=%7B%22min%22%3A%5B0%5D%2C%22max%22%3A%5B1%5D%7D",
        ))
        .await;
    assert_eq!(r.status, 201, "{}", r.text);
}

/// A tag is at most 64 characters, as the spec's `maxLength` counts them, not 64 UTF-8 bytes: 64
/// `é` (128 bytes) used to be refused with 422.
#[tokio::test]
async fn a_tag_of_64_characters_is_taken_whatever_its_bytes() {
    let key = "conformance-key";
    let app = spawn_app_with(|c| c.api_keys = vec![key.into()]).await;
    let long = "é".repeat(64);
    let mut body = sign("accents", "ACCENTS", "DGS", &["test"]);
    body["tags"] = json!([long]);
    let r = app
        .send(
            app.client
                .post(app.url("/v1/signs"))
                .bearer_auth(key)
                .json(&body),
        )
        .await;
    assert_eq!(r.status, 201, "{}", r.text);
    assert_eq!(r.json()["tags"], json!([long]));
    body["slug"] = json!("accents-2");
    body["tags"] = json!(["é".repeat(65)]);
    let r = app
        .send(
            app.client
                .post(app.url("/v1/signs"))
                .bearer_auth(key)
                .json(&body),
        )
        .await;
    assert_eq!(r.problem(422)["path"], "tags[0]");
}

/// An empty value of a query parameter that the spec gives an enum (`status=`, `method=`,
/// `robot=`) is none of its values: a 400. It was taken for no filter or the default (200).
#[tokio::test]
async fn an_empty_value_of_an_enum_query_parameter_is_a_400() {
    let app = spawn_app().await;
    for path in [
        "/v1/jobs?status=",
        "/v1/signs/hello/trajectory?method=",
        "/v1/signs/hello/trajectory?robot=",
    ] {
        app.get(path).await.problem(400);
    }
}
