//! Jobs: queue, follow (status and Server-Sent Events), cancel, get the trajectory as JSON and CSV;
//! idempotent retries; every error case as a problem document.

mod common;

use std::time::Duration;

use common::{crossing_demo, demo, read_events, spawn_app, spawn_app_with, TestApp};
use serde_json::{json, Value};

/// Options that make a job run for seconds (a 400-point solve to a 1e-12 relative cost decrease), so
/// a cancel or a shutdown lands while it runs.
static LONG_OPTIONS: std::sync::LazyLock<Value> = std::sync::LazyLock::new(
    || json!({"points": 400, "max_rounds": 30, "joint": {"cost_tolerance": 1e-12, "max_iterations": 250}}),
);

async fn post_demo(app: &TestApp, n: usize) -> String {
    post_demo_doc(app, &demo(n)).await
}

async fn post_demo_doc(app: &TestApp, doc: &Value) -> String {
    let r = app.post_json("/v1/demonstrations", doc).await;
    assert_eq!(r.status, 201, "{}", r.text);
    r.json()["id"].as_str().unwrap().to_string()
}

async fn post_job(app: &TestApp, body: &Value) -> Value {
    let r = app.post_json("/v1/jobs", body).await;
    assert_eq!(r.status, 202, "{}", r.text);
    let job = r.json();
    assert_eq!(
        r.header("location").unwrap(),
        format!("/v1/jobs/{}", job["id"].as_str().unwrap())
    );
    job
}

#[tokio::test]
async fn post_job_follow_events_get_trajectory_as_json_and_csv() {
    let app = spawn_app().await;
    let demo_id = post_demo(&app, 40).await;
    let job = post_job(&app, &json!({"demonstration_id": demo_id, "method": "dmp"})).await;
    let id = job["id"].as_str().unwrap();
    assert!(["queued", "running"].contains(&job["status"].as_str().unwrap()));

    let res = app
        .client
        .get(app.url(&format!("/v1/jobs/{id}/events")))
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), 200);
    assert!(res.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/event-stream"));
    let events = read_events(res, Duration::from_secs(600)).await;
    assert_eq!(events[0].0, "status", "starts with the job's status");
    let (last_kind, last) = events.last().unwrap();
    assert_eq!(last_kind, "status");
    let last: Value = serde_json::from_str(last).unwrap();
    assert_eq!(last["status"], "succeeded", "{last}");
    for (kind, data) in &events {
        let v: Value = serde_json::from_str(data).unwrap();
        let schema = if kind == "progress" {
            "Progress"
        } else {
            "Job"
        };
        app.spec
            .validate(
                &json!({"$ref": format!("#/components/schemas/{schema}")}),
                &v,
                "$",
            )
            .unwrap_or_else(|e| panic!("{kind} event does not match openapi.yaml: {e}"));
    }
    assert!(
        events.iter().any(|(k, _)| k == "progress"),
        "progress was reported"
    );

    // Regression: progress writes are throttled, and a finished job used to show whichever report the
    // throttle let through first rather than its last one.
    let finished = app.get(&format!("/v1/jobs/{id}")).await.json();
    assert_eq!(
        finished["progress"]["stage"], "done",
        "a finished job shows its last progress report: {finished}"
    );

    let traj = app.get(&format!("/v1/jobs/{id}/trajectory")).await;
    assert_eq!(traj.status, 200);
    let doc = traj.json();
    assert_eq!(doc["format"], "signmotion.result/v1");
    let joints = doc["joint_names"].as_array().unwrap().len();
    let times = doc["times"].as_array().unwrap().len();
    assert_eq!(joints, 26);

    let csv = app
        .send(
            app.client
                .get(app.url(&format!("/v1/jobs/{id}/trajectory")))
                .header("accept", "text/csv"),
        )
        .await;
    assert_eq!(csv.status, 200);
    assert!(csv.header("content-type").unwrap().starts_with("text/csv"));
    let lines: Vec<&str> = csv.text.lines().collect();
    assert_eq!(lines.len(), times + 1);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header[0], "time");
    assert_eq!(
        header[1..],
        doc["joint_names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j.as_str().unwrap())
            .collect::<Vec<_>>()[..]
    );
    let row: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(row.len(), joints + 1);
    assert_eq!(row[1], doc["positions"][0][0].as_f64().unwrap());

    let metrics = app.get("/metrics").await.text;
    assert!(
        metrics.contains(
            "signmotion_retarget_duration_seconds_count{method=\"dmp\",result=\"succeeded\"} 1"
        ),
        "{metrics}"
    );
}

