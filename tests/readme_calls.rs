//! The README's "A few calls" block is a script a newcomer pastes top to bottom: this test takes
//! that very block out of README.md (the fenced `sh` block after `<!-- readme-calls -->`), runs it
//! with bash against the real binary on a free port (`BASE`), from a folder holding only the sample
//! CSV it uploads, and checks that each step shows what the README says it does.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::spawn_binary;

const MARKER: &str = "<!-- readme-calls -->";

/// The fenced `sh` block that follows the marker.
fn readme_block() -> String {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let (_, after) = readme
        .split_once(MARKER)
        .unwrap_or_else(|| panic!("README.md has no {MARKER}"));
    let body = after
        .trim_start()
        .strip_prefix("```sh\n")
        .unwrap_or_else(|| panic!("no ```sh block right after {MARKER}"));
    let end = body.find("\n```").expect("the block ends");
    body[..end].to_string()
}

/// The programs the block calls, or the first one missing.
fn missing_tool() -> Option<&'static str> {
    ["curl", "jq"].into_iter().find(|tool| {
        Command::new(tool)
            .arg("--version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_err()
    })
}

#[test]
fn the_readme_calls_run_top_to_bottom() {
    if let Some(tool) = missing_tool() {
        eprintln!(
            "skipped: {tool} is not installed, and the README's calls use it (scripts/test.sh \
             installs curl and jq with apt-get)"
        );
        return;
    }
    let block = readme_block();
    assert!(
        block.contains("BASE=${BASE:-http://127.0.0.1:8080}"),
        "{block}"
    );

    let data = tempfile::tempdir().unwrap();
    let mut server = spawn_binary(data.path(), &["--workers", "2"]);
    // The newcomer runs it from the repository's root, where the sample CSV is.
    let cwd = tempfile::tempdir().unwrap();
    let sample = "assets/samples/wave.csv";
    std::fs::create_dir_all(cwd.path().join("assets/samples")).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(sample),
        cwd.path().join(sample),
    )
    .unwrap();

    let started = Instant::now();
    let mut child = Command::new("bash")
        .args(["-euo", "pipefail", "-c", &block])
        .current_dir(cwd.path())
        .env("BASE", &server.base)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("bash runs");
    let timeout = Duration::from_secs(600);
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > timeout {
            child.kill().unwrap();
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = child.wait_with_output().unwrap();
    server.child.kill().unwrap();
    server.child.wait().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).replace('\r', "");
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!(
        "the README's calls ran in {:.1} s; their output:\n{stdout}\nstderr:\n{stderr}",
        started.elapsed().as_secs_f64()
    );
    assert!(
        started.elapsed() < timeout,
        "the README's calls did not end within {timeout:?}"
    );
    assert!(out.status.success(), "the block failed: {}", out.status);

    // The dictionary search finds THANK-YOU.
    assert!(stdout.contains("\"slug\":\"thank-you\""), "search");
    // demo.json is the sign's demonstration, in the native format.
    let demo: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cwd.path().join("demo.json")).unwrap())
            .unwrap();
    assert_eq!(demo["format"], "signmotion.demonstration/v1");
    // Two uploads (JSON, CSV): 201 with Location; one job: 202 with Location.
    let lower = stdout.to_lowercase();
    assert_eq!(
        lower.matches("location: /v1/demonstrations/").count(),
        2,
        "two uploads with their Location"
    );
    assert_eq!(stdout.matches("HTTP/1.1 201 Created").count(), 2, "201s");
    assert!(stdout.contains("HTTP/1.1 202 Accepted"), "the job's 202");
    assert!(lower.contains("location: /v1/jobs/"), "the job's Location");
    // The event stream: the job's status first, progress, and its final status.
    let events: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.strip_prefix("event: "))
        .collect();
    let progress = events.iter().filter(|e| **e == "progress").count();
    assert!(
        events.first() == Some(&"status") && events.last() == Some(&"status") && progress >= 1,
        "events: {events:?}"
    );
    assert!(
        stdout.contains("\"status\":\"succeeded\""),
        "the job succeeded"
    );
    // The trajectory as CSV: its header names the time and the joints.
    assert!(stdout.lines().any(|l| l.starts_with("time,")), "CSV header");
    // The deletions: the job (ended: 204), then the two demonstrations (204 each).
    let tail: Vec<&str> = stdout.lines().rev().take(3).collect();
    assert_eq!(tail, ["204", "204", "204"], "the deletions");
}
