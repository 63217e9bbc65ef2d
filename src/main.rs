//! The airdrop-planner binary: wiring only. It reads the configuration, sets up logging, serves
//! the app until SIGTERM or SIGINT, then drains; or prints the OpenAPI document; or checks the
//! health of a running instance (the container's `HEALTHCHECK`).

use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

use airdrop_planner::config::Rate;
use airdrop_planner::config::default_workers;
use airdrop_planner::config::{AllowedOrigins, Readiness, parse_duration, parse_duration_or_zero};
use airdrop_planner::keys::KeyFile;
use airdrop_planner::server::{self, ServerSettings};
use airdrop_planner::telemetry::{self, LogFormat};
use airdrop_planner::terrain::{self, Terrain};
use airdrop_planner::tls;
use airdrop_planner::{Config, api, app};
use clap::{CommandFactory, Parser, Subcommand};
use tokio::sync::oneshot;

/// Mission planning for cargo drops from low-speed aircraft and UAVs, over HTTP/JSON.
///
/// Every option can also be set by the environment variable shown with it; an option on the
/// command line wins.
#[derive(Debug, Parser)]
#[command(version, about, long_about = None)]
struct Cli {
    /// Address and port to listen on.
    #[arg(long, env = "AIRDROP_BIND", default_value = "0.0.0.0:8080", global = true)]
    bind: SocketAddr,

    /// What to log: a level (error, warn, info, debug, trace) or comma-separated `target=level`
    /// directives, e.g. `info,tower_http=debug`.
    #[arg(long, env = "AIRDROP_LOG_LEVEL", default_value = "info", value_parser = telemetry::parse_filter, global = true)]
    log_level: String,

    /// Log format: `text` for people, `json` (one object per line) for log collectors.
    #[arg(long, env = "AIRDROP_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text, global = true)]
    log_format: LogFormat,

    /// Browser origins allowed to call the API (CORS): a comma-separated list such as
    /// `https://map.example.org,http://localhost:3000`, `*` for any, empty (the default) for none.
    #[arg(long, env = "AIRDROP_CORS_ALLOWED_ORIGINS", default_value = "", hide_default_value = true, global = true)]
    cors_allowed_origins: AllowedOrigins,

