//! The HTTP/1.1 server: connections accepted up to a cap, over TLS when configured (the handshake
//! within the header deadline), each request head read within a deadline (which also closes idle
//! keep-alive connections), the app served on each connection with the client's address
//! (`ConnectInfo`), and a graceful drain on shutdown.

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use std::net::SocketAddr;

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

/// How connections are handled.
#[derive(Debug, Clone)]
pub struct ServerSettings {
    /// Most connections open at once; past it the listener stops accepting (new connections wait
    /// in the kernel's backlog) until one closes.
    pub max_connections: usize,
    /// Longest the head of a request (request line and headers) may take to arrive, and longest
    /// an idle keep-alive connection stays open; the connection is then closed.
    pub header_read_timeout: Duration,
    /// Serve HTTPS with this configuration (plain HTTP when `None`).
    pub tls: Option<Arc<ServerConfig>>,
}

/// Pause after a failed `accept` (out of file descriptors, say) before trying again.
const ACCEPT_BACKOFF: Duration = Duration::from_millis(50);

/// Serves `app` on `listener` until `shutdown` resolves; then stops accepting, lets the requests
/// in flight finish (idle connections are closed at once) and returns.
pub async fn serve(listener: TcpListener, app: Router, settings: ServerSettings, shutdown: impl Future<Output = ()>) {
    let places = Arc::new(Semaphore::new(settings.max_connections));
    let graceful = GracefulShutdown::new();
    let mut builder = http1::Builder::new();
    builder.timer(TokioTimer::new()).header_read_timeout(settings.header_read_timeout);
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
        if let Err(error) = stream.set_nodelay(true) {
            tracing::debug!(%error, "cannot set TCP_NODELAY");
        }
        let (builder, watcher, app) = (builder.clone(), graceful.watcher(), app.clone());
        let tls = settings.tls.clone().map(TlsAcceptor::from);
        let handshake_timeout = settings.header_read_timeout;
        tokio::spawn(async move {
            match tls {
                None => connection(builder, watcher, app, peer, stream).await,
                Some(acceptor) => match tokio::time::timeout(handshake_timeout, acceptor.accept(stream)).await {
                    Ok(Ok(stream)) => connection(builder, watcher, app, peer, stream).await,
                    Ok(Err(error)) => tracing::debug!(%error, %peer, "TLS handshake failed"),
                    Err(_) => tracing::debug!(%peer, "TLS handshake too slow"),
                },
            }
            drop(place);
        });
    }
    drop(listener);
    graceful.shutdown().await;
}

/// Serves `app` on one connection from `peer`, each request carrying the peer's address.
async fn connection<S>(
    builder: http1::Builder,
    watcher: hyper_util::server::graceful::Watcher,
    app: Router,
    peer: SocketAddr,
    stream: S,
) where
    S: AsyncRead + AsyncWrite + Unpin + Send + 'static,
{
    let app = app.map_request(move |mut request: Request<Incoming>| {
        request.extensions_mut().insert(ConnectInfo(peer));
        request
    });
    let connection = watcher.watch(builder.serve_connection(TokioIo::new(stream), TowerToHyperService::new(app)));
    if let Err(error) = connection.await {
        tracing::debug!(%error, "connection ended with an error");
    }
}
