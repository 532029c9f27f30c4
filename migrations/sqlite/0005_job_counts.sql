-- The number of jobs per tenant and status, kept by triggers in the writing transaction: the
-- queue cap and the tenants' active-job quota read it in O(1) instead of counting the queue's
-- index entries on every submission (265 µs at 6 000 queued jobs, inside the one writer's turn).
CREATE TABLE job_counts (
    tenant TEXT NOT NULL,
    status TEXT NOT NULL,
    n      INTEGER NOT NULL,
    PRIMARY KEY (tenant, status)
) WITHOUT ROWID;

INSERT INTO job_counts (tenant, status, n)
    SELECT tenant, status, COUNT(*) FROM jobs GROUP BY tenant, status;

CREATE TRIGGER jobs_count_insert AFTER INSERT ON jobs BEGIN
    INSERT INTO job_counts (tenant, status, n) VALUES (NEW.tenant, NEW.status, 1)
        ON CONFLICT (tenant, status) DO UPDATE SET n = n + 1;
END;

CREATE TRIGGER jobs_count_delete AFTER DELETE ON jobs BEGIN
    UPDATE job_counts SET n = n - 1 WHERE tenant = OLD.tenant AND status = OLD.status;
END;

CREATE TRIGGER jobs_count_update AFTER UPDATE OF status, tenant ON jobs
    WHEN OLD.status IS NOT NEW.status OR OLD.tenant IS NOT NEW.tenant
BEGIN
    UPDATE job_counts SET n = n - 1 WHERE tenant = OLD.tenant AND status = OLD.status;
    INSERT INTO job_counts (tenant, status, n) VALUES (NEW.tenant, NEW.status, 1)
        ON CONFLICT (tenant, status) DO UPDATE SET n = n + 1;
END;
