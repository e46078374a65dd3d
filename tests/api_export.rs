//! `GET /v1/jobs/{id}/trajectory` in the outputs a robot can run, for a dictionary sign computed by
//! the real service: every `format` (and its `Accept` type), `rate`, `group`, and the bad values of
//! each parameter as problem documents naming it.

mod common;

use std::time::Duration;

use common::{spawn_app, TestApp};
use serde_json::Value;

/// Computes the dictionary sign `slug` and returns its job's trajectory path (from the sign's
/// `Content-Location`).
async fn sign_job(app: &TestApp, slug: &str) -> String {
    let first = app.get(&format!("/v1/signs/{slug}/trajectory")).await;
    assert_eq!(first.status, 202, "{}", first.text);
    let id = first.json()["id"].as_str().unwrap().to_string();
    let done = app.wait_job(&id, Duration::from_secs(600)).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    let again = app.get(&format!("/v1/signs/{slug}/trajectory")).await;
    assert_eq!(again.status, 200);
    let path = format!("/v1/jobs/{id}/trajectory");
    assert_eq!(again.header("content-location"), Some(path.as_str()));
    path
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The `time_from_start` of each JointTrajectory point, in seconds.
fn times_from_start(points: &[Value]) -> Vec<f64> {
    points
        .iter()
        .map(|p| {
            p["time_from_start"]["sec"].as_f64().unwrap()
                + p["time_from_start"]["nanosec"].as_f64().unwrap() * 1e-9
        })
        .collect()
}

fn assert_increasing(times: &[f64]) {
    assert!(times.len() > 2);
    assert!(
        times.windows(2).all(|w| w[1] > w[0]),
        "times strictly increasing"
    );
}

async fn bytes(
    app: &TestApp,
    path: &str,
    accept: Option<&str>,
) -> (u16, reqwest::header::HeaderMap, Vec<u8>) {
    let mut req = app.client.get(app.url(path));
    if let Some(a) = accept {
        req = req.header("accept", a);
    }
    let res = req.send().await.unwrap();
    let status = res.status().as_u16();
    let headers = res.headers().clone();
    (status, headers, res.bytes().await.unwrap().to_vec())
}

/// The entries of a stored zip (names and contents), read from its central directory.
fn unzip(b: &[u8]) -> Vec<(String, String)> {
    let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]) as usize;
    let u32_at = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap()) as usize;
    let eocd = b.len() - 22;
    assert_eq!(u32_at(eocd), 0x0605_4b50);
    let mut cd = u32_at(eocd + 16);
    (0..u16_at(eocd + 10))
        .map(|_| {
            let size = u32_at(cd + 20);
            let nlen = u16_at(cd + 28);
            let off = u32_at(cd + 42);
            let name = String::from_utf8(b[cd + 46..cd + 46 + nlen].to_vec()).unwrap();
            let start = off + 30 + u16_at(off + 26) + u16_at(off + 28);
            cd += 46 + nlen;
            (
                name,
                String::from_utf8(b[start..start + size].to_vec()).unwrap(),
            )
        })
        .collect()
}