    /// Largest request body accepted, bytes (larger ones get 413).
    #[arg(long, env = "AIRDROP_BODY_LIMIT_BYTES", default_value = "65536",
          value_parser = clap::value_parser!(u32).range(1..), global = true)]
    body_limit_bytes: u32,

    /// Largest body of POST /v1/batch, bytes (it carries many requests in one body).
    #[arg(long, env = "AIRDROP_BATCH_BODY_LIMIT_BYTES", default_value = "4194304",
          value_parser = clap::value_parser!(u32).range(1..), global = true)]
    batch_body_limit_bytes: u32,

    /// Largest GRIB2 body of POST /v1/soundings, bytes (a forecast file; cut a larger download
    /// to a region). Its upload may take the upload timeout per batch body limit of bytes, and
    /// its request as much longer. At most the upload budget and a client's share of it.
    #[arg(long, env = "AIRDROP_GRIB_BODY_LIMIT", default_value = "33554432",
          value_parser = clap::value_parser!(u32).range(1..), global = true)]
    grib_body_limit: u32,

    /// Longest a request may take, upload included (slower ones get 408): e.g. 500ms, 10s, 1m.
    #[arg(long, env = "AIRDROP_REQUEST_TIMEOUT", default_value = "10s", value_parser = parse_duration, global = true)]
    request_timeout: Duration,

    /// Most requests served at once; past it, requests get 503 with retry-after (health,
    /// readiness and metrics are exempt).
    #[arg(long, env = "AIRDROP_MAX_CONCURRENT_REQUESTS", default_value = "512",
          value_parser = clap::value_parser!(u32).range(1..=1_000_000), global = true)]
    max_concurrent_requests: u32,

    /// Most samples a trajectory may have.
    #[arg(long, env = "AIRDROP_MAX_TRAJECTORY_POINTS", default_value = "10000",
          value_parser = clap::value_parser!(u32).range(2..=1_000_000), global = true)]
    max_trajectory_points: u32,

    /// Work budget of one request, in evaluations of the equations of motion (about 20 to 40 ns
    /// each): a request estimated to need more is answered 422 before it runs.
    #[arg(long, env = "AIRDROP_WORK_BUDGET", default_value = "50000000",
          value_parser = clap::value_parser!(u64).range(1_000..), global = true)]
    work_budget: u64,

    /// Output budget of one request, in points (trajectory samples over a batch, kept Monte Carlo
    /// impacts): a request that would produce more is answered 422 before it runs.
    #[arg(long, env = "AIRDROP_OUTPUT_BUDGET", default_value = "200000",
          value_parser = clap::value_parser!(u64).range(2..), global = true)]
    output_budget: u64,

    /// Threads that run heavy requests (default: one less than the cores, at least one).
    #[arg(long, env = "AIRDROP_WORKERS", default_value_t = default_workers() as u16,
          value_parser = clap::value_parser!(u16).range(1..), global = true)]
    workers: u16,

    /// Heavy requests that may wait for a worker; past it, 503 with retry-after.
    #[arg(long, env = "AIRDROP_WORK_QUEUE", default_value = "16",
          value_parser = clap::value_parser!(u32).range(0..=100_000), global = true)]
    work_queue: u32,

    /// Most connections open at once (the process's open-file limit must allow them); past it,
    /// new connections wait in the listen backlog.
    #[arg(long, env = "AIRDROP_MAX_CONNECTIONS", default_value = "1024",
          value_parser = clap::value_parser!(u32).range(1..=1_000_000), global = true)]
    max_connections: u32,

    /// Most connections open at once of one client (default: seven eighths of
    /// --max-connections): from one address, its further ones are closed at once; with access
    /// keys, a connection counts for the key its requests give, and one past the key's share is
    /// answered 503 and closed. So an eighth stays for the others (probes included).
    #[arg(long, env = "AIRDROP_MAX_CONNECTIONS_PER_CLIENT",
          value_parser = clap::value_parser!(u32).range(1..=1_000_000), global = true)]
    max_connections_per_client: Option<u32>,

    /// Longest the head of a request may take to arrive, and longest a keep-alive connection may
    /// stay idle; the connection is then closed. Shorter than the request timeout.
    #[arg(long, env = "AIRDROP_HEADER_READ_TIMEOUT", default_value = "5s", value_parser = parse_duration, global = true)]
    header_read_timeout: Duration,

    /// Longest the body of a request may take to arrive after its head; it is then answered 408
    /// and its connection closed. Shorter than the request timeout.
    #[arg(long, env = "AIRDROP_UPLOAD_TIMEOUT", default_value = "5s", value_parser = parse_duration, global = true)]
    upload_timeout: Duration,

    /// Longest the server waits for a client to take any more of its answer; the connection is
    /// then closed and the answer dropped.
    #[arg(long, env = "AIRDROP_WRITE_TIMEOUT", default_value = "10s", value_parser = parse_duration, global = true)]
    write_timeout: Duration,

    /// Most bytes of request bodies held at once, uploads in flight included; a body that does
    /// not fit is answered 503 with retry-after. A body holds its declared length (at most the
    /// body limit) before it is read, more as its bytes arrive. At least the batch body limit.
    #[arg(long, env = "AIRDROP_UPLOAD_BUDGET_BYTES", default_value = "67108864",
          value_parser = clap::value_parser!(u32).range(1..), global = true)]
    upload_budget_bytes: u32,

    /// Most bytes of that budget the bodies of one client (its key, or its address) may hold
    /// (default: a quarter of the budget, at least the batch and GRIB body limits); past it, 503.
    #[arg(long, env = "AIRDROP_UPLOAD_BUDGET_PER_CLIENT_BYTES",
          value_parser = clap::value_parser!(u32).range(1..), global = true)]
    upload_budget_per_client_bytes: Option<u32>,

    /// Most bytes of answers held at once while they are sent; an answer that does not fit is
    /// answered 503 with retry-after instead. Above the largest answer the output budget allows.
    #[arg(long, env = "AIRDROP_ANSWER_BUDGET_BYTES", default_value = "67108864",
          value_parser = clap::value_parser!(u32).range(1..), global = true)]
    answer_budget_bytes: u32,

    /// On SIGTERM/SIGINT, how long to keep accepting requests while /readyz answers 503, so that
    /// load balancers stop sending traffic first (e.g. 5s in Kubernetes); 0s to stop at once.
    #[arg(long, env = "AIRDROP_SHUTDOWN_DELAY", default_value = "0s", value_parser = parse_duration_or_zero, global = true)]
    shutdown_delay: Duration,

    /// After it stops accepting, how long to wait for the requests in flight before exiting anyway.
    #[arg(long, env = "AIRDROP_SHUTDOWN_GRACE", default_value = "20s", value_parser = parse_duration, global = true)]
    shutdown_grace: Duration,

    /// Serve HTTPS with this certificate chain (PEM), with `--tls-key`; TLS 1.2 and 1.3 only.
    #[arg(long, env = "AIRDROP_TLS_CERT", requires = "tls_key", global = true)]
    tls_cert: Option<PathBuf>,

    /// The private key (PEM) of `--tls-cert`.
    #[arg(long, env = "AIRDROP_TLS_KEY", requires = "tls_cert", global = true)]
    tls_key: Option<PathBuf>,

    /// Access keys: a file of one key per line (`name:key`, or a bare key; `#` comments). With
    /// it, every /v1 request needs `Authorization: Bearer <key>`. Reloaded on SIGHUP.
    #[arg(long, env = "AIRDROP_API_KEYS_FILE", global = true)]
    api_keys_file: Option<PathBuf>,

    /// With access keys, also require one for /metrics, /docs and /openapi.json.
    #[arg(long, env = "AIRDROP_PROTECT_DOCS", global = true)]
    protect_docs: bool,

    /// Rate limit per client (its key, or its address without keys) on /v1: `RATE` or
    /// `RATE/BURST` requests per second, a request weighted by its estimated cost; past it, 429.
    #[arg(long, env = "AIRDROP_RATE_LIMIT", global = true)]
    rate_limit: Option<Rate>,

    /// Elevation models to load at start: a GeoTIFF (EPSG:4326) or SRTM `.hgt` file, or a
    /// directory of them (its `.tif`, `.tiff` and `.hgt` files); repeat the option for more, or
    /// separate paths with `:`. Where models overlap the finer wins, then the one named last.
    #[arg(long, env = "AIRDROP_TERRAIN", value_name = "PATH", value_delimiter = ':', global = true)]
    terrain: Vec<PathBuf>,

    /// Most bytes the elevation models may take in memory (4 a sample); models that need more
    /// stop the start.
    #[arg(long, env = "AIRDROP_TERRAIN_MAX_BYTES", default_value = "268435456",
          value_parser = clap::value_parser!(u64).range(1..), global = true)]
    terrain_max_bytes: u64,

    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Serve the API (the default).
    Serve,
    /// Print the OpenAPI document (`airdrop-planner openapi > openapi/openapi.json`).
    Openapi,
    /// Check a running instance: exit 0 if its GET /healthz answers 200, else 1.
    ///
    /// It asks the bind address (loopback when that is all addresses): the container's
    /// HEALTHCHECK, with no curl in the image.
    Healthcheck {
        /// How long to wait for the answer.
        #[arg(long, default_value = "2s", value_parser = parse_duration)]
        timeout: Duration,
    },
}

