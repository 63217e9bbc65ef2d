//! Prometheus metrics of one app: requests by route and status, their latency, requests in
//! flight, and figures of the process. The registry belongs to the app (no process-global
//! recorder), so every router built by [`crate::app`] counts on its own and tests can build as
//! many as they like.

use std::fs;
use std::sync::atomic::AtomicU64;

use prometheus_client::collector::Collector;
use prometheus_client::encoding::{DescriptorEncoder, EncodeLabelSet, EncodeMetric, prometheus_text};
use prometheus_client::metrics::counter::{ConstCounter, Counter};
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::{ConstGauge, Gauge};
use prometheus_client::metrics::histogram::Histogram;
use prometheus_client::registry::{Registry, Unit};

use crate::terrain::Terrain;

/// The `Content-Type` of `/metrics`: the Prometheus text format, version 0.0.4.
pub const CONTENT_TYPE: &str = prometheus_text::CONTENT_TYPE;

/// The `route` label of requests that matched no route: one series for all unknown paths, so
/// that scanning random URLs cannot create new series.
pub const UNMATCHED_ROUTE: &str = "unmatched";

/// Upper bounds of the latency histogram's buckets, seconds: 100 µs to 10 s.
const LATENCY_BUCKETS_S: [f64; 14] =
    [0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 1.0, 2.5, 10.0];

/// The label of one access key's series: its name (never the key).
#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct KeyLabels {
    /// The key's name in the key file.
    key: String,
    /// The response status code.
    status: u16,
}

/// The labels of one request series.
#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RequestLabels {
    /// The method, or `other` for extension methods.
    method: &'static str,
    /// The matched route template (`/v1/impact`), or [`UNMATCHED_ROUTE`].
    route: String,
    /// The response status code.
    status: u16,
}

/// The label of one edge of the loaded terrain's bounds.
#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct EdgeLabels {
    /// `west`, `south`, `east` or `north`.
    edge: &'static str,
}

type LatencyFamily = Family<RequestLabels, Histogram, fn() -> Histogram>;

/// The metrics of one app and the registry they are exposed from.
#[derive(Debug)]
pub struct Metrics {
    registry: Registry,
    requests: Family<RequestLabels, Counter>,
    by_key: Family<KeyLabels, Counter>,
    latency: LatencyFamily,
    in_flight: Gauge,
    /// The heavy pool's figures.
    pub work: WorkMetrics,
}

/// The heavy work pool's figures (see [`crate::api::jobs::admission`]); clones share them.
#[derive(Debug, Clone, Default)]
pub struct WorkMetrics {
    /// Heavy jobs waiting for a thread.
    pub queued: Gauge,
    /// Heavy jobs running.
    pub running: Gauge,
    /// Heavy requests refused because the queue was full.
    pub refused: Counter,
    /// Heavy jobs stopped before their answer: cancelled (client gone, timeout) or past their deadline.
    pub cancelled: Counter,
}

impl Default for Metrics {
    fn default() -> Self {
        Self::new()
    }
}

impl Metrics {
    /// A registry with the HTTP metrics and, on Linux, the process metrics.
    pub fn new() -> Self {
        let mut registry = Registry::default();
        let requests = Family::<RequestLabels, Counter>::default();
        let latency: LatencyFamily = Family::new_with_constructor(|| Histogram::new(LATENCY_BUCKETS_S));
        let in_flight = Gauge::default();
        registry.register(
            "http_requests",
            "HTTP requests answered, by method, matched route and status",
            requests.clone(),
        );
        registry.register_with_unit(
            "http_request_duration",
            "Time from receiving a request to having its response ready, by method, matched route and status",
            Unit::Seconds,
            latency.clone(),
        );
        registry.register("http_requests_in_flight", "HTTP requests being served now", in_flight.clone());
        let by_key = Family::<KeyLabels, Counter>::default();
        registry.register(
            "http_requests_by_key",
            "HTTP requests answered with an access key, by the key's name and status",
            by_key.clone(),
        );
        let work = WorkMetrics::default();
        registry.register("work_queue_depth", "Heavy jobs waiting for a thread of the work pool", work.queued.clone());
        registry.register("work_running", "Heavy jobs running on the work pool", work.running.clone());
        registry.register(
            "work_refused",
            "Heavy requests refused with 503 because the work queue was full",
            work.refused.clone(),
        );
        registry.register(
            "work_cancelled",
            "Heavy jobs stopped before their answer: their client left, or their deadline passed",
            work.cancelled.clone(),
        );
        registry.register_collector(Box::new(ProcessCollector::new()));
        Self { registry, requests, by_key, latency, in_flight, work }
    }