#[tokio::test]
async fn a_dictionary_sign_in_every_output_format() {
    let app = spawn_app().await;
    let path = sign_job(&app, "hello").await;
    let result = app.get(&path).await.json();
    assert_eq!(result["format"], "signmotion.result/v1");
    let path_times = numbers(&result["times"]);
    let duration = path_times.last().unwrap() - path_times[0];
    let names: Vec<String> = result["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap().to_string())
        .collect();
    let robot = app.get("/v1/robots/yumi-inspire").await.json();
    let vlim: Vec<f64> = robot["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["velocity"].as_f64().unwrap())
        .collect();

    // json with a rate: the samples, on the 250 Hz grid, within the velocity limits, at rest at the ends.
    let r = app.get(&format!("{path}?format=json&rate=250")).await;
    assert_eq!(r.status, 200, "{}", r.text);
    let s = r.json();
    assert_eq!(s["format"], "signmotion.sampled/v1");
    let times = numbers(&s["times"]);
    assert_increasing(&times);
    assert!((times[1] - 0.004).abs() < 1e-12);
    let scale = s["time_scale"].as_f64().unwrap();
    assert!(scale >= 1.0);
    assert_eq!(
        r.header("x-signmotion-time-scale")
            .unwrap()
            .parse::<f64>()
            .unwrap(),
        scale
    );
    assert_eq!(r.header("x-signmotion-rate"), Some("250"));
    assert!((times.last().unwrap() - duration * scale).abs() < 1e-9);
    let vel = s["velocities"].as_array().unwrap();
    let pos = s["positions"].as_array().unwrap();
    for (i, row) in vel.iter().enumerate() {
        for (j, v) in numbers(row).iter().enumerate() {
            assert!(
                v.abs() <= vlim[j] * (1.0 + 1e-9),
                "{} at sample {i}: {v}",
                names[j]
            );
        }
    }
    // Velocities agree with the positions' central differences (within 2 % of the joint's peak;
    // for a shape-preserving (C1) joint, across a path point, within Taylor's bound h max|a| / 2).
    let knots = numbers(&s["knot_times"]);
    let acc = s["accelerations"].as_array().unwrap();
    for j in 0..names.len() {
        let c1 = s["shape_preserving"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n == names[j].as_str());
        let amax = acc
            .iter()
            .fold(0.0f64, |m, r| m.max(r[j].as_f64().unwrap().abs()));
        let p: Vec<f64> = pos.iter().map(|r| r[j].as_f64().unwrap()).collect();
        let v: Vec<f64> = vel.iter().map(|r| r[j].as_f64().unwrap()).collect();
        let peak = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 1..p.len() - 1 {
            let fd = (p[i + 1] - p[i - 1]) / (times[i + 1] - times[i - 1]);
            if c1 && knots.iter().any(|&k| k > times[i - 1] && k < times[i + 1]) {
                assert!((fd - v[i]).abs() <= 0.5 * (times[i + 1] - times[i]) * amax + 1e-9);
                continue;
            }
            assert!(
                (fd - v[i]).abs() <= 0.02 * peak + 1e-6,
                "{} at {i}: {fd} vs {}",
                names[j],
                v[i]
            );
        }
    }

    // csv: the path points without a rate (as before), the samples with one.
    let plain = app
        .send(app.client.get(app.url(&format!("{path}?format=csv"))))
        .await;
    assert_eq!(plain.text.lines().count(), path_times.len() + 1);
    let sampled = app.get(&format!("{path}?format=csv&rate=250")).await;
    assert!(sampled
        .header("content-type")
        .unwrap()
        .starts_with("text/csv"));
    assert_eq!(sampled.text.lines().count(), times.len() + 1);
    assert_eq!(
        sampled.text.lines().next().unwrap().split(',').count(),
        1 + 3 * names.len()
    );

    // joint-trajectory: one message (default 100 Hz), or four.
    let jt = app.get(&format!("{path}?format=joint-trajectory")).await;
    assert_eq!(jt.status, 200, "{}", jt.text);
    assert_eq!(
        jt.header("content-type"),
        Some("application/vnd.ros.joint-trajectory+json")
    );
    let jt = jt.json();
    assert_eq!(jt["joint_names"].as_array().unwrap().len(), 26);
    let pts = jt["points"].as_array().unwrap();
    let t = times_from_start(pts);
    assert_increasing(&t);
    assert!((t[1] - 0.01).abs() < 1e-9);
    let split = app
        .get(&format!("{path}?format=joint-trajectory&group=split"))
        .await
        .json();
    for g in ["left_arm", "right_arm", "left_hand", "right_hand"] {
        assert_eq!(split[g]["points"].as_array().unwrap().len(), pts.len());
    }
    assert_eq!(split["left_arm"]["joint_names"][2], "yumi_joint_7_l");
    let one = app
        .get(&format!(
            "{path}?format=joint-trajectory&group=right_hand&rate=50"
        ))
        .await
        .json();
    assert_eq!(one["joint_names"].as_array().unwrap().len(), 6);
    assert_eq!(one["points"][0]["positions"].as_array().unwrap().len(), 6);

    // YAML, by format or by Accept: the same message.
    let yaml = app
        .get(&format!("{path}?format=joint-trajectory-yaml"))
        .await;
    assert_eq!(yaml.header("content-type"), Some("application/yaml"));
    let by_accept = app
        .send(
            app.client
                .get(app.url(&path))
                .header("accept", "application/yaml"),
        )
        .await;
    assert_eq!(by_accept.text, yaml.text);
    let back: Value = serde_yaml::from_str(&yaml.text).unwrap();
    assert_eq!(back, jt, "the YAML reads back as the JSON message");

    // RAPID: a zip of the two modules, in sync.
    for (url, accept) in [
        (format!("{path}?format=rapid"), None),
        (path.clone(), Some("application/zip")),
    ] {
        let (status, headers, body) = bytes(&app, &url, accept).await;
        assert_eq!(status, 200);
        assert_eq!(headers["content-type"], "application/zip");
        assert!(headers["content-disposition"]
            .to_str()
            .unwrap()
            .contains("rapid.zip"));
        let files = unzip(&body);
        assert_eq!(
            files.iter().map(|f| f.0.as_str()).collect::<Vec<_>>(),
            ["T_ROB_L.mod", "T_ROB_R.mod"]
        );
        let ids: Vec<usize> = files
            .iter()
            .map(|f| f.1.matches("\\ID:=").count())
            .collect();
        assert_eq!(ids[0], ids[1], "as many sync points in both arms");
        let targets = files[0].1.matches("CONST jointtarget").count();
        assert_eq!(ids[0], targets - 1);
        // 25 Hz by default.
        assert_eq!(headers["x-signmotion-rate"], "25");
        for (_, text) in &files {
            assert!(text.contains("SyncMoveOn sync_on, task_list;"));
            assert!(text.contains("SyncMoveOff sync_off;"));
        }
    }

    // Inspire: JSON and CSV, the same targets.
    let ins = app.get(&format!("{path}?format=inspire")).await;
    assert_eq!(
        ins.header("content-type"),
        Some("application/vnd.signmotion.inspire+json")
    );
    let ins = ins.json();
    let csv = app.get(&format!("{path}?format=inspire-csv")).await;
    let rows: Vec<Vec<f64>> = csv
        .text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let it = numbers(&ins["times"]);
    assert_increasing(&it);
    assert_eq!(rows.len(), it.len());
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0], it[i]);
        for k in 0..6 {
            assert_eq!(row[1 + k], ins["left"]["targets"][i][k].as_f64().unwrap());
            assert_eq!(row[7 + k], ins["right"]["targets"][i][k].as_f64().unwrap());
            assert!((0.0..=1000.0).contains(&row[1 + k]));
        }
    }
}