impl Cli {
    /// The app's part of the configuration; the key file and the elevation models are read here.
    fn config(&self, readiness: Readiness) -> Result<Config, String> {
        let keys = self.api_keys_file.clone().map(KeyFile::open).transpose().map_err(|error| error.to_string())?;
        let terrain = self.terrain()?;
        Ok(Config {
            max_trajectory_points: self.max_trajectory_points as usize,
            body_limit_bytes: self.body_limit_bytes as usize,
            batch_body_limit_bytes: self.batch_body_limit_bytes as usize,
            grib_body_limit_bytes: self.grib_body_limit as usize,
            request_timeout: self.request_timeout,
            max_concurrent_requests: self.max_concurrent_requests as usize,
            cors_allowed_origins: self.cors_allowed_origins.clone(),
            readiness,
            work_budget_evaluations: self.work_budget,
            output_budget_points: self.output_budget,
            workers: usize::from(self.workers),
            work_queue: self.work_queue as usize,
            upload_timeout: self.upload_timeout,
            upload_budget_bytes: self.upload_budget_bytes as usize,
            upload_budget_per_client_bytes: self.upload_budget_per_client_bytes() as usize,
            answer_budget_bytes: self.answer_budget_bytes as usize,
            api_keys: keys,
            protect_docs: self.protect_docs,
            rate_limit: self.rate_limit,
            terrain: Arc::new(terrain),
        })
    }

