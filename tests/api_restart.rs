//! A restart loses nothing: the real binary is killed with SIGKILL while jobs are queued and running,
//! started again on the same data folder, and finishes all of them and still serves every demonstration.

mod common;

use std::time::Duration;

use common::{demo, spawn_binary, wait_for_status};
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
