//! A service a team shares: with API keys configured every write needs one (401 otherwise), reads
//! stay open, and a job or a demonstration belongs to the key that created it: another key may read
//! it but not cancel or delete it (403).

mod common;

use std::time::Duration;

use common::{crossing_demo, demo, spawn_app_with, TestApp};
use serde_json::{json, Value};

const KEY_A: &str = "team-a-secret";
const KEY_B: &str = "team-b-secret";

async fn keyed_app() -> TestApp {
    spawn_app_with(|c| c.api_keys = vec![KEY_A.into(), KEY_B.into()]).await
}

/// A request with `key` as bearer token (none when `None`).
fn with_key(req: reqwest::RequestBuilder, key: Option<&str>) -> reqwest::RequestBuilder {
    match key {
        Some(k) => req.bearer_auth(k),
        None => req,
    }
}

async fn post_demo_as(app: &TestApp, key: &str, doc: &Value) -> String {
    let r = app
        .send(
            app.client
                .post(app.url("/v1/demonstrations"))
                .bearer_auth(key)
                .json(doc),
        )
        .await;
    assert_eq!(r.status, 201, "{}", r.text);
    r.json()["id"].as_str().unwrap().to_string()
}

async fn post_job_as(app: &TestApp, key: &str, body: &Value) -> Value {
    let r = app
        .send(
            app.client
                .post(app.url("/v1/jobs"))
                .bearer_auth(key)
                .json(body),
        )
        .await;
    assert_eq!(r.status, 202, "{}", r.text);
    r.json()
}

/// Asserts a 401 problem document with the `WWW-Authenticate` challenge.
/// A demonstration stored by `key` and a job of it that has succeeded: their ids.
async fn finished_job_of(app: &TestApp, key: &str) -> (String, String) {
    let demo_id = post_demo_as(app, key, &demo(8)).await;
    let job = post_job_as(
        app,
        key,
        &json!({"demonstration_id": demo_id, "options": {"points": 10}}),
    )
    .await;
    let job_id = job["id"].as_str().unwrap().to_string();
    let done = app.wait_job(&job_id, Duration::from_secs(120)).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    (demo_id, job_id)
}

fn assert_unauthorized(r: &common::Resp) {
    r.problem(401);
    assert_eq!(r.header("www-authenticate"), Some("Bearer"), "{}", r.text);
}

/// The detail of a 401 says whether the key was missing or wrong.
fn assert_unauthorized_saying(r: &common::Resp, key: Option<&str>) {
    assert_unauthorized(r);
    let detail = r.json()["detail"].as_str().unwrap().to_string();
    let want = match key {
        None => "needs an API key",
        Some(_) => "not one of this instance's keys",
    };
    assert!(detail.contains(want), "{key:?}: {detail}");
}

#[tokio::test]
async fn every_write_needs_a_key_when_keys_are_configured() {
    let app = keyed_app().await;
    for key in [None, Some("wrong-key")] {
        let r = app
            .send(with_key(
                app.client
                    .post(app.url("/v1/demonstrations"))
                    .json(&demo(5)),
                key,
            ))
            .await;
        assert_unauthorized_saying(&r, key);
        // The CSV import is the same upload route: refused before its body is read.
        let r = app
            .send(with_key(
                app.client
                    .post(app.url("/v1/demonstrations?mirror=true"))
                    .header("content-type", "text/csv")
                    .body("t,x\n0,1\n"),
                key,
            ))
            .await;
        assert_unauthorized(&r);
        let r = app
            .send(with_key(
                app.client
                    .post(app.url("/v1/jobs"))
                    .json(&json!({"demonstration": demo(5)})),
                key,
            ))
            .await;
        assert_unauthorized(&r);
    }
    let none = app.get("/v1/demonstrations").await.json();
    assert_eq!(none["total"], 0, "no refused upload was stored: {none}");

    // With a key: accepted; X-API-Key works as well as the bearer token.
    let demo_id = post_demo_as(&app, KEY_A, &demo(5)).await;
    let r = app
        .send(
            app.client
                .post(app.url("/v1/jobs"))
                .header("x-api-key", KEY_B)
                .json(&json!({"demonstration_id": demo_id, "options": {"points": 10}})),
        )
        .await;
    assert_eq!(
        r.status, 202,
        "another key may use a demonstration: {}",
        r.text
    );
    let job_id = r.json()["id"].as_str().unwrap().to_string();

    // Cancelling needs a key too.
    for key in [None, Some("wrong-key")] {
        let r = app
            .send(with_key(
                app.client.delete(app.url(&format!("/v1/jobs/{job_id}"))),
                key,
            ))
            .await;
        assert_unauthorized(&r);
    }

    // Reads stay open.
    for path in [
        format!("/v1/demonstrations/{demo_id}"),
        "/v1/demonstrations".to_string(),
        format!("/v1/jobs/{job_id}"),
        "/v1/jobs".to_string(),
    ] {
        let r = app.get(&path).await;
        assert_eq!(r.status, 200, "GET {path} without a key: {}", r.text);
    }
    let job = app.wait_job(&job_id, Duration::from_secs(120)).await;
    assert_eq!(job["status"], "succeeded", "{job}");
}