    /// The elevation models of `--terrain`, read into memory (and logged when there are any).
    fn terrain(&self) -> Result<Terrain, String> {
        let started = Instant::now();
        let budget = usize::try_from(self.terrain_max_bytes).unwrap_or(usize::MAX);
        let terrain = terrain::load(&self.terrain, budget).map_err(|error| error.to_string())?;
        if let Some(bounds) = terrain.bounds() {
            tracing::info!(
                models = terrain.models().len(),
                bytes = terrain.bytes(),
                max_bytes = self.terrain_max_bytes,
                west_deg = bounds.west_deg,
                south_deg = bounds.south_deg,
                east_deg = bounds.east_deg,
                north_deg = bounds.north_deg,
                load_ms = started.elapsed().as_secs_f64() * 1e3,
                "terrain loaded"
            );
        }
        Ok(terrain)
    }

    /// How connections are handled; the TLS files are read here.
    fn server_settings(&self) -> Result<ServerSettings, String> {
        let tls = match (&self.tls_cert, &self.tls_key) {
            (Some(certificate), Some(key)) => Some(tls::server_config(certificate, key)?),
            _ => None,
        };
        Ok(ServerSettings {
            max_connections: self.max_connections as usize,
            max_connections_per_client: self.max_connections_per_client() as usize,
            header_read_timeout: self.header_read_timeout,
            write_timeout: self.write_timeout,
            tls,
        })
    }

    /// The connections one address may hold: as set, or seven eighths of all (at least one).
    fn max_connections_per_client(&self) -> u32 {
        self.max_connections_per_client.unwrap_or((self.max_connections / 8 * 7).max(1))
    }

    /// The bytes of uploads one client may hold: as set, or a quarter of the budget (at least
    /// the batch and GRIB body limits).
    fn upload_budget_per_client_bytes(&self) -> u32 {
        self.upload_budget_per_client_bytes
            .unwrap_or((self.upload_budget_bytes / 4).max(self.batch_body_limit_bytes).max(self.grib_body_limit))
    }

    /// Settings that are valid alone but not together, in words.
    fn inconsistency(&self) -> Option<String> {
        for (flag, timeout) in
            [("--header-read-timeout", self.header_read_timeout), ("--upload-timeout", self.upload_timeout)]
        {
            if timeout >= self.request_timeout {
                return Some(format!("{flag} must be shorter than --request-timeout"));
            }
        }
        let per_client = self.upload_budget_per_client_bytes();
        [
            (
                self.upload_budget_bytes < self.batch_body_limit_bytes,
                "--upload-budget-bytes must be at least --batch-body-limit-bytes",
            ),
            (
                per_client < self.batch_body_limit_bytes,
                "--upload-budget-per-client-bytes must be at least --batch-body-limit-bytes",
            ),
            (
                self.upload_budget_bytes < self.grib_body_limit,
                "--upload-budget-bytes must be at least --grib-body-limit",
            ),
            (per_client < self.grib_body_limit, "--upload-budget-per-client-bytes must be at least --grib-body-limit"),
            (
                per_client > self.upload_budget_bytes,
                "--upload-budget-per-client-bytes must be at most --upload-budget-bytes",
            ),
            (
                self.max_connections_per_client() > self.max_connections,
                "--max-connections-per-client must be at most --max-connections",
            ),
        ]
        .into_iter()
        .find_map(|(inconsistent, problem)| inconsistent.then(|| problem.to_owned()))
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(problem) = cli.inconsistency() {
        Cli::command().error(clap::error::ErrorKind::ArgumentConflict, problem).exit();
    }
    match cli.command {
        Some(Command::Openapi) => match serde_json::to_string_pretty(&api::openapi()) {
            Ok(document) => {
                println!("{document}");
                ExitCode::SUCCESS
            }
            Err(error) => {
                eprintln!("airdrop-planner: cannot write the OpenAPI document: {error}");
                ExitCode::FAILURE
            }
        },
        Some(Command::Healthcheck { timeout }) => healthcheck(loopback_for(cli.bind), cli.tls_cert.as_deref(), timeout),
        Some(Command::Serve) | None => serve(&cli),
    }
}

/// Serves until a signal, then drains.
fn serve(cli: &Cli) -> ExitCode {
    if let Err(error) = telemetry::init(&cli.log_level, cli.log_format) {
        eprintln!("airdrop-planner: cannot set up logging: {error}");
        return ExitCode::FAILURE;
    }
    let runtime = match tokio::runtime::Builder::new_multi_thread().enable_all().build() {
        Ok(runtime) => runtime,
        Err(error) => {
            eprintln!("airdrop-planner: cannot start the async runtime: {error}");
            return ExitCode::FAILURE;
        }
    };
    runtime.block_on(run(cli))
}

async fn run(cli: &Cli) -> ExitCode {
    let readiness = Readiness::default();
    let settings = cli.server_settings().and_then(|settings| Ok((settings, cli.config(readiness.clone())?)));
    let (settings, config) = match settings {
        Ok(both) => both,
        Err(error) => {
            tracing::error!(%error, "cannot start");
            eprintln!("airdrop-planner: {error}");
            return ExitCode::FAILURE;
        }
    };
    if let Some(keys) = config.api_keys.as_ref() {
        reload_on_hangup(keys.clone());
    }
    let mut signals = match Signals::new() {
        Ok(signals) => signals,
        Err(error) => {
            eprintln!("airdrop-planner: cannot listen for signals: {error}");
            return ExitCode::FAILURE;
        }
    };
    let listener = match tokio::net::TcpListener::bind(cli.bind).await {
        Ok(listener) => listener,
        Err(error) => {
            tracing::error!(address = %cli.bind, %error, "cannot listen");
            eprintln!("airdrop-planner: cannot listen on {}: {error}", cli.bind);
            return ExitCode::FAILURE;
        }
    };
    let address = listener.local_addr().map_or_else(|_| cli.bind.to_string(), |a| a.to_string());
    tracing::info!(
        %address,
        tls = cli.tls_cert.is_some(),
        keys = config.api_keys.as_ref().is_some(),
        rate_limit = ?cli.rate_limit,
        terrain_models = config.terrain.models().len(),
        version = env!("CARGO_PKG_VERSION"),
        body_limit_bytes = config.body_limit_bytes,
        batch_body_limit_bytes = config.batch_body_limit_bytes,
        grib_body_limit_bytes = config.grib_body_limit_bytes,
        request_timeout_ms = config.request_timeout.as_millis() as u64,
        max_concurrent_requests = config.max_concurrent_requests,
        max_trajectory_points = config.max_trajectory_points,
        work_budget = config.work_budget_evaluations,
        output_budget = config.output_budget_points,
        workers = config.workers,
        work_queue = config.work_queue,
        max_connections = cli.max_connections,
        max_connections_per_client = settings.max_connections_per_client,
        header_read_timeout_ms = cli.header_read_timeout.as_millis() as u64,
        write_timeout_ms = cli.write_timeout.as_millis() as u64,
        upload_timeout_ms = config.upload_timeout.as_millis() as u64,
        upload_budget_bytes = config.upload_budget_bytes,
        upload_budget_per_client_bytes = config.upload_budget_per_client_bytes,
        answer_budget_bytes = config.answer_budget_bytes,
        cors = ?config.cors_allowed_origins,
        shutdown_delay_ms = cli.shutdown_delay.as_millis() as u64,
        shutdown_grace_ms = cli.shutdown_grace.as_millis() as u64,
        "listening"
    );

    let (stop_accepting, stopped) = oneshot::channel::<()>();
    let server = server::serve(listener, app(&config), settings, async move {
        let _ = stopped.await;
    });
    let mut server = tokio::spawn(server);

    tokio::select! {
        result = &mut server => return served(result),
        () = signals.recv() => {}
    }
    readiness.shut_down();
    if !cli.shutdown_delay.is_zero() {
        tracing::info!(delay_ms = cli.shutdown_delay.as_millis() as u64, "shutting down: not ready, still serving");
        tokio::select! {
            () = tokio::time::sleep(cli.shutdown_delay) => {}
            () = signals.recv() => tracing::warn!("second signal: skipping the shutdown delay"),
        }
    }
    tracing::info!(grace_ms = cli.shutdown_grace.as_millis() as u64, "shutting down: no new connections, draining");
    let _ = stop_accepting.send(());
    tokio::select! {
        result = &mut server => {
            let code = served(result);
            tracing::info!("shut down");
            code
        }
        () = tokio::time::sleep(cli.shutdown_grace) => {
            tracing::warn!("shutdown grace elapsed with requests still in flight; exiting without them");
            ExitCode::SUCCESS
        }
        () = signals.recv() => {
            tracing::warn!("second signal: exiting without the requests in flight");
            ExitCode::SUCCESS
        }
    }
}

/// Reads the key file again on every SIGHUP; a file that does not read keeps the keys in force.
fn reload_on_hangup(keys: KeyFile) {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        let Ok(mut hangups) = signal(SignalKind::hangup()) else {
            tracing::warn!("cannot listen for SIGHUP: the key file will not be reloaded");
            return;
        };
        tokio::spawn(async move {
            while hangups.recv().await.is_some() {
                match keys.reload() {
                    Ok(count) => tracing::info!(keys = count, "key file reloaded"),
                    Err(error) => tracing::error!(%error, "key file not reloaded; the keys in force stay"),
                }
            }
        });
    }
    #[cfg(not(unix))]
    drop(keys);
}

