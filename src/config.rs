//! Settings of one service instance, and the readiness handle it shares with the binary.

use std::fmt;
use std::num::NonZeroU32;
use std::str::FromStr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use axum::http::{HeaderValue, Uri};

use crate::keys::KeyFile;
use crate::terrain::Terrain;

/// What an instance of the service is configured with. The binary builds it from its command
/// line and environment (`airdrop-planner --help`); the tests start from [`Config::default`].
#[derive(Debug, Clone)]
pub struct Config {
    /// Most samples a trajectory response may have.
    pub max_trajectory_points: usize,
    /// Largest request body accepted, bytes; a larger one is answered 413.
    pub body_limit_bytes: usize,
    /// Largest body of `POST /v1/batch`, bytes (up to 1,000 requests in one body).
    pub batch_body_limit_bytes: usize,
    /// Largest GRIB2 body of `POST /v1/soundings`, bytes (a forecast file).
    pub grib_body_limit_bytes: usize,
    /// Longest a request may take, body upload included; a slower one is answered 408, and its
    /// work is stopped.
    pub request_timeout: Duration,
    /// Most requests served at once; one more is answered 503 with `retry-after` (the health,
    /// readiness and metrics endpoints are exempt, so probes and scrapes still work under load).
    pub max_concurrent_requests: usize,
    /// Which browser origins may call the API (CORS).
    pub cors_allowed_origins: AllowedOrigins,
    /// Whether the instance is ready; the binary marks it not ready when it starts shutting down.
    pub readiness: Readiness,
    /// Most evaluations of the equations of motion one request may take; a request estimated
    /// to need more is answered 422 before it runs.
    pub work_budget_evaluations: u64,
    /// Most output points one request may produce (trajectory samples over a batch, kept Monte
    /// Carlo impacts); a request that would produce more is answered 422 before it runs.
    pub output_budget_points: u64,
    /// Threads of the pool that runs heavy requests.
    pub workers: usize,
    /// Heavy requests that may wait for a worker; one more is answered 503 with `retry-after`.
    pub work_queue: usize,
    /// Longest the upload of a request body may take once its head has arrived; a slower one is
    /// answered 408 and its connection closed.
    pub upload_timeout: Duration,
    /// Most bytes of request bodies held at once (uploads in flight and bodies being answered);
    /// a body that does not fit is answered 503 with `retry-after`. A body holds its declared
    /// length (at most `body_limit_bytes`) before it is read, and more only as its bytes arrive.
    pub upload_budget_bytes: usize,
    /// Most bytes of that budget the bodies of one client (its key, or its address) may hold.
    pub upload_budget_per_client_bytes: usize,
    /// Most bytes of answers held at once while they are sent; an answer that does not fit is
    /// answered 503 with `retry-after` instead.
    pub answer_budget_bytes: usize,
    /// The access keys every `/v1` request needs (none: open).
    pub api_keys: Option<KeyFile>,
    /// With keys, also require one for `/metrics`, `/docs` and `/openapi.json`.
    pub protect_docs: bool,
    /// Each client's rate limit over the `/v1` routes (none: unlimited).
    pub rate_limit: Option<Rate>,
    /// The elevation models loaded at start (none by default).
    pub terrain: Arc<Terrain>,
}

/// The default number of heavy workers: one less than the cores, at least one, so that one core
/// stays for the light requests.
pub fn default_workers() -> usize {
    std::thread::available_parallelism().map_or(1, |cores| cores.get().saturating_sub(1)).max(1)
}

impl Default for Config {
    fn default() -> Self {
        Self {
            max_trajectory_points: 10_000,
            body_limit_bytes: 64 * 1024,
            batch_body_limit_bytes: 4 * 1024 * 1024,
            grib_body_limit_bytes: 32 * 1024 * 1024,
            request_timeout: Duration::from_secs(10),
            max_concurrent_requests: 512,
            cors_allowed_origins: AllowedOrigins::None,
            readiness: Readiness::default(),
            work_budget_evaluations: 50_000_000,
            output_budget_points: 200_000,
            workers: default_workers(),
            work_queue: 16,
            upload_timeout: Duration::from_secs(5),
            upload_budget_bytes: 64 * 1024 * 1024,
            upload_budget_per_client_bytes: 32 * 1024 * 1024,
            answer_budget_bytes: 64 * 1024 * 1024,
            api_keys: None,
            protect_docs: false,
            rate_limit: None,
            terrain: Arc::default(),
        }
    }
}