#[tokio::test]
async fn inline_demonstration_and_idempotent_retries() {
    let app = spawn_app().await;
    let body =
        json!({"demonstration": demo(10), "robot": "yumi-inspire", "options": {"points": 20}});
    let send = |b: &Value, key: &str| {
        app.send(
            app.client
                .post(app.url("/v1/jobs"))
                .header("idempotency-key", key)
                .json(b),
        )
    };
    let first = send(&body, "retry-1").await;
    assert_eq!(first.status, 202, "{}", first.text);
    let job = first.json();
    assert_eq!(job["options"]["points"], 20);
    assert_eq!(job["method"], "dmp");
    let again = send(&body, "retry-1").await;
    assert_eq!(again.status, 202);
    assert_eq!(
        again.json()["id"],
        job["id"],
        "a retried POST returns the same job"
    );
    assert_eq!(again.header("idempotent-replayed"), Some("true"));
    let demos = app.get("/v1/demonstrations").await.json();
    assert_eq!(
        demos["total"], 1,
        "the retry stored no second demonstration"
    );
    assert_eq!(demos["items"][0]["id"], job["demonstration_id"]);

    let mut other = body.clone();
    other["options"]["points"] = json!(30);
    let p = send(&other, "retry-1").await.problem(422);
    assert_eq!(p["path"], "Idempotency-Key");
    let second = send(&other, "retry-2").await;
    assert_eq!(second.status, 202);
    assert_ne!(second.json()["id"], job["id"]);
}

#[tokio::test]
async fn job_errors_are_problem_documents() {
    let app = spawn_app_with(|c| c.body_limit = 64 * 1024).await;
    let demo_id = post_demo(&app, 5).await;

    let p = app
        .post_json("/v1/jobs", &json!({"demonstration_id": "nope"}))
        .await
        .problem(422);
    assert_eq!(p["path"], "demonstration_id");
    let p = app
        .post_json(
            "/v1/jobs",
            &json!({"demonstration_id": demo_id, "demonstration": demo(3)}),
        )
        .await
        .problem(422);
    assert!(p["detail"].as_str().unwrap().contains("exactly one"));
    app.post_json("/v1/jobs", &json!({})).await.problem(422);
    let p = app
        .post_json(
            "/v1/jobs",
            &json!({"demonstration_id": demo_id, "robot": "r2d2"}),
        )
        .await
        .problem(422);
    assert_eq!(p["path"], "robot");
    let p = app
        .post_json(
            "/v1/jobs",
            &json!({"demonstration_id": demo_id, "method": "magic"}),
        )
        .await
        .problem(422);
    assert_eq!(p["path"], "method");
    let p = app
        .post_json(
            "/v1/jobs",
            &json!({"demonstration_id": demo_id, "options": {"pointz": 3}}),
        )
        .await
        .problem(422);
    assert!(p["detail"].as_str().unwrap().contains("pointz"), "{p}");
    let mut bad = demo(6);
    bad["frames"][5]["left"]["elbow"] = json!([0.0, "x", 0.0]);
    let p = app
        .post_json("/v1/jobs", &json!({"demonstration": bad}))
        .await
        .problem(422);
    assert_eq!(p["path"], "demonstration.frames[5].left.elbow[1]");
    assert_eq!(p["frame"], 5);
    let mut bad = demo(6);
    bad["frames"][4]["t"] = json!(0.0);
    let p = app
        .post_json("/v1/jobs", &json!({"demonstration": bad}))
        .await
        .problem(422);
    assert!(
        p["path"]
            .as_str()
            .unwrap()
            .starts_with("demonstration.frames[4]"),
        "{p}"
    );
    assert_eq!(p["frame"], 4);

    let raw = |body: &'static str| {
        app.client
            .post(app.url("/v1/jobs"))
            .header("content-type", "application/json")
            .body(body)
    };
    app.send(raw("{\"demonstration_id\": ")).await.problem(400);
    app.send(app.client.post(app.url("/v1/jobs")).body("{}"))
        .await
        .problem(415);
    app.post_json("/v1/jobs", &json!({"demonstration": demo(300)}))
        .await
        .problem(413);

    for path in [
        "/v1/jobs/nope",
        "/v1/jobs/nope/trajectory",
        "/v1/jobs/nope/events",
    ] {
        app.get(path).await.problem(404);
    }
    app.send(app.client.delete(app.url("/v1/jobs/nope")))
        .await
        .problem(404);

    // A job with no trajectory yet (or a failed one): 409; an Accept we cannot serve: 406.
    let job = post_job(&app, &json!({"demonstration_id": demo_id})).await;
    let id = job["id"].as_str().unwrap();
    let t = app.get(&format!("/v1/jobs/{id}/trajectory")).await;
    if t.status != 200 {
        t.problem(409);
    }
    app.send(
        app.client
            .get(app.url(&format!("/v1/jobs/{id}/trajectory")))
            .header("accept", "image/png"),
    )
    .await
    .problem(406);
}

