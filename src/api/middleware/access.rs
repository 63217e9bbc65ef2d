//! Who may plan: access keys and per-client rate limits, both off by default.
//!
//! - **Keys** (`--api-keys-file`): one key per line, `name:key` or a bare key (named by its line),
//!   `#` comments and blank lines allowed. With keys, every `/v1` request needs
//!   `Authorization: Bearer <key>`; a missing, malformed or unknown key is 401 with
//!   `WWW-Authenticate: Bearer`, the same answer whatever was wrong. Keys are compared in
//!   constant time (each candidate against every key) and never logged: logs and metrics carry
//!   the key's name. The probes, the planner page and (unless `--protect-docs`) `/metrics`,
//!   `/docs` and `/openapi.json` stay open. The file is reloaded on SIGHUP.
//! - **Rate limits** (`--rate-limit RATE[/BURST]`): a token bucket per client (its key's name,
//!   or its address without keys) over the `/v1` routes. Every request takes a token on arrival;
//!   a request's estimated cost takes more when it is known (a batch's items, a Monte Carlo run's
//!   samples, one per typical fall of heavy work), at most a full burst, so one large request
//!   empties the bucket rather than being refused for ever. Past the bucket: 429 with
//!   `retry-after`. Failed authentications are limited per address, before any body is read:
//!   once an address has used up its failures, everything it sends to a guarded route is 429,
//!   its key not even looked at, until its next failure is allowed (one every 2 s), so that the
//!   limit slows guessing down rather than relabelling it.

use std::collections::HashMap;
use std::fmt;
use std::hash::Hash;
use std::net::{IpAddr, SocketAddr};
use std::num::NonZeroU32;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::{Duration, Instant};

use axum::extract::{ConnectInfo, FromRequestParts, Request};
use axum::http::request::Parts;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use governor::clock::{Clock, DefaultClock};
use governor::{DefaultKeyedRateLimiter, Quota, RateLimiter};

use crate::api::error::Problem;
use crate::api::jobs::{Meter, RETRY_AFTER_S};
use crate::config::Rate;
use crate::keys::KeyFile;
use crate::shares::{Client, Seat};

/// Failed authentications an address may make per minute (and at once).
const AUTH_FAILURES_PER_MINUTE: u32 = 30;

/// The detail of a 429 to an address locked out after its failed authentications.
const LOCKED_OUT: &str =
    "too many failed authentications from your address; no key from it is checked until its next try";

/// Buckets kept for at least this many clients before full ones are dropped.
const PRUNE_FLOOR: usize = 1024;

/// Keyed token buckets whose map is pruned as it grows: when it has doubled since the last
/// prune, the buckets that are full again (clients idle long enough) are dropped, so memory
/// follows the clients active within a refill time, not every client ever seen.
struct Buckets<K: Hash + Eq + Clone> {
    limiter: DefaultKeyedRateLimiter<K>,
    prune_at: AtomicUsize,
}

impl<K: Hash + Eq + Clone> fmt::Debug for Buckets<K> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Buckets").field("clients", &self.limiter.len()).finish()
    }
}

impl<K: Hash + Eq + Clone> Buckets<K> {
    fn new(quota: Quota) -> Self {
        Self { limiter: RateLimiter::keyed(quota), prune_at: AtomicUsize::new(PRUNE_FLOOR) }
    }

    /// Takes `tokens` from `key`'s bucket: `Err(wait)` when they are not there yet, `Err(None)`
    /// when the bucket could never hold them.
    fn check(&self, key: &K, tokens: NonZeroU32) -> Result<(), Option<Duration>> {
        let outcome = match self.limiter.check_key_n(key, tokens) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(not_until)) => Err(Some(not_until.wait_time_from(DefaultClock::default().now()))),
            Err(_) => Err(None),
        };
        let len = self.limiter.len();
        if len >= self.prune_at.load(Ordering::Relaxed) {
            self.limiter.retain_recent();
            self.limiter.shrink_to_fit();
            self.prune_at.store((2 * self.limiter.len()).max(PRUNE_FLOOR), Ordering::Relaxed);
        }
        outcome
    }
}

/// The buckets of every client.
pub struct RateLimits {
    rate: Rate,
    buckets: Buckets<Client>,
}

impl fmt::Debug for RateLimits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("RateLimits").field("rate", &self.rate).finish_non_exhaustive()
    }
}

impl RateLimits {
    /// Buckets of `rate`.
    pub fn new(rate: Rate) -> Self {
        let quota = Quota::per_second(rate.per_second).allow_burst(rate.burst);
        Self { rate, buckets: Buckets::new(quota) }
    }

    /// Takes `tokens` (at most a full bucket) from `client`'s bucket, or says how long to wait.
    fn take(&self, client: &Client, tokens: u32) -> Result<(), Duration> {
        let tokens = NonZeroU32::new(tokens.clamp(1, self.rate.burst.get())).unwrap_or(self.rate.burst);
        // `None` never happens: the tokens are capped at the bucket's size.
        self.buckets.check(client, tokens).map_err(|wait| wait.unwrap_or(Duration::from_secs(1)))
    }
}

