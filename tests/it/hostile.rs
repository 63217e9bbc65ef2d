//! What a client does with its connection must not cost the others their service (issue 25):
//! uploads held by the bytes they sent and by a share per client, the budget of answers being
//! sent, gzip off the runtime, the limits on a head, on the connections of one address and on a
//! client that does not read, the lockout after failed authentications, a half-closed request,
//! the headers of the documentation's pages, encoded bodies and unknown expectations. Through
//! the router where the socket does not matter, through the real binary where it does.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpStream};
use std::pin::Pin;
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::{Body, Bytes};
use axum::extract::ConnectInfo;
use axum::http::{Method, Request, StatusCode, header};
use http_body::{Frame, SizeHint};
use http_body_util::BodyExt;
use serde_json::{Value, json};
use tower::ServiceExt;

use crate::support::raw::{self, RawConnection};
use crate::support::router::reference;
use crate::support::server::{IMPACT_BODY, Server};
use crate::support::{Config, Reply, app};

/// A body that sends `first` and then nothing, ever, having declared `declared` bytes (none:
/// no length).
struct Stalled {
    first: Option<Bytes>,
    declared: Option<u64>,
}

impl http_body::Body for Stalled {
    type Data = Bytes;
    type Error = std::convert::Infallible;

    fn poll_frame(mut self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<Option<Result<Frame<Bytes>, Self::Error>>> {
        match self.first.take() {
            Some(bytes) => Poll::Ready(Some(Ok(Frame::data(bytes)))),
            None => Poll::Pending,
        }
    }

    fn size_hint(&self) -> SizeHint {
        self.declared.map_or_else(SizeHint::new, SizeHint::with_exact)
    }
}

/// A body of these chunks, each ready at once, of no declared length.
struct Chunks(Vec<Bytes>);

impl http_body::Body for Chunks {
    type Data = Bytes;
    type Error = std::convert::Infallible;