#[tokio::test]
async fn a_key_cannot_cancel_another_keys_job() {
    let app = keyed_app().await;
    // Seconds of work (as in api_jobs' cancel test), so the job is still queued or running when the
    // cancels arrive; the ownership answer does not depend on it.
    let demo_id = post_demo_as(&app, KEY_A, &crossing_demo(400)).await;
    let job = post_job_as(
        &app,
        KEY_A,
        &json!({"demonstration_id": demo_id, "options": {"points": 400, "max_rounds": 30,
                 "joint": {"cost_tolerance": 1e-12, "max_iterations": 250}}}),
    )
    .await;
    let id = job["id"].as_str().unwrap();
    let url = app.url(&format!("/v1/jobs/{id}"));

    let p = app
        .send(app.client.delete(&url).bearer_auth(KEY_B))
        .await
        .problem(403);
    assert!(
        p["detail"].as_str().unwrap().contains("another API key"),
        "{p}"
    );
    let seen = app.get(&format!("/v1/jobs/{id}")).await.json();
    assert_eq!(seen["cancel_requested"], false, "{seen}");
    assert!(
        ["queued", "running"].contains(&seen["status"].as_str().unwrap()),
        "{seen}"
    );

    // Its own key may.
    let c = app.send(app.client.delete(&url).bearer_auth(KEY_A)).await;
    assert!([200, 202].contains(&c.status.as_u16()), "{}", c.text);
    let done = app.wait_job(id, Duration::from_secs(60)).await;
    assert_eq!(done["status"], "cancelled", "{done}");
}

/// Another key may not delete a demonstration or a finished job either; their own key may.
#[tokio::test]
async fn another_key_cannot_delete_a_demonstration_or_a_finished_job() {
    let app = keyed_app().await;
    let (demo_id, job_id) = finished_job_of(&app, KEY_A).await;

    let job_url = app.url(&format!("/v1/jobs/{job_id}"));
    let demo_url = app.url(&format!("/v1/demonstrations/{demo_id}"));
    for url in [&job_url, &demo_url] {
        app.send(app.client.delete(url).bearer_auth(KEY_B))
            .await
            .problem(403);
        assert_unauthorized(&app.send(app.client.delete(url)).await);
        assert_eq!(
            app.send(app.client.get(url)).await.status,
            200,
            "{url} still there"
        );
    }
    for url in [&job_url, &demo_url] {
        let d = app.send(app.client.delete(url).bearer_auth(KEY_A)).await;
        assert_eq!(d.status, 204, "{url}: {}", d.text);
        app.send(app.client.get(url)).await.problem(404);
    }
}

/// What a key made stays deletable after the operator removes that key from the configuration
/// (a team rotating its keys): a row whose owner is no configured key any key may cancel or delete,
/// while rows of keys still configured stay their owners' alone.
#[tokio::test]
async fn rows_of_a_removed_key_can_be_deleted_by_a_remaining_key() {
    let mut app = keyed_app().await;
    let (demo_id, job_id) = finished_job_of(&app, KEY_A).await;
    let b_demo = post_demo_as(&app, KEY_B, &demo(8)).await;

    // KEY_A rotated out, a new key in: KEY_B and the new key remain.
    const KEY_C: &str = "team-c-secret";
    app.restart(|c| c.api_keys = vec![KEY_B.into(), KEY_C.into()])
        .await;
    let job_url = app.url(&format!("/v1/jobs/{job_id}"));
    let demo_url = app.url(&format!("/v1/demonstrations/{demo_id}"));
    assert_unauthorized(
        &app.send(app.client.delete(&job_url).bearer_auth(KEY_A))
            .await,
    );
    for url in [&job_url, &demo_url] {
        let d = app.send(app.client.delete(url).bearer_auth(KEY_C)).await;
        assert_eq!(d.status, 204, "{url}: {}", d.text);
        app.send(app.client.get(url)).await.problem(404);
    }
    // KEY_B is still configured: its demonstration is still its own.
    let b_url = app.url(&format!("/v1/demonstrations/{b_demo}"));
    app.send(app.client.delete(&b_url).bearer_auth(KEY_C))
        .await
        .problem(403);
    let d = app.send(app.client.delete(&b_url).bearer_auth(KEY_B)).await;
    assert_eq!(d.status, 204, "{}", d.text);
}

