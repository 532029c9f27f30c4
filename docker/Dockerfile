# Multi-stage build: compile in the Rust image, run as a non-root user in a slim Debian.
# Build from the repository root:  docker build -f docker/Dockerfile -t stochtower .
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
ENV STOCHTOWER_BIND=0.0.0.0:8080 \
    STOCHTOWER_DATABASE=/var/lib/stochtower/stochtower.db
EXPOSE 8080
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=30s --timeout=3s CMD ["/bin/sh", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && grep -q '200 OK' <&3"]
ENTRYPOINT ["stochtower"]
CMD ["serve"]
