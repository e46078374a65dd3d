//! Health, readiness, metrics, the healthcheck subcommand.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{demo, spawn_app};

#[tokio::test]
async fn health_ready_and_metrics() {
    let app = spawn_app().await;
    assert_eq!(app.get("/healthz").await.json()["status"], "ok");
    let ready = app.get("/readyz").await;
    assert_eq!(ready.status, 200);
    assert_eq!(ready.json()["workers"], 1);
    app.post_json("/v1/demonstrations", &demo(4)).await;
    app.get("/v1/signs").await;
    app.get("/v1/signs/no-such").await;
    let m = app.get("/metrics").await;
    assert!(m.header("content-type").unwrap().starts_with("text/plain"));
    let t = m.text;
    for needle in [
        "signmotion_http_requests_total{method=\"GET\",route=\"/v1/signs\",status=\"200\"} 1\n",
        "signmotion_http_requests_total{method=\"GET\",route=\"/v1/signs/{slug}\",status=\"404\"} 1\n",
        "signmotion_http_requests_total{method=\"POST\",route=\"/v1/demonstrations\",status=\"201\"} 1\n",
        "signmotion_http_request_duration_seconds_bucket{route=\"/v1/signs\",le=\"+Inf\"} 1\n",
        "signmotion_queue_depth 0\n",
        "signmotion_jobs{status=\"queued\"} 0\n",
        "signmotion_workers 1\n",
        "# TYPE signmotion_retarget_duration_seconds histogram\n",
    ] {
        assert!(t.contains(needle), "missing {needle:?} in\n{t}");
    }
}

/// Runs `signmotion healthcheck` off the runtime (the server runs on it).
async fn healthcheck(args: Vec<String>) -> bool {
    tokio::task::spawn_blocking(move || {
        std::process::Command::new(env!("CARGO_BIN_EXE_signmotion"))
            .arg("healthcheck")
            .args(args)
            .status()
            .unwrap()
            .success()
    })
    .await
    .unwrap()
}

#[tokio::test]
async fn healthcheck_subcommand() {
    let app = spawn_app().await;
    assert!(healthcheck(vec!["--url".into(), app.url("/readyz")]).await);
    assert!(
        !healthcheck(vec!["--url".into(), app.url("/nothing-here")]).await,
        "a 404 is unhealthy"
    );
    let closed = vec![
        "--url".into(),
        "http://127.0.0.1:1/readyz".into(),
        "--timeout".into(),
        "1".into(),
    ];
    assert!(!healthcheck(closed).await, "nothing listening is unhealthy");
}

