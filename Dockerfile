# syntax=docker/dockerfile:1
# airdrop-planner: build with the official Rust image, run on distroless (glibc, no shell) as a
# non-root user. Build:  docker build -t airdrop-planner .
# Run:                   docker run --rm -p 8080:8080 airdrop-planner

FROM rust:1.95-slim-bookworm AS builder
WORKDIR /build

# Dependencies first, in a layer of their own: it is rebuilt only when the manifest or the lock
# file changes (the [[bench]] targets must exist for the manifest to load, hence benches/).
COPY Cargo.toml Cargo.lock ./
COPY benches ./benches
RUN mkdir src \
    && echo 'fn main() {}' > src/main.rs \
    && touch src/lib.rs \
    && cargo build --release --locked \
    && rm -rf src

# Then the service itself.
COPY src ./src
RUN touch src/main.rs src/lib.rs \
    && cargo build --release --locked \
    && cp target/release/airdrop-planner /airdrop-planner

FROM gcr.io/distroless/cc-debian12:nonroot
COPY --from=builder /airdrop-planner /usr/local/bin/airdrop-planner
ENV AIRDROP_BIND=0.0.0.0:8080 \
    AIRDROP_LOG_FORMAT=json
# 65532 is the `nonroot` user of the distroless image.
USER 65532:65532
EXPOSE 8080
# The binary checks itself: GET /healthz on the bind address (no curl in the image).
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/airdrop-planner", "healthcheck"]
ENTRYPOINT ["/usr/local/bin/airdrop-planner"]
CMD ["serve"]