/// The exit code of the server task.
fn served(result: Result<(), tokio::task::JoinError>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            tracing::error!(%error, "the server task failed");
            ExitCode::FAILURE
        }
    }
}

/// SIGTERM and SIGINT, listened for from creation on (so that a signal that comes right after
/// the `listening` line is not missed and does not kill the process by its default action).
struct Signals {
    #[cfg(unix)]
    terminate: tokio::signal::unix::Signal,
    #[cfg(unix)]
    interrupt: tokio::signal::unix::Signal,
}

impl Signals {
    #[cfg(unix)]
    fn new() -> std::io::Result<Self> {
        use tokio::signal::unix::{SignalKind, signal};
        Ok(Self { terminate: signal(SignalKind::terminate())?, interrupt: signal(SignalKind::interrupt())? })
    }

    #[cfg(not(unix))]
    fn new() -> std::io::Result<Self> {
        Ok(Self {})
    }

    /// Resolves on the next SIGTERM or SIGINT.
    #[cfg(unix)]
    async fn recv(&mut self) {
        let name = tokio::select! {
            _ = self.terminate.recv() => "SIGTERM",
            _ = self.interrupt.recv() => "SIGINT",
        };
        tracing::info!(signal = name, "signal received");
    }

    /// Resolves on the next Ctrl-C.
    #[cfg(not(unix))]
    async fn recv(&mut self) {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
        tracing::info!(signal = "ctrl-c", "signal received");
    }
}