/// A known path with a method it does not have: 405 as a problem document, with the Allow header
/// (it used to be an empty body).
#[tokio::test]
async fn a_wrong_method_is_a_problem_document_with_allow() {
    let app = common::spawn_app().await;
    // Sent around the harness's `send`, which checks every operation against openapi.yaml (a
    // method the API does not have is not in it).
    let r = app
        .client
        .patch(app.url("/v1/demonstrations"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 405);
    let allow = r.headers()["allow"].to_str().unwrap().to_string();
    assert!(allow.contains("GET") && allow.contains("POST"), "{allow}");
    assert!(r.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("application/problem+json"));
    let p: serde_json::Value = r.json().await.unwrap();
    assert_eq!(p["title"], "Method not allowed", "{p}");
    assert_eq!(p["status"], 405, "{p}");
    assert!(p["detail"].as_str().unwrap().contains("PATCH"), "{p}");
}

/// The real binary with `args` after `serve --data DIR` and `env`, without any `SIGNMOTION_*`
/// variable of the test's own environment.
fn serve_command(data: &std::path::Path, args: &[&str], env: &[(&str, &str)]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_signmotion"));
    cmd.args(["serve", "--data"]).arg(data).args(args);
    for (k, _) in std::env::vars() {
        if k.starts_with("SIGNMOTION_") {
            cmd.env_remove(k);
        }
    }
    cmd.envs(env.iter().copied()).env("RUST_LOG", "warn");
    cmd
}

/// A container listens on 0.0.0.0: without an API key that start is refused with a message saying
/// what to do, unless the operator asks for anonymous serving (flag or variable) or gives a key.
#[tokio::test]
async fn anonymous_serving_beyond_loopback_is_refused_unless_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let mut refused = serve_command(dir.path(), &["--addr", "0.0.0.0:0"], &[])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(s) = refused.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            refused.kill().unwrap();
            panic!("a start without a key on 0.0.0.0 did not end within 30 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let out = refused.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!status.success(), "refused: {stderr}");
    assert!(
        stderr.contains("refusing to listen on 0.0.0.0:0 without an API key")
            && stderr.contains("--allow-anonymous"),
        "{stderr}"
    );
    assert!(out.stdout.is_empty(), "never listened");

    for (args, env) in [
        (
            vec!["--addr", "0.0.0.0:0"],
            vec![("SIGNMOTION_ALLOW_ANONYMOUS", "1")],
        ),
        (vec!["--addr", "0.0.0.0:0", "--allow-anonymous"], vec![]),
        (
            vec!["--addr", "0.0.0.0:0"],
            vec![("SIGNMOTION_API_KEYS", "k1")],
        ),
    ] {
        let mut child = serve_command(dir.path(), &args, &env)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let port = line
            .trim()
            .strip_prefix("listening on http://0.0.0.0:")
            .unwrap_or_else(|| panic!("{args:?} {env:?}: {line:?}"))
            .to_string();
        let ready = reqwest::get(format!("http://127.0.0.1:{port}/readyz")).await;
        child.kill().unwrap();
        child.wait().unwrap();
        assert_eq!(ready.unwrap().status(), 200, "{args:?} {env:?}");
    }
}

/// One HTTP/1.1 response read off a raw socket: its status, headers (lower-case names) and body (by
/// Content-Length, so an unread request body on the server's side does not matter).
async fn read_response(s: &mut tokio::net::TcpStream) -> (u16, Vec<(String, String)>, String) {
    use tokio::io::AsyncReadExt;
    let mut buf = Vec::new();
    let mut chunk = [0u8; 4096];
    let head_end = loop {
        if let Some(i) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            break i + 4;
        }
        let n = s.read(&mut chunk).await.expect("reads the response");
        assert!(n > 0, "connection closed before a response: {buf:?}");
        buf.extend_from_slice(&chunk[..n]);
    };
    let head = String::from_utf8_lossy(&buf[..head_end]).to_string();
    let mut lines = head.split("\r\n");
    let status = lines
        .next()
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("not an HTTP response: {head:?}"));
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    let length: usize = headers
        .iter()
        .find(|(k, _)| k == "content-length")
        .map(|(_, v)| v.parse().unwrap())
        .unwrap_or_else(|| panic!("no content-length: {head:?}"));
    while buf.len() < head_end + length {
        let n = s.read(&mut chunk).await.expect("reads the body");
        assert!(n > 0, "connection closed inside the body");
        buf.extend_from_slice(&chunk[..n]);
    }
    let body = String::from_utf8_lossy(&buf[head_end..head_end + length]).to_string();
    (status, headers, body)
}

