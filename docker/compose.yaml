# docker compose -f docker/compose.yaml up --build
services:
  stochtower:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:8080:8080"
    environment:
      STOCHTOWER_WORKERS: "0"          # one per core
      # STOCHTOWER_BIND and STOCHTOWER_DATABASE are set in the image
    volumes:
      - stochtower-data:/var/lib/stochtower
    stop_grace_period: 20s
    restart: unless-stopped

volumes:
  stochtower-data:
