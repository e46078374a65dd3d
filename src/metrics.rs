//! Prometheus metrics in the text exposition format, hand-written (a few counters and histograms do
//! not need a metrics crate). Queue depth and jobs by status are read from the store at scrape time.

use std::collections::BTreeMap;
use std::fmt::Write;
use std::sync::Mutex;

/// Upper bounds (s) of the request latency buckets.
const LATENCY_BUCKETS: [f64; 12] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 5.0,
];
/// Upper bounds (s) of the retarget duration buckets.
const RETARGET_BUCKETS: [f64; 10] = [0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0, 300.0];

#[derive(Debug, Clone, Default)]
struct Histogram {
    /// Cumulative counts are computed at render time; these are per bucket (+1 for +Inf).
    counts: Vec<u64>,
    sum: f64,
    count: u64,
}

impl Histogram {
    fn observe(&mut self, bounds: &[f64], v: f64) {
        if self.counts.is_empty() {
            self.counts = vec![0; bounds.len() + 1];
        }
        let i = bounds.iter().position(|b| v <= *b).unwrap_or(bounds.len());
        self.counts[i] += 1;
        self.sum += v;
        self.count += 1;
    }

    fn render(&self, out: &mut String, name: &str, labels: &str, bounds: &[f64]) {
        let sep = if labels.is_empty() { "" } else { "," };
        let mut cum = 0;
        for (i, b) in bounds.iter().enumerate() {
            cum += self.counts.get(i).copied().unwrap_or(0);
            let _ = writeln!(out, "{name}_bucket{{{labels}{sep}le=\"{b}\"}} {cum}");
        }
        let _ = writeln!(
            out,
            "{name}_bucket{{{labels}{sep}le=\"+Inf\"}} {}",
            self.count
        );
        let braces = if labels.is_empty() {
            String::new()
        } else {
            format!("{{{labels}}}")
        };
        let _ = writeln!(out, "{name}_sum{braces} {}", self.sum);
        let _ = writeln!(out, "{name}_count{braces} {}", self.count);
    }
}

#[derive(Default)]
struct Inner {
    /// (method, route template, status) -> count.
    requests: BTreeMap<(String, String, u16), u64>,
    /// route template -> latency histogram.
    latency: BTreeMap<String, Histogram>,
    /// (method, result) -> duration histogram.
    retarget: BTreeMap<(String, String), Histogram>,
}

/// The service's metrics.
#[derive(Default)]
pub struct Metrics {
    inner: Mutex<Inner>,
}

impl Metrics {
    pub fn record_request(&self, method: &str, route: &str, status: u16, seconds: f64) {
        if let Ok(mut m) = self.inner.lock() {
            *m.requests
                .entry((method.to_string(), route.to_string(), status))
                .or_default() += 1;
            m.latency
                .entry(route.to_string())
                .or_default()
                .observe(&LATENCY_BUCKETS, seconds);
        }
    }

    /// A finished retargeting run; `result` is the job's final status.
    pub fn record_retarget(&self, method: &str, result: &str, seconds: f64) {
        if let Ok(mut m) = self.inner.lock() {
            m.retarget
                .entry((method.to_string(), result.to_string()))
                .or_default()
                .observe(&RETARGET_BUCKETS, seconds);
        }
    }

    /// The exposition text; `jobs` is the number of jobs in each status, `workers` the pool size.
    pub fn render(&self, jobs: &[(&str, i64)], workers: usize) -> String {
        let mut out = String::new();
        let m = match self.inner.lock() {
            Ok(m) => m,
            Err(p) => p.into_inner(),
        };
        out.push_str("# HELP signmotion_http_requests_total HTTP requests handled.\n");
        out.push_str("# TYPE signmotion_http_requests_total counter\n");
        for ((method, route, status), n) in &m.requests {
            let _ = writeln!(
                out,
                "signmotion_http_requests_total{{method=\"{method}\",route=\"{}\",status=\"{status}\"}} {n}",
                escape(route)
            );
        }
        out.push_str(
            "# HELP signmotion_http_request_duration_seconds Time to the response head.\n",
        );
        out.push_str("# TYPE signmotion_http_request_duration_seconds histogram\n");
        for (route, h) in &m.latency {
            h.render(
                &mut out,
                "signmotion_http_request_duration_seconds",
                &format!("route=\"{}\"", escape(route)),
                &LATENCY_BUCKETS,
            );
        }
        out.push_str("# HELP signmotion_queue_depth Jobs waiting for a worker.\n");
        out.push_str("# TYPE signmotion_queue_depth gauge\n");
        let queued = jobs
            .iter()
            .find(|(s, _)| *s == "queued")
            .map_or(0, |(_, n)| *n);
        let _ = writeln!(out, "signmotion_queue_depth {queued}");
        out.push_str("# HELP signmotion_workers Worker threads that run jobs.\n");
        out.push_str("# TYPE signmotion_workers gauge\n");
        let _ = writeln!(out, "signmotion_workers {workers}");
        out.push_str("# HELP signmotion_jobs Jobs in the store by status.\n");
        out.push_str("# TYPE signmotion_jobs gauge\n");
        for (status, n) in jobs {
            let _ = writeln!(out, "signmotion_jobs{{status=\"{status}\"}} {n}");
        }
        out.push_str(
            "# HELP signmotion_retarget_duration_seconds Wall-clock time of retargeting runs.\n",
        );
        out.push_str("# TYPE signmotion_retarget_duration_seconds histogram\n");
        for ((method, result), h) in &m.retarget {
            h.render(
                &mut out,
                "signmotion_retarget_duration_seconds",
                &format!("method=\"{method}\",result=\"{result}\""),
                &RETARGET_BUCKETS,
            );
        }
        out
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_buckets_are_cumulative() {
        let m = Metrics::default();
        m.record_request("GET", "/v1/signs", 200, 0.002);
        m.record_request("GET", "/v1/signs", 200, 0.02);
        m.record_request("GET", "/v1/signs", 404, 7.0);
        let text = m.render(&[("queued", 3)], 2);
        assert!(text.contains(
            "signmotion_http_requests_total{method=\"GET\",route=\"/v1/signs\",status=\"200\"} 2"
        ));
        assert!(
            text.contains("route=\"/v1/signs\",le=\"0.0025\"} 1\n"),
            "{text}"
        );
        assert!(
            text.contains("route=\"/v1/signs\",le=\"0.025\"} 2\n"),
            "{text}"
        );
        assert!(text.contains("route=\"/v1/signs\",le=\"5\"} 2\n"), "{text}");
        assert!(
            text.contains("route=\"/v1/signs\",le=\"+Inf\"} 3\n"),
            "{text}"
        );
        assert!(text.contains("signmotion_queue_depth 3\n"));
    }
}