/// Slow clients cannot starve the service (#16 row 4): 60 uploads that send their headers and one
/// byte of a 100,000-byte body, then nothing, more than the 16 requests the server handles at once.
/// The 16 it took get a 408 problem document after --request-timeout (no longer a 503), the others
/// are shed at once (503); while they stall, the request pool is full (other routes are shed) and
/// `/healthz` and `/readyz` still answer 200.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stalled_uploads_get_408_while_health_keeps_answering() {
    use tokio::io::AsyncWriteExt;
    let (timeout, pool, sockets) = (5, 16, 60);
    let app = common::spawn_app_with(|c| {
        c.request_timeout = timeout;
        c.max_concurrency = pool;
    })
    .await;
    let addr = app.base.strip_prefix("http://").unwrap().to_string();
    let sent = Instant::now();
    let mut stalled = Vec::new();
    for _ in 0..sockets {
        let mut s = tokio::net::TcpStream::connect(&addr).await.unwrap();
        s.write_all(
            b"POST /v1/demonstrations HTTP/1.1\r\nHost: test\r\n\
              Content-Type: application/json\r\nContent-Length: 100000\r\n\r\n{",
        )
        .await
        .unwrap();
        stalled.push(s);
    }
    // The pool fills: a route inside it is shed (polled, as the server reads the stalled heads).
    let mut shed = false;
    while !shed && sent.elapsed() < Duration::from_secs(timeout - 2) {
        let r = app.client.get(app.url("/v1/signs")).send().await.unwrap();
        shed = r.status() == 503;
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert!(shed, "the stalled uploads did not fill the request pool");
    // Health and readiness answer while it is full.
    let mut probes = 0;
    while sent.elapsed() < Duration::from_secs(timeout - 1) {
        let h = app.get("/healthz").await;
        assert_eq!(h.status, 200, "{}", h.text);
        let r = app.get("/readyz").await;
        assert_eq!(r.status, 200, "{}", r.text);
        probes += 1;
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    assert!(probes >= 5, "only {probes} health probes");

    let mut answers = Vec::new();
    for s in &mut stalled {
        let (status, headers, body) =
            tokio::time::timeout(Duration::from_secs(60), read_response(s))
                .await
                .expect("a stalled upload is answered");
        let media = headers.iter().find(|(k, _)| k == "content-type");
        assert_eq!(
            media.map(|(_, v)| v.as_str()),
            Some("application/problem+json"),
            "{status} {body}"
        );
        let p: serde_json::Value = serde_json::from_str(&body).unwrap();
        assert_eq!(p["status"], status, "{p}");
        if status == 408 {
            assert!(
                sent.elapsed() >= Duration::from_secs(timeout),
                "408 only after the timeout"
            );
            assert_eq!(p["title"], "Request timeout", "{p}");
            assert!(
                p["detail"].as_str().unwrap().contains("5 s"),
                "the detail says the limit: {p}"
            );
        } else {
            assert_eq!(status, 503, "{p}");
            assert_eq!(p["title"], "Overloaded", "{p}");
        }
        answers.push(status);
    }
    let timed_out = answers.iter().filter(|&&s| s == 408).count();
    assert_eq!(timed_out, pool, "{answers:?}");
    // The pool is free again.
    assert_eq!(app.get("/v1/signs").await.status, 200);
}

/// A client dribbling a request's head cannot hold its connection (#16): with `--header-timeout 1`,
/// connections that sent half a request line, a request line and part of a header, or whole headers
/// but not the blank line ending them, and then one more byte every 100 ms (never finishing), are
/// closed about a second after they opened (or answered 408), while `/healthz` answers 200 all along.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn dribbled_request_heads_are_cut_off_after_the_header_timeout() {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let timeout = Duration::from_secs(1);
    let app = common::spawn_app_with(|c| c.header_timeout = timeout.as_secs()).await;
    let addr = app.base.strip_prefix("http://").unwrap().to_string();
    let heads: [&[u8]; 3] = [
        b"GET /v1/si",
        b"GET /v1/signs HTTP/1.1\r\nHost: te",
        b"POST /v1/jobs HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\nX-Slow: ",
    ];
    let mut slow = Vec::new();
    for head in heads {
        let mut s = tokio::net::TcpStream::connect(&addr).await.unwrap();
        let opened = Instant::now();
        s.write_all(head).await.unwrap();
        slow.push(tokio::spawn(async move {
            let mut buf = [0u8; 512];
            loop {
                tokio::select! {
                    read = s.read(&mut buf) => {
                        let answer = match read {
                            Ok(0) | Err(_) => None,
                            Ok(n) => Some(String::from_utf8_lossy(&buf[..n]).to_string()),
                        };
                        return (opened.elapsed(), answer);
                    }
                    _ = tokio::time::sleep(Duration::from_millis(100)) => {
                        if s.write_all(b"a").await.is_err() {
                            return (opened.elapsed(), None);
                        }
                        assert!(opened.elapsed() < Duration::from_secs(10), "still open after 10 s");
                    }
                }
            }
        }));
    }
    let mut probes = 0;
    while slow.iter().any(|t| !t.is_finished()) {
        let h = app.get("/healthz").await;
        assert_eq!(h.status, 200, "{}", h.text);
        probes += 1;
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert!(
        probes >= 5,
        "only {probes} health probes while the heads dribbled"
    );
    for (head, task) in heads.iter().zip(slow) {
        let (after, answer) = task.await.unwrap();
        let head = String::from_utf8_lossy(head);
        assert!(
            after >= timeout - Duration::from_millis(100) && after < timeout * 3,
            "{head:?}: closed after {after:?}, the header timeout is {timeout:?}"
        );
        if let Some(a) = answer {
            assert!(a.starts_with("HTTP/1.1 408"), "{head:?}: answered {a:?}");
        }
    }
    // A request sent whole on a new connection is served.
    assert_eq!(app.get("/v1/signs").await.status, 200);
}
