//! The HTTP/1.1 server: connections accepted up to a cap, and from one address up to its share
//! of it (its further connections closed at once; a connection moves to the share of the key
//! its requests give, see [`Seat`]); over TLS when configured (the handshake within
//! the header deadline); each request head read within a deadline (which also closes idle
//! keep-alive connections) and within [`MAX_HEAD_BYTES`] (431 beyond); the connection's buffers
//! bounded; its writes under a deadline (a client that takes nothing of its answer for the write
//! timeout loses it and its connection); the app served on each connection with the client's
//! address (`ConnectInfo`); and a graceful drain on shutdown.

mod write_deadline;

use std::future::Future;
use std::net::{IpAddr, SocketAddr};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::Router;
use axum::extract::ConnectInfo;
use axum::http::Request;
use hyper::body::Incoming;
use hyper::server::conn::http1;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use tokio::io::{AsyncRead, AsyncWrite};
use tokio::net::TcpListener;
use tokio::sync::Semaphore;
use tokio_rustls::TlsAcceptor;
use tokio_rustls::rustls::ServerConfig;
use tower::ServiceExt;

use crate::shares::{Budget, Client, Seat};
use write_deadline::WriteDeadline;

/// How connections are handled.
#[derive(Debug, Clone)]
pub struct ServerSettings {
    /// Most connections open at once; past it the listener stops accepting (new connections wait
    /// in the kernel's backlog) until one closes.
    pub max_connections: usize,
    /// Most connections open at once of one client: its address, and with keys the key its
    /// requests give. An address's further connections are closed as soon as they are accepted,
    /// a key's answered 503 and closed, so that the others keep the rest of the places.
    pub max_connections_per_client: usize,
    /// Longest the head of a request (request line and headers) may take to arrive, and longest
    /// an idle keep-alive connection stays open; the connection is then closed.
    pub header_read_timeout: Duration,
    /// Longest a connection may wait for its client to take any more of an answer; the
    /// connection is then closed and the answer dropped.
    pub write_timeout: Duration,
    /// Serve HTTPS with this configuration (plain HTTP when `None`).
    pub tls: Option<Arc<ServerConfig>>,
}

/// The most bytes of a request's head (request line and headers): a larger one is answered 431
/// (by hyper, without a body) and its connection closed.
pub const MAX_HEAD_BYTES: usize = 16 * 1024;

/// hyper's buffers of one connection, each at most this: what it has read (a head, or a chunk of
/// a body) and the answer it has queued to write.
pub const CONNECTION_BUFFER_BYTES: usize = 16 * 1024;

/// rustls's buffer of a TLS connection's answer not yet written, at most this.
pub const TLS_BUFFER_BYTES: usize = 16 * 1024;

/// Pause after a failed `accept` (out of file descriptors, say) before trying again.
const ACCEPT_BACKOFF: Duration = Duration::from_millis(50);

/// The connections closed because their address held its share are logged at most this often.
const REFUSALS_LOGGED_EVERY: Duration = Duration::from_secs(10);

/// Serves `app` on `listener` until `shutdown` resolves; then stops accepting, lets the requests
/// in flight finish (idle connections are closed at once) and returns.
pub async fn serve(listener: TcpListener, app: Router, settings: ServerSettings, shutdown: impl Future<Output = ()>) {
    let places = Arc::new(Semaphore::new(settings.max_connections));
    let shares = Budget::<Client>::new(settings.max_connections, settings.max_connections_per_client);
    let mut refusals = Refusals::default();
    let graceful = GracefulShutdown::new();
    let mut builder = http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(settings.header_read_timeout)
        .max_header_size(MAX_HEAD_BYTES)
        .max_buf_size(CONNECTION_BUFFER_BYTES);
    let mut shutdown = std::pin::pin!(shutdown);
    loop {
        let place = tokio::select! {
            place = places.clone().acquire_owned() => place,
            () = &mut shutdown => break,
        };
        let Ok(place) = place else { break };
        let (stream, peer) = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok(accepted) => accepted,
                Err(error) => {
                    tracing::warn!(%error, "cannot accept a connection");
                    tokio::time::sleep(ACCEPT_BACKOFF).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        let Ok(seat) = shares.take(Client::Address(peer.ip()), 1) else {
            refusals.note(peer.ip(), settings.max_connections_per_client);
            continue;
        };
        let seat = Seat(Arc::new(Mutex::new(seat)));
        if let Err(error) = stream.set_nodelay(true) {
            tracing::debug!(%error, "cannot set TCP_NODELAY");
        }
        let stream = WriteDeadline::new(stream, settings.write_timeout, peer);
        let (builder, watcher, app) = (builder.clone(), graceful.watcher(), app.clone());
        let tls = settings.tls.clone().map(TlsAcceptor::from);
        let handshake_timeout = settings.header_read_timeout;
        tokio::spawn(async move {
            match tls {
                None => connection(builder, watcher, app, peer, seat, stream).await,
                Some(acceptor) => {
                    let handshake = acceptor.accept_with(stream, |tls| tls.set_buffer_limit(Some(TLS_BUFFER_BYTES)));
                    match tokio::time::timeout(handshake_timeout, handshake).await {
                        Ok(Ok(stream)) => connection(builder, watcher, app, peer, seat, stream).await,
                        Ok(Err(error)) => tracing::debug!(%error, %peer, "TLS handshake failed"),
                        Err(_) => tracing::debug!(%peer, "TLS handshake too slow"),
                    }
                }
            }
            drop(place);
        });
    }
    drop(listener);
    graceful.shutdown().await;
}

/// The connections closed because their address held its share, counted between log lines.
#[derive(Debug, Default)]
struct Refusals {
    count: u64,
    logged: Option<Instant>,
}

impl Refusals {
    /// Counts one refused connection from `address`; logs the count now and then.
    fn note(&mut self, address: IpAddr, share: usize) {
        self.count += 1;
        if self.logged.is_none_or(|logged| logged.elapsed() >= REFUSALS_LOGGED_EVERY) {
            tracing::warn!(
                %address,
                share,
                refused = self.count,
                "an address holds its share of the connections; its new connections are closed at once"
            );
            self.count = 0;
            self.logged = Some(Instant::now());
        }
    }
}

/// Serves `app` on one connection from `peer`, each request carrying the peer's address and
/// the connection's seat in its client's share.
async fn connection<S>(
    builder: http1::Builder,
    watcher: hyper_util::server::graceful::Watcher,
    app: Router,
    peer: SocketAddr,
    seat: Seat,
    stream: S,
) where
    S: AsyncRead + AsyncWrite + Unpin + Send + 'static,
{
    let app = app.map_request(move |mut request: Request<Incoming>| {
        request.extensions_mut().insert(ConnectInfo(peer));
        request.extensions_mut().insert(seat.clone());
        request
    });
    let connection = watcher.watch(builder.serve_connection(TokioIo::new(stream), TowerToHyperService::new(app)));
    match connection.await {
        // The client's end of the stream came while a request was read or answered: it closed
        // the connection, or only its sending side (a half-close). hyper cannot tell the two
        // apart, and it takes the end as the client leaving (which is how the work of a client
        // that left is stopped), so the request is dropped without an answer.
        Err(error) if error.is_incomplete_message() => tracing::info!(
            %peer,
            "the client closed the connection, or its sending side (a half-close), before its answer was sent; request dropped"
        ),
        Err(error) => tracing::debug!(%error, %peer, "connection ended with an error"),
        Ok(()) => {}
    }
}