#[tokio::test]
async fn a_full_queue_answers_503_with_retry_after() {
    let app = spawn_app_with(|c| c.queue_size = 0).await;
    let demo_id = post_demo(&app, 5).await;
    let r = app
        .post_json("/v1/jobs", &json!({"demonstration_id": demo_id}))
        .await;
    r.problem(503);
    assert_eq!(r.header("retry-after"), Some("5"));
    let r = app.get("/v1/signs/hello/trajectory").await;
    r.problem(503);
    assert!(r.header("retry-after").is_some());
}

#[tokio::test]
async fn cancelled_jobs_end_cancelled_queued_or_running() {
    let app = spawn_app().await;
    // Hands that pass through each other at 400 path points, solved to a tight tolerance: seconds of
    // work, so the cancel lands while it runs.
    let demo_id = post_demo_doc(&app, &crossing_demo(400)).await;
    let long = json!({"demonstration_id": demo_id, "options": LONG_OPTIONS.clone()});
    let running = post_job(&app, &long).await;
    let queued = post_job(&app, &long).await;
    let rid = running["id"].as_str().unwrap();
    let qid = queued["id"].as_str().unwrap();

    // The second waits behind the first (one worker): cancelled at once.
    let c = app
        .send(app.client.delete(app.url(&format!("/v1/jobs/{qid}"))))
        .await;
    assert_eq!(c.status, 200, "{}", c.text);
    assert_eq!(c.json()["status"], "cancelled");

    // The first: wait until it runs (it must not finish first), then cancel; it stops at its next
    // check.
    app.wait_status(rid, &["running"], &["queued"], Duration::from_secs(60))
        .await;
    let c = app
        .send(app.client.delete(app.url(&format!("/v1/jobs/{rid}"))))
        .await;
    assert_eq!(c.status, 202, "{}", c.text);
    assert_eq!(c.json()["cancel_requested"], true);
    let done = app.wait_job(rid, Duration::from_secs(60)).await;
    assert_eq!(done["status"], "cancelled", "{done}");
    app.get(&format!("/v1/jobs/{rid}/trajectory"))
        .await
        .problem(409);
    // A finished job is removed by a DELETE, with its result.
    let d = app
        .send(app.client.delete(app.url(&format!("/v1/jobs/{rid}"))))
        .await;
    assert_eq!(d.status, 204, "{}", d.text);
    app.get(&format!("/v1/jobs/{rid}")).await.problem(404);
    app.send(app.client.delete(app.url(&format!("/v1/jobs/{rid}"))))
        .await
        .problem(404);
    assert_eq!(
        app.get("/v1/jobs").await.json()["total"],
        1,
        "the other job stays"
    );
}

#[tokio::test]
async fn shutdown_ends_event_streams_and_requeues_running_jobs() {
    let mut app = spawn_app().await;
    let demo_id = post_demo_doc(&app, &crossing_demo(400)).await;
    let job = post_job(
        &app,
        &json!({"demonstration_id": demo_id, "options": LONG_OPTIONS.clone()}),
    )
    .await;
    let id = job["id"].as_str().unwrap().to_string();
    let res = app
        .client
        .get(app.url(&format!("/v1/jobs/{id}/events")))
        .send()
        .await
        .unwrap();
    app.wait_status(&id, &["running"], &["queued"], Duration::from_secs(60))
        .await;
    let server = app.server.take().unwrap();
    let stopping = tokio::spawn(server.stop());
    let events = read_events(res, Duration::from_secs(30)).await;
    assert!(!events.is_empty());
    stopping.await.unwrap().unwrap();
    app.restart(|_| {}).await;
    // Re-queued at shutdown and run again after the restart: seeing it run again is the proof;
    // running the long job to its end again would only cost minutes. Then cancelled. A graceful
    // re-queue gives its attempt back (#16): the run after the restart is its first attempt still,
    // so restarts of a healthy service never use up a healthy job's attempts.
    let j = app
        .wait_status(&id, &["running"], &["queued"], Duration::from_secs(60))
        .await;
    assert_eq!(
        j["attempts"], 1,
        "re-queued at shutdown (the attempt given back), run again after the restart: {j}"
    );
    let c = app
        .send(app.client.delete(app.url(&format!("/v1/jobs/{id}"))))
        .await;
    assert_eq!(c.status, 202, "{}", c.text);
    let j = app.wait_job(&id, Duration::from_secs(60)).await;
    assert_eq!(j["status"], "cancelled", "{j}");
}