#[tokio::test]
async fn bad_export_parameters_are_problems_that_name_them() {
    let app = spawn_app().await;
    let path = "/v1/jobs/no-such-job/trajectory";
    for (query, name) in [
        ("format=xml", "format"),
        ("format=", "format"),
        ("rate=fast", "rate"),
        ("rate=0", "rate"),
        ("rate=1001", "rate"),
        ("rate=NaN", "rate"),
        ("rate=", "rate"),
        ("group=both", "group"),
        ("format=rapid&colour=red", "colour"),
    ] {
        let r = app.get(&format!("{path}?{query}")).await;
        let p = r.problem(400);
        assert!(p["detail"].as_str().unwrap().contains(name), "{query}: {p}");
    }
    let r = app
        .send(app.client.get(app.url(path)).header("accept", "text/html"))
        .await;
    r.problem(406);
    app.get(&format!("{path}?format=rapid&rate=100&group=split"))
        .await
        .problem(404);
}

#[test]
fn the_cli_writes_the_robot_formats_and_refuses_a_bad_rate() {
    let dir = tempfile::tempdir().unwrap();
    let sign: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/signs/hello.json"
        ))
        .unwrap(),
    )
    .unwrap();
    let demo = dir.path().join("hello.json");
    std::fs::write(&demo, sign["demonstration"].to_string()).unwrap();
    let bin = env!("CARGO_BIN_EXE_signmotion");
    let yaml = dir.path().join("hello.yaml");
    let out = std::process::Command::new(bin)
        .args([
            "retarget",
            demo.to_str().unwrap(),
            "--method",
            "pure-ik",
            "--format",
            "joint-trajectory-yaml",
            "--sample-rate",
            "50",
            "--group",
            "split",
            "-o",
        ])
        .arg(&yaml)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("joint-trajectory-yaml: 50 Hz, time scale")
    );
    let doc: Value = serde_yaml::from_str(&std::fs::read_to_string(&yaml).unwrap()).unwrap();
    let t = times_from_start(doc["left_arm"]["points"].as_array().unwrap());
    assert_increasing(&t);
    assert!((t[1] - 0.02).abs() < 1e-9);
    let bad = std::process::Command::new(bin)
        .args([
            "retarget",
            demo.to_str().unwrap(),
            "--format",
            "rapid",
            "--sample-rate",
            "0",
        ])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("rate"),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );
}
