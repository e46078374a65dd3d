//! Shared test helpers: a real server on a random port with a fresh data folder ([`spawn_app`]), the
//! real binary ([`spawn_binary`]), demonstrations to send, and an OpenAPI checker that validates every
//! response the tests get against `openapi.yaml`.
#![allow(dead_code)]

use std::collections::BTreeSet;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use reqwest::{Method, StatusCode};
use serde_json::{json, Value};
use signmotion::config::Config;
use signmotion::server::Server;

/// A server running in this process.
pub struct TestApp {
    pub base: String,
    pub client: reqwest::Client,
    pub spec: Spec,
    pub server: Option<Server>,
    pub dir: tempfile::TempDir,
}

/// Starts the server on 127.0.0.1:0 with a fresh temporary data folder; `tweak` adjusts the config.
pub async fn spawn_app_with(tweak: impl FnOnce(&mut Config)) -> TestApp {
    let dir = tempfile::tempdir().expect("temp dir");
    let server = start(dir.path(), tweak).await;
    TestApp {
        base: format!("http://{}", server.addr),
        client: reqwest::Client::new(),
        spec: Spec::load(),
        server: Some(server),
        dir,
    }
}

async fn start(data: &Path, tweak: impl FnOnce(&mut Config)) -> Server {
    let mut config = Config::for_data(data.to_path_buf());
    config.workers = Some(1);
    tweak(&mut config);
    Server::start(config).await.expect("server starts")
}

pub async fn spawn_app() -> TestApp {
    spawn_app_with(|_| {}).await
}

/// A response, read whole, already checked against `openapi.yaml`.
#[derive(Debug)]
pub struct Resp {
    pub status: StatusCode,
    pub headers: reqwest::header::HeaderMap,
    pub text: String,
}

impl Resp {
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.text).unwrap_or_else(|e| panic!("not JSON ({e}): {}", self.text))
    }
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.get(name).and_then(|v| v.to_str().ok())
    }
    /// Asserts a problem document with this status; returns it.
    pub fn problem(&self, status: u16) -> Value {
        assert_eq!(self.status.as_u16(), status, "body: {}", self.text);
        assert_eq!(
            self.header("content-type"),
            Some("application/problem+json")
        );
        let p = self.json();
        assert_eq!(p["status"], status);
        assert!(p["type"]
            .as_str()
            .unwrap()
            .starts_with("urn:signmotion:problem:"));
        assert!(!p["detail"].as_str().unwrap().is_empty());
        p
    }
}

impl TestApp {
    /// Stops the server gracefully and starts a new one on the same data folder.
    pub async fn restart(&mut self, tweak: impl FnOnce(&mut Config)) {
        if let Some(s) = self.server.take() {
            s.stop().await.expect("server stops");
        }
        let server = start(self.dir.path(), tweak).await;
        self.base = format!("http://{}", server.addr);
        self.server = Some(server);
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// Sends a request and checks the response against the spec (status documented, body valid).
    pub async fn send(&self, req: reqwest::RequestBuilder) -> Resp {
        let req = req.build().expect("request builds");
        let method = req.method().clone();
        let path = req.url().path().to_string();
        let res = self.client.execute(req).await.expect("request sent");
        let status = res.status();
        let headers = res.headers().clone();
        let text = res.text().await.expect("body read");
        self.spec
            .check_response(&method, &path, status.as_u16(), &headers, &text);
        Resp {
            status,
            headers,
            text,
        }
    }

    pub async fn get(&self, path: &str) -> Resp {
        self.send(self.client.get(self.url(path))).await
    }

    pub async fn post_json(&self, path: &str, body: &Value) -> Resp {
        self.send(self.client.post(self.url(path)).json(body)).await
    }

    /// Polls a job until it is in a final status (or `timeout` passes, which fails the test).
    pub async fn wait_job(&self, id: &str, timeout: Duration) -> Value {
        self.wait_status(
            id,
            &["succeeded", "failed", "cancelled"],
            &["queued", "running"],
            timeout,
        )
        .await
    }

    /// [`wait_for_status`] on this server's job `id`, polled every 20 ms for at most `timeout`.
    pub async fn wait_status(
        &self,
        id: &str,
        want: &[&str],
        passing: &[&str],
        timeout: Duration,
    ) -> Value {
        let every = Duration::from_millis(20);
        let tries = (timeout.as_millis() / every.as_millis()).max(1) as usize;
        let url = format!("/v1/jobs/{id}");
        wait_for_status(
            || async { self.get(&url).await.json() },
            want,
            passing,
            every,
            tries,
        )
        .await
    }
}

/// The shared sample data folder (`$SIGNMOTION_SHARED`, else `../shared` beside the repository) when
/// it holds `sub`; otherwise a notice on stderr and `None`, and the calling test returns (skipped).
pub fn shared_with(sub: &str) -> Option<std::path::PathBuf> {
    let root = std::env::var_os("SIGNMOTION_SHARED")
        .filter(|v| !v.is_empty())
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared"))
        });
    if root.join(sub).is_dir() {
        Some(root)
    } else {
        eprintln!(
            "skipped: shared data not found at {}",
            root.join(sub).display()
        );
        None
    }
}