/// Addresses that have used up their failed authentications, each until its next one is allowed.
#[derive(Debug, Default)]
struct Lockouts(Mutex<HashMap<IpAddr, Instant>>);

impl Lockouts {
    /// How long `address` stays locked out, if it is.
    fn remaining(&self, address: &IpAddr) -> Option<Duration> {
        let until = *self.0.lock().unwrap_or_else(PoisonError::into_inner).get(address)?;
        until.checked_duration_since(Instant::now()).filter(|wait| !wait.is_zero())
    }

    /// Locks `address` out for `wait`; forgets the lockouts that have ended when there are many.
    fn lock_out(&self, address: IpAddr, wait: Duration) {
        let mut lockouts = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        let now = Instant::now();
        if lockouts.len() >= PRUNE_FLOOR {
            lockouts.retain(|_, until| *until > now);
        }
        lockouts.insert(address, now + wait);
    }
}

/// The access settings of a server.
#[derive(Debug, Clone)]
pub struct Access {
    keys: Option<KeyFile>,
    protect_docs: bool,
    limits: Option<Arc<RateLimits>>,
    failures: Arc<Buckets<IpAddr>>,
    lockouts: Arc<Lockouts>,
}

impl Access {
    /// Keys from `keys` (none: open), `/metrics`, `/docs` and `/openapi.json` behind them when
    /// `protect_docs`, and per-client buckets of `rate`.
    pub fn new(keys: Option<KeyFile>, protect_docs: bool, rate: Option<Rate>) -> Self {
        let per_minute = NonZeroU32::new(AUTH_FAILURES_PER_MINUTE).unwrap_or(NonZeroU32::MIN);
        Self {
            keys,
            protect_docs,
            limits: rate.map(|rate| Arc::new(RateLimits::new(rate))),
            failures: Arc::new(Buckets::new(Quota::per_minute(per_minute))),
            lockouts: Arc::default(),
        }
    }

    /// Whether `path` needs a key (when there are keys).
    fn guarded(&self, path: &str) -> bool {
        let docs = path == "/metrics" || path == "/openapi.json" || path == "/docs" || path.starts_with("/docs/");
        path.starts_with("/v1/") || (self.protect_docs && docs)
    }
}

/// A request's client and its buckets, put in the request's extensions by [`guard`]: the
/// handler hands it to the admission, which charges the request's estimated cost to it.
#[derive(Debug, Clone, Default)]
pub struct Charge(Option<(Arc<RateLimits>, Client)>);

impl Meter for Charge {
    /// Takes `tokens - 1` more tokens (the request's estimated cost beyond the token it took on
    /// arrival), when rate limits are on; at most what a full bucket holds beside the arrival's
    /// token, so that a large request empties it rather than being refused for ever.
    fn charge(&self, tokens: u64) -> Result<(), Problem> {
        let Some((limits, client)) = &self.0 else {
            return Ok(());
        };
        let extra = u32::try_from(tokens.saturating_sub(1)).unwrap_or(u32::MAX).min(limits.rate.burst.get() - 1);
        if extra == 0 {
            return Ok(());
        }
        limits
            .take(client, extra)
            .map_err(|wait| too_many(wait, "this request's cost is more than what is left of your rate limit"))
    }
}

/// A request without the access layer (a router built without it) is charged nothing.
impl<S: Send + Sync> FromRequestParts<S> for Charge {
    type Rejection = std::convert::Infallible;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<Self, Self::Rejection> {
        Ok(parts.extensions.get::<Charge>().cloned().unwrap_or_default())
    }
}

/// A 429 telling the client to wait `wait`.
fn too_many(wait: Duration, detail: &str) -> Problem {
    let seconds = wait.as_secs_f64().ceil().max(1.0) as u64;
    Problem::new(StatusCode::TOO_MANY_REQUESTS, format!("{detail}: retry in {seconds} s")).with_retry_after(seconds)
}

/// The bearer token of `request`, if it has a well-formed one.
fn bearer(request: &Request) -> Option<&[u8]> {
    let value = request.headers().get(header::AUTHORIZATION)?.as_bytes();
    let (scheme, token) = value.split_at_checked(7)?;
    (scheme.eq_ignore_ascii_case(b"bearer ") && !token.is_empty()).then_some(token)
}

