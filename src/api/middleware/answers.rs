//! Answers on their way out: the budget of answer bytes held while they are sent, and gzip.
//!
//! - **The budget** (`--answer-budget-bytes`): an answer whose size is known when it is ready
//!   holds its bytes until it has been handed to the connection whole, or dropped (its client
//!   left, or did not read within the write timeout); one that does not fit with the answers
//!   already held is a 503 with `retry-after`, and its bytes are freed at once. A gzipped answer
//!   holds its compressor's state besides ([`GZIP_STATE_BYTES`]), streamed or not. A large answer is
//!   handed over in copied pieces of [`PIECE`] bytes, so that its buffer is freed as soon as its
//!   last piece is taken. Streamed answers (NDJSON) hold one item at a time and are not counted
//!   but for their compressor.
//!   Probes and metrics are exempt.
//! - **gzip**, for a client that accepts it and an answer of at least 1 KiB that is not already
//!   encoded (nor an image other than SVG, a gRPC message or an event stream): pieces of up to
//!   16 KiB are compressed on the async runtime, larger ones (up to [`GZIP_PIECE`]) on the
//!   blocking pool, at most one piece per answer and `--workers` pieces at once, so that the
//!   compression of a large answer never holds up the light requests. What has been compressed is
//!   flushed at the end of every chunk the answer is made of (an NDJSON line is sent as it comes).

use std::future::Future;
use std::io::{self, Write};
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll, ready};

use axum::body::{Body, Bytes};
use axum::extract::{MatchedPath, Request};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use flate2::Compression;
use flate2::write::GzEncoder;
use http_body::{Body as _, Frame, SizeHint};
use tokio::sync::Semaphore;

use super::intake::OPERATIONAL_ROUTES;
use crate::api::error::Problem;
use crate::api::jobs::RETRY_AFTER_S;
use crate::shares::{Budget, Hold};

/// Answers smaller than this are sent uncompressed.
const COMPRESS_ABOVE_BYTES: u64 = 1024;

/// The most bytes of a large answer handed to the connection at once (a copy).
pub const PIECE: usize = 16 * 1024;

/// The most bytes compressed at once off the runtime.
const GZIP_PIECE: usize = 256 * 1024;

/// Pieces up to this size are compressed on the runtime: a fraction of a millisecond.
const GZIP_INLINE: usize = 16 * 1024;

/// What a gzipped answer holds of the budget besides its size: its compressor's state (about
/// 350 KiB: miniz_oxide's dictionary, hash chains, code and output buffers, and flate2's
/// buffer), with a margin.
const GZIP_STATE_BYTES: usize = 384 * 1024;

/// The settings of the answers' layer.
#[derive(Debug, Clone)]
pub struct Answers {
    /// Bytes of answers held at once.
    pub budget: Arc<Budget<()>>,
    /// Pieces that may be compressed at once off the runtime.
    pub compressions: Arc<Semaphore>,
}

/// The middleware: the answer's bytes held in the budget (503 when they do not fit), gzip when
/// the client accepts it.
pub async fn send(answers: &Answers, request: Request, next: impl AsyncFnOnce(Request) -> Response) -> Response {
    let gzip = accepts_gzip(request.headers());
    let exempt =
        request.extensions().get::<MatchedPath>().is_some_and(|route| OPERATIONAL_ROUTES.contains(&route.as_str()));
    let response = next(request).await;
    let size = http_body::Body::size_hint(response.body()).exact();
    let compressible = compressible(response.headers(), size);
    let gzip = gzip && compressible;
    let bytes = size.map_or(0, |size| usize::try_from(size).unwrap_or(usize::MAX)).saturating_add(if gzip {
        GZIP_STATE_BYTES
    } else {
        0
    });
    let hold = match (bytes > 0 && !exempt).then_some(bytes) {
        Some(bytes) => match answers.budget.take((), bytes) {
            Ok(hold) => Some(hold),
            Err(_) => {
                tracing::warn!(
                    budget = answers.budget.limit(),
                    bytes,
                    "the budget of answers is in use; refusing an answer"
                );
                let detail = format!(
                    "the server holds its limit of {} bytes of answers being sent; retry in {RETRY_AFTER_S} s",
                    answers.budget.limit()
                );
                return Problem::new(StatusCode::SERVICE_UNAVAILABLE, detail)
                    .with_retry_after(RETRY_AFTER_S)
                    .into_response();
            }
        },
        None => None,
    };
    let (mut parts, body) = response.into_parts();
    if compressible && !parts.headers.get_all(header::VARY).iter().any(names_accept_encoding) {
        parts.headers.append(header::VARY, HeaderValue::from_static("accept-encoding"));
    }
    let gzip = gzip.then(|| {
        parts.headers.remove(header::ACCEPT_RANGES);
        parts.headers.remove(header::CONTENT_LENGTH);
        parts.headers.insert(header::CONTENT_ENCODING, HeaderValue::from_static("gzip"));
        Gzip {
            encoder: Some(GzEncoder::new(Vec::new(), Compression::default())),
            job: None,
            compressions: answers.compressions.clone(),
        }
    });
    let outgoing = Outgoing { inner: body, current: Bytes::new(), inner_done: false, hold, gzip };
    Response::from_parts(parts, Body::new(outgoing))
}