/// Polls a job (`fetch` returns its document) every `every` until its status is one of `want`, at
/// most `tries` times; a status that is neither wanted nor in `passing` fails at once. The bound is
/// against a hang, far above the time the work takes: it is not a speed check.
pub async fn wait_for_status<F, Fut>(
    mut fetch: F,
    want: &[&str],
    passing: &[&str],
    every: Duration,
    tries: usize,
) -> Value
where
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = Value>,
{
    let mut last = Value::Null;
    for _ in 0..tries {
        let job = fetch().await;
        let status = job["status"].as_str().unwrap_or("?");
        if want.contains(&status) {
            return job;
        }
        assert!(
            passing.contains(&status),
            "job became {status} while waiting for {want:?}: {job}"
        );
        last = job;
        tokio::time::sleep(every).await;
    }
    panic!("job still not {want:?} after {tries} polls {every:?} apart: {last}");
}

/// A plausible two-arm demonstration in the torso frame: `n` frames over 2 s, arms in front of the
/// chest, upper arm 0.30 m and forearm 0.26 m, the right hand moving up and down.
pub fn demo(n: usize) -> Value {
    let frames: Vec<Value> = (0..n)
        .map(|i| {
            let s = i as f64 / (n.max(2) - 1) as f64;
            let lift = 0.6 * (std::f64::consts::PI * s).sin();
            let arm = |side: f64, lift: f64| {
                let shoulder = [0.0, side * 0.18, 0.0];
                let elbow = [0.05, side * 0.22, -0.2948];
                let fore = [0.26 * lift.cos(), 0.0, 0.26 * lift.sin()];
                let wrist = [elbow[0] + fore[0], elbow[1] + fore[1], elbow[2] + fore[2]];
                let half = -lift / 2.0;
                json!({
                    "wrist": wrist,
                    "wrist_quat": [half.cos(), 0.0, half.sin(), 0.0],
                    "elbow": elbow,
                    "shoulder": shoulder,
                })
            };
            json!({ "t": 2.0 * s, "left": arm(1.0, 0.1), "right": arm(-1.0, lift) })
        })
        .collect();
    json!({ "format": "signmotion.demonstration/v1", "name": "test-wave", "source": "synthetic", "frames": frames })
}

/// A two-armed demonstration whose hands pass through each other: each forearm swings about a fixed
/// elbow toward the midline and back, and the wrists meet at y = 0 (so collision avoidance has work to
/// do: several rounds of the three-step loop). Torso frame; the arm lengths stay constant.
pub fn crossing_demo(n: usize) -> Value {
    let frames: Vec<Value> = (0..n)
        .map(|i| {
            let s = i as f64 / (n.max(2) - 1) as f64;
            let phi = 1.0 * (std::f64::consts::PI * s).sin();
            let arm = |side: f64| {
                let shoulder = [0.0, side * 0.18, 0.0];
                let elbow = [0.05, side * 0.2, -0.29];
                let wrist = [
                    elbow[0] + 0.26 * phi.cos(),
                    elbow[1] - side * 0.26 * phi.sin(),
                    elbow[2],
                ];
                let half = -side * phi / 2.0;
                json!({
                    "wrist": wrist,
                    "wrist_quat": [half.cos(), 0.0, 0.0, half.sin()],
                    "elbow": elbow,
                    "shoulder": shoulder,
                })
            };
            json!({ "t": 3.0 * s, "left": arm(1.0), "right": arm(-1.0) })
        })
        .collect();
    json!({ "format": "signmotion.demonstration/v1", "name": "test-crossing", "source": "synthetic", "frames": frames })
}

/// A sign entry around [`demo`].
pub fn sign(slug: &str, gloss: &str, language: &str, tags: &[&str]) -> Value {
    json!({
        "slug": slug, "gloss": gloss, "language": language, "meaning": format!("{gloss} (test sign)"),
        "tags": tags, "provenance": "synthetic", "description": "made by the tests",
        "demonstration": demo(12),
    })
}