impl Config {
    /// Longest a GRIB2 body may take to arrive: the upload timeout per batch body limit of
    /// bytes (the batch route's pace), at least the upload timeout.
    pub fn grib_upload_timeout(&self) -> Duration {
        let scale = self.grib_body_limit_bytes as f64 / self.batch_body_limit_bytes.max(1) as f64;
        self.upload_timeout.mul_f64(scale.max(1.0))
    }
}

/// A rate: tokens per second and the bucket's size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rate {
    /// Tokens per second.
    pub per_second: NonZeroU32,
    /// The bucket's size: how many requests may come at once.
    pub burst: NonZeroU32,
}

impl std::str::FromStr for Rate {
    type Err = String;

    /// `RATE` (the burst equal to it) or `RATE/BURST`, requests per second.
    fn from_str(text: &str) -> Result<Self, String> {
        let number = |part: &str| {
            part.trim().parse::<u32>().ok().and_then(NonZeroU32::new).ok_or_else(|| {
                format!("{text:?} is not a rate: give RATE or RATE/BURST, whole requests per second above 0")
            })
        };
        match text.split_once('/') {
            Some((rate, burst)) => Ok(Self { per_second: number(rate)?, burst: number(burst)? }),
            None => number(text).map(|rate| Self { per_second: rate, burst: rate }),
        }
    }
}

/// Whether the instance accepts new work: `/readyz` answers 200 while it does, 503 once the
/// binary has begun to shut down. Clones share one flag.
#[derive(Debug, Clone, Default)]
pub struct Readiness(Arc<AtomicBool>);

impl Readiness {
    /// True until [`Readiness::shut_down`] is called on this handle or a clone of it.
    pub fn is_ready(&self) -> bool {
        !self.0.load(Ordering::Acquire)
    }

    /// Marks the instance not ready, for good: it is shutting down.
    pub fn shut_down(&self) {
        self.0.store(true, Ordering::Release);
    }
}

/// The browser origins allowed to call the API across origins (CORS).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum AllowedOrigins {
    /// No cross-origin calls: no CORS headers are sent (same-origin pages and non-browser
    /// clients are unaffected).
    #[default]
    None,
    /// Any origin (`*`).
    Any,
    /// These origins, each `scheme://host[:port]`.
    List(Vec<HeaderValue>),
}

/// A malformed setting, with what is wrong in words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigError(String);

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ConfigError {}

impl FromStr for AllowedOrigins {
    type Err = ConfigError;

    /// Parses `""` (none), `*` (any) or a comma-separated list of origins such as
    /// `https://map.example.org,http://localhost:3000`.
    fn from_str(text: &str) -> Result<Self, ConfigError> {
        let text = text.trim();
        if text.is_empty() {
            return Ok(Self::None);
        }
        if text == "*" {
            return Ok(Self::Any);
        }
        text.split(',').map(|origin| parse_origin(origin.trim())).collect::<Result<Vec<_>, _>>().map(Self::List)
    }
}

/// One origin: `http` or `https`, a host, an optional port, and nothing else.
fn parse_origin(origin: &str) -> Result<HeaderValue, ConfigError> {
    let bad = |why: &str| ConfigError(format!("invalid origin `{origin}`: {why} (expected scheme://host[:port])"));
    if origin == "*" {
        return Err(bad("`*` cannot be combined with other origins"));
    }
    let uri: Uri = origin.parse().map_err(|_| bad("not a URL"))?;
    match uri.scheme_str() {
        Some("http" | "https") => {}
        _ => return Err(bad("the scheme must be http or https")),
    }
    let authority = uri.authority().ok_or_else(|| bad("no host"))?;
    if authority.as_str().contains('@') || authority.host().is_empty() {
        return Err(bad("no host"));
    }
    if !matches!(uri.path(), "" | "/") || uri.query().is_some() {
        return Err(bad("an origin has no path or query"));
    }
    let normalized = format!("{}://{}", uri.scheme_str().unwrap_or_default(), authority).to_ascii_lowercase();
    HeaderValue::from_str(&normalized).map_err(|_| bad("not a valid header value"))
}

