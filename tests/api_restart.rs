//! A restart loses nothing: the real binary is killed with SIGKILL while jobs are queued and running,
//! started again on the same data folder, and finishes all of them and still serves every demonstration;
//! SIGTERM during a long job ends the process within 5 s and the job runs again at the next start.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::{crossing_demo, demo, spawn_binary, wait_for_status};
use serde_json::{json, Value};

async fn get(client: &reqwest::Client, url: String) -> Value {
    client.get(url).send().await.unwrap().json().await.unwrap()
}

#[tokio::test]
async fn sigkill_with_jobs_queued_and_running_then_restart_finishes_them() {
    let dir = tempfile::tempdir().unwrap();
    let client = reqwest::Client::new();
    let mut server = spawn_binary(dir.path(), &["--workers", "1"]);
    let mut demos = Vec::new();
    let mut jobs = Vec::new();
    for i in 0..4 {
        let d: Value = client
            .post(format!("{}/v1/demonstrations", server.base))
            .json(&demo(30 + i))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        let id = d["id"].as_str().unwrap().to_string();
        let res = client
            .post(format!("{}/v1/jobs", server.base))
            .json(&json!({"demonstration_id": id, "options": {"points": 60}}))
            .send()
            .await
            .unwrap();
        assert_eq!(res.status(), 202);
        let job: Value = res.json().await.unwrap();
        demos.push(id);
        jobs.push(job["id"].as_str().unwrap().to_string());
    }
    // Wait until the first runs, then kill while the others are queued.
    let url = format!("{}/v1/jobs/{}", server.base, jobs[0]);
    let every = Duration::from_millis(10);
    wait_for_status(
        || get(&client, url.clone()),
        &["running"],
        &["queued"],
        every,
        3000,
    )
    .await;
    let statuses: Vec<String> = {
        let mut v = Vec::new();
        for id in &jobs {
            v.push(
                get(&client, format!("{}/v1/jobs/{id}", server.base)).await["status"]
                    .as_str()
                    .unwrap()
                    .to_string(),
            );
        }
        v
    };
    assert!(statuses.iter().any(|s| s == "queued"), "{statuses:?}");
    server.child.kill().unwrap(); // SIGKILL
    server.child.wait().unwrap();

    let mut server = spawn_binary(dir.path(), &["--workers", "2"]);
    for id in &jobs {
        let url = format!("{}/v1/jobs/{id}", server.base);
        let (want, passing) = (&["succeeded"], &["queued", "running"]);
        let every = Duration::from_millis(100);
        wait_for_status(|| get(&client, url.clone()), want, passing, every, 6000).await;
        let t = client
            .get(format!("{}/v1/jobs/{id}/trajectory", server.base))
            .send()
            .await
            .unwrap();
        assert_eq!(t.status(), 200);
    }
    let first = get(&client, format!("{}/v1/jobs/{}", server.base, jobs[0])).await;
    assert_eq!(
        first["attempts"], 2,
        "the job running at the kill ran again"
    );
    for id in &demos {
        let d = client
            .get(format!("{}/v1/demonstrations/{id}", server.base))
            .send()
            .await
            .unwrap();
        assert_eq!(d.status(), 200);
    }
    server.child.kill().unwrap();
    server.child.wait().unwrap();
}

/// The same without retargeting: what was accepted before a SIGKILL is still there after it.
#[tokio::test]
async fn sigkill_loses_no_accepted_demonstration() {
    let dir = tempfile::tempdir().unwrap();
    let client = reqwest::Client::new();
    let mut server = spawn_binary(dir.path(), &[]);
    let mut ids = Vec::new();
    for i in 0..5 {
        let d: Value = client
            .post(format!("{}/v1/demonstrations", server.base))
            .json(&demo(5 + i))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        ids.push(d["id"].as_str().unwrap().to_string());
    }
    server.child.kill().unwrap();
    server.child.wait().unwrap();
    let mut server = spawn_binary(dir.path(), &[]);
    let page = get(
        &client,
        format!("{}/v1/demonstrations?limit=100", server.base),
    )
    .await;
    assert_eq!(page["total"], 5);
    for (i, id) in ids.iter().enumerate() {
        let d = get(&client, format!("{}/v1/demonstrations/{id}", server.base)).await;
        assert_eq!(d["frames"], 5 + i);
    }
    server.child.kill().unwrap();
    server.child.wait().unwrap();
}