/// The real binary, serving a data folder on a random port.
pub struct BinaryServer {
    pub child: Child,
    pub base: String,
}

pub fn spawn_binary(data: &Path, extra: &[&str]) -> BinaryServer {
    let mut child = Command::new(env!("CARGO_BIN_EXE_signmotion"))
        .args(["serve", "--addr", "127.0.0.1:0", "--data"])
        .arg(data)
        .args(extra)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("binary starts");
    let stdout = child.stdout.take().expect("stdout piped");
    let mut line = String::new();
    BufReader::new(stdout)
        .read_line(&mut line)
        .expect("reads the address");
    let addr = line
        .trim()
        .strip_prefix("listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"));
    BinaryServer {
        child,
        base: addr.to_string(),
    }
}

// ---------------------------------------------------------------------------------------------
// OpenAPI checks: a small validator for the JSON Schema subset `openapi.yaml` uses.

pub struct Spec {
    pub doc: Value,
}

impl Spec {
    pub fn load() -> Spec {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml"))
            .expect("openapi.yaml");
        let doc: Value = serde_yaml::from_str(&text).expect("openapi.yaml parses");
        Spec { doc }
    }

    /// Every `(METHOD, path template)` in the spec.
    pub fn operations(&self) -> BTreeSet<(String, String)> {
        let mut ops = BTreeSet::new();
        for (path, item) in self.doc["paths"].as_object().expect("paths") {
            for m in ["get", "post", "put", "delete", "patch"] {
                if item.get(m).is_some() {
                    ops.insert((m.to_uppercase(), path.clone()));
                }
            }
        }
        ops
    }

    /// The spec's template matching a concrete path (`/v1/jobs/abc` → `/v1/jobs/{id}`).
    pub fn template_for(&self, path: &str) -> Option<String> {
        let segs: Vec<&str> = path.split('/').collect();
        self.doc["paths"]
            .as_object()?
            .keys()
            .find(|t| {
                let ts: Vec<&str> = t.split('/').collect();
                ts.len() == segs.len()
                    && ts
                        .iter()
                        .zip(&segs)
                        .all(|(a, b)| a.starts_with('{') || a == b)
            })
            .cloned()
    }

    fn resolve<'a>(&'a self, mut v: &'a Value) -> &'a Value {
        while let Some(r) = v.get("$ref").and_then(Value::as_str) {
            let mut cur = &self.doc;
            for part in r.trim_start_matches("#/").split('/') {
                cur = &cur[part];
            }
            assert!(!cur.is_null(), "unresolved $ref {r}");
            v = cur;
        }
        v
    }

    /// Panics unless the response is documented and its JSON body validates.
    pub fn check_response(
        &self,
        method: &Method,
        path: &str,
        status: u16,
        headers: &reqwest::header::HeaderMap,
        body: &str,
    ) {
        let template = self
            .template_for(path)
            .unwrap_or_else(|| panic!("{method} {path}: path not in openapi.yaml"));
        let op = &self.doc["paths"][&template][method.as_str().to_lowercase()];
        assert!(
            !op.is_null(),
            "{method} {template}: operation not in openapi.yaml"
        );
        let resp = op["responses"].get(status.to_string()).unwrap_or_else(|| {
            panic!("{method} {template}: status {status} not documented (body {body})")
        });
        let resp = self.resolve(resp);
        let media = headers
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .map(|v| v.split(';').next().unwrap().trim().to_string());
        let Some(content) = resp.get("content") else {
            assert!(
                body.is_empty(),
                "{method} {template} {status}: undocumented body {body}"
            );
            return;
        };
        let media =
            media.unwrap_or_else(|| panic!("{method} {template} {status}: no content-type"));
        let entry = content.get(&media).unwrap_or_else(|| {
            panic!("{method} {template} {status}: media type {media} not documented")
        });
        if media.contains("json") {
            let v: Value = serde_json::from_str(body)
                .unwrap_or_else(|e| panic!("{method} {template}: bad JSON {e}"));
            if let Err(e) = self.validate(&entry["schema"], &v, "$") {
                panic!("{method} {template} {status}: response does not match openapi.yaml: {e}\nbody: {body}");
            }
        }
    }

