//! The web page is built into the binary: started from a folder that has no `static/`, the server
//! still serves the page and its modules with their media types (and revalidates them by ETag);
//! `--static DIR` serves a folder instead, and one that does not exist, or has no `index.html`, is
//! refused at start with a message naming it.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// `signmotion serve` on a free port with a fresh data folder, run from `cwd`, with `args`; none of
/// the test's own `SIGNMOTION_*` variables.
fn serve(cwd: &Path, args: &[&str]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_signmotion"));
    cmd.current_dir(cwd)
        .args(["serve", "--addr", "127.0.0.1:0", "--data"])
        .arg(cwd.join("data"))
        .args(args)
        .env("RUST_LOG", "warn");
    for (k, _) in std::env::vars() {
        if k.starts_with("SIGNMOTION_") {
            cmd.env_remove(k);
        }
    }
    cmd
}

/// Starts `cmd` and reads the address it prints.
fn start(mut cmd: Command) -> (Child, String) {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("binary starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_string();
    (child, addr)
}

/// Runs `cmd`, which must end by itself (within 30 s).
fn run_to_end(mut cmd: Command) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            child.kill().unwrap();
            panic!("the start did not end within 30 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

fn repo_file(path: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

#[tokio::test]
async fn the_page_is_served_from_the_binary_wherever_it_is_started() {
    let cwd = tempfile::tempdir().unwrap();
    assert!(!cwd.path().join("static").exists());
    let (mut child, base) = start(serve(cwd.path(), &[]));
    let client = reqwest::Client::new();

    for (path, file, media) in [
        ("/", "static/index.html", "text/html"),
        ("/index.html", "static/index.html", "text/html"),
        ("/js/app.js", "static/js/app.js", "javascript"),
        ("/css/app.css", "static/css/app.css", "text/css"),
        (
            "/vendor/three/three.module.js",
            "static/vendor/three/three.module.js",
            "javascript",
        ),
    ] {
        let r = client.get(format!("{base}{path}")).send().await.unwrap();
        assert_eq!(r.status(), 200, "{path}");
        let ct = r.headers()["content-type"].to_str().unwrap().to_string();
        assert!(ct.contains(media), "{path}: content-type {ct}");
        let etag = r.headers()["etag"].to_str().unwrap().to_string();
        assert_eq!(r.bytes().await.unwrap().as_ref(), repo_file(file), "{path}");
        // A browser's revalidation: the same ETag is a 304 without a body.
        let again = client
            .get(format!("{base}{path}"))
            .header("if-none-match", &etag)
            .send()
            .await
            .unwrap();
        assert_eq!(again.status(), 304, "{path}");
        assert!(again.bytes().await.unwrap().is_empty());
    }
    // Another file's ETag is no match.
    let r = client
        .get(format!("{base}/js/app.js"))
        .header("if-none-match", "\"0123\"")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);

    // A path that names no file is the API's problem document 404, as it was with the folder.
    for path in ["/nothing.js", "/js/", "/v2/nothing"] {
        let r = client.get(format!("{base}{path}")).send().await.unwrap();
        assert_eq!(r.status(), 404, "{path}");
        assert_eq!(
            r.headers()["content-type"],
            "application/problem+json",
            "{path}"
        );
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

#[tokio::test]
async fn static_serves_a_folder_instead() {
    let cwd = tempfile::tempdir().unwrap();
    let page = cwd.path().join("page");
    std::fs::create_dir(&page).unwrap();
    std::fs::write(
        page.join("index.html"),
        "<!doctype html><title>being worked on</title>",
    )
    .unwrap();
    let (mut child, base) = start(serve(cwd.path(), &["--static", "page"]));
    let r = reqwest::get(format!("{base}/")).await.unwrap();
    assert_eq!(r.status(), 200);
    assert!(r.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/html"));
    assert!(r.text().await.unwrap().contains("being worked on"));
    let r = reqwest::get(format!("{base}/js/app.js")).await.unwrap();
    assert_eq!(r.status(), 404, "only the folder's files");
    assert_eq!(r.headers()["content-type"], "application/problem+json");
    child.kill().unwrap();
    child.wait().unwrap();
}

#[test]
fn a_static_folder_that_is_not_a_page_is_refused_at_start() {
    let cwd = tempfile::tempdir().unwrap();
    let out = run_to_end(serve(cwd.path(), &["--static", "/nonexistent"]));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains("--static /nonexistent: no such directory"),
        "{stderr}"
    );
    assert!(out.stdout.is_empty(), "never listened");

    // The variable is the flag, and a folder without index.html is no page.
    let empty = cwd.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let mut cmd = serve(cwd.path(), &[]);
    cmd.env("SIGNMOTION_STATIC", &empty);
    let out = run_to_end(cmd);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!("--static {}", empty.display()))
            && stderr.contains("no index.html"),
        "{stderr}"
    );
}