/// `docker stop` sends SIGTERM and kills 10 s later: the process ends by itself within 5 s of the
/// signal even while a long dmp job runs, and that job is re-queued, not lost, not left running; the
/// next start runs it again.
#[tokio::test]
async fn sigterm_during_a_long_job_exits_within_5_s_and_the_job_runs_again() {
    let dir = tempfile::tempdir().unwrap();
    let client = reqwest::Client::new();
    let mut server = spawn_binary(dir.path(), &["--workers", "1"]);
    // Seconds of dmp work: hands passing through each other at 400 path points, to a tight tolerance.
    let d: Value = client
        .post(format!("{}/v1/demonstrations", server.base))
        .json(&crossing_demo(400))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let options = json!({"points": 400, "max_rounds": 30,
        "joint": {"cost_tolerance": 1e-12, "max_iterations": 250}});
    let res = client
        .post(format!("{}/v1/jobs", server.base))
        .json(&json!({"demonstration_id": d["id"], "method": "dmp", "options": options}))
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), 202);
    let job: Value = res.json().await.unwrap();
    let id = job["id"].as_str().unwrap().to_string();
    let url = format!("{}/v1/jobs/{id}", server.base);
    let every = Duration::from_millis(10);
    wait_for_status(
        || get(&client, url.clone()),
        &["running"],
        &["queued"],
        every,
        3000,
    )
    .await;
    // Well into the solve.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let running = get(&client, url.clone()).await;
    assert_eq!(running["status"], "running", "still running: {running}");

    let pid = server.child.id().to_string();
    let sent = Instant::now();
    let killed = Command::new("kill").args(["-TERM", &pid]).status().unwrap();
    assert!(killed.success());
    let status = loop {
        if let Some(s) = server.child.try_wait().unwrap() {
            break s;
        }
        if sent.elapsed() > Duration::from_secs(5) {
            server.child.kill().unwrap();
            server.child.wait().unwrap();
            panic!("still alive 5 s after SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(status.success(), "a clean exit after SIGTERM: {status:?}");
    eprintln!("exited {:?} after SIGTERM", sent.elapsed());

    let mut server = spawn_binary(dir.path(), &["--workers", "1"]);
    let url = format!("{}/v1/jobs/{id}", server.base);
    let after = get(&client, url.clone()).await;
    assert!(
        after["status"] == "queued" || after["status"] == "running",
        "re-queued by the shutdown: {after}"
    );
    // The new process runs it again, and it is live there: a cancel ends it. The SIGTERM's re-queue
    // gave its attempt back (#16), so this run is its first attempt again.
    let given_back = if after["status"] == "queued" { 0 } else { 1 };
    assert_eq!(
        after["attempts"], given_back,
        "the attempt given back: {after}"
    );
    let mut again = Value::Null;
    for _ in 0..3000 {
        again = get(&client, url.clone()).await;
        if again["status"] == "running" && again["attempts"] == 1 {
            break;
        }
        assert!(
            again["status"] == "queued" || again["status"] == "running",
            "{again}"
        );
        tokio::time::sleep(every).await;
    }
    assert_eq!(again["attempts"], 1, "run again after the restart: {again}");
    let del = client.delete(url.clone()).send().await.unwrap();
    assert_eq!(del.status(), 202);
    wait_for_status(
        || get(&client, url.clone()),
        &["cancelled"],
        &["running"],
        every,
        3000,
    )
    .await;
    server.child.kill().unwrap();
    server.child.wait().unwrap();
}