/// Where to reach an instance bound to `bind` from the same host.
fn loopback_for(bind: SocketAddr) -> SocketAddr {
    match bind.ip() {
        IpAddr::V4(ip) if ip.is_unspecified() => SocketAddr::new(Ipv4Addr::LOCALHOST.into(), bind.port()),
        IpAddr::V6(ip) if ip.is_unspecified() => SocketAddr::new(Ipv6Addr::LOCALHOST.into(), bind.port()),
        _ => bind,
    }
}

/// GET /healthz over HTTP/1.1 (HTTPS trusting exactly `certificate` when TLS is on): 0 on 200,
/// 1 otherwise.
fn healthcheck(address: SocketAddr, certificate: Option<&Path>, timeout: Duration) -> ExitCode {
    let scheme = if certificate.is_some() { "https" } else { "http" };
    match probe(address, certificate, timeout) {
        Ok(status) if status == "200" => ExitCode::SUCCESS,
        Ok(status) => {
            eprintln!("airdrop-planner healthcheck: {scheme}://{address}/healthz answered {status}");
            ExitCode::FAILURE
        }
        Err(error) => {
            eprintln!("airdrop-planner healthcheck: {scheme}://{address}/healthz: {error}");
            ExitCode::FAILURE
        }
    }
}

/// The status code of GET /healthz at `address`, over TLS when a certificate is given.
fn probe(address: SocketAddr, certificate: Option<&Path>, timeout: Duration) -> std::io::Result<String> {
    use std::io::{BufRead, BufReader, Write};
    let stream = std::net::TcpStream::connect_timeout(&address, timeout)?;
    stream.set_read_timeout(Some(timeout))?;
    stream.set_write_timeout(Some(timeout))?;
    let mut stream: Box<dyn ReadWrite> = match certificate {
        None => Box::new(stream),
        Some(certificate) => {
            let invalid = |error: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, error);
            let config = tls::pinned_client(certificate).map_err(invalid)?;
            let name = tokio_rustls::rustls::pki_types::ServerName::IpAddress(address.ip().into());
            let connection = tokio_rustls::rustls::ClientConnection::new(config, name)
                .map_err(|error| invalid(error.to_string()))?;
            Box::new(tokio_rustls::rustls::StreamOwned::new(connection, stream))
        }
    };
    // One write: a server may answer (and close) as soon as it has the request line.
    stream.write_all(format!("GET /healthz HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\n\r\n").as_bytes())?;
    stream.flush()?;
    let mut status_line = String::new();
    BufReader::new(stream).read_line(&mut status_line)?;
    match status_line.split_whitespace().collect::<Vec<_>>().as_slice() {
        [version, status, ..] if version.starts_with("HTTP/1.") => Ok((*status).to_owned()),
        _ => Err(std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not an HTTP answer: {status_line:?}"))),
    }
}

/// A byte stream both ways: a TCP connection, or TLS over one.
trait ReadWrite: std::io::Read + std::io::Write {}