    /// The registry with the figures of the elevation models loaded at start: how many, their
    /// bytes in memory, and the edges of the rectangle around them (none without models).
    pub fn with_terrain(mut self, terrain: &Terrain) -> Self {
        let models = Gauge::<i64>::default();
        models.set(i64::try_from(terrain.models().len()).unwrap_or(i64::MAX));
        self.registry.register("terrain_models", "Elevation models loaded at start", models);
        let bytes = Gauge::<i64>::default();
        bytes.set(i64::try_from(terrain.bytes()).unwrap_or(i64::MAX));
        self.registry.register_with_unit(
            "terrain_memory",
            "Memory the elevation models' samples take",
            Unit::Bytes,
            bytes,
        );
        let edges = Family::<EdgeLabels, Gauge<f64, AtomicU64>>::default();
        if let Some(b) = terrain.bounds() {
            for (edge, degrees) in
                [("west", b.west_deg), ("south", b.south_deg), ("east", b.east_deg), ("north", b.north_deg)]
            {
                edges.get_or_create(&EdgeLabels { edge }).set(degrees);
            }
        }
        self.registry.register(
            "terrain_bounds_degrees",
            "Edges of the rectangle around the elevation models, degrees of longitude (west, east) and latitude (south, north)",
            edges,
        );
        self
    }

    /// Every metric in the Prometheus text format.
    pub fn render(&self) -> String {
        let mut text = String::with_capacity(8 * 1024);
        // Writing to a String cannot fail; an error here would come from a metric's own encoder.
        if let Err(error) = prometheus_text::encode(&mut text, &self.registry) {
            tracing::error!(%error, "cannot encode the metrics");
        }
        text
    }

    /// Counts a request answered with `status` after `seconds`, under its `method`, matched
    /// `route` and, when it gave one, its access key's name.
    pub fn answered(&self, method: &'static str, route: String, status: u16, seconds: f64, key: Option<&str>) {
        let labels = RequestLabels { method, route, status };
        self.requests.get_or_create(&labels).inc();
        self.latency.get_or_create(&labels).observe(seconds);
        if let Some(key) = key {
            self.by_key.get_or_create(&KeyLabels { key: key.to_owned(), status }).inc();
        }
    }

    /// The gauge of requests being served.
    pub fn in_flight(&self) -> &Gauge {
        &self.in_flight
    }
}

/// Figures of this process, read from `/proc/self` at each scrape (Linux; elsewhere none).
#[derive(Debug)]
struct ProcessCollector {
    /// Clock ticks per second of `/proc/self/stat` (`USER_HZ`, 100 on every Linux platform we
    /// build for; the Prometheus Go client assumes the same).
    ticks_per_second: f64,
}

impl ProcessCollector {
    fn new() -> Self {
        Self { ticks_per_second: 100.0 }
    }
}

/// What one scrape reads about the process.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
struct ProcessFigures {
    cpu_seconds: Option<f64>,
    resident_bytes: Option<f64>,
    virtual_bytes: Option<f64>,
    start_time_seconds: Option<f64>,
    threads: Option<i64>,
    open_fds: Option<i64>,
    max_fds: Option<i64>,
}

impl ProcessCollector {
    fn read(&self) -> ProcessFigures {
        let mut figures = ProcessFigures::default();
        if let Ok(stat) = fs::read_to_string("/proc/self/stat") {
            let boot_time = fs::read_to_string("/proc/stat").ok().and_then(|s| boot_time_seconds(&s));
            parse_stat(&stat, self.ticks_per_second, boot_time, &mut figures);
        }
        if let Ok(status) = fs::read_to_string("/proc/self/status") {
            figures.resident_bytes = status_kib(&status, "VmRSS:").map(|kib| kib * 1024.0);
            figures.virtual_bytes = status_kib(&status, "VmSize:").map(|kib| kib * 1024.0);
        }
        if let Ok(entries) = fs::read_dir("/proc/self/fd") {
            figures.open_fds = i64::try_from(entries.count()).ok();
        }
        if let Ok(limits) = fs::read_to_string("/proc/self/limits") {
            figures.max_fds = max_open_files(&limits);
        }
        figures
    }
}