/// The middleware: the key checked on the guarded routes (401, and failures limited per
/// address: 429 without a look at the key while an address is locked out), the client's bucket
/// on `/v1` (429), the client named in the request's log span and put in its extensions.
pub async fn guard(access: &Access, mut request: Request, next: impl AsyncFnOnce(Request) -> Response) -> Response {
    let address = request
        .extensions()
        .get::<ConnectInfo<SocketAddr>>()
        .map_or(IpAddr::from([0, 0, 0, 0]), |ConnectInfo(address)| address.ip());
    let path = request.uri().path();
    let api = path.starts_with("/v1/");
    let client = match &access.keys {
        Some(file) if access.guarded(path) => {
            if let Some(wait) = access.lockouts.remaining(&address) {
                return too_many(wait, LOCKED_OUT).into_response();
            }
            let keys = file.current();
            match bearer(&request).and_then(|token| keys.name_of(token)) {
                Some(name) => Client::Key(name.to_owned()),
                None => {
                    if let Err(wait) = access.failures.check(&address, NonZeroU32::MIN) {
                        let wait = wait.unwrap_or(Duration::from_secs(60));
                        tracing::warn!(%address, wait_ms = wait.as_millis() as u64, "too many failed authentications; locked out");
                        access.lockouts.lock_out(address, wait);
                        return too_many(wait, LOCKED_OUT).into_response();
                    }
                    tracing::warn!(%address, "request without a valid access key");
                    return unauthorized();
                }
            }
        }
        Some(_) => Client::Address(address),
        None => Client::Address(address),
    };
    tracing::Span::current().record("client", tracing::field::display(&client));
    if let (Client::Key(_), Some(Seat(seat))) = (&client, request.extensions().get::<Seat>())
        && seat.lock().unwrap_or_else(PoisonError::into_inner).transfer(client.clone()).is_err()
    {
        tracing::warn!(%client, "a key holds its share of the connections; closing a connection of it");
        let detail = format!("the connections of your key hold its share of this server's; retry in {RETRY_AFTER_S} s");
        let mut response =
            Problem::new(StatusCode::SERVICE_UNAVAILABLE, detail).with_retry_after(RETRY_AFTER_S).into_response();
        response.headers_mut().insert(header::CONNECTION, HeaderValue::from_static("close"));
        return response;
    }
    if let Some(limits) = access.limits.as_ref().filter(|_| api) {
        if let Err(wait) = limits.take(&client, 1) {
            return too_many(wait, "you are over your rate limit").into_response();
        }
        request.extensions_mut().insert(Charge(Some((limits.clone(), client.clone()))));
    }
    request.extensions_mut().insert(client.clone());
    let mut response = next(request).await;
    // For the metrics, which count requests by key name.
    if let Client::Key(_) = &client {
        response.extensions_mut().insert(client);
    }
    response
}

/// 401 with `WWW-Authenticate: Bearer`, the same whatever was wrong with the key.
fn unauthorized() -> Response {
    let mut response = Problem::new(
        StatusCode::UNAUTHORIZED,
        "this server needs an access key: send the header `Authorization: Bearer <key>`",
    )
    .into_response();
    response.headers_mut().insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_of_idle_clients_are_dropped_as_the_map_grows() {
        // One token per 200 ms; governor drops a bucket once it has been full for one period.
        let period = Duration::from_millis(200);
        let buckets = Buckets::new(Quota::with_period(period).expect("a period").allow_burst(NonZeroU32::MIN));
        // Clients seen once, each bucket emptied: none may be dropped while it refills.
        for client in 0..PRUNE_FLOOR as u32 {
            assert_eq!(buckets.check(&client, NonZeroU32::MIN), Ok(()));
        }
        assert_eq!(buckets.limiter.len(), PRUNE_FLOOR);
        assert!(buckets.check(&0, NonZeroU32::MIN).is_err(), "the first client's bucket is kept, empty");
        // Later those buckets are full again: when the map has doubled they are dropped and the
        // new clients' kept.
        std::thread::sleep(3 * period);
        for client in PRUNE_FLOOR as u32..2 * PRUNE_FLOOR as u32 {
            assert_eq!(buckets.check(&client, NonZeroU32::MIN), Ok(()));
        }
        assert_eq!(buckets.limiter.len(), PRUNE_FLOOR, "{buckets:?} kept");
        assert!(buckets.check(&(2 * PRUNE_FLOOR as u32 - 1), NonZeroU32::MIN).is_err(), "a new client's kept");
        let two = NonZeroU32::new(2).unwrap();
        assert_eq!(buckets.check(&u32::MAX, two), Err(None), "more than a bucket holds");
    }

    #[test]
    fn a_bucket_empties_and_refills() {
        let limits = RateLimits::new("10/3".parse().unwrap());
        let client = Client::Key("a".into());
        for _ in 0..3 {
            assert!(limits.take(&client, 1).is_ok());
        }
        let wait = limits.take(&client, 1).unwrap_err();
        assert!(wait <= Duration::from_millis(100), "{wait:?}");
        // Another client has its own bucket; a cost over the bucket takes it all.
        let other = Client::Key("b".into());
        assert!(limits.take(&other, 1000).is_ok());
        assert!(limits.take(&other, 1).is_err());
    }
}