/// A key with `--max-jobs-per-key` jobs queued or running gets 429 with Retry-After for one more;
/// another key is not held back by it, and a slot freed (a cancel) is a slot to use again.
#[tokio::test]
async fn a_key_over_its_job_quota_gets_429_with_retry_after() {
    let app = spawn_app_with(|c| {
        c.api_keys = vec![KEY_A.into(), KEY_B.into()];
        c.max_jobs_per_key = 2;
    })
    .await;
    // The first job is seconds of work on the one worker: the second waits behind it.
    let long_demo = post_demo_as(&app, KEY_A, &crossing_demo(400)).await;
    let long = json!({"demonstration_id": long_demo, "options": {"points": 400, "max_rounds": 30,
                      "joint": {"cost_tolerance": 1e-12, "max_iterations": 250}}});
    post_job_as(&app, KEY_A, &long).await;
    let second = post_job_as(&app, KEY_A, &long).await;
    let third = app
        .send(
            app.client
                .post(app.url("/v1/jobs"))
                .bearer_auth(KEY_A)
                .json(&long),
        )
        .await;
    let p = third.problem(429);
    assert!(p["detail"].as_str().unwrap().contains("quota"), "{p}");
    assert_eq!(third.header("retry-after"), Some("10"));
    // With its demonstration inline: refused too, and the demonstration is not stored.
    let inline = app
        .send(
            app.client
                .post(app.url("/v1/jobs"))
                .bearer_auth(KEY_A)
                .json(&json!({"demonstration": demo(5)})),
        )
        .await;
    inline.problem(429);
    let jobs = app.get("/v1/jobs").await.json();
    assert_eq!(
        jobs["total"], 2,
        "the refused jobs were not created: {jobs}"
    );
    let demos = app.get("/v1/demonstrations").await.json();
    assert_eq!(demos["total"], 1, "no demonstration left behind: {demos}");

    // Another key's quota is its own.
    post_job_as(&app, KEY_B, &long).await;

    // A freed slot can be used again.
    let second_id = second["id"].as_str().unwrap();
    let c = app
        .send(
            app.client
                .delete(app.url(&format!("/v1/jobs/{second_id}")))
                .bearer_auth(KEY_A),
        )
        .await;
    assert!([200, 202].contains(&c.status.as_u16()), "{}", c.text);
    app.wait_status(
        second_id,
        &["cancelled"],
        &["queued", "running"],
        Duration::from_secs(60),
    )
    .await;
    post_job_as(&app, KEY_A, &long).await;
}

/// An Idempotency-Key is the key's own: another key sending the same one makes its own job (it
/// used to get the first key's job, which it could then not cancel); a retry by the same key
/// gets the job it made.
#[tokio::test]
async fn idempotency_keys_are_per_api_key() {
    let app = keyed_app().await;
    let body = json!({"demonstration": demo(6), "options": {"points": 10}});
    let send = |key: &str| {
        app.send(
            app.client
                .post(app.url("/v1/jobs"))
                .bearer_auth(key)
                .header("idempotency-key", "nightly-1")
                .json(&body),
        )
    };
    let a = send(KEY_A).await;
    assert_eq!(a.status, 202, "{}", a.text);
    let b = send(KEY_B).await;
    assert_eq!(b.status, 202, "{}", b.text);
    assert_eq!(b.header("idempotent-replayed"), None);
    assert_ne!(b.json()["id"], a.json()["id"], "another key's job");
    let again = send(KEY_A).await;
    assert_eq!(again.header("idempotent-replayed"), Some("true"));
    assert_eq!(again.json()["id"], a.json()["id"]);
}