    fn poll_frame(mut self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<Option<Result<Frame<Bytes>, Self::Error>>> {
        Poll::Ready((!self.0.is_empty()).then(|| Ok(Frame::data(self.0.remove(0)))))
    }
}

/// A request from `client` (its address) to `uri` with `body`, as the server hands it to the app.
fn from(client: [u8; 4], method: Method, uri: &str, body: Body) -> Request<Body> {
    let mut request =
        Request::builder().method(method).uri(uri).header(header::CONTENT_TYPE, "application/json").body(body).unwrap();
    request.extensions_mut().insert(ConnectInfo(SocketAddr::from((client, 40_000))));
    request
}

/// The reference impact from `client`.
fn impact_from(client: [u8; 4]) -> Request<Body> {
    from(client, Method::POST, "/v1/impact", Body::from(reference().to_string()))
}

/// A stalled upload from `client`: `declared` bytes announced, one sent.
fn stalled_from(client: [u8; 4], uri: &str, declared: Option<u64>) -> Request<Body> {
    from(client, Method::POST, uri, Body::new(Stalled { first: Some(Bytes::from_static(b"{")), declared }))
}

/// The answer of `router` to `request`, read whole.
async fn call(router: &Router, request: Request<Body>) -> Reply {
    let (head, body) = router.clone().oneshot(request).await.expect("infallible").into_parts();
    Reply::new(head, &body.collect().await.expect("body").to_bytes())
}

/// Starts `request` on `router` in the background, where it stays until the test ends.
fn stall(router: &Router, request: Request<Body>) -> tokio::task::JoinHandle<Reply> {
    let router = router.clone();
    tokio::spawn(async move { call(&router, request).await })
}

#[tokio::test]
async fn an_upload_holds_the_bytes_it_sent_not_the_length_it_declares() {
    // The budget is one batch body: sixteen uploads that each declared a whole batch and sent a
    // byte used to hold it all.
    let batch = 4 * 1024 * 1024;
    let config = Config {
        upload_budget_bytes: batch,
        upload_budget_per_client_bytes: batch,
        batch_body_limit_bytes: batch,
        ..Config::default()
    };
    let router = app(&config);
    let stalled: Vec<_> =
        (0..16).map(|_| stall(&router, stalled_from([10, 0, 0, 2], "/v1/batch", Some(batch as u64)))).collect();
    tokio::time::sleep(Duration::from_millis(100)).await;
    let answer = call(&router, impact_from([10, 0, 0, 1])).await;
    assert_eq!(answer.status, 200, "{}", answer.text);
    stalled.iter().for_each(tokio::task::JoinHandle::abort);
}

#[tokio::test]
async fn one_client_holds_at_most_its_share_of_the_uploads() {
    let config = Config {
        upload_budget_bytes: 16_384,
        upload_budget_per_client_bytes: 8_192,
        body_limit_bytes: 8_192,
        batch_body_limit_bytes: 8_192,
        ..Config::default()
    };
    let router = app(&config);
    // An upload of no declared length holds the route's limit: this client's whole share.
    let stalled = stall(&router, stalled_from([10, 0, 0, 2], "/v1/impact", None));
    tokio::time::sleep(Duration::from_millis(50)).await;
    let refused = call(&router, impact_from([10, 0, 0, 2])).await;
    let problem = refused.problem(503);
    assert!(problem["detail"].as_str().unwrap().contains("share of 8192 bytes"), "{problem}");
    assert_eq!(refused.header("retry-after"), Some("1"));
    assert_eq!(call(&router, impact_from([10, 0, 0, 1])).await.status, 200, "another client has the rest");
    stalled.abort();
    let _ = stalled.await;
    assert_eq!(call(&router, impact_from([10, 0, 0, 2])).await.status, 200, "the share came back");
}

#[tokio::test]
async fn a_body_that_outgrows_the_budget_as_it_arrives_is_refused_and_its_connection_closed() {
    let config = Config {
        upload_budget_bytes: 100_000,
        upload_budget_per_client_bytes: 100_000,
        body_limit_bytes: 40_000,
        batch_body_limit_bytes: 100_000,
        ..Config::default()
    };
    let router = app(&config);
    let stalled = stall(&router, stalled_from([10, 0, 0, 2], "/v1/impact", None));
    tokio::time::sleep(Duration::from_millis(50)).await;
    // 90 KB in chunks of 10 KB, no length declared: it holds what it has, until it no longer fits.
    let body = Body::new(Chunks(vec![Bytes::from(vec![b' '; 10_000]); 9]));
    let refused = call(&router, from([10, 0, 0, 1], Method::POST, "/v1/batch", body)).await;
    refused.problem(503);
    assert_eq!(refused.header("connection"), Some("close"), "the rest of the body is not read");
    stalled.abort();
}

#[tokio::test]
async fn a_body_in_a_content_coding_is_415_and_an_unknown_expectation_417() {
    let router = app(&Config::default());
    let with = |name: &str, value: &str| {
        let mut request = impact_from([10, 0, 0, 1]);
        request.headers_mut().insert(header::HeaderName::from_bytes(name.as_bytes()).unwrap(), value.parse().unwrap());
        request
    };
    let encoded = call(&router, with("content-encoding", "gzip")).await;
    encoded.problem(415);
    assert_eq!(encoded.header("accept-encoding"), Some("identity"));
    call(&router, with("content-encoding", "identity, gzip")).await.problem(415);
    assert_eq!(call(&router, with("content-encoding", "Identity")).await.status, 200);
    call(&router, with("expect", "200-ok")).await.problem(417);
    assert_eq!(call(&router, with("expect", "100-Continue")).await.status, 200);
}

#[tokio::test]
async fn the_documentation_has_the_security_headers_of_the_page() {
    let router = app(&Config::default());
    for path in ["/docs/", "/docs/swagger-ui.css", "/docs/swagger-initializer.js", "/"] {
        let answer = call(&router, from([10, 0, 0, 1], Method::GET, path, Body::empty())).await;
        assert_eq!(answer.status, 200, "{path}");
        let policy = answer.header("content-security-policy").unwrap_or_else(|| panic!("{path}: no policy"));
        for directive in ["default-src 'self'", "script-src 'self';", "frame-ancestors 'none'", "object-src 'none'"] {
            assert!(policy.contains(directive), "{path}: {policy}");
        }
        assert_eq!(answer.header("x-content-type-options"), Some("nosniff"), "{path}");
        assert_eq!(answer.header("referrer-policy"), Some("no-referrer"), "{path}");
    }
}

/// A trajectory of `points` samples from the reference drop.
fn trajectory(points: u32) -> Value {
    let mut body = reference();
    body["sampling"] = json!({ "points": points });
    body
}

#[tokio::test]
async fn an_answer_past_the_budget_of_answers_is_503_and_the_bytes_come_back_when_it_is_sent() {
    let body = trajectory(2_000).to_string();
    let size =
        call(&app(&Config::default()), from([10, 0, 0, 1], Method::POST, "/v1/trajectory", Body::from(body.clone())))
            .await
            .text
            .len();
    let router = app(&Config { answer_budget_bytes: size * 3 / 2, ..Config::default() });
    let request = || from([10, 0, 0, 1], Method::POST, "/v1/trajectory", Body::from(body.clone()));
    // The first answer, not read yet, holds its bytes.
    let unread = router.clone().oneshot(request()).await.unwrap();
    assert_eq!(unread.status(), 200);
    let refused = call(&router, request()).await;
    let problem = refused.problem(503);
    assert!(problem["detail"].as_str().unwrap().contains("bytes of answers being sent"), "{problem}");
    assert_eq!(refused.header("retry-after"), Some("1"));
    // Small answers still fit, and the probes are never refused.
    assert_eq!(call(&router, impact_from([10, 0, 0, 1])).await.status, 200);
    assert_eq!(call(&router, from([10, 0, 0, 1], Method::GET, "/healthz", Body::empty())).await.status, 200);
    // Once the first is read (or dropped), the next fits.
    let read = unread.into_body().collect().await.unwrap().to_bytes();
    assert_eq!(read.len(), size);
    assert_eq!(call(&router, request()).await.status, 200);
}

/// The answer to `request` with `accept-encoding: gzip`, and without.
async fn gzipped_and_plain(router: &Router, request: impl Fn() -> Request<Body>) -> (Vec<u8>, Vec<u8>) {
    let mut gzipped = request();
    gzipped.headers_mut().insert(header::ACCEPT_ENCODING, "gzip".parse().unwrap());
    let (head, body) = router.clone().oneshot(gzipped).await.unwrap().into_parts();
    assert_eq!(head.headers.get("content-encoding").map(|v| v.to_str().unwrap()), Some("gzip"));
    assert!(head.headers.get("content-length").is_none());
    assert!(head.headers.get_all("vary").iter().any(|v| v == "accept-encoding"));
    let compressed = body.collect().await.unwrap().to_bytes();
    let mut decompressed = Vec::new();
    flate2::read::GzDecoder::new(&compressed[..]).read_to_end(&mut decompressed).expect("a whole gzip stream");
    let plain = router.clone().oneshot(request()).await.unwrap().into_body().collect().await.unwrap().to_bytes();
    assert!(compressed.len() * 3 < plain.len(), "{} vs {}", compressed.len(), plain.len());
    (decompressed, plain.to_vec())
}

#[tokio::test]
async fn large_and_streamed_answers_gzip_to_what_they_are_uncompressed() {
    let router = app(&Config::default());
    // 10,000 samples: megabytes of JSON, compressed off the runtime in pieces.
    let body = trajectory(10_000).to_string();
    let (decompressed, plain) =
        gzipped_and_plain(&router, || from([10, 0, 0, 1], Method::POST, "/v1/trajectory", Body::from(body.clone())))
            .await;
    assert!(plain.len() > 1_000_000, "{} bytes", plain.len());
    assert_eq!(decompressed, plain);
    // A streamed batch, flushed line by line.
    let item = json!({"kind": "trajectory", "request": trajectory(500)});
    let batch = json!({ "items": vec![item; 8] }).to_string();
    let (decompressed, plain) = gzipped_and_plain(&router, || {
        from([10, 0, 0, 1], Method::POST, "/v1/batch?format=ndjson", Body::from(batch.clone()))
    })
    .await;
    // Lines come as their items are answered: compare them in the order of their items.
    let lines = |text: &[u8]| -> Vec<Value> {
        let mut lines: Vec<Value> =
            String::from_utf8_lossy(text).lines().map(|line| serde_json::from_str(line).unwrap()).collect();
        lines.sort_by_key(|line| line["index"].as_u64());
        lines
    };
    assert_eq!(lines(&decompressed).len(), 8);
    assert_eq!(lines(&decompressed), lines(&plain));
}

/// A TCP connection to `address` from the loopback address `source` (127.0.0.2: another client).
fn connect_from(source: [u8; 4], address: &str) -> TcpStream {
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let address: SocketAddr = address.parse().unwrap();
    let stream = runtime
        .block_on(async {
            let socket = tokio::net::TcpSocket::new_v4()?;
            socket.bind(SocketAddr::from((source, 0)))?;
            socket.connect(address).await?.into_std()
        })
        .unwrap_or_else(|e| panic!("cannot connect from {source:?}: {e}"));
    stream.set_nonblocking(false).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    stream
}

/// The status of the answer to `request` on `stream`, `None` if it was closed without one.
fn status_on(stream: &mut TcpStream, request: &str) -> Option<u16> {
    stream.write_all(request.as_bytes()).ok()?;
    let mut line = String::new();
    BufReader::new(stream).read_line(&mut line).ok()?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Waits until a log line of `server` contains every one of `parts`.
fn wait_for_log(server: &Server, parts: &[&str], limit: Duration) {
    let deadline = Instant::now() + limit;
    while !server.logs().iter().any(|line| parts.iter().all(|part| line.contains(part))) {
        assert!(Instant::now() < deadline, "no log line with {parts:?}:\n{}", server.logs().join("\n"));
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_head_of_16_kib_is_431_and_a_smaller_one_is_served() {
    let server = Server::start(&[]);
    // Exactly 16 KiB of a head that has not ended: the server has read it all when it answers.
    let start = "GET /healthz HTTP/1.1\r\nHost: test\r\nX-Padding: ";
    let head = format!("{start}{}", "a".repeat(16 * 1024 - start.len()));
    let mut connection = RawConnection::open(&server.address).unwrap();
    let answer = connection.request(&head).expect("an answer");
    assert_eq!(answer.status, 431);
    assert!(connection.read_response().is_err(), "the connection is closed");
    let head = format!("{start}{}\r\n\r\n", "a".repeat(15 * 1024));
    assert_eq!(RawConnection::open(&server.address).unwrap().request(&head).unwrap().status, 200);
}

#[test]
fn one_address_holds_at_most_its_share_of_the_connections_and_the_others_are_served() {
    let server = Server::start(&["--max-connections", "8", "--max-connections-per-client", "3"]);
    let held: Vec<TcpStream> = (0..3).map(|_| connect_from([127, 0, 0, 1], &server.address)).collect();
    std::thread::sleep(Duration::from_millis(200));
    let mut fourth = connect_from([127, 0, 0, 1], &server.address);
    assert_eq!(status_on(&mut fourth, &raw::get("/healthz", true)), None, "closed without an answer");
    let mut other = connect_from([127, 0, 0, 2], &server.address);
    assert_eq!(status_on(&mut other, &raw::get("/healthz", true)), Some(200), "another address is served");
    wait_for_log(&server, &["holds its share of the connections", "127.0.0.1"], Duration::from_secs(5));
    drop(held);
    std::thread::sleep(Duration::from_millis(200));
    let mut again = connect_from([127, 0, 0, 1], &server.address);
    assert_eq!(status_on(&mut again, &raw::get("/healthz", true)), Some(200), "the places came back");
}

/// A key file of `lines` in a folder of this test's own, named by `test`.
fn key_file(test: &str, lines: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("airdrop-hostile-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("keys");
    std::fs::write(&file, lines).unwrap();
    file
}

#[test]
fn with_keys_a_key_holds_at_most_its_share_of_the_connections() {
    let (tablet, laptop) = ("0123456789abcdef-tablet", "0123456789abcdef-laptop");
    let file = key_file("seats", &format!("tablet: {tablet}\nlaptop: {laptop}\n"));
    let args =
        ["--api-keys-file", file.to_str().unwrap(), "--max-connections", "8", "--max-connections-per-client", "2"];
    let server = Server::start(&args);
    let impact = |key: &str| {
        let head = raw::post_head("/v1/impact", IMPACT_BODY.len(), false);
        let head = head.replacen("\r\n", &format!("\r\nAuthorization: Bearer {key}\r\n"), 1);
        head + IMPACT_BODY
    };
    // Two connections of the tablet's key from one address: each moves from the address's share
    // to the key's, so the address holds none of its share and a third connection is accepted...
    let mut held: Vec<TcpStream> = (0..2).map(|_| connect_from([127, 0, 0, 1], &server.address)).collect();
    for stream in &mut held {
        assert_eq!(status_on(stream, &impact(tablet)), Some(200));
    }
    let mut third = connect_from([127, 0, 0, 1], &server.address);
    assert_eq!(status_on(&mut third, &impact(tablet)), Some(503), "the key holds its share");
    wait_for_log(&server, &["a key holds its share of the connections", "key:tablet"], Duration::from_secs(5));
    // ... where another key, behind the same address, is served.
    let mut other = connect_from([127, 0, 0, 1], &server.address);
    assert_eq!(status_on(&mut other, &impact(laptop)), Some(200), "another key is served");
    drop(held);
    std::thread::sleep(Duration::from_millis(200));
    let mut again = connect_from([127, 0, 0, 1], &server.address);
    assert_eq!(status_on(&mut again, &impact(tablet)), Some(200), "the key's places came back");
}

#[test]
fn an_address_over_its_failed_authentication_limit_is_429_even_with_the_right_key() {
    let key = "0123456789abcdef-tablet";
    let file = key_file("lockout", &format!("tablet: {key}\n"));
    let server = Server::start(&["--api-keys-file", file.to_str().unwrap()]);
    let mut client = server.client();
    let mut impact = |key: &str| {
        let authorization = format!("Bearer {key}");
        let headers = [("content-type", "application/json"), ("authorization", authorization.as_str())];
        client.call(Method::POST, "/v1/impact", &headers, IMPACT_BODY)
    };
    for guess in 0..30 {
        assert_eq!(impact(&format!("wrong-guess-number-{guess:04}")).status, 401);
    }
    assert_eq!(impact("wrong-guess-number-0030").status, 429, "the 31st failure");
    // Locked out: the right key is not even looked at.
    let locked = impact(key);
    assert_eq!(locked.status, StatusCode::TOO_MANY_REQUESTS, "{}", locked.text);
    let wait: u64 = locked.header("retry-after").and_then(|s| s.parse().ok()).expect("retry-after");
    assert!((1..=2).contains(&wait), "{wait}");
    std::thread::sleep(Duration::from_secs(wait) + Duration::from_millis(100));
    assert_eq!(impact(key).status, 200, "after the lockout the right key is accepted");
}

/// A Monte Carlo run that takes the debug build seconds.
fn heavy_dispersion() -> String {
    json!({
        "release": {"position": {"up_m": 9000}, "velocity": {"east_mps": 60}},
        "cargo": {"mass_kg": 100, "ballistic_coefficient_kg_m2": 100},
        "uncertainty": {"wind_mps": 2, "release_timing_s": 0.3, "drag_coefficient_relative": 0.05},
        "method": "monte_carlo", "samples": 30_000
    })
    .to_string()
}

#[test]
fn a_request_whose_client_half_closes_is_dropped_and_says_so_in_the_log() {
    let server = Server::start(&[]);
    let mut stream = TcpStream::connect(&server.address).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    stream.write_all(raw::post("/v1/dispersion", &heavy_dispersion(), false).as_bytes()).unwrap();
    stream.shutdown(Shutdown::Write).unwrap();
    let mut answer = Vec::new();
    let _ = stream.read_to_end(&mut answer);
    assert!(answer.is_empty(), "{}", String::from_utf8_lossy(&answer));
    let peer = stream.local_addr().unwrap().to_string();
    wait_for_log(&server, &["half-close", "request dropped", &peer], Duration::from_secs(5));
}

#[test]
fn a_client_that_does_not_read_loses_its_answer_at_the_write_timeout_and_its_bytes_come_back() {
    // Four trajectories of 10,000 samples: about 9 MB of JSON, far more than the sockets hold.
    let item = json!({"kind": "trajectory", "request": trajectory(10_000)});
    let batch = json!({ "items": vec![item; 4] }).to_string();
    let size = tokio::runtime::Runtime::new().unwrap().block_on(async {
        call(&app(&Config::default()), from([10, 0, 0, 1], Method::POST, "/v1/batch", Body::from(batch.clone())))
            .await
            .text
            .len()
    });
    // Room for the batch's answer and 1 MB: not for a trajectory's 2 MB besides.
    let budget = (size + 1_000_000).to_string();
    let server = Server::start(&["--write-timeout", "3s", "--answer-budget-bytes", &budget]);
    let mut reader = server.client();
    let mut unread = TcpStream::connect(&server.address).unwrap();
    unread.write_all(raw::post("/v1/batch", &batch, false).as_bytes()).unwrap();
    wait_for_log(&server, &["route=/v1/batch", "status=200"], Duration::from_secs(60));
    let refused = reader.post("/v1/trajectory", &trajectory(10_000).to_string());
    assert_eq!(refused.status, 503, "the unread answer holds the budget");
    wait_for_log(&server, &["took nothing of its answer within the write timeout"], Duration::from_secs(10));
    let answered = reader.post("/v1/batch", &batch);
    assert_eq!((answered.status, answered.text.len()), (StatusCode::OK, size), "its bytes came back");
    drop(unread);
}