    /// Validates `v` against a schema (type, enum, const, properties, required, additionalProperties,
    /// items, minItems, maxItems, allOf, oneOf, anyOf, $ref).
    pub fn validate(&self, schema: &Value, v: &Value, at: &str) -> Result<(), String> {
        let s = self.resolve(schema);
        if let Some(all) = s.get("allOf").and_then(Value::as_array) {
            for sub in all {
                self.validate(sub, v, at)?;
            }
        }
        if let Some(one) = s.get("oneOf").and_then(Value::as_array) {
            let n = one
                .iter()
                .filter(|sub| self.validate(sub, v, at).is_ok())
                .count();
            if n != 1 {
                return Err(format!("{at}: matches {n} of oneOf"));
            }
        }
        if let Some(any) = s.get("anyOf").and_then(Value::as_array) {
            if !any.iter().any(|sub| self.validate(sub, v, at).is_ok()) {
                return Err(format!("{at}: matches none of anyOf"));
            }
        }
        if let Some(t) = s.get("type") {
            let types: Vec<&str> = match t {
                Value::String(t) => vec![t.as_str()],
                Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
                _ => vec![],
            };
            let ok = types.iter().any(|t| match *t {
                "null" => v.is_null(),
                "boolean" => v.is_boolean(),
                "integer" => v.is_i64() || v.is_u64(),
                "number" => v.is_number(),
                "string" => v.is_string(),
                "array" => v.is_array(),
                "object" => v.is_object(),
                _ => false,
            });
            if !ok {
                return Err(format!("{at}: expected {types:?}, got {v}"));
            }
        }
        if let Some(e) = s.get("enum").and_then(Value::as_array) {
            if !e.contains(v) {
                return Err(format!("{at}: {v} not in {e:?}"));
            }
        }
        if let Some(c) = s.get("const") {
            if c != v {
                return Err(format!("{at}: expected {c}, got {v}"));
            }
        }
        if let Some(obj) = v.as_object() {
            if let Some(req) = s.get("required").and_then(Value::as_array) {
                for r in req.iter().filter_map(Value::as_str) {
                    if !obj.contains_key(r) {
                        return Err(format!("{at}: missing required {r}"));
                    }
                }
            }
            let props = s.get("properties").and_then(Value::as_object);
            for (k, val) in obj {
                match props.and_then(|p| p.get(k)) {
                    Some(ps) => self.validate(ps, val, &format!("{at}.{k}"))?,
                    None => match s.get("additionalProperties") {
                        Some(Value::Bool(false)) => {
                            return Err(format!("{at}: unexpected property {k}"))
                        }
                        Some(extra @ Value::Object(_)) => {
                            self.validate(extra, val, &format!("{at}.{k}"))?
                        }
                        _ => {}
                    },
                }
            }
        }
        if let Some(arr) = v.as_array() {
            if let Some(min) = s.get("minItems").and_then(Value::as_u64) {
                if (arr.len() as u64) < min {
                    return Err(format!("{at}: fewer than {min} items"));
                }
            }
            if let Some(max) = s.get("maxItems").and_then(Value::as_u64) {
                if (arr.len() as u64) > max {
                    return Err(format!("{at}: more than {max} items"));
                }
            }
            if let Some(items) = s.get("items") {
                for (i, item) in arr.iter().enumerate() {
                    self.validate(items, item, &format!("{at}[{i}]"))?;
                }
            }
        }
        Ok(())
    }
}

/// Reads Server-Sent Events until the stream ends: `(event, data)` pairs.
pub async fn read_events(res: reqwest::Response, timeout: Duration) -> Vec<(String, String)> {
    let mut res = res;
    let mut buf = String::new();
    let deadline = Instant::now() + timeout;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        assert!(
            !left.is_zero(),
            "event stream did not end within {timeout:?}; got so far: {buf}"
        );
        match tokio::time::timeout(left, res.chunk()).await {
            Ok(Ok(Some(c))) => buf.push_str(&String::from_utf8_lossy(&c)),
            Ok(Ok(None)) => break,
            Ok(Err(e)) => panic!("event stream failed: {e}"),
            Err(_) => panic!("event stream did not end within {timeout:?}; got so far: {buf}"),
        }
    }
    parse_events(&buf)
}

pub fn parse_events(text: &str) -> Vec<(String, String)> {
    text.split("\n\n")
        .filter_map(|block| {
            let mut event = String::from("message");
            let mut data = Vec::new();
            for line in block.lines() {
                if let Some(e) = line.strip_prefix("event:") {
                    event = e.trim().to_string();
                } else if let Some(d) = line.strip_prefix("data:") {
                    data.push(d.strip_prefix(' ').unwrap_or(d).to_string());
                }
            }
            (!data.is_empty()).then(|| (event, data.join("\n")))
        })
        .collect()
}
