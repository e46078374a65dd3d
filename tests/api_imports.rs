//! Other formats of `POST /v1/demonstrations`: mocap CSV (`text/csv`, `?mirror=true`) and `.pose`
//! files (`application/x-pose`), on the shared recordings.

mod common;

use common::spawn_app;
use std::path::PathBuf;

fn shared() -> Option<PathBuf> {
    common::shared_with("data")
}

#[tokio::test]
async fn mocap_csv_with_mirror() {
    let Some(shared) = shared() else { return };
    let app = spawn_app().await;
    let csv =
        std::fs::read_to_string(shared.join("data/mocap/left_arm_circle_motion.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    let post = |q: &str, body: String| {
        app.client
            .post(app.url(&format!("/v1/demonstrations{q}")))
            .header("content-type", "text/csv")
            .body(body)
    };
    let r = app
        .send(post("?mirror=true&name=circle", csv.clone()))
        .await;
    assert_eq!(r.status, 201, "{}", r.text);
    let s = r.json();
    assert_eq!(s["frames"], rows);
    assert_eq!(s["name"], "circle");
    let doc = app
        .get(&format!("/v1/demonstrations/{}", s["id"].as_str().unwrap()))
        .await
        .json();
    let f0 = &doc["demonstration"]["frames"][0];
    assert_eq!(
        f0["left"]["wrist"][1].as_f64().unwrap(),
        -f0["right"]["wrist"][1].as_f64().unwrap(),
        "mirrored"
    );

    // A broken row says where.
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    lines[5] = lines[5].replacen("0.", "x.", 1);
    let p = app
        .send(post("?mirror=true", lines.join("\n")))
        .await
        .problem(422);
    assert!(p["path"].as_str().unwrap().contains("line"), "{p}");
    app.send(post("?colour=red", csv.clone()))
        .await
        .problem(400);

    // The command line's other input options: a given hand-frame offset is applied (the wrist
    // orientation is the rigid body's itself), a malformed one is a 400 naming the parameter.
    let r = app
        .send(post("?mirror=true&hand_offset=identity", csv.clone()))
        .await;
    assert_eq!(r.status, 201, "{}", r.text);
    let id = r.json()["id"].as_str().unwrap().to_string();
    let doc = app.get(&format!("/v1/demonstrations/{id}")).await.json();
    let q = &doc["demonstration"]["frames"][0]["left"]["wrist_quat"];
    let estimated = &f0["left"]["wrist_quat"];
    assert_ne!(q, estimated, "identity is not the estimated offset");
    let p = app
        .send(post("?mirror=true&hand_offset=1,2", csv.clone()))
        .await
        .problem(400);
    assert!(p.to_string().contains("hand_offset"), "{p}");

    // A hand body that turns on the hand (each row's rotation turned about the world axes by a
    // different cyclic permutation): the offset cannot be estimated. Stored with the default and a
    // warning that says so, or refused with `strict`.
    let header: Vec<String> = csv
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(String::from)
        .collect();
    let r = |i: usize, j: usize| {
        header
            .iter()
            .position(|c| *c == format!("l_wrist_R{i}{j}"))
            .unwrap()
    };
    let turned: Vec<String> = csv
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k == 0 {
                return l.to_string();
            }
            let old: Vec<&str> = l.split(',').collect();
            let mut new: Vec<&str> = old.clone();
            for i in 0..3 {
                for j in 0..3 {
                    new[r(i, j)] = old[r((i + k) % 3, j)];
                }
            }
            new.join(",")
        })
        .collect();
    let turned = turned.join("\n");
    let r = app.send(post("?mirror=true", turned.clone())).await;
    assert_eq!(r.status, 201, "{}", r.text);
    let w = &r.json()["warnings"];
    assert_eq!(w[0]["code"], "hand_offset_default", "{w}");
    assert_eq!(w[0]["path"], "hand_offset.left", "{w}");
    let p = app
        .send(post("?mirror=true&strict=true", turned))
        .await
        .problem(422);
    assert_eq!(p["path"], "hand_offset", "{p}");
    // The other options of the command line are accepted here too.
    let r = app
        .send(post(
            "?mirror=true&rate=60&frame=torso&max_frames=500&column_major=false",
            csv.clone(),
        ))
        .await;
    assert_eq!(r.status, 201, "{}", r.text);
    assert_eq!(
        r.json()["duration"].as_f64().unwrap(),
        (rows - 1) as f64 / 60.0
    );
    let p = app
        .send(post("?mirror=true&rate_hz=1e308", csv.clone()))
        .await
        .problem(422);
    assert_eq!(p["path"], "rate_hz", "{p}");
    let p = app
        .send(post("?mirror=true&max_frames=10", csv.clone()))
        .await
        .problem(422);
    assert!(p.to_string().contains("at most 10"), "{p}");
    let p = app
        .send(post("?mirror=true&glove_calibration=/etc/passwd", csv))
        .await
        .problem(400);
    assert!(p.to_string().contains("glove_calibration"), "{p}");
}

/// `sign_7bd6dd_91f.pose` imports and validates. (`sign_example_97f.pose` imports but fails validation:
/// its estimated forearm length varies by 29 % over the clip, beyond the validator's 25 %.)
#[tokio::test]
async fn pose_files() {
    let Some(shared) = shared() else { return };
    let app = spawn_app().await;
    let bytes = std::fs::read(shared.join("data/pose/sign_7bd6dd_91f.pose")).unwrap();
    let r = app
        .send(
            app.client
                .post(app.url("/v1/demonstrations?name=example"))
                .header("content-type", "application/x-pose")
                .body(bytes.clone()),
        )
        .await;
    assert_eq!(r.status, 201, "{}", r.text);
    assert!(r.json()["frames"].as_u64().unwrap() >= 2);
    let p = app
        .send(
            app.client
                .post(app.url("/v1/demonstrations"))
                .header("content-type", "application/octet-stream")
                .body(bytes[..100].to_vec()),
        )
        .await
        .problem(422);
    assert!(!p["detail"].as_str().unwrap().is_empty());
}
