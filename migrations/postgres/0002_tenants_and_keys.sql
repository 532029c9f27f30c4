-- Teams on one service: every job belongs to a tenant (jobs from before this migration to
-- `default`), and API keys live here, each as a short public prefix and the SHA-256 of the
-- whole key (the key itself is never stored).
ALTER TABLE jobs ADD COLUMN tenant TEXT NOT NULL DEFAULT 'default';
CREATE INDEX jobs_tenant ON jobs (tenant, created_ms DESC, seq DESC);
CREATE INDEX jobs_tenant_active ON jobs (tenant) WHERE status IN ('accepted', 'running');

CREATE TABLE api_keys (
    prefix       TEXT PRIMARY KEY,                   -- public: the key's first characters
    hash         TEXT NOT NULL,                      -- SHA-256 of the whole key, hex
    tenant       TEXT NOT NULL,
    role         TEXT NOT NULL CHECK (role IN ('submit', 'read', 'admin')),
    name         TEXT,
    created_ms   BIGINT NOT NULL DEFAULT stochtower_now_ms(),
    expires_ms   BIGINT,
    revoked_ms   BIGINT,
    last_used_ms BIGINT
);
