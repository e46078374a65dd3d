//! Demonstrations: store, get, list with paging; the error cases of a body.

mod common;

use std::time::Duration;

use common::{crossing_demo, demo, spawn_app, spawn_app_with, TestApp};
use serde_json::json;

#[tokio::test]
async fn post_get_and_list_demonstrations() {
    let app = spawn_app().await;
    let mut ids = Vec::new();
    for n in [5, 6, 7] {
        let r = app.post_json("/v1/demonstrations", &demo(n)).await;
        assert_eq!(r.status, 201, "{}", r.text);
        let body = r.json();
        assert_eq!(body["frames"], n);
        assert_eq!(body["duration"], 2.0);
        let id = body["id"].as_str().unwrap().to_string();
        assert_eq!(
            r.header("location"),
            Some(format!("/v1/demonstrations/{id}").as_str())
        );
        ids.push(id);
    }
    let one = app.get(&format!("/v1/demonstrations/{}", ids[1])).await;
    assert_eq!(one.status, 200);
    let doc = one.json();
    assert_eq!(doc["demonstration"]["frames"].as_array().unwrap().len(), 6);
    assert_eq!(
        doc["demonstration"]["frames"][2],
        demo(6)["frames"][2],
        "stored as sent"
    );

    let page = app.get("/v1/demonstrations?limit=2").await.json();
    assert_eq!(page["total"], 3);
    let got: Vec<&str> = page["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["id"].as_str().unwrap())
        .collect();
    assert_eq!(got, [ids[2].as_str(), ids[1].as_str()], "newest first");
    let rest = app.get("/v1/demonstrations?limit=2&offset=2").await.json();
    assert_eq!(rest["items"].as_array().unwrap().len(), 1);
    assert_eq!(rest["items"][0]["id"], ids[0].as_str());

    app.get("/v1/demonstrations?limit=0").await.problem(400);
    app.get("/v1/demonstrations?limit=abc").await.problem(400);
    app.get("/v1/demonstrations?color=blue").await.problem(400);
}

#[tokio::test]
async fn bad_bodies_get_problem_documents() {
    let app = spawn_app_with(|c| c.body_limit = 4096).await;
    let post = |body: &'static str, ct: &'static str| {
        app.client
            .post(app.url("/v1/demonstrations"))
            .header("content-type", ct)
            .body(body)
    };

    // Malformed JSON: 400 with line and column.
    let p = app
        .send(post("{\"frames\": [\n  {\"t\": 0.0,", "application/json"))
        .await
        .problem(400);
    assert_eq!(p["line"], 2);
    assert!(p["column"].as_u64().unwrap() > 0);

    // Well-formed but wrong: 422 with the JSON path and the frame index.
    let mut d = demo(4);
    d["frames"][2]["left"]["wrist"] = json!([0.1, 0.2]);
    let p = app.post_json("/v1/demonstrations", &d).await.problem(422);
    assert_eq!(p["path"], "frames[2].left.wrist");
    assert_eq!(p["frame"], 2);
    let mut d = demo(3);
    d["frames"][1]["right"]["colour"] = json!("red");
    let p = app.post_json("/v1/demonstrations", &d).await.problem(422);
    assert_eq!(p["frame"], 1);
    assert!(p["detail"].as_str().unwrap().contains("colour"), "{p}");
    let p = app
        .post_json("/v1/demonstrations", &json!({"name": "x"}))
        .await
        .problem(422);
    assert!(p["detail"].as_str().unwrap().contains("frames"), "{p}");

    // Unknown media type: 415.
    app.send(post("a,b\n1,2\n", "application/vnd.unknown"))
        .await
        .problem(415);
    app.send(app.client.post(app.url("/v1/demonstrations")).body("{}"))
        .await
        .problem(415);

    // Larger than the body limit: 413.
    let big = demo(200);
    assert!(big.to_string().len() > 4096);
    app.post_json("/v1/demonstrations", &big).await.problem(413);

    // Unknown id: 404.
    app.get("/v1/demonstrations/no-such-id").await.problem(404);
}

#[tokio::test]
async fn invalid_demonstrations_say_where() {
    let app = spawn_app().await;
    let mut d = demo(5);
    d["frames"][3]["left"]["wrist_quat"] = json!([2.0, 0.0, 0.0, 0.0]);
    let p = app.post_json("/v1/demonstrations", &d).await.problem(422);
    assert_eq!(p["path"], "frames[3].left.wrist_quat");
    assert_eq!(p["frame"], 3);
    let mut d = demo(5);
    d["frames"][2]["t"] = json!(0.1);
    let p = app.post_json("/v1/demonstrations", &d).await.problem(422);
    assert_eq!(p["frame"], 2, "{p}");
    let p = app
        .post_json("/v1/demonstrations", &demo(1))
        .await
        .problem(422);
    assert_eq!(p["path"], "frames");
}

async fn post_demo(app: &TestApp, doc: &serde_json::Value) -> String {
    let r = app.post_json("/v1/demonstrations", doc).await;
    assert_eq!(r.status, 201, "{}", r.text);
    r.json()["id"].as_str().unwrap().to_string()
}

async fn post_job(app: &TestApp, body: &serde_json::Value) -> String {
    let r = app.post_json("/v1/jobs", body).await;
    assert_eq!(r.status, 202, "{}", r.text);
    r.json()["id"].as_str().unwrap().to_string()
}

/// A demonstration is deleted with the finished jobs made from it, not while a job queued or running
/// uses it (409 naming the job) nor while a sign shows it; what was deleted stays deleted after a
/// restart on the same SQLite file.
#[tokio::test]
async fn deleted_demonstrations_and_their_jobs_stay_deleted_after_a_restart() {
    let mut app = spawn_app().await;
    let keep = post_demo(&app, &demo(5)).await;
    let gone = post_demo(&app, &demo(12)).await;
    let finished = post_job(
        &app,
        &json!({"demonstration_id": gone, "options": {"points": 10}}),
    )
    .await;
    let job = app.wait_job(&finished, Duration::from_secs(120)).await;
    assert_eq!(job["status"], "succeeded", "{job}");

    // Seconds of work on the one worker, so that a job on `gone` waits in the queue.
    let blocker_demo = post_demo(&app, &crossing_demo(400)).await;
    let blocker = post_job(
        &app,
        &json!({"demonstration_id": blocker_demo, "options": {"points": 400, "max_rounds": 30,
                 "joint": {"cost_tolerance": 1e-12, "max_iterations": 250}}}),
    )
    .await;
    let waiting = post_job(&app, &json!({"demonstration_id": gone})).await;
    let delete = |id: &str| {
        app.client
            .delete(app.url(&format!("/v1/demonstrations/{id}")))
    };
    let p = app.send(delete(&gone)).await.problem(409);
    assert!(
        p["detail"].as_str().unwrap().contains(&waiting),
        "names the job: {p}"
    );
    assert_eq!(
        app.get(&format!("/v1/demonstrations/{gone}")).await.status,
        200,
        "still there"
    );

    for id in [&waiting, &blocker] {
        let c = app
            .send(app.client.delete(app.url(&format!("/v1/jobs/{id}"))))
            .await;
        assert!([200, 202].contains(&c.status.as_u16()), "{}", c.text);
        let j = app.wait_job(id, Duration::from_secs(60)).await;
        assert_eq!(j["status"], "cancelled", "{j}");
    }
    let d = app.send(delete(&gone)).await;
    assert_eq!(d.status, 204, "{}", d.text);
    app.get(&format!("/v1/demonstrations/{gone}"))
        .await
        .problem(404);
    for id in [&finished, &waiting] {
        app.get(&format!("/v1/jobs/{id}")).await.problem(404);
    }
    app.get(&format!("/v1/jobs/{finished}/trajectory"))
        .await
        .problem(404);
    app.send(delete(&gone)).await.problem(404);

    // A sign's demonstration goes with its sign, not on its own.
    let hello = app.get("/v1/signs/hello").await.json();
    let p = app
        .send(delete(hello["demonstration_id"].as_str().unwrap()))
        .await
        .problem(409);
    assert!(p["detail"].as_str().unwrap().contains("sign hello"), "{p}");

    app.restart(|_| {}).await;
    app.get(&format!("/v1/demonstrations/{gone}"))
        .await
        .problem(404);
    app.get(&format!("/v1/jobs/{finished}")).await.problem(404);
    assert_eq!(
        app.get(&format!("/v1/demonstrations/{keep}")).await.status,
        200
    );
    let demos = app.get("/v1/demonstrations").await.json();
    assert_eq!(demos["total"], 2, "keep and the blocker's: {demos}");
    let jobs = app.get("/v1/jobs").await.json();
    assert_eq!(jobs["total"], 1, "the blocker's job only: {jobs}");
    assert_eq!(jobs["items"][0]["id"], blocker.as_str());
}