impl<T: std::io::Read + std::io::Write> ReadWrite for T {}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_cli_is_well_formed() {
        Cli::command().debug_assert();
    }

    #[test]
    fn the_cli_defaults_are_the_library_defaults() {
        let cli = Cli::try_parse_from(["airdrop-planner"]).expect("defaults parse");
        let config = cli.config(Readiness::default()).expect("no key file to read");
        let default = Config::default();
        assert_eq!(config.max_trajectory_points, default.max_trajectory_points);
        assert_eq!(config.body_limit_bytes, default.body_limit_bytes);
        assert_eq!(config.batch_body_limit_bytes, default.batch_body_limit_bytes);
        assert_eq!(config.grib_body_limit_bytes, default.grib_body_limit_bytes);
        assert_eq!(config.request_timeout, default.request_timeout);
        assert_eq!(config.max_concurrent_requests, default.max_concurrent_requests);
        assert_eq!(config.cors_allowed_origins, default.cors_allowed_origins);
        assert_eq!(config.work_budget_evaluations, default.work_budget_evaluations);
        assert_eq!(config.output_budget_points, default.output_budget_points);
        assert_eq!(config.workers, default.workers);
        assert_eq!(config.work_queue, default.work_queue);
        assert_eq!(config.upload_timeout, default.upload_timeout);
        assert_eq!(config.upload_budget_bytes, default.upload_budget_bytes);
        assert_eq!(config.upload_budget_per_client_bytes, default.upload_budget_per_client_bytes);
        assert_eq!(config.answer_budget_bytes, default.answer_budget_bytes);
        assert!(config.terrain.is_empty() && default.terrain.is_empty());
        assert_eq!(cli.terrain_max_bytes, 256 << 20);
        let settings = cli.server_settings().expect("no TLS files to read");
        assert_eq!((settings.max_connections, settings.max_connections_per_client), (1024, 896));
        assert_eq!(cli.bind, "0.0.0.0:8080".parse().unwrap());
        assert_eq!(cli.shutdown_grace, Duration::from_secs(20));
    }

    #[test]
    fn bad_values_are_refused() {
        for args in [
            &["x", "--bind", "nowhere"][..],
            &["x", "--log-level", "loud"],
            &["x", "--log-format", "xml"],
            &["x", "--body-limit-bytes", "0"],
            &["x", "--batch-body-limit-bytes", "-1"],
            &["x", "--request-timeout", "0s"],
            &["x", "--max-concurrent-requests", "0"],
            &["x", "--max-trajectory-points", "1"],
            &["x", "--cors-allowed-origins", "example.org"],
            &["x", "--shutdown-grace", "forever"],
            &["x", "--workers", "0"],
            &["x", "--work-budget", "10"],
            &["x", "--upload-timeout", "never"],
        ] {
            assert!(Cli::try_parse_from(args).is_err(), "{args:?}");
        }
        for args in [
            &["x", "--upload-timeout", "10s"][..],
            &["x", "--header-read-timeout", "20s"],
            &["x", "--upload-budget-bytes", "1000"],
            &["x", "--upload-budget-per-client-bytes", "1000"],
            &["x", "--upload-budget-per-client-bytes", "100000000"],
            &["x", "--upload-budget-per-client-bytes", "8388608"],
            &["x", "--grib-body-limit", "100000000"],
            &["x", "--max-connections-per-client", "2000"],
        ] {
            let cli = Cli::try_parse_from(args).expect("each alone parses");
            assert!(cli.inconsistency().is_some(), "{args:?}");
        }
        assert_eq!(Cli::try_parse_from(["x"]).unwrap().inconsistency(), None);
        let cli = Cli::try_parse_from(["x", "--terrain", "a.tif:dems", "--terrain", "b.hgt"]).expect("paths");
        assert_eq!(cli.terrain, ["a.tif", "dems", "b.hgt"].map(PathBuf::from));
        assert!(Cli::try_parse_from(["x", "--terrain-max-bytes", "0"]).is_err());
        let cli = Cli::try_parse_from(["x", "healthcheck", "--bind", "127.0.0.1:9"]).expect("global flag");
        assert_eq!(cli.bind, "127.0.0.1:9".parse().unwrap());
    }

    #[test]
    fn the_healthcheck_reaches_wildcard_binds_on_loopback() {
        assert_eq!(loopback_for("0.0.0.0:8080".parse().unwrap()), "127.0.0.1:8080".parse().unwrap());
        assert_eq!(loopback_for("[::]:8080".parse().unwrap()), "[::1]:8080".parse().unwrap());
        assert_eq!(loopback_for("10.1.2.3:80".parse().unwrap()), "10.1.2.3:80".parse().unwrap());
    }
}