/// Parses a duration written as a number and a unit: `250ms`, `10s`, `2m`; a bare number is
/// seconds. Fractions are allowed (`1.5s`); the result must be positive and at most a day.
pub fn parse_duration(text: &str) -> Result<Duration, ConfigError> {
    match seconds(text)? {
        0.0 => Err(ConfigError(format!("invalid duration `{}`: must be more than 0", text.trim()))),
        seconds => Ok(Duration::from_secs_f64(seconds)),
    }
}

/// Parses a duration that may be zero (`0s` means none); otherwise as [`parse_duration`].
pub fn parse_duration_or_zero(text: &str) -> Result<Duration, ConfigError> {
    seconds(text).map(Duration::from_secs_f64)
}

/// The seconds of a duration in [0, one day].
fn seconds(text: &str) -> Result<f64, ConfigError> {
    let text = text.trim();
    let bad = || ConfigError(format!("invalid duration `{text}`: expected e.g. 250ms, 10s or 2m"));
    let split = text.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(text.len());
    let (number, unit) = text.split_at(split);
    let number: f64 = number.parse().map_err(|_| bad())?;
    let seconds = match unit.trim() {
        "ms" => number / 1000.0,
        "" | "s" => number,
        "m" | "min" => number * 60.0,
        _ => return Err(bad()),
    };
    if !(seconds.is_finite() && (0.0..=86_400.0).contains(&seconds)) {
        return Err(ConfigError(format!("invalid duration `{text}`: must be at most a day")));
    }
    Ok(seconds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_read_as_rate_or_rate_over_burst() {
        let rate: Rate = "5/20".parse().unwrap();
        assert_eq!((rate.per_second.get(), rate.burst.get()), (5, 20));
        let rate: Rate = "8".parse().unwrap();
        assert_eq!((rate.per_second.get(), rate.burst.get()), (8, 8));
        assert!("0".parse::<Rate>().is_err() && "5/x".parse::<Rate>().is_err());
    }

    #[test]
    fn durations_take_a_unit() {
        assert_eq!(parse_duration("10s"), Ok(Duration::from_secs(10)));
        assert_eq!(parse_duration("10"), Ok(Duration::from_secs(10)));
        assert_eq!(parse_duration("250ms"), Ok(Duration::from_millis(250)));
        assert_eq!(parse_duration("1.5s"), Ok(Duration::from_millis(1500)));
        assert_eq!(parse_duration("2m"), Ok(Duration::from_secs(120)));
        for bad in ["", "s", "0s", "-1s", "10h", "ten", "1e3s", "100000000s", "NaN"] {
            assert!(parse_duration(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_duration_or_zero("0s"), Ok(Duration::ZERO));
        assert_eq!(parse_duration_or_zero("0"), Ok(Duration::ZERO));
        assert_eq!(parse_duration_or_zero("5s"), Ok(Duration::from_secs(5)));
        assert!(parse_duration_or_zero("-1s").is_err());
        assert!(parse_duration_or_zero("0x").is_err());
    }

    #[test]
    fn origins_are_checked_and_normalized() {
        assert_eq!("".parse(), Ok(AllowedOrigins::None));
        assert_eq!(" * ".parse(), Ok(AllowedOrigins::Any));
        assert_eq!(
            "https://Map.example.org, http://localhost:3000/".parse(),
            Ok(AllowedOrigins::List(vec![
                HeaderValue::from_static("https://map.example.org"),
                HeaderValue::from_static("http://localhost:3000"),
            ]))
        );
        for bad in
            ["map.example.org", "ftp://x.org", "https://x.org/path", "https://x.org,*", "https://", "https://u@x"]
        {
            assert!(bad.parse::<AllowedOrigins>().is_err(), "{bad}");
        }
    }

    #[test]
    fn readiness_is_shared_by_clones() {
        let readiness = Readiness::default();
        let clone = readiness.clone();
        assert!(readiness.is_ready());
        clone.shut_down();
        assert!(!readiness.is_ready());
    }
}
