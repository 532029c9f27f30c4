# Scale-out on PostgreSQL: one API node, N worker nodes, one database.
#   docker compose -f docker/compose.yaml up --build --scale worker=4
# The API (dashboard included) is on http://127.0.0.1:8080. Every worker is named after its
# container (the host name), which statusInfo's `node` and the leases show.
# API keys are on (STOCHTOWER_AUTH=keys): make the first admin key, shown once, with
#   docker compose -f docker/compose.yaml run --rm api keys create --tenant ops --role admin
# then more with it (`keys create --tenant T --role submit|read`), `keys list`, `keys revoke`.
# One machine needs none of this: `stochtower serve` on its embedded SQLite file is the default.
name: stochtower

x-stochtower: &stochtower
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: stochtower:latest
  environment: &environment
    STOCHTOWER_DATABASE: postgres://stochtower:stochtower@postgres:5432/stochtower
    STOCHTOWER_AUTH: keys
  depends_on:
    postgres:
      condition: service_healthy
  stop_grace_period: 20s
  restart: unless-stopped

services:
  postgres:
    image: postgres:16-bookworm
    environment:
      POSTGRES_USER: stochtower
      POSTGRES_PASSWORD: stochtower
      POSTGRES_DB: stochtower
    volumes:
      - postgres-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "stochtower", "-d", "stochtower"]
      interval: 5s
      timeout: 3s
      retries: 20
    restart: unless-stopped

  api:
    <<: *stochtower
    command: ["serve", "--workers", "0"]
    environment:
      <<: *environment
      STOCHTOWER_BIND: 0.0.0.0:8080
    ports:
      - "127.0.0.1:8080:8080"
    healthcheck:
      test: ["CMD", "stochtower", "healthcheck", "http://127.0.0.1:8080/healthz"]
      interval: 30s
      timeout: 5s
      start_period: 10s

  worker:
    <<: *stochtower
    command: ["worker"]
    environment:
      <<: *environment
      STOCHTOWER_WORKERS: "2"          # solver threads per worker container; unset = one per core
      STOCHTOWER_HEALTH_BIND: 0.0.0.0:8081
    healthcheck:
      test: ["CMD", "stochtower", "healthcheck", "http://127.0.0.1:8081/healthz"]
      interval: 30s
      timeout: 5s
      start_period: 10s

volumes:
  postgres-data:
