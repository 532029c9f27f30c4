# Multi-stage build: compile in the Rust image, run as a non-root user in a slim Debian.
# Build from the repository root:  docker build -f docker/Dockerfile -t stochtower .
# One container on its SQLite volume:  docker run -p 8080:8080 -v st:/var/lib/stochtower stochtower
# (API keys on: see STOCHTOWER_AUTH below for the first key)
# Many nodes on PostgreSQL:  docker compose -f docker/compose.yaml up --build --scale worker=N
FROM rust:1-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src src
COPY migrations migrations
COPY presets presets
COPY config config
COPY openapi openapi
COPY benches benches
RUN cargo build --release --locked --bin stochtower

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --home-dir /var/lib/stochtower --create-home stochtower
COPY --from=build /src/target/release/stochtower /usr/local/bin/stochtower
USER stochtower
WORKDIR /var/lib/stochtower
VOLUME ["/var/lib/stochtower"]
# Bound to every interface, so keys are on: make the first admin key with
#   docker run --rm -v st:/var/lib/stochtower stochtower keys create --tenant ops --role admin
ENV STOCHTOWER_BIND=0.0.0.0:8080 \
    STOCHTOWER_DATABASE=/var/lib/stochtower/stochtower.db \
    STOCHTOWER_AUTH=keys
EXPOSE 8080
STOPSIGNAL SIGTERM
# No shell involved (Debian's dash has no /dev/tcp): the binary checks itself. A worker
# container overrides it with its health port (see compose.yaml).
HEALTHCHECK --interval=30s --timeout=5s CMD ["stochtower", "healthcheck", "http://127.0.0.1:8080/healthz"]
ENTRYPOINT ["stochtower"]
CMD ["serve"]