/// Fills CPU time, threads and start time from `/proc/self/stat`.
fn parse_stat(stat: &str, ticks_per_second: f64, boot_time: Option<f64>, figures: &mut ProcessFigures) {
    // The command name (field 2) is in parentheses and may hold spaces: fields count from after it.
    let Some(after_name) = stat.rfind(')').map(|i| &stat[i + 1..]) else {
        return;
    };
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    // after_name starts at field 3 (state), so field n is fields[n - 3].
    let field = |n: usize| fields.get(n - 3).and_then(|f| f.parse::<f64>().ok());
    if let (Some(user), Some(system)) = (field(14), field(15)) {
        figures.cpu_seconds = Some((user + system) / ticks_per_second);
    }
    figures.threads = fields.get(20 - 3).and_then(|f| f.parse().ok());
    if let (Some(start), Some(boot)) = (field(22), boot_time) {
        figures.start_time_seconds = Some(boot + start / ticks_per_second);
    }
}

/// The `btime` line of `/proc/stat`: when the machine booted, seconds since the Unix epoch.
fn boot_time_seconds(stat: &str) -> Option<f64> {
    stat.lines().find_map(|line| line.strip_prefix("btime")).and_then(|v| v.trim().parse().ok())
}

/// A `Key:   123 kB` line of `/proc/self/status`, in KiB.
fn status_kib(status: &str, key: &str) -> Option<f64> {
    let line = status.lines().find_map(|line| line.strip_prefix(key))?;
    line.split_whitespace().next()?.parse().ok()
}

/// The soft limit of `Max open files` in `/proc/self/limits` (none when `unlimited`).
fn max_open_files(limits: &str) -> Option<i64> {
    let line = limits.lines().find_map(|line| line.strip_prefix("Max open files"))?;
    line.split_whitespace().next()?.parse().ok()
}

impl Collector for ProcessCollector {
    fn encode(&self, mut encoder: DescriptorEncoder) -> Result<(), std::fmt::Error> {
        let figures = self.read();
        if let Some(value) = figures.cpu_seconds {
            let counter = ConstCounter::new(value);
            let metric = encoder.encode_descriptor(
                "process_cpu",
                "User and system CPU time spent",
                Some(&Unit::Seconds),
                counter.metric_type(),
            )?;
            counter.encode(metric)?;
        }
        let measures = [
            ("process_resident_memory", "Resident memory size", Unit::Bytes, figures.resident_bytes),
            ("process_virtual_memory", "Virtual memory size", Unit::Bytes, figures.virtual_bytes),
            (
                "process_start_time",
                "Start time of the process since the Unix epoch",
                Unit::Seconds,
                figures.start_time_seconds,
            ),
        ];
        for (name, help, unit, value) in measures {
            if let Some(value) = value {
                let gauge = ConstGauge::new(value);
                let metric = encoder.encode_descriptor(name, help, Some(&unit), gauge.metric_type())?;
                gauge.encode(metric)?;
            }
        }
        let counts = [
            ("process_threads", "Operating system threads in the process", figures.threads),
            ("process_open_fds", "Open file descriptors", figures.open_fds),
            ("process_max_fds", "Most open file descriptors allowed", figures.max_fds),
        ];
        for (name, help, value) in counts {
            if let Some(value) = value {
                let gauge = ConstGauge::new(value);
                let metric = encoder.encode_descriptor(name, help, None, gauge.metric_type())?;
                gauge.encode(metric)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proc_files_are_parsed() {
        let stat = "4242 (tokio (runtime) x) S 1 2 3 4 5 6 7 8 9 10 250 50 0 0 20 0 7 0 1000 123456 789";
        let mut figures = ProcessFigures::default();
        parse_stat(stat, 100.0, Some(1_700_000_000.0), &mut figures);
        assert_eq!(figures.cpu_seconds, Some(3.0));
        assert_eq!(figures.threads, Some(7));
        assert_eq!(figures.start_time_seconds, Some(1_700_000_010.0));
        assert_eq!(boot_time_seconds("cpu 1 2 3\nbtime 1700000000\nprocesses 9\n"), Some(1_700_000_000.0));
        assert_eq!(status_kib("Name:\tx\nVmSize:\t  20000 kB\nVmRSS:\t   5120 kB\n", "VmRSS:"), Some(5120.0));
        let limits = "Limit                     Soft Limit           Hard Limit           Units\n\
                      Max open files            1024                 524288               files\n";
        assert_eq!(max_open_files(limits), Some(1024));
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn the_process_figures_are_read_on_linux() {
        let text = Metrics::new().render();
        for name in [
            "process_cpu_seconds_total",
            "process_resident_memory_bytes",
            "process_start_time_seconds",
            "process_open_fds",
            "process_max_fds",
            "process_threads",
        ] {
            assert!(text.lines().any(|line| line.starts_with(&format!("{name} "))), "{name} missing from\n{text}");
        }
    }
}