/// Whether the client accepts gzip at least as much as no coding (`Accept-Encoding`, with
/// q-values and `*`).
fn accepts_gzip(headers: &HeaderMap) -> bool {
    let (mut gzip, mut identity, mut any) = (None, None, None);
    let items = headers.get_all(header::ACCEPT_ENCODING).into_iter().filter_map(|value| value.to_str().ok());
    for item in items.flat_map(|value| value.split(',')) {
        let (coding, parameter) = item.split_once(';').map_or((item, None), |(coding, rest)| (coding, Some(rest)));
        let Some(q) = parameter.map_or(Some(1.0), q_value) else {
            continue;
        };
        match coding.trim().to_ascii_lowercase().as_str() {
            "gzip" | "x-gzip" => gzip = Some(q),
            "identity" => identity = Some(q),
            "*" => any = Some(q),
            _ => {}
        }
    }
    let gzip = gzip.or(any).unwrap_or(0.0);
    gzip > 0.0 && gzip >= identity.or(any).unwrap_or(0.0)
}

/// The weight of `q=0.5`, if it is one (between 0 and 1).
fn q_value(parameter: &str) -> Option<f32> {
    let (name, value) = parameter.trim().split_once('=')?;
    let q: f32 = value.trim().parse().ok()?;
    (name.trim().eq_ignore_ascii_case("q") && (0.0..=1.0).contains(&q)).then_some(q)
}

/// Whether a `Vary` value names `accept-encoding`.
fn names_accept_encoding(vary: &HeaderValue) -> bool {
    vary.as_bytes().split(|byte| *byte == b',').any(|name| name.trim_ascii().eq_ignore_ascii_case(b"accept-encoding"))
}

/// Whether an answer with these headers and this size is worth compressing.
fn compressible(headers: &HeaderMap, size: Option<u64>) -> bool {
    let content_type = headers.get(header::CONTENT_TYPE).and_then(|value| value.to_str().ok()).unwrap_or_default();
    let excluded = (content_type.starts_with("image/") && !content_type.starts_with("image/svg+xml"))
        || content_type.starts_with("application/grpc")
        || content_type.starts_with("text/event-stream");
    !excluded
        && !headers.contains_key(header::CONTENT_ENCODING)
        && !headers.contains_key(header::CONTENT_RANGE)
        && size.is_none_or(|size| size >= COMPRESS_ABOVE_BYTES)
}

/// An answer's body: its hold on the budget, its pieces, its compression.
struct Outgoing {
    inner: Body,
    /// The unsent rest of a chunk of `inner` larger than a piece.
    current: Bytes,
    inner_done: bool,
    hold: Option<Hold<()>>,
    gzip: Option<Gzip>,
}

/// One step of compression off the runtime: the encoder back, with what it wrote.
type Job = Pin<Box<dyn Future<Output = io::Result<(GzEncoder<Vec<u8>>, Bytes)>> + Send>>;

/// The compression of one answer.
struct Gzip {
    /// `None` while a job has it, or once the stream is finished.
    encoder: Option<GzEncoder<Vec<u8>>>,
    job: Option<Job>,
    compressions: Arc<Semaphore>,
}

/// Compresses `input` into `encoder`, flushing when asked; returns what it wrote.
fn deflate(mut encoder: GzEncoder<Vec<u8>>, input: &[u8], flush: bool) -> io::Result<(GzEncoder<Vec<u8>>, Bytes)> {
    encoder.write_all(input)?;
    if flush {
        encoder.flush()?;
    }
    let written = std::mem::take(encoder.get_mut());
    Ok((encoder, written.into()))
}

/// [`deflate`] on the blocking pool, when one of the compression slots is free.
async fn deflate_off_runtime(
    compressions: Arc<Semaphore>,
    encoder: GzEncoder<Vec<u8>>,
    input: Bytes,
    flush: bool,
) -> io::Result<(GzEncoder<Vec<u8>>, Bytes)> {
    let slot = compressions.acquire_owned().await.map_err(io::Error::other)?;
    tokio::task::spawn_blocking(move || {
        let _slot = slot;
        deflate(encoder, &input, flush)
    })
    .await
    .map_err(io::Error::other)?
}

/// What polling an answer's body gives.
type Polled = Poll<Option<Result<Frame<Bytes>, axum::Error>>>;

/// A data frame, or nothing yet when it is empty.
fn data(bytes: Bytes) -> Option<Polled> {
    (!bytes.is_empty()).then(|| Poll::Ready(Some(Ok(Frame::data(bytes)))))
}

impl Outgoing {
    /// Takes the next frame of `inner`: `Some` is a frame to pass on as it is (not data, or data
    /// that fit in a piece when not compressing); `None` when its data are now `current`, or
    /// when `inner` has ended.
    fn pull(&mut self, cx: &mut Context<'_>) -> Polled {
        match ready!(Pin::new(&mut self.inner).poll_frame(cx)) {
            Some(Ok(frame)) => match frame.into_data() {
                Ok(bytes) if self.gzip.is_none() && bytes.len() <= PIECE => Poll::Ready(Some(Ok(Frame::data(bytes)))),
                Ok(bytes) => {
                    self.current = bytes;
                    Poll::Ready(None)
                }
                Err(frame) => Poll::Ready(Some(Ok(frame))),
            },
            Some(Err(error)) => Poll::Ready(Some(Err(error))),
            None => {
                self.inner_done = true;
                Poll::Ready(None)
            }
        }
    }

    /// The answer as it is: pieces of `current` copied out, so that its buffer goes with the last.
    fn poll_identity(&mut self, cx: &mut Context<'_>) -> Polled {
        loop {
            if !self.current.is_empty() {
                let length = self.current.len().min(PIECE);
                let piece = Bytes::copy_from_slice(&self.current[..length]);
                self.current = if length == self.current.len() { Bytes::new() } else { self.current.slice(length..) };
                return Poll::Ready(Some(Ok(Frame::data(piece))));
            }
            if self.inner_done {
                self.hold = None;
                return Poll::Ready(None);
            }
            if let Some(frame) = ready!(self.pull(cx)) {
                return Poll::Ready(Some(frame));
            }
        }
    }

    /// The answer compressed: `current` a piece at a time, large pieces off the runtime.
    fn poll_gzip(&mut self, cx: &mut Context<'_>) -> Polled {
        loop {
            let Some(gzip) = self.gzip.as_mut() else {
                return Poll::Ready(None);
            };
            if let Some(job) = gzip.job.as_mut() {
                let (encoder, written) = ready!(job.as_mut().poll(cx)).map_err(axum::Error::new)?;
                gzip.job = None;
                gzip.encoder = Some(encoder);
                match data(written) {
                    Some(frame) => return frame,
                    None => continue,
                }
            }
            let Some(encoder) = gzip.encoder.take() else {
                self.hold = None;
                return Poll::Ready(None);
            };
            if !self.current.is_empty() {
                let piece = self.current.split_to(self.current.len().min(GZIP_PIECE));
                let flush = self.current.is_empty() && !http_body::Body::is_end_stream(&self.inner);
                if piece.len() <= GZIP_INLINE {
                    let (encoder, written) = deflate(encoder, &piece, flush).map_err(axum::Error::new)?;
                    gzip.encoder = Some(encoder);
                    if let Some(frame) = data(written) {
                        return frame;
                    }
                } else {
                    gzip.job = Some(Box::pin(deflate_off_runtime(gzip.compressions.clone(), encoder, piece, flush)));
                }
                continue;
            }
            if self.inner_done {
                let trailer = encoder.finish().map_err(axum::Error::new)?;
                self.hold = None;
                return Poll::Ready(Some(Ok(Frame::data(trailer.into()))));
            }
            gzip.encoder = Some(encoder);
            if let Some(frame) = ready!(self.pull(cx)) {
                return Poll::Ready(Some(frame));
            }
        }
    }
}

impl http_body::Body for Outgoing {
    type Data = Bytes;
    type Error = axum::Error;

    fn poll_frame(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<Result<Frame<Bytes>, Self::Error>>> {
        let this = self.get_mut();
        if this.gzip.is_some() { this.poll_gzip(cx) } else { this.poll_identity(cx) }
    }

    fn is_end_stream(&self) -> bool {
        match &self.gzip {
            Some(gzip) => gzip.encoder.is_none() && gzip.job.is_none(),
            None => self.current.is_empty() && (self.inner_done || self.inner.is_end_stream()),
        }
    }

    fn size_hint(&self) -> SizeHint {
        if self.gzip.is_some() {
            return SizeHint::default();
        }
        let inner = self.inner.size_hint();
        let current = self.current.len() as u64;
        match inner.exact() {
            Some(exact) => SizeHint::with_exact(exact + current),
            None => {
                let mut hint = SizeHint::new();
                hint.set_lower(inner.lower() + current);
                if let Some(upper) = inner.upper() {
                    hint.set_upper(upper + current);
                }
                hint
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accepts(value: &str) -> bool {
        let mut headers = HeaderMap::new();
        headers.insert(header::ACCEPT_ENCODING, HeaderValue::from_str(value).unwrap());
        accepts_gzip(&headers)
    }

    #[test]
    fn gzip_is_chosen_by_its_weight() {
        assert!(accepts("gzip") && accepts("br;q=1, gzip;q=0.5") && accepts("*") && accepts("x-gzip"));
        assert!(accepts("gzip;q=0.5, identity;q=0.5"), "gzip wins a tie");
        assert!(!accepts("gzip;q=0.5, identity") && !accepts("gzip;q=0") && !accepts("*;q=0") && !accepts("br"));
        assert!(!accepts("gzip;level=9"), "an item with another parameter is ignored");
        assert!(!accepts_gzip(&HeaderMap::new()));
    }
}
