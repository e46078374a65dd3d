//! The sign dictionary: built-in signs loaded on first start, browsing, search, filters, paging; writes
//! with an API key; a sign's trajectory computed once and then served from the store.

mod common;

use std::time::Duration;

use common::{sign, spawn_app, spawn_app_with};
use serde_json::{json, Value};

/// The built-in sign files (what the build embeds).
fn builtin_files() -> usize {
    std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/signs"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "json")
        })
        .count()
}

fn slugs(page: &Value) -> Vec<String> {
    page["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["slug"].as_str().unwrap().to_string())
        .collect()
}

#[tokio::test]
async fn builtin_dictionary_browse_search_filter_page() {
    let app = spawn_app().await;
    let n = builtin_files();
    assert!(n >= 12, "the dictionary ships at least 12 signs, found {n}");
    let all = app.get("/v1/signs?limit=100").await.json();
    assert_eq!(all["total"], n as u64, "every built-in sign is loaded");
    let names = slugs(&all);
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(names, sorted, "listed by slug");
    for s in all["items"].as_array().unwrap() {
        assert_eq!(s["builtin"], true);
        assert!(!s["provenance"].as_str().unwrap().is_empty());
        assert!(!s["gloss"].as_str().unwrap().is_empty());
    }
    let two = all["items"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["tags"].as_array().unwrap().contains(&json!("two-handed")))
        .count();
    assert!(two >= 3, "several two-handed signs");

    // Search by text (case-insensitive, in gloss and meaning).
    let found = app.get("/v1/signs?q=THANK").await.json();
    assert!(slugs(&found).contains(&"thank-you".to_string()), "{found}");
    assert!(slugs(&found).len() < n);
    let none = app.get("/v1/signs?q=zzzz-no-such-sign").await.json();
    assert_eq!(none["total"], 0);
    // A NUL ended SQLite's LIKE pattern, so `%00` matched every sign: control characters are
    // refused, as are terms longer than any field.
    let p = app.get("/v1/signs?q=%00").await.problem(400);
    assert!(p["detail"].as_str().unwrap().contains("control"), "{p}");
    app.get(&format!("/v1/signs?q={}", "x".repeat(201)))
        .await
        .problem(400);

    // Filter by tag and language.
    let tagged = app.get("/v1/signs?tag=two-handed&limit=100").await.json();
    assert_eq!(tagged["total"], two as u64);
    for s in tagged["items"].as_array().unwrap() {
        assert!(s["tags"].as_array().unwrap().contains(&json!("two-handed")));
    }
    let lang = all["items"][0]["language"].as_str().unwrap().to_lowercase();
    let by_lang = app
        .get(&format!("/v1/signs?language={lang}&limit=100"))
        .await
        .json();
    assert!(by_lang["total"].as_u64().unwrap() >= 1);
    assert_eq!(
        app.get("/v1/signs?language=xx-none").await.json()["total"],
        0
    );

    // Paging: two pages make the whole.
    let p1 = app.get("/v1/signs?limit=5").await.json();
    let p2 = app.get("/v1/signs?limit=5&offset=5").await.json();
    assert_eq!(slugs(&p1), names[..5]);
    assert_eq!(slugs(&p2), names[5..10.min(n)]);
    app.get("/v1/signs?limit=500").await.problem(400);

    // One sign with its demonstration.
    let one = app.get(&format!("/v1/signs/{}", names[0])).await;
    assert_eq!(one.status, 200);
    assert!(
        one.json()["demonstration"]["frames"]
            .as_array()
            .unwrap()
            .len()
            >= 2
    );
    app.get("/v1/signs/no-such-sign").await.problem(404);
}

#[tokio::test]
async fn writes_are_refused_without_configured_keys() {
    let app = spawn_app().await;
    let r = app
        .send(
            app.client
                .post(app.url("/v1/signs"))
                .bearer_auth("anything")
                .json(&sign("x1", "X", "ASL", &[])),
        )
        .await;
    r.problem(403);
    app.send(
        app.client
            .delete(app.url("/v1/signs/hello"))
            .bearer_auth("anything"),
    )
    .await
    .problem(403);
    assert_eq!(app.get("/v1/signs/hello").await.status, 200, "still there");
}

#[tokio::test]
async fn writes_need_the_right_key_and_deleted_builtins_stay_deleted() {
    let key = "team-secret-1";
    let mut app = spawn_app_with(|c| c.api_keys = vec![key.into(), "other-key".into()]).await;
    let body = sign("wave-test", "WAVE-TEST", "DGS", &["test", "one-handed"]);
    let post = |k: Option<&str>| {
        let r = app.client.post(app.url("/v1/signs")).json(&body);
        match k {
            Some(k) => r.bearer_auth(k),
            None => r,
        }
    };
    let r = app.send(post(None)).await;
    r.problem(401);
    assert_eq!(r.header("www-authenticate"), Some("Bearer"));
    app.send(post(Some("wrong"))).await.problem(401);
    let created = app.send(post(Some(key))).await;
    assert_eq!(created.status, 201, "{}", created.text);
    assert_eq!(created.header("location"), Some("/v1/signs/wave-test"));
    assert_eq!(created.json()["builtin"], false);
    app.send(post(Some(key))).await.problem(409);

    // X-API-Key works too; PUT replaces.
    let mut changed = body.clone();
    changed["meaning"] = json!("changed meaning");
    let put = app
        .send(
            app.client
                .put(app.url("/v1/signs/wave-test"))
                .header("x-api-key", "other-key")
                .json(&changed),
        )
        .await;
    assert_eq!(put.status, 200, "{}", put.text);
    let got = app.get("/v1/signs/wave-test").await.json();
    assert_eq!(got["meaning"], "changed meaning");
    // The scheme name is case-insensitive (RFC 9110): `bearer` is `Bearer`.
    let put = app
        .send(
            app.client
                .put(app.url("/v1/signs/wave-test"))
                .header("authorization", format!("bearer {key}"))
                .json(&changed),
        )
        .await;
    assert_eq!(put.status, 200, "{}", put.text);
    assert_eq!(app.get("/v1/signs?language=dgs").await.json()["total"], 1);

    // Texts have bounded lengths and no control characters.
    for (field, value) in [
        ("gloss", json!("G".repeat(100_000))),
        ("meaning", json!("a\u{0}b")),
        ("description", json!("d".repeat(10_001))),
    ] {
        let mut long = body.clone();
        long["slug"] = json!("long-test");
        long[field] = value;
        let p = app
            .send(
                app.client
                    .post(app.url("/v1/signs"))
                    .bearer_auth(key)
                    .json(&long),
            )
            .await
            .problem(422);
        assert_eq!(p["path"], field, "{p}");
    }

    // Bad entries say where.
    let mut bad = body.clone();
    bad["slug"] = json!("Not A Slug");
    let p = app
        .send(
            app.client
                .post(app.url("/v1/signs"))
                .bearer_auth(key)
                .json(&bad),
        )
        .await
        .problem(422);
    assert_eq!(p["path"], "slug");
    let mut bad = sign("bad-demo", "BAD", "ASL", &[]);
    bad["demonstration"]["frames"][4]["right"]["wrist_quat"] = json!([0.0, 0.0, 0.0, 3.0]);
    let p = app
        .send(
            app.client
                .post(app.url("/v1/signs"))
                .bearer_auth(key)
                .json(&bad),
        )
        .await
        .problem(422);
    assert_eq!(p["path"], "demonstration.frames[4].right.wrist_quat");
    assert_eq!(p["frame"], 4);
    let mut bad = body.clone();
    bad["slug"] = json!("elsewhere");
    app.send(
        app.client
            .put(app.url("/v1/signs/wave-test"))
            .bearer_auth(key)
            .json(&bad),
    )
    .await
    .problem(422);

    // Delete a built-in and a new one.
    let del = app
        .send(
            app.client
                .delete(app.url("/v1/signs/hello"))
                .bearer_auth(key),
        )
        .await;
    assert_eq!(del.status, 204);
    app.send(
        app.client
            .delete(app.url("/v1/signs/hello"))
            .bearer_auth(key),
    )
    .await
    .problem(404);
    app.get("/v1/signs/hello").await.problem(404);

    app.restart(|c| c.api_keys = vec![key.into()]).await;
    app.get("/v1/signs/hello").await.problem(404);
    assert_eq!(
        app.get("/v1/signs/wave-test").await.json()["meaning"],
        "changed meaning"
    );
    assert_eq!(
        app.get("/v1/signs?limit=100").await.json()["total"],
        builtin_files() as u64
    );
}

#[tokio::test]
async fn sign_trajectory_is_computed_once_then_served_from_the_store() {
    let app = spawn_app().await;
    let first = app.get("/v1/signs/more/trajectory").await;
    assert_eq!(first.status, 202, "{}", first.text);
    let job = first.json();
    let location = first.header("location").unwrap().to_string();
    assert_eq!(
        location,
        format!("/v1/jobs/{}", job["id"].as_str().unwrap())
    );
    assert_eq!(job["sign"], "more");
    // Asked again while computing: the same job.
    let again = app.get("/v1/signs/more/trajectory").await;
    if again.status == 202 {
        assert_eq!(again.json()["id"], job["id"]);
    }
    let done = app
        .wait_job(job["id"].as_str().unwrap(), Duration::from_secs(600))
        .await;
    assert_eq!(done["status"], "succeeded", "{done}");
    let traj = app.get("/v1/signs/more/trajectory").await;
    assert_eq!(traj.status, 200);
    let doc = traj.json();
    assert_eq!(doc["robot"], "yumi-inspire");
    assert_eq!(doc["method"], "dmp");
    let csv = app
        .send(
            app.client
                .get(app.url("/v1/signs/more/trajectory"))
                .header("accept", "text/csv"),
        )
        .await;
    assert_eq!(csv.status, 200);
    assert!(csv.text.starts_with("time,"));
    // Its job holds the cached trajectory: not deleted by a DELETE of the job.
    let p = app
        .send(
            app.client
                .delete(app.url(&format!("/v1/jobs/{}", job["id"].as_str().unwrap()))),
        )
        .await
        .problem(409);
    assert!(p["detail"].as_str().unwrap().contains("sign more"), "{p}");
    // Served from the store: no new job.
    let jobs_after = app.get("/metrics").await.text;
    assert!(
        jobs_after.contains("signmotion_jobs{status=\"succeeded\"} 1\n"),
        "{jobs_after}"
    );
    app.get("/v1/signs/more/trajectory?method=nonsense")
        .await
        .problem(400);
    app.get("/v1/signs/more/trajectory?robot=no-such-robot")
        .await
        .problem(400);
    app.get("/v1/signs/no-such-sign/trajectory")
        .await
        .problem(404);
}