#[tokio::test]
async fn jobs_are_listed_newest_first_and_filtered_by_status() {
    let app = spawn_app().await;
    let demo_id = post_demo(&app, 10).await;
    let body = json!({"demonstration_id": demo_id, "options": {"points": 10}});
    let a = post_job(&app, &body).await;
    let b = post_job(&app, &body).await;
    let (a, b) = (a["id"].as_str().unwrap(), b["id"].as_str().unwrap());
    app.wait_job(a, Duration::from_secs(120)).await;
    app.wait_job(b, Duration::from_secs(120)).await;

    let all = app.get("/v1/jobs").await.json();
    assert_eq!(all["total"], 2, "{all}");
    assert_eq!(all["items"][0]["id"], b, "newest first");
    assert_eq!(all["items"][1]["id"], a);
    let page = app.get("/v1/jobs?limit=1&offset=1").await.json();
    assert_eq!(page["items"].as_array().unwrap().len(), 1);
    assert_eq!(page["items"][0]["id"], a);
    let done = app.get("/v1/jobs?status=succeeded").await.json();
    assert_eq!(done["total"], 2, "{done}");
    let none = app.get("/v1/jobs?status=queued").await.json();
    assert_eq!(none["total"], 0, "{none}");
    app.get("/v1/jobs?status=finished").await.problem(400);
    app.get("/v1/jobs?limit=0").await.problem(400);
}

/// What reading a demonstration assumed reaches everything that rests on it: the stored
/// demonstration's summary, the job resource and its status events, and the result document.
#[tokio::test]
async fn warnings_reach_the_demonstration_the_job_its_events_and_the_result() {
    let app = spawn_app().await;
    // The test demonstration's elbows do not move; without its recorded shoulders, the shoulder
    // cannot be fitted and is placed by the fallback: one warning per arm.
    let mut doc = demo(20);
    for f in doc["frames"].as_array_mut().unwrap() {
        for side in ["left", "right"] {
            f[side].as_object_mut().unwrap().remove("shoulder");
        }
    }
    let r = app.post_json("/v1/demonstrations", &doc).await;
    assert_eq!(r.status, 201, "{}", r.text);
    let summary = r.json();
    let codes = |w: &Value| -> Vec<String> {
        w.as_array()
            .unwrap()
            .iter()
            .map(|w| w["code"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(
        codes(&summary["warnings"]),
        ["shoulder_fallback", "shoulder_fallback"]
    );
    let id = summary["id"].as_str().unwrap();
    let job = post_job(&app, &json!({"demonstration_id": id})).await;
    assert_eq!(
        job["warnings"], summary["warnings"],
        "the job says it at once"
    );
    let job_id = job["id"].as_str().unwrap();
    let res = app
        .client
        .get(app.url(&format!("/v1/jobs/{job_id}/events")))
        .send()
        .await
        .unwrap();
    let events = read_events(res, Duration::from_secs(600)).await;
    let statuses: Vec<Value> = events
        .iter()
        .filter(|(k, _)| k == "status")
        .map(|(_, v)| serde_json::from_str(v).unwrap())
        .collect();
    assert!(statuses.len() >= 2, "{events:?}");
    for s in statuses {
        assert_eq!(
            s["warnings"], summary["warnings"],
            "every status event carries them"
        );
    }
    let result = app
        .get(&format!("/v1/jobs/{job_id}/trajectory"))
        .await
        .json();
    assert_eq!(
        result["warnings"], summary["warnings"],
        "and the result document"
    );
    // A demonstration without warnings has an empty list, and its result none.
    let plain = post_demo(&app, 20).await;
    let job = post_job(&app, &json!({"demonstration_id": plain})).await;
    assert_eq!(job["warnings"], json!([]));
}

/// Options outside their bounds are refused when the job is submitted (422 naming the field), not
/// accepted and failed later; none of them creates a job. (Issue #16 row 5; `points` 1e9 once
/// aborted the process on allocation, row 1.)
#[tokio::test]
async fn out_of_bounds_options_are_refused_at_the_door() {
    let app = spawn_app().await;
    let demo_id = post_demo(&app, 5).await;
    for (options, path) in [
        (json!({"points": 0}), "options.points"),
        (json!({"points": 1_000_000_000u64}), "options.points"),
        (json!({"max_rounds": 0}), "options.max_rounds"),
        (json!({"max_rounds": 1_000_000}), "options.max_rounds"),
        (json!({"safety_margin": -1.0}), "options.safety_margin"),
        (json!({"max_frames": 1}), "options.max_frames"),
        (
            json!({"joint": {"wrist_position": -1.0}}),
            "options.joint.wrist_position",
        ),
        (
            json!({"joint": {"max_iterations": 0}}),
            "options.joint.max_iterations",
        ),
    ] {
        for method in ["dmp", "pure-ik"] {
            let p = app
                .post_json(
                    "/v1/jobs",
                    &json!({"demonstration_id": demo_id, "method": method, "options": options}),
                )
                .await
                .problem(422);
            assert_eq!(p["path"], path, "{method} {options}: {p}");
        }
    }
    let jobs = app.get("/v1/jobs").await.json();
    assert_eq!(jobs["total"], 0, "no job was created: {jobs}");
}

/// Options each within its bounds may still multiply to hours of work (issue #16 row 3: 5000
/// points, the most rounds, passes and iterations): a job asking for more path-point iterations
/// than the service's ceiling (`--max-work`) is refused at submission, naming the ceiling; the
/// same options under a raised ceiling are accepted, and the defaults pass the default ceiling.
#[tokio::test]
async fn a_job_asking_for_more_work_than_the_ceiling_is_refused_at_the_door() {
    let heavy = json!({"points": 5000, "max_rounds": 100,
        "joint": {"max_iterations": 10000, "dense_passes": 20, "cost_tolerance": 1e-300}});
    let app = spawn_app().await;
    let demo_id = post_demo(&app, 5).await;
    for method in ["dmp", "pure-ik"] {
        let p = app
            .post_json(
                "/v1/jobs",
                &json!({"demonstration_id": demo_id, "method": method, "options": heavy}),
            )
            .await
            .problem(422);
        assert_eq!(p["path"], "options", "{method}: {p}");
        let detail = p["detail"].as_str().unwrap_or_default();
        assert!(
            detail.contains("100000000000") && detail.contains("20000000"),
            "the work asked for and the ceiling: {p}"
        );
    }
    let jobs = app.get("/v1/jobs").await.json();
    assert_eq!(jobs["total"], 0, "no job was created: {jobs}");
    // The defaults are well within the default ceiling.
    post_job(&app, &json!({"demonstration_id": demo_id})).await;

    // A ceiling is the operator's: lowered, it refuses the defaults (50 × 10 × 6 × 60 = 180,000).
    let strict = spawn_app_with(|c| c.max_work = 100_000).await;
    let demo_id = post_demo(&strict, 5).await;
    let p = strict
        .post_json("/v1/jobs", &json!({"demonstration_id": demo_id}))
        .await
        .problem(422);
    assert!(
        p["detail"].as_str().unwrap_or_default().contains("180000"),
        "{p}"
    );
    post_job(
        &strict,
        &json!({"demonstration_id": demo_id, "options": {"points": 20}}),
    )
    .await;
}

/// A job still running when its wall-clock budget (`--job-timeout`) is spent is stopped through the
/// observer, as a cancel stops it, and ends failed saying why; it is not re-queued.
#[tokio::test]
async fn a_job_over_its_time_budget_ends_failed_saying_so() {
    let app = spawn_app_with(|c| c.job_timeout = 1).await;
    // Seconds of dmp work (400 path points to a tight tolerance) against a 1 s budget.
    let demo_id = post_demo_doc(&app, &crossing_demo(400)).await;
    let job = post_job(
        &app,
        &json!({"demonstration_id": demo_id, "method": "dmp", "options": LONG_OPTIONS.clone()}),
    )
    .await;
    let id = job["id"].as_str().unwrap();
    let done = app.wait_job(id, Duration::from_secs(60)).await;
    assert_eq!(done["status"], "failed", "{done}");
    assert_eq!(done["error"]["title"], "Time budget exceeded", "{done}");
    assert!(
        done["error"]["detail"]
            .as_str()
            .unwrap()
            .contains("exceeded its time budget of 1 s"),
        "{done}"
    );
    assert_eq!(done["cancel_requested"], false);
    assert_eq!(done["attempts"], 1, "not run again: {done}");
    let p = app
        .get(&format!("/v1/jobs/{id}/trajectory"))
        .await
        .problem(409);
    assert!(p["detail"].as_str().unwrap().contains("time budget"), "{p}");
    let metrics = app.get("/metrics").await.text;
    assert!(
        metrics.contains(
            "signmotion_retarget_duration_seconds_count{method=\"dmp\",result=\"failed\"} 1"
        ),
        "{metrics}"
    );
}
